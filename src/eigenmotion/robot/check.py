"""Checks of a loaded robot (``eigenmotion robot check CONFIG``).

:func:`check_robot` returns :class:`CheckResult`: ``problems`` (one line each, naming the joint,
point or frame) and ``facts`` (what was measured). Checked: the rest pose against the VDM's
joint-limit margin and rotor inertia; Pinocchio against MuJoCo (mass matrix, point positions,
wrist force/torque readings at random poses); the points distinct; the hands' workspace box and
whether the ball's grasp points lie in it; a short VDM reach towards the ball that must stay
stable (the divergence message names the joint).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from eigenmotion.errors import DivergenceError
from eigenmotion.robot.mjspec import site_name
from eigenmotion.robot.model import RobotModel, point_positions, rest_pose
from eigenmotion.robot.scene import placed

#: Agreement tolerances of Pinocchio and MuJoCo: mass matrix (relative), points (m), wrench.
MASS_TOL = 1e-6
POINT_TOL = 1e-6
WRENCH_TOL = 1e-5


@dataclass(frozen=True)
class CheckResult:
    """Outcome of :func:`check_robot`: ``problems`` (empty when all is well) and ``facts``."""

    problems: list[str] = field(default_factory=list)
    facts: list[str] = field(default_factory=list)


def _random_poses(robot: RobotModel, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.q_min), robot.q_min, -np.pi)
    hi = np.where(np.isfinite(robot.q_max), robot.q_max, np.pi)
    return lo + (hi - lo) * rng.uniform(0.05, 0.95, size=(n, robot.nv))


def check_rest(robot: RobotModel, margin: float = float(np.deg2rad(5.0))) -> list[str]:
    """Active joints whose rest angle is inside the joint-limit margin, or without armature."""
    out = []
    for i, name in enumerate(robot.joint_names):
        q, lo, hi = robot.q_rest[i], robot.q_min[i], robot.q_max[i]
        if q < lo + margin or q > hi - margin:
            out.append(
                f"joint {name!r}: rest angle {q:.4g} rad is within {np.rad2deg(margin):.0f} deg "
                f"of its limits [{lo:.4g}, {hi:.4g}] (the VDM's limit spring acts there); "
                "set [joints.rest]"
            )
        if not robot.armature[i] > 0:
            out.append(
                f"joint {name!r}: no rotor inertia (armature 0): stiff servos throw the ball at "
                "the first palm contact; set [joints.armature] (0.01 works)"
            )
    return out


def check_points(robot: RobotModel, min_distance: float = 0.005) -> list[str]:
    """Points that coincide at the rest pose."""
    pos = point_positions(robot, robot.create_data(), rest_pose(robot))
    out = []
    names = robot.point_names
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            d = float(np.linalg.norm(pos[i] - pos[j]))
            if d < min_distance:
                out.append(f"points {names[i]!r} and {names[j]!r} are {1000 * d:.1f} mm apart")
    return out


def check_mujoco(robot: RobotModel, n_poses: int = 3, seed: int = 0) -> list[str]:
    """Pinocchio against MuJoCo at random poses: mass matrix, points, wrist F/T readings."""
    from eigenmotion.robot.scene import SceneParams
    from eigenmotion.sim.plant import Plant
    from eigenmotion.sim.world import TaskWorld

    plant = Plant(robot, world=TaskWorld(scene=SceneParams(meshes=False)))
    m, d = plant.model, plant.data
    pm = robot.pin_model
    pd = pm.createData()
    sites = {
        n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site_name(pm.frames[f].name))
        for n, f in zip(robot.point_names, robot.point_frame_ids, strict=True)
    }
    out: list[str] = []
    far = np.array([100.0, 0.0, 0.0])  # the ball out of the way
    for q in _random_poses(robot, n_poses, seed):
        plant.reset(q, far)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)  # MuJoCo 4 signature
        m_mj = full[np.ix_(plant._vadr, plant._vadr)]
        m_pin = pin.crba(pm, pd, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        err = np.abs(m_mj - m_pin).max() / max(np.abs(m_pin).max(), 1e-12)
        if err > MASS_TOL:
            i, j = np.unravel_index(np.argmax(np.abs(m_mj - m_pin)), m_pin.shape)
            out.append(
                f"mass matrix: Pinocchio and MuJoCo differ by {err:.2g} (relative) at joints "
                f"{robot.joint_names[i]!r} / {robot.joint_names[j]!r}"
            )
        pin.framesForwardKinematics(pm, pd, q)
        for n, f in zip(robot.point_names, robot.point_frame_ids, strict=True):
            gap = float(np.linalg.norm(d.site_xpos[sites[n]] - pd.oMf[f].translation))
            if gap > POINT_TOL:
                out.append(f"point {n!r}: Pinocchio and MuJoCo differ by {1000 * gap:.3g} mm")
        residual = plant.wrist_wrenches()  # no contact: compensated readings are zero
        for k, side in enumerate(plant.sides):
            if np.abs(residual[k]).max() > WRENCH_TOL:
                out.append(
                    f"hand {side!r}: the MuJoCo wrist F/T reading differs from Pinocchio's "
                    f"hand wrench by {np.abs(residual[k]).max():.3g} (N, N m): the F/T frame "
                    f"{robot.hands[side].wrist_ft!r} is not where the hand is mounted"
                )
    return sorted(set(out))


def workspace(robot: RobotModel, n: int = 2000, seed: int = 0) -> dict[str, np.ndarray]:
    """Box ``(2, 3)`` (min, max) m of each hand centre over ``n`` random poses."""
    data = robot.create_data()
    boxes = {}
    poses = _random_poses(robot, n, seed)
    for side, hand in robot.hands.items():
        pts = np.empty((n, 3))
        for k, q in enumerate(poses):
            pin.framesForwardKinematics(robot.pin_model, data.pin_data, q)
            pts[k] = data.pin_data.oMf[hand.frame_id].translation
        boxes[side] = np.stack([pts.min(axis=0), pts.max(axis=0)])
    return boxes


def check_settle(robot: RobotModel, duration: float = 0.5) -> list[str]:
    """A short VDM reach of the hands 5 cm towards the ball from the rest pose (the task's reach
    gains): it must stay stable."""
    from eigenmotion.control.vdm import VDMGains, VDMOptions, make_data, make_vdm, vdm_step
    from eigenmotion.types import POINTS_OF_INTEREST

    names = [n for n in POINTS_OF_INTEREST if n in robot.point_names] or list(robot.point_names)
    vdm = make_vdm(robot, names, VDMGains.stiff(), VDMOptions(damper="relative"))
    data = make_data(vdm, rest_pose(robot))
    start = point_positions(robot, robot.create_data(), rest_pose(robot), names)
    ball = np.asarray(placed(robot)[0].position)
    direction = ball - start
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-9)
    movable = np.array([not n.endswith("_shoulder") for n in names])
    goal = start + 0.05 * direction * movable[:, None]
    steps = round(duration / vdm.options.dt)
    try:
        for k in range(steps):
            s = min((k + 1) / steps * 2.0, 1.0)
            vdm_step(vdm, data, start + (goal - start) * (10 * s**3 - 15 * s**4 + 6 * s**5))
    except DivergenceError as exc:
        return [f"VDM settle: {exc}"]
    return []


def check_robot(robot: RobotModel, seed: int = 0) -> CheckResult:
    """Every check above (see the module docstring)."""
    problems = check_rest(robot) + check_points(robot) + check_mujoco(robot, seed=seed)
    facts = [
        f"{robot.nv} active joints ({len(robot.arms.get('waist', ()))} waist, "
        f"{len(robot.arms.get('l', ()))} left arm, {len(robot.arms.get('r', ()))} right arm), "
        f"{len(robot.locked)} locked; {len(robot.point_names)} points",
        "link lengths: "
        + ", ".join(f"{k} {100 * v:.1f} cm" for k, v in sorted(robot.link_lengths.items())),
    ]
    placed_ball, scene = placed(robot)
    ball = np.asarray(placed_ball.position)
    facts.append(
        f"task scene: ball of radius {placed_ball.radius:g} m at ({ball[0]:.3f}, {ball[1]:.3f}, "
        f"{ball[2]:.3f}) m, floor at {scene.floor_height:.3f} m"
    )
    for side, box in workspace(robot, seed=seed).items():
        lo, hi = box
        facts.append(
            f"hand {side!r} workspace: x [{lo[0]:.2f}, {hi[0]:.2f}], y [{lo[1]:.2f}, "
            f"{hi[1]:.2f}], z [{lo[2]:.2f}, {hi[2]:.2f}] m"
        )
        radius = placed_ball.radius
        grasp = ball + np.array([0.0, (radius if side == "l" else -radius), 0.0])
        if np.any(grasp < lo) or np.any(grasp > hi):
            problems.append(
                f"hand {side!r}: the grasp point ({grasp[0]:.2f}, {grasp[1]:.2f}, "
                f"{grasp[2]:.2f}) m is outside its workspace box; move the ball ([scene])"
            )
    problems += check_settle(robot)
    return CheckResult(problems, facts)
