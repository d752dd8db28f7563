"""The paper's dual-arm task: reach → grasp → hold → move → hold (docs/method.md §8, Fig. 11).

Inputs are target point trajectories, however they were made (eigenmotion + EEA, a data set, or
:func:`~eigenmotion.sim.targets.minimum_jerk_targets`):

* ``reach``: a :class:`~eigenmotion.types.Trajectory` of the spring points (usually the ten
  points of interest) from the robot's rest-pose points to the pre-grasp pose, hands on the
  ball's sides (a few cm off its surface).
* ``move``: a Trajectory of the same points for the held ball's motion, hands rebuilt for the
  squeezing radius r_o (0.05 m on the 0.15 m ball, docs/method.md §8), starting (and, for the
  paper's closed path, ending) at the post-grasp pose.
* a :class:`GraspRamp`: how the commanded radius goes from the reach's end value to the move's
  start value (minimum jerk over 1.0 s by default). During the ramp the object pose, radius and
  hand-point offsets of the object frame (docs/method.md §5,
  :func:`~eigenmotion.generate.object_frame.object_frame`) are interpolated between the reach's
  last frame and the move's first frame and the hands rebuilt from them; other points (elbows,
  shoulders) blend linearly with the same weight.

The squeeze comes from commanding the hands inside the ball (the paper's r_o = 0.05 m on the
0.15 m ball, :attr:`TaskWorld.squeeze_radius <eigenmotion.sim.world.TaskWorld>`); the VDM's
wrist-force feedback (α F_FT, the full 6-D wrench of eq. 12) and the ball's resistance set the
force (docs/method.md §8). The VDM is built once, with the model-level settings of
:attr:`TaskParams.vdm_options` (α, C₀, joint limits) for the whole task; only the point springs
change: from the reach gains to the hold gains over ``gain_blend_time`` at grasp onset
(docs/method.md §8 [A]).

Hold gains (:func:`grasp_hold_gains`): the soft set of docs/method.md §12 (45 N/m per hand,
k_d = 2 N·s/m, with α = 0.6 a squeeze F ≈ 45 N/m · (R − r_o) / α) with each hand's stiffness on
its thumb and pinky springs and none on the middle-finger spring. Then the hand's stiffness
centre is the hand centre (T + Pk)/2, which is where the palm touches the ball (the object frame
puts the hand centres on the ball's sides), so neither the squeeze nor the carried weight puts a
moment on the VDM hand. With the uniform 15 N/m of docs/method.md §12 (:func:`paper_task_params`)
the stiffness centre is (M − h)/3 ahead of the contact, and the squeeze and the weight twist the
hand about it until the palms tilt and the ball slides down between them.

Sag of the held ball: the VDM's static compliance is set by the squeeze, not by the gains
(k_p/α = F/(n Δ) for a force F from a commanded penetration Δ = R − r_o), so without
compensation the ball would sag by about W Δ / (2 F) whatever k_p and α are. The task removes
the ball's known weight from the fed-back wrenches once the grasp ramp ends
(``payload_compensation``). :func:`stiff_task_params` (stiff springs, r_o =
:data:`~eigenmotion.sim.world.STIFF_SQUEEZE_RADIUS`) is the alternative with a small Δ.
``benchmarks/bench_task.py`` and the README give the measured figures.

Success criteria (:class:`TaskCriteria`), computed from the log:
* the ball never drops: from the end of the grasp ramp on, both palms touch it (gaps shorter than
  ``max_contact_gap`` allowed) and its centre stays above the stand;
* mean normal contact force on the left palm (MuJoCo) during hold, move and final hold within
  7 ± 2 N (:meth:`TaskCriteria.closed_loop`: 7 ± 1 N and never below 4 N);
* ball centre within 3 cm RMS of the commanded object centre (mid-point of the commanded hand
  centres) during the move;
* hand points (thumb, middle, pinky of both hands) within 2 cm RMS of the reach targets during
  the reach.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from eigenmotion import validate
from eigenmotion.control import vdm_kernel
from eigenmotion.control.gain_blend import GainBlend
from eigenmotion.control.vdm import (
    VDMGains,
    VDMOptions,
    make_data,
    make_vdm,
    point_states,
    vdm_step,
)
from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.hand import hand_centre
from eigenmotion.generate.object_frame import (
    HAND_POINT_NAMES,
    HandOffsets,
    hands_from_frame,
    object_frame,
)
from eigenmotion.robot.model import RobotModel, rest_pose
from eigenmotion.robot.reach import check_reachable
from eigenmotion.robot.scene import BallParams
from eigenmotion.sim.control_step import ScheduledStep
from eigenmotion.sim.criteria import TaskCriteria, evaluate_task
from eigenmotion.sim.grip import GripParams, grasp_hold_gains
from eigenmotion.sim.observation import PerceptionParams
from eigenmotion.sim.plant import Plant, PlantParams, started_plant
from eigenmotion.sim.replan import ReplanParams
from eigenmotion.sim.world import STIFF_SQUEEZE_RADIUS, TaskWorld
from eigenmotion.types import HAND_POINTS, SIDES, Trajectory

PHASES = ("reach", "grasp", "hold", "move", "final_hold")
MODES = ("paper", "closed_loop")
GRAVITY = 9.81
#: Longest duration of one task phase, s.
MAX_PHASE = 600.0


@dataclass(frozen=True)
class GraspRamp:
    """Commanded-radius ramp of the grasp (docs/method.md §8 [A]: minimum jerk over 1.0 s)."""

    duration: float = 1.0


@dataclass(frozen=True)
class TaskTargets:
    """Target trajectories of the task.

    Attributes:
        reach: reach targets (start = the robot's rest-pose points).
        move: move targets, hands rebuilt for the squeezing radius r_o.
        grasp: the radius ramp between them.
        ball: the ball the targets were planned for (closed-loop mode re-targets from it to the
            observed ball); ``None``: the plant's ball.
        grasp_pitch: the hands' turn about the grip axis at the grasp the targets were made for,
            rad (0: fingers forward; :func:`~eigenmotion.sim.targets.grasp_pose`).
    """

    reach: Trajectory
    move: Trajectory
    grasp: GraspRamp = field(default_factory=GraspRamp)
    ball: BallParams | None = None
    grasp_pitch: float = 0.0

    def __post_init__(self) -> None:
        if self.reach.point_names != self.move.point_names:
            raise InputError(
                f"reach and move targets need the same points, got "
                f"{self.reach.point_names} and {self.move.point_names}"
            )
        validate.duration(self.grasp.duration, "grasp ramp duration", maximum=MAX_PHASE)
        validate.motion_duration(self.reach.duration, "reach duration")
        validate.motion_duration(self.move.duration, "move duration")


def _default_hold_gains() -> VDMGains:
    return grasp_hold_gains()


@dataclass(frozen=True)
class TaskParams:
    """Task parameters.

    Attributes:
        reach_gains: point springs during the reach (default :meth:`VDMGains.stiff`:
            k_p = 150 N/m, k_d = 6 N·s/m on every point).
        hold_gains: point springs from grasp onset on (default :func:`grasp_hold_gains`:
            22.5 N/m on each thumb and pinky, 0 on the middle fingers, 15 N/m on elbows and
            shoulders, k_d = 2 N·s/m). The uniform set of docs/method.md §12
            (:func:`paper_task_params`) twists the hands and lets the ball slide.
        gain_blend_time: blend from reach to hold springs at grasp onset, s.
        vdm_options: the VDM's model-level settings for the whole task (default α = 0.6, C₀
            of :data:`~eigenmotion.control.vdm.JOINT_DAMPING`, the relative damper so moving
            targets are tracked without velocity lag).
        plant: plant options (servo gains, F/T compensation, sub-steps).
        world: the ball, the stand and the squeeze radius r_o (:class:`TaskWorld`).
        hold_time: hold between grasp and move, s; final_hold_time: after the move, s.
        tare_steps: control steps at rest for the F/T bias estimate before the reach.
        log_every: keep every n-th control step in the log.
        criteria: success thresholds (default: the mode's, :meth:`success_criteria`).
        payload_compensation: once the grasp ramp ends, remove the held ball's known weight
            (its share per hand, acting at the palm centre) from the fed-back wrist wrenches,
            ramped in over ``payload_ramp_time`` s — as the hand's own weight is removed. Without
            it the soft hold springs let the ball sag by about α W / (2 k_hand).
            In closed-loop mode the weight is the one estimated from the F/T instead.
        mode: ``"paper"``: the paper's open-loop squeeze at the targets' r_o; ``"closed_loop"``:
            contact from the F/T, the squeeze regulated to ``grip.set_point``, slip detection,
            targets re-aimed at the observed ball (:mod:`eigenmotion.sim.closed_loop`).
        grip, perception, replan: closed-loop settings (:mod:`eigenmotion.sim.grip`,
            :mod:`eigenmotion.sim.observation`, :mod:`eigenmotion.sim.replan`).
        max_wait: closed loop: the move waits at most this long for the grip to settle, s.
    """

    reach_gains: VDMGains = field(default_factory=VDMGains.stiff)
    hold_gains: VDMGains = field(default_factory=_default_hold_gains)
    gain_blend_time: float = 0.3
    vdm_options: VDMOptions = field(default_factory=lambda: VDMOptions(damper="relative"))
    plant: PlantParams = field(default_factory=PlantParams)
    world: TaskWorld = field(default_factory=TaskWorld)
    hold_time: float = 0.5
    final_hold_time: float = 0.5
    tare_steps: int = 50
    log_every: int = 5
    criteria: TaskCriteria | None = None
    payload_compensation: bool = True
    payload_ramp_time: float = 0.5
    mode: str = "paper"
    grip: GripParams = field(default_factory=GripParams)
    perception: PerceptionParams = field(default_factory=PerceptionParams)
    replan: ReplanParams = field(default_factory=ReplanParams)
    max_wait: float = 1.5

    def success_criteria(self) -> TaskCriteria:
        """``criteria``, or the mode's defaults."""
        if self.criteria is not None:
            return self.criteria
        return TaskCriteria.closed_loop() if self.mode == "closed_loop" else TaskCriteria()

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise InputError(f"task mode must be one of {MODES}, got {self.mode!r}")
        validate.number(self.max_wait, "max_wait (s)", 0.0, MAX_PHASE)
        for name in ("gain_blend_time", "hold_time", "final_hold_time", "payload_ramp_time"):
            validate.number(getattr(self, name), f"{name} (s)", 0.0, MAX_PHASE)
        validate.integer(self.tare_steps, "tare_steps", 0, 1_000_000)
        validate.integer(self.log_every, "log_every", 1, 1_000_000)


@dataclass(frozen=True, eq=False)
class TaskLog:
    """Per-step log (every ``log_every``-th control step).

    Attributes:
        times: ``(N,)`` s since the start of the reach.
        phase: ``(N,)`` index into :data:`PHASES`.
        point_names: the ``P`` spring points.
        targets: ``(N, P, 3)`` commanded points, m.
        points: ``(N, P, 3)`` current points of the robot (forward kinematics of the encoders), m.
        q: ``(N, nv)`` robot joint angles, rad; q_vdm: ``(N, nv)`` VDM set-points, rad.
        wrist: ``(N, K, 6)`` environment wrench on each hand (force N, moment N·m, world).
        wrist_sides: the ``K`` hands.
        ball_position: ``(N, 3)`` m; ball_quat: ``(N, 4)`` (w, x, y, z).
        object_target: ``(N, 3)`` commanded object centre (NaN during the reach), m.
        palm_contact: ``(N, K)`` whether each palm touches the ball.
        grip_force: ``(N, K)`` measured normal contact force of the ball on each palm (MuJoCo's
            contact solution, the mean over the physics steps since the previous log row), N.
        signals: closed-loop signals ``name -> (N,)`` (commanded radius m, F/T normal force N,
            set-point N, payload estimate N).
    """

    times: np.ndarray
    phase: np.ndarray
    point_names: tuple[str, ...]
    targets: np.ndarray
    points: np.ndarray
    q: np.ndarray
    q_vdm: np.ndarray
    wrist: np.ndarray
    wrist_sides: tuple[str, ...]
    ball_position: np.ndarray
    ball_quat: np.ndarray
    object_target: np.ndarray
    palm_contact: np.ndarray
    grip_force: np.ndarray
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    def mask(self, *phases: str) -> np.ndarray:
        """Boolean ``(N,)`` mask of the steps in ``phases``."""
        unknown = [p for p in phases if p not in PHASES]
        if unknown:
            raise InputError(f"unknown phase(s) {unknown}; phases: {PHASES}")
        return np.isin(self.phase, [PHASES.index(p) for p in phases])


@dataclass(frozen=True, eq=False)
class TaskResult:
    """Log and metrics of one task run (``metrics`` follows metrics.json's ``task`` block;
    ``report``: what happened per phase and the events, closed-loop mode)."""

    log: TaskLog
    metrics: dict[str, float | bool | str | None]
    phase_times: dict[str, tuple[float, float]]
    report: dict = field(default_factory=dict)


# -- object frame (docs/method.md §5) ------------------------------------------------------------
def object_centre(positions: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """Commanded object centre ``(..., 3)``: the mid-point of the two hand centres
    (thumb + pinky) / 2, or the mean of the available hand points."""
    names = list(names)
    pos = np.asarray(positions, dtype=float)
    if all(f"{s}_{p}" in names for s in SIDES for p in ("thumb", "pinky")):
        return 0.5 * (hand_centre(pos, names, "l") + hand_centre(pos, names, "r"))
    idx = [i for i, n in enumerate(names) if n.split("_", 1)[-1] in HAND_POINTS]
    if not idx:
        raise InputError(f"no hand points among {names} to define the object centre")
    return pos[..., idx, :].mean(axis=-2)


def grasp_targets(
    reach_end: np.ndarray, move_start: np.ndarray, names: Sequence[str], weights: np.ndarray
) -> np.ndarray:
    """Targets ``(T, P, 3)`` of the grasp ramp for blend weights ``(T,)`` in [0, 1].

    Hands are rebuilt from the interpolated object frame (position, rotation by slerp, radius and
    hand offsets); every other point blends linearly.
    """
    names = list(names)
    w = np.asarray(weights, dtype=float)
    out = (1 - w)[:, None, None] * reach_end + w[:, None, None] * move_start
    if not all(n in names for n in HAND_POINT_NAMES):
        return out
    p0, r0, rad0, off0 = object_frame(reach_end, names)
    p1, r1, rad1, off1 = object_frame(move_start, names)
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([r0, r1])))
    ww = w[:, None, None]
    offsets = HandOffsets(
        (1 - ww) * off0.left + ww * off1.left, (1 - ww) * off0.right + ww * off1.right
    )
    hands = hands_from_frame(
        (1 - w)[:, None] * p0 + w[:, None] * p1,
        slerp(w).as_matrix(),
        (1 - w) * rad0 + w * rad1,
        offsets,
    )
    out[:, [names.index(n) for n in HAND_POINT_NAMES]] = hands
    return out


# -- schedule -------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Schedule:
    targets: np.ndarray  # (N, P, 3)
    velocities: np.ndarray  # (N, P, 3)
    phase: np.ndarray  # (N,)
    object_target: np.ndarray  # (N, 3)
    bounds: dict[str, tuple[float, float]]


def _schedule(targets: TaskTargets, params: TaskParams, dt: float) -> _Schedule:
    names = targets.reach.point_names
    reach, move = targets.reach, targets.move
    n = {
        "reach": round(reach.duration / dt),
        "grasp": round(targets.grasp.duration / dt),
        "hold": round(params.hold_time / dt),
        "move": round(move.duration / dt),
        "final_hold": round(params.final_hold_time / dt),
    }
    parts_p, parts_v, phase = [], [], []
    # Targets are sampled at the end of each control period (the set-point for that step).
    t_reach = (np.arange(n["reach"]) + 1) * dt
    p, v = reach.sample(t_reach)
    parts_p.append(p)
    parts_v.append(v)
    s = (np.arange(n["grasp"]) + 1) / max(n["grasp"], 1)
    grasp = grasp_targets(
        reach.positions[-1], move.positions[0], names, minimum_jerk_profile(np.clip(s, 0.0, 1.0))
    )
    parts_p.append(grasp)
    parts_v.append(np.gradient(grasp, dt, axis=0) if len(grasp) > 1 else np.zeros_like(grasp))
    parts_p.append(np.repeat(move.positions[:1], n["hold"], axis=0))
    parts_v.append(np.zeros((n["hold"], *move.positions.shape[1:])))
    p, v = move.sample((np.arange(n["move"]) + 1) * dt)
    parts_p.append(p)
    parts_v.append(v)
    parts_p.append(np.repeat(move.positions[-1:], n["final_hold"], axis=0))
    parts_v.append(np.zeros((n["final_hold"], *move.positions.shape[1:])))
    bounds, start = {}, 0
    for k, name in enumerate(PHASES):
        phase.append(np.full(n[name], k))
        bounds[name] = (start * dt, (start + n[name]) * dt)
        start += n[name]
    all_p = np.concatenate(parts_p)
    obj = object_centre(all_p, names)
    obj[: n["reach"]] = np.nan
    return _Schedule(all_p, np.concatenate(parts_v), np.concatenate(phase), obj, bounds)


def schedule_targets(
    targets: TaskTargets, params: TaskParams | None = None, dt: float = 1e-3
) -> tuple[np.ndarray, np.ndarray, dict[str, tuple[float, float]]]:
    """The task's commanded points at ``dt`` (the end of each control period): positions
    ``(N, P, 3)`` m, velocities ``(N, P, 3)`` m/s and each phase's (start, end) time, s."""
    schedule = _schedule(targets, params or TaskParams(), dt)
    return schedule.targets, schedule.velocities, schedule.bounds


# -- run ------------------------------------------------------------------------------------------
def run_task(
    robot: RobotModel, targets: TaskTargets, params: TaskParams | None = None
) -> TaskResult:
    """Simulate the task and evaluate its success criteria.

    The robot starts at rest in its rest pose with the ball on the stand; the wrist sensors are
    tared for ``tare_steps`` control steps, then reach, grasp, hold, move and final hold follow.
    """
    params = params or TaskParams()
    if params.mode == "closed_loop":
        from eigenmotion.sim.closed_loop import TaskKit, run_closed_loop

        kit = TaskKit(PHASES, _schedule, _LogBuffer, evaluate_task)
        return TaskResult(*run_closed_loop(robot, targets, params, kit))
    names = targets.reach.point_names
    check_reachable(
        robot, {n: np.concatenate([targets.reach.point(n), targets.move.point(n)]) for n in names}
    )
    q0 = rest_pose(robot)
    plant = started_plant(
        robot, params.plant, params.world, q0, params.tare_steps, params.vdm_options.dt
    )
    dt = plant.dt
    schedule = _schedule(targets, params, dt)
    vdm = make_vdm(robot, names, params.reach_gains, params.vdm_options)
    data = make_data(vdm, plant.encoders()[0])
    n_steps = len(schedule.phase)
    grasp_start, grasp_end = schedule.bounds["grasp"]
    payload = plant.world.ball.mass * GRAVITY / max(len(plant.sides), 1)
    keep = np.arange(params.log_every - 1, n_steps, params.log_every)
    log = _LogBuffer(len(keep), len(names), robot.nv, len(plant.sides))
    wall = time.perf_counter()
    encoder = params.vdm_options.spring_state == "encoder"
    compensate = params.payload_compensation
    ramp, log_every = max(params.payload_ramp_time, dt), params.log_every
    p_all, v_all, phase_all, obj_all = (
        schedule.targets,
        schedule.velocities,
        schedule.phase,
        schedule.object_target,
    )
    blending, step = True, ScheduledStep(vdm, data, plant, p_all, v_all, log)
    # the held ball's weight per hand removed from the wrenches (N; None before the ramp)
    shares = [
        min(((k + 1) * dt - grasp_end) / ramp, 1.0) * payload
        if compensate and (k + 1) * dt > grasp_end
        else None
        for k in range(n_steps)
    ]
    blend = GainBlend(params.reach_gains, params.hold_gains, names)
    for k in range(n_steps):
        t = (k + 1) * dt
        if blending and t > grasp_start:
            elapsed = t - grasp_start
            s = 1.0 if params.gain_blend_time <= 0 else min(elapsed / params.gain_blend_time, 1.0)
            blend.apply(data, s)
            blending = s < 1.0
        share = shares[k]
        row = (k + 1) % log_every == 0  # (the scheduled columns of a row are filled in below)
        if encoder:  # the held ball's weight removed from the wrenches (share N per hand)
            wrench = plant.wrist_wrenches(share)
            q_enc, v_enc = plant.encoders()
            vdm_step(vdm, data, p_all[k], v_all[k], wrench, q_enc, v_enc)
            plant.step(data.q, data.v)
            if row:
                log.add_measured(vdm, plant, data, wrench)
        else:  # the same wrenches, vdm_step, plant.step and the row in one compiled call
            step.step(k, share, row)
    rows = keep[: log.i]
    log.fill_scheduled((rows + 1) * dt, phase_all[rows], p_all[rows], obj_all[rows])
    task_log = log.finish(names, plant.sides)
    wall = time.perf_counter() - wall
    metrics = evaluate_task(task_log, params.success_criteria(), plant.world.ball)
    sim_time = n_steps * dt
    metrics.update(sim_time_s=sim_time, wall_time_s=wall, realtime_factor=sim_time / wall)
    return TaskResult(task_log, metrics, schedule.bounds)


class _LogBuffer:
    """Preallocated log rows, written by :meth:`add` every ``log_every``-th control step."""

    def __init__(self, n: int, p: int, nv: int, k: int) -> None:
        self.i = 0
        self._vdm = None
        self.times = np.empty(n)
        self.phase = np.empty(n, dtype=int)
        self.targets = np.empty((n, p, 3))
        self.points = np.empty((n, p, 3))
        self.q = np.empty((n, nv))
        self.q_vdm = np.empty((n, nv))
        self.wrist = np.empty((n, k, 6))
        self.ball_position = np.empty((n, 3))
        self.ball_quat = np.empty((n, 4))
        self.object_target = np.empty((n, 3))
        self.palm_contact = np.zeros((n, k), dtype=bool)
        self.grip_force = np.zeros((n, k))

    def add(
        self,
        vdm,
        plant: Plant,
        data,
        t: float,
        phase: int,
        targets: np.ndarray,
        object_target: np.ndarray,
        wrench: np.ndarray,
    ) -> None:
        i = self.i
        self._vdm = vdm
        self.times[i] = t
        self.phase[i] = phase
        self.targets[i] = targets
        plant.record(self.q[i], self.ball_position[i], self.ball_quat[i], self.grip_force[i])
        self.q_vdm[i] = data.q
        self.wrist[i] = wrench
        self.object_target[i] = object_target
        self.i += 1

    def added(self, vdm, plant: Plant, logged: int) -> None:
        """Count a row that compiled code wrote (the columns :meth:`add` writes): ``logged``
        1, or 2 when the plant's grip window was empty (its forces then read now, as
        :meth:`Plant.record <eigenmotion.sim.plant.Plant.record>` does)."""
        self._vdm = vdm
        if logged == 2:
            self.grip_force[self.i] = plant.palm_normal_forces()
        self.i += 1

    def _robot_points(self, n: int) -> None:
        """The robot's points ``(n, P, 3)`` m of the first ``n`` rows: forward kinematics of
        the logged joint angles (one compiled call for all rows on the numba backend)."""
        vdm, p = self._vdm, self.points.shape[1]
        if vdm.backend == "numba":
            out = np.empty((n, len(vdm.frame_ids), 3))
            vdm_kernel.point_positions(vdm.kernel_tuple, self.q[:n], out)
            self.points[:n] = out[:, :p]
            return
        zeros = np.zeros(self.q.shape[1])
        for i in range(n):
            self.points[i] = point_states(vdm, self.q[i], zeros)[0][:p]

    def add_measured(self, vdm, plant: Plant, data, wrench: np.ndarray) -> None:
        """A row of the measured columns only (robot, ball, VDM set-points, wrenches, grip):
        a loop whose commanded columns are the schedule's fills them in with
        :meth:`fill_scheduled`."""
        i = self.i
        self._vdm = vdm
        plant.record(self.q[i], self.ball_position[i], self.ball_quat[i], self.grip_force[i])
        self.q_vdm[i] = data.q
        self.wrist[i] = wrench
        self.i += 1

    def fill_scheduled(
        self, times: np.ndarray, phase: np.ndarray, targets: np.ndarray, object_target: np.ndarray
    ) -> None:
        """The commanded columns of the rows added so far: times ``(n,)`` s, phases ``(n,)``,
        targets ``(n, P, 3)`` m and object targets ``(n, 3)`` m."""
        n = len(times)
        self.times[:n] = times
        self.phase[:n] = phase
        self.targets[:n] = targets
        self.object_target[:n] = object_target

    def finish(self, names: tuple[str, ...], sides: tuple[str, ...]) -> TaskLog:
        """The log of the rows added; the derived columns (the robot's points: forward
        kinematics of the logged joint angles, the palm contacts: a positive normal force) are
        computed here, from the logged state."""
        n = self.i
        if n:
            self._robot_points(n)
        self.palm_contact[:n] = self.grip_force[:n] > 0
        return TaskLog(
            self.times[:n],
            self.phase[:n],
            names,
            self.targets[:n],
            self.points[:n],
            self.q[:n],
            self.q_vdm[:n],
            self.wrist[:n],
            sides,
            self.ball_position[:n],
            self.ball_quat[:n],
            self.object_target[:n],
            self.palm_contact[:n],
            self.grip_force[:n],
        )


def paper_task_params(**overrides) -> TaskParams:
    """Task parameters with the uniform soft hold springs of docs/method.md §12 (k_p = 15 N/m on
    every point, k_d = 2 N·s/m), for move targets rebuilt at the paper's r_o = 0.05 m.

    The middle-finger springs put the hand's stiffness centre ahead of the palm contact: the
    hands twist and the ball slides down between them on the lift, so the success criteria fail.
    Kept for comparison with the default :func:`grasp_hold_gains`.
    """
    return TaskParams(hold_gains=VDMGains.paper(), **overrides)


def stiff_task_params(**overrides) -> TaskParams:
    """The stiff alternative: :meth:`VDMGains.stiff` springs (k_p = 150 N/m, k_d = 6 N·s/m on
    every point) in reach and hold, and the world's squeeze radius set to
    :data:`~eigenmotion.sim.world.STIFF_SQUEEZE_RADIUS` (hands 17 mm inside the ball), so the
    commanded penetration and the sag are small; build the move targets for
    ``params.world.squeeze_radius``."""
    world = TaskWorld(squeeze_radius=STIFF_SQUEEZE_RADIUS)
    return TaskParams(**{"hold_gains": VDMGains.stiff(), "world": world, **overrides})


def stand_height(robot: RobotModel, world: TaskWorld | None = None) -> float:
    """z of the stand supports' centres for ``robot``, m (for plots and checks)."""
    return (world or TaskWorld()).for_robot(robot).stand_height()
