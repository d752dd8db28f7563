"""From an eigenmotion to a robot's joint trajectory (``eigenmotion generate``).

Two tasks: the ball task (reach → grasp → hold → move → hold around a ball at a given centre and
radius, targets as :func:`eigenmotion.sim.targets.task_targets` makes them) or a reach
from start to goal points. The joint angles come either from the VDM with an ideal servo
(:func:`eigenmotion.control.rollout.track`: no inverse kinematics, docs/method.md §7 step 6) or, with
``simulate``, from the MuJoCo plant (what the robot did). The result is a
:class:`~eigenmotion.export.JointTrajectory`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.export import JointTrajectory, from_task_log
from eigenmotion.generate import EigenMotion
from eigenmotion.robot.model import RobotModel, point_positions, rest_pose
from eigenmotion.robot.scene import BallParams
from eigenmotion.types import POINTS_OF_INTEREST, Trajectory


@dataclass(frozen=True)
class MotionRequest:
    """What to generate.

    Attributes:
        ball: the ball task's ball (``position`` ``None``: the robot's placement); ``None`` for
            a start/goal reach.
        start, goal: point name -> ``(3,)`` m for the reach (``start`` default the rest points;
            points missing from ``goal`` stay where they start).
        simulate: run it in MuJoCo and export what the robot did.
        fps: export rate, Hz.
        seed: seed of the embedded synthetic data set the default models are fitted on.
    """

    ball: BallParams | None = None
    start: Mapping[str, np.ndarray] | None = None
    goal: Mapping[str, np.ndarray] | None = None
    simulate: bool = False
    fps: float = 100.0
    seed: int = 0


def read_points(path: str | Path) -> dict[str, np.ndarray]:
    """A point file: a JSON object ``{"l_thumb": [x, y, z], ...}`` (robot frame, m)."""
    path = Path(path)
    try:
        raw = json.loads(path.read_text())
    except OSError as exc:
        raise InputError(f"{path}: cannot read the point file ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(raw, dict) or not raw:
        raise InputError(f'{path}: expected {{"point": [x, y, z], ...}}')
    out = {}
    for name, value in raw.items():
        arr = np.asarray(value, dtype=float) if isinstance(value, list) else np.zeros(0)
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise InputError(f"{path}: point {name!r} must be three numbers, got {value!r}")
        out[str(name)] = arr
    return out


def _trials(robot: RobotModel, seed: int):
    from eigenmotion import synthetic
    from eigenmotion.prepare import robot_scaled

    return (
        robot_scaled(robot, synthetic.reaching_trials(seed=seed)),
        robot_scaled(robot, synthetic.moving_trials(seed=seed)),
    )


def reach_model(robot: RobotModel, path: str | Path | None = None, seed: int = 0) -> EigenMotion:
    """A saved eigenmotion (``path``) or one fitted on the embedded synthetic reaches scaled to
    the robot."""
    from eigenmotion.sim.targets import EM_POINTS

    if path is not None:
        return EigenMotion.load(path)
    reach, _ = _trials(robot, seed)
    return EigenMotion.fit(reach, points=EM_POINTS)


def _dense(positions: np.ndarray, start: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Times ``(N + 1,)`` from 0 and targets ``(N + 1, P, 3)`` with the start frame first."""
    out = np.concatenate([start[None], positions])
    return np.arange(len(out)) * dt, out


def _vdm_rollout(
    robot: RobotModel, times: np.ndarray, targets: np.ndarray, names: tuple[str, ...]
) -> np.ndarray:
    """Joint angles ``(N, nv)`` of the VDM following ``targets`` ``(N, P, 3)`` with an ideal
    servo (the task's reach gains, no force feedback)."""
    from eigenmotion.control.rollout import track
    from eigenmotion.control.vdm import VDMGains, VDMOptions

    traj = Trajectory(targets, names, float(times[-1]), dataset="targets")
    options = VDMOptions(alpha=0.0, damper="relative")
    _, q = track(robot, rest_pose(robot), traj, VDMGains.stiff(), options)
    return q


def _simulate_reach(
    robot: RobotModel, times: np.ndarray, targets: np.ndarray, names: tuple[str, ...]
) -> np.ndarray:
    """Joint angles ``(N, nv)`` of the MuJoCo plant driven by the VDM along ``targets`` (no
    ball: it is parked out of reach)."""
    from eigenmotion.control.vdm import VDMGains, VDMOptions, make_data, make_vdm, vdm_step
    from eigenmotion.robot.scene import SceneParams
    from eigenmotion.sim.plant import Plant
    from eigenmotion.sim.world import TaskWorld

    plant = Plant(robot, world=TaskWorld(scene=SceneParams(meshes=False)))
    q0 = rest_pose(robot)
    plant.reset(q0, np.array([100.0, 0.0, 0.0]))
    vdm = make_vdm(robot, names, VDMGains.stiff(), VDMOptions(damper="relative"))
    data = make_data(vdm, q0)
    traj = Trajectory(targets, names, float(times[-1]))
    dt = plant.dt
    n = round(times[-1] / dt)
    p_d, v_d = traj.sample((np.arange(n) + 1) * dt)
    qs = np.empty((n + 1, robot.nv))
    qs[0] = q0
    for k in range(n):
        vdm_step(vdm, data, p_d[k], v_d[k])
        plant.step(data.q, data.v)
        qs[k + 1] = plant.encoders()[0]
    idx = np.clip(np.round(times / dt).astype(int), 0, n)
    return qs[idx]


def ball_motion(
    robot: RobotModel, request: MotionRequest, model: EigenMotion
) -> tuple[JointTrajectory, dict[str, float | bool]]:
    """The ball task: ``(trajectory, task metrics)`` (metrics only with ``simulate``)."""
    from eigenmotion.sim.targets import task_targets
    from eigenmotion.sim.task import TaskParams, run_task, schedule_targets
    from eigenmotion.sim.world import TaskWorld

    world = TaskWorld(ball=request.ball or BallParams()).for_robot(robot)
    reach_trials, move_trials = _trials(robot, request.seed)
    targets = task_targets(robot, reach_trials, move_trials, world=world, reach_model=model)
    names = targets.reach.point_names
    if request.simulate:
        world = replace(world, scene=replace(world.scene, meshes=False))
        result = run_task(robot, targets, TaskParams(world=world))
        return from_task_log(result.log, robot.joint_names, request.fps), result.metrics
    dt = 1.0 / request.fps
    positions, _, _ = schedule_targets(targets, TaskParams(), dt)
    times, dense = _dense(positions, targets.reach.positions[0], dt)
    q = _vdm_rollout(robot, times, dense, names)
    return JointTrajectory.from_samples(times, q, robot.joint_names, dense, names), {}


def reach_motion(
    robot: RobotModel, request: MotionRequest, model: EigenMotion
) -> tuple[JointTrajectory, dict[str, float | bool]]:
    """A reach from ``request.start`` to ``request.goal`` (eigenmotion + wrists + elbows)."""
    from eigenmotion.generate import ElbowElevationModel
    from eigenmotion.generate.hand import wrists_from_hands

    if request.goal is None:
        raise InputError("--goal: a reach needs goal points")
    em_points = model.point_names
    rest = dict(
        zip(
            robot.point_names,
            point_positions(robot, robot.create_data(), rest_pose(robot)),
            strict=True,
        )
    )
    start = {**{n: rest[n] for n in em_points if n in rest}, **(request.start or {})}
    goal = {**start, **request.goal}
    unknown = sorted(set(request.goal) - set(em_points))
    if unknown:
        raise InputError(
            f"--goal: the eigenmotion has no point(s) {unknown}; it has {list(em_points)}"
        )
    missing = [n for n in em_points if n not in start]
    if missing:
        raise InputError(f"--start: no start for point(s) {missing} (the robot has no such point)")
    s = np.array([start[n] for n in em_points])
    g = np.array([goal[n] for n in em_points])
    reach_trials, _ = _trials(robot, request.seed)
    motion = model.generate(s, g)
    lengths = (robot.link_lengths["upper_arm"], robot.link_lengths["forearm"])
    motion = ElbowElevationModel.fit(reach_trials).add_elbows(
        wrists_from_hands(motion, robot.wrist_offsets), {"l": lengths, "r": lengths}
    )
    names = tuple(
        n for n in POINTS_OF_INTEREST if n in robot.point_names and n in motion.point_names
    )
    motion = motion.select(names)
    dt = 1.0 / request.fps
    n = max(round(motion.duration / dt), 1)
    times = np.arange(n + 1) * dt
    dense, _ = motion.sample(times)
    run = _simulate_reach if request.simulate else _vdm_rollout
    q = run(robot, times, dense, names)
    return JointTrajectory.from_samples(times, q, robot.joint_names, dense, names), {}


def generate_motion(
    robot: RobotModel, request: MotionRequest, model_path: str | Path | None = None
) -> tuple[JointTrajectory, dict[str, float | bool]]:
    """The joint trajectory of ``request`` on ``robot`` (see the module docstring)."""
    if not request.fps > 0:
        raise InputError(f"--fps must be > 0, got {request.fps}")
    model = reach_model(robot, model_path, request.seed)
    if request.goal is not None:
        return reach_motion(robot, request, model)
    return ball_motion(robot, request, model)
