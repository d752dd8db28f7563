"""The dual-arm task of the paper: reach → grasp → hold → move → hold (METHOD §8, Fig. 11).

Inputs are target point trajectories, however they were made (eigenmotion + EEA, a data set, or
:func:`minimum_jerk_targets`):

* ``reach``: a :class:`~eigenmotion.types.Trajectory` of the spring points (usually the ten
  points of interest) from the robot's rest-pose points to the pre-grasp pose, hands on the
  ball's sides (a few cm off its surface).
* ``move``: a Trajectory of the same points for the held ball's motion, hands rebuilt for the
  squeezing radius r_o (0.05 m on the 0.15 m ball, METHOD §8), starting (and, for the paper's
  closed path, ending) at the post-grasp pose.
* a :class:`GraspRamp`: how the commanded radius goes from the reach's end value to the move's
  start value (minimum jerk over 1.0 s by default). During the ramp the object pose, radius and
  hand-point offsets of the object frame (METHOD §5) are interpolated between the reach's last
  frame and the move's first frame and the hands rebuilt from them; other points (elbows,
  shoulders) blend linearly with the same weight. Both ends are met exactly.

The squeeze comes from commanding the hands inside the ball (the paper's r_o = 0.05 m on the
0.15 m ball, :data:`SQUEEZE_RADIUS`); the VDM's wrist-force feedback (α F_FT, the full 6-D wrench
of eq. 12) and the ball's resistance set the force (METHOD §8). The gains switch from stiff reach
gains to the soft hold gains over ``gain_blend_time`` at grasp onset (METHOD §8 [A]).

Hold gains (:func:`grasp_hold_gains`): METHOD's soft set (45 N/m per hand, k_d = 2 N·s/m,
α = 0.6, so F ≈ 45 N/m · 0.10 m / 0.6 ≈ 7.5 N) with each hand's stiffness on its thumb and pinky
springs and none on the middle-finger spring. Then the hand's stiffness centre is the hand centre
(T + Pk)/2, which is where the palm touches the ball (the object frame puts the hand centres on
the ball's sides), so neither the squeeze nor the carried weight puts a moment on the VDM hand.
With METHOD's uniform 15 N/m the stiffness centre is (M − h)/3 = 2 cm ahead of the contact: the
squeeze (α · 7 N · 2 cm ≈ 0.08 N·m) and the weight twist the hand, whose rotational stiffness is
only k Σ L² ≈ 0.1 N·m/rad, until the palms tilt 35-60° and the ball slides down between them
(ball path ≈ 5 cm RMS, see :func:`paper_task_params`).

Limits of the paper's squeeze (measured): the VDM's static compliance is fixed by the squeeze,
not by the gains: k_p/α = F/(n Δ) for a force F from a commanded penetration Δ = R − r_o. So the
held ball sags by about W Δ / (2 F) = 2.75 N · 0.10 m / 14 N ≈ 2 cm whatever k_p and α are,
the largest part of the ball-path error (1.5 cm of the 2.2 cm RMS on the default move; 3 cm
allowed). :func:`stiff_task_params` with :data:`STIFF_SQUEEZE_RADIUS` (Δ = 17 mm, k_p = 150 N/m)
has W Δ / (2 F) ≈ 3 mm (ball path 1.2 cm RMS on the default move).

Success criteria (:class:`TaskCriteria`), computed from the log:
* the ball never drops: from the end of the grasp ramp on, both palms touch it (gaps shorter than
  ``max_contact_gap`` allowed) and its centre stays above the stand;
* mean left-wrist force magnitude during hold, move and final hold within 7 ± 2 N;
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

from eigenmotion.control.vdm import (
    VDMGains,
    VDMOptions,
    blend_gains,
    make_data,
    make_vdm,
    point_states,
    set_gains,
    vdm_step,
)
from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.elbow import elbow_elevation_angle, elbow_position
from eigenmotion.robot.model import RobotModel, hand_pose, point_positions, rest_pose
from eigenmotion.robot.scene import BallParams, placed, support_height
from eigenmotion.sim.plant import Plant, PlantParams
from eigenmotion.types import POINTS_OF_INTEREST, Trajectory

PHASES = ("reach", "grasp", "hold", "move", "final_hold")
_HAND = ("thumb", "middle", "pinky")
GRAVITY = 9.81


@dataclass(frozen=True)
class GraspRamp:
    """Commanded-radius ramp of the grasp (METHOD §8 [A]: minimum jerk over 1.0 s)."""

    duration: float = 1.0


@dataclass(frozen=True)
class TaskTargets:
    """Target trajectories of the task.

    Attributes:
        reach: reach targets (start = the robot's rest-pose points).
        move: move targets, hands rebuilt for the squeezing radius r_o.
        grasp: the radius ramp between them.
    """

    reach: Trajectory
    move: Trajectory
    grasp: GraspRamp = field(default_factory=GraspRamp)

    def __post_init__(self) -> None:
        if self.reach.point_names != self.move.point_names:
            raise InputError(
                f"reach and move targets need the same points, got "
                f"{self.reach.point_names} and {self.move.point_names}"
            )
        if not self.grasp.duration > 0:
            raise InputError("the grasp ramp duration must be > 0 s")


def _default_reach_gains() -> VDMGains:
    return VDMGains(k_p=150.0, k_d=6.0, alpha=0.6)


def grasp_hold_gains(
    hand_stiffness: float = 45.0,
    k_p: float = 15.0,
    k_d: float = 2.0,
    alpha: float = 0.6,
    sides: Sequence[str] = ("l", "r"),
) -> VDMGains:
    """Hold gains with each hand's stiffness centred on its contact point (the default).

    Args:
        hand_stiffness: spring stiffness of one hand, N/m, split equally between its thumb and
            pinky springs (METHOD §12: 3 × 15 N/m); the middle-finger spring gets 0.
        k_p: stiffness of every other point (elbows, shoulders), N/m.
        k_d: damper of every point, N·s/m.
        alpha: force scaling α of eq. (12).
        sides: hand prefixes.

    The thumb and pinky springs pull on points symmetric about the hand centre (T + Pk)/2, the
    point that touches the ball, so the squeeze and the carried weight put no moment on the VDM
    hand (see the module docstring). Squeeze ≈ ``hand_stiffness`` · (R − r_o) / α.
    """
    half = 0.5 * hand_stiffness
    point_k_p = {f"{s}_{p}": half for s in sides for p in ("thumb", "pinky")}
    point_k_p.update({f"{s}_middle": 0.0 for s in sides})
    return VDMGains(k_p=k_p, k_d=k_d, point_k_p=point_k_p, alpha=alpha)


def _default_hold_gains() -> VDMGains:
    return grasp_hold_gains()


#: The paper's commanded object radius r_o = 0.05 m on the 0.15 m ball (METHOD §8): hands
#: commanded 0.10 m inside the ball; with :func:`grasp_hold_gains` about 7 N of grip.
SQUEEZE_RADIUS = 0.05

#: Commanded penetration R − r_o of the paper's squeeze (0.10 m): targets built for another ball
#: size command r_o = R − this (:func:`squeeze_radius_for`).
SQUEEZE_DEPTH = 0.10


def squeeze_radius_for(ball: BallParams) -> float:
    """The commanded radius r_o for ``ball``: the paper's penetration :data:`SQUEEZE_DEPTH`
    (r_o = 0.05 m on the 0.15 m ball), but at least a fifth of the radius (the object frame needs
    the two hands apart)."""
    return max(ball.radius - SQUEEZE_DEPTH, 0.2 * ball.radius)


#: Squeeze radius of :func:`stiff_task_params`: r_o = 0.133 m (17 mm inside the ball) with
#: k_p = 150 N/m per point gives about 7.5 N.
STIFF_SQUEEZE_RADIUS = 0.133


@dataclass(frozen=True)
class TaskCriteria:
    """Success thresholds (issue 4)."""

    grip_force: tuple[float, float] = (5.0, 9.0)
    ball_path_rms: float = 0.03
    hand_tracking_rms: float = 0.02
    max_contact_gap: float = 0.1
    drop_height: float = 0.05


@dataclass(frozen=True)
class TaskParams:
    """Task parameters.

    Attributes:
        reach_gains: VDM gains during the reach (k_p = 150 N/m, k_d = 6 N·s/m per point with the
            relative damper, α = 0.6: hands track within about 2 mm RMS).
        hold_gains: VDM gains from grasp onset on (default :func:`grasp_hold_gains`: 22.5 N/m
            on each thumb and pinky, 0 on the middle fingers, 15 N/m on elbows and shoulders,
            k_d = 2 N·s/m, α = 0.6; at the paper's r_o = :data:`SQUEEZE_RADIUS` they squeeze
            with about 7 N and carry the ball within about 2.2 cm RMS of its path). METHOD §12's
            uniform set (:func:`paper_task_params`) twists the hands and lets the ball slide.
        gain_blend_time: blend from reach to hold gains at grasp onset, s.
        vdm_options: VDM options (default: relative damper, so moving targets are tracked
            without velocity lag).
        plant: plant options (ball, scene, servo gains).
        hold_time: hold between grasp and move, s; final_hold_time: after the move, s.
        tare_steps: control steps at rest for the F/T bias estimate before the reach.
        log_every: keep every n-th control step in the log.
        criteria: success thresholds.
        payload_compensation: once the grasp ramp ends, remove the held ball's known weight
            (its share per hand, acting at the palm centre) from the fed-back wrist wrenches,
            ramped in over ``payload_ramp_time`` s — as the hand's own weight is removed. Without
            it the soft hold springs let the ball sag by about α W / (2 k_hand) ≈ 2 cm.
    """

    reach_gains: VDMGains = field(default_factory=_default_reach_gains)
    hold_gains: VDMGains = field(default_factory=_default_hold_gains)
    gain_blend_time: float = 0.3
    vdm_options: VDMOptions = field(default_factory=lambda: VDMOptions(damper="relative"))
    plant: PlantParams = field(default_factory=PlantParams)
    hold_time: float = 0.5
    final_hold_time: float = 0.5
    tare_steps: int = 50
    log_every: int = 5
    criteria: TaskCriteria = field(default_factory=TaskCriteria)
    payload_compensation: bool = True
    payload_ramp_time: float = 0.5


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

    def mask(self, *phases: str) -> np.ndarray:
        """Boolean ``(N,)`` mask of the steps in ``phases``."""
        unknown = [p for p in phases if p not in PHASES]
        if unknown:
            raise InputError(f"unknown phase(s) {unknown}; phases: {PHASES}")
        return np.isin(self.phase, [PHASES.index(p) for p in phases])


@dataclass(frozen=True, eq=False)
class TaskResult:
    """Log and metrics of one task run (``metrics`` follows metrics.json's ``task`` block)."""

    log: TaskLog
    metrics: dict[str, float | bool]
    phase_times: dict[str, tuple[float, float]]


# -- object frame (METHOD §5) -------------------------------------------------------------------
def _object_frame(points: np.ndarray, names: Sequence[str]):
    """Object position (3,), rotation (3, 3), radius and hand offsets {name: (3,)} of one frame,
    or ``None`` when the hand triangles are incomplete."""
    needed = [f"{s}_{p}" for s in ("l", "r") for p in _HAND]
    if not all(n in names for n in needed):
        return None
    pt = {n: points[names.index(n)] for n in needed}
    h = {s: 0.5 * (pt[f"{s}_thumb"] + pt[f"{s}_pinky"]) for s in ("l", "r")}
    y = h["l"] - h["r"]
    radius = 0.5 * np.linalg.norm(y)
    y = y / (2 * radius)
    xt = 0.5 * ((pt["l_middle"] - h["l"]) + (pt["r_middle"] - h["r"]))
    x = xt - (xt @ y) * y
    x /= np.linalg.norm(x)
    rot = np.column_stack([x, y, np.cross(x, y)])
    offsets = {n: rot.T @ (pt[n] - h[n[0]]) for n in needed}
    return 0.5 * (h["l"] + h["r"]), rot, radius, offsets


def object_centre(positions: np.ndarray, names: Sequence[str]) -> np.ndarray:
    """Commanded object centre ``(..., 3)``: the mid-point of the two hand centres
    (thumb + pinky) / 2, or the mean of the available hand points."""
    names = list(names)
    pos = np.asarray(positions, dtype=float)
    if all(f"{s}_{p}" in names for s in ("l", "r") for p in ("thumb", "pinky")):
        idx = [names.index(f"{s}_{p}") for s in ("l", "r") for p in ("thumb", "pinky")]
        return pos[..., idx, :].mean(axis=-2)
    idx = [i for i, n in enumerate(names) if n.split("_", 1)[-1] in _HAND]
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
    a, b = _object_frame(reach_end, names), _object_frame(move_start, names)
    if a is None or b is None:
        return out
    p0, r0, rad0, off0 = a
    p1, r1, rad1, off1 = b
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([r0, r1])))
    rot = slerp(w).as_matrix()
    pos = (1 - w)[:, None] * p0 + w[:, None] * p1
    radius = (1 - w) * rad0 + w * rad1
    for n in off0:
        side = 1.0 if n[0] == "l" else -1.0
        offset = (1 - w)[:, None] * off0[n] + w[:, None] * off1[n]
        centre = pos + side * radius[:, None] * rot[:, :, 1]
        out[:, names.index(n)] = centre + np.einsum("tij,tj->ti", rot, offset)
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
    names = targets.reach.point_names
    plant = Plant(robot, params.plant)
    q0 = rest_pose(robot)
    plant.reset(q0)
    plant.tare(params.tare_steps, q0)
    dt = plant.dt
    if abs(dt - params.vdm_options.dt) > 1e-12:
        raise InputError(f"VDM dt {params.vdm_options.dt} s differs from the plant's {dt} s")
    schedule = _schedule(targets, params, dt)
    vdm = make_vdm(robot, names, params.hold_gains, params.vdm_options)
    data = make_data(vdm, plant.encoders()[0])
    reach_kp, reach_kd = params.reach_gains.spring_gains(names)
    set_gains(vdm, data, reach_kp, reach_kd)
    n_steps = len(schedule.phase)
    grasp_start, grasp_end = schedule.bounds["grasp"]
    payload = params.plant.ball.mass * GRAVITY / max(len(plant.sides), 1)
    rd = robot.create_data()
    keep = np.arange(params.log_every - 1, n_steps, params.log_every)
    log = _LogBuffer(len(keep), len(names), robot.nv, len(plant.sides))
    wall = time.perf_counter()
    encoder = params.vdm_options.spring_state == "encoder"
    blending = True
    for k in range(n_steps):
        t = (k + 1) * dt
        if blending and t > grasp_start:
            elapsed = t - grasp_start
            s = 1.0 if params.gain_blend_time <= 0 else min(elapsed / params.gain_blend_time, 1.0)
            set_gains(vdm, data, *blend_gains(params.reach_gains, params.hold_gains, names, s))
            blending = s < 1.0
        wrench = plant.wrist_wrenches()
        if params.payload_compensation and t > grasp_end:
            share = min((t - grasp_end) / max(params.payload_ramp_time, dt), 1.0) * payload
            wrench = wrench + _payload_wrench(robot, rd, plant.encoders()[0], plant.sides, share)
        if encoder:
            q_enc, v_enc = plant.encoders()
            vdm_step(vdm, data, schedule.targets[k], schedule.velocities[k], wrench, q_enc, v_enc)
        else:
            vdm_step(vdm, data, schedule.targets[k], schedule.velocities[k], wrench)
        plant.step(data.q, data.v)
        if (k + 1) % params.log_every == 0:
            log.add(vdm, plant, data, t, schedule, k, wrench)
    wall = time.perf_counter() - wall
    task_log = log.finish(names, plant.sides)
    metrics = evaluate_task(task_log, params.criteria, plant.ball)
    sim_time = n_steps * dt
    metrics.update(sim_time_s=sim_time, wall_time_s=wall, realtime_factor=sim_time / wall)
    return TaskResult(task_log, metrics, schedule.bounds)


def _payload_wrench(
    robot: RobotModel, data, q: np.ndarray, sides: Sequence[str], share: float
) -> np.ndarray:
    """Wrench ``(K, 6)`` (world, moment about each wrist point) cancelling a downward force of
    ``share`` N at each palm centre: what the held object's weight adds to the readings."""
    force = np.array([0.0, 0.0, share])
    out = np.zeros((len(sides), 6))
    for k, side in enumerate(sides):
        thumb, pinky, wrist = point_positions(
            robot, data, q, (f"{side}_thumb", f"{side}_pinky", f"{side}_wrist")
        )
        lever = 0.5 * (thumb + pinky) - wrist
        out[k, :3] = force
        out[k, 3:] = (lever[1] * share, -lever[0] * share, 0.0)  # lever × (0, 0, share)
    return out


class _LogBuffer:
    def __init__(self, n: int, p: int, nv: int, k: int) -> None:
        self.i = 0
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

    def add(
        self, vdm, plant: Plant, data, t: float, schedule: _Schedule, k: int, wrench: np.ndarray
    ) -> None:
        i = self.i
        q, _ = plant.encoders()
        self.times[i] = t
        self.phase[i] = schedule.phase[k]
        self.targets[i] = schedule.targets[k]
        self.points[i] = point_states(vdm, q, np.zeros_like(q))[0][: vdm.n_points]
        self.q[i] = q
        self.q_vdm[i] = data.q
        self.wrist[i] = wrench
        self.ball_position[i], self.ball_quat[i] = plant.ball_pose()
        self.object_target[i] = schedule.object_target[k]
        touching = plant.ball_contact_sides()
        self.palm_contact[i] = [s in touching for s in plant.sides]
        self.i += 1

    def finish(self, names: tuple[str, ...], sides: tuple[str, ...]) -> TaskLog:
        n = self.i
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
        )


# -- metrics --------------------------------------------------------------------------------------
def _rms(errors: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(errors**2, axis=-1)))) if errors.size else float("nan")


def _longest_run(flags: np.ndarray) -> int:
    best = run = 0
    for f in flags:
        run = run + 1 if f else 0
        best = max(best, run)
    return best


def evaluate_task(
    log: TaskLog, criteria: TaskCriteria | None = None, ball: BallParams | None = None
) -> dict[str, float | bool]:
    """Success criteria of the task from its log (see the module docstring)."""
    criteria = criteria or TaskCriteria()
    ball = ball or BallParams()
    names = list(log.point_names)
    reach = log.mask("reach")
    held = log.mask("hold", "move", "final_hold")
    move = log.mask("move")
    hand_idx = [i for i, n in enumerate(names) if n.split("_", 1)[-1] in _HAND]
    hand_rms = _rms((log.points - log.targets)[reach][:, hand_idx])
    path_rms = _rms(log.ball_position[move] - log.object_target[move])
    left = log.wrist_sides.index("l") if "l" in log.wrist_sides else 0
    grip = np.linalg.norm(log.wrist[held, left, :3], axis=-1) if log.wrist.size else np.zeros(0)
    step = float(np.median(np.diff(log.times))) if len(log.times) > 1 else 1.0
    both = np.all(log.palm_contact, axis=1) if log.palm_contact.size else np.zeros(len(held), bool)
    gap = _longest_run(~both[held]) * step
    rest_z = ball.position[2] if ball.position is not None else log.ball_position[0, 2]
    floor = rest_z - criteria.drop_height
    dropped = bool(np.any(log.ball_position[held, 2] < floor) or gap > criteria.max_contact_gap)
    lo, hi = criteria.grip_force
    grip_mean = float(grip.mean()) if grip.size else float("nan")
    metrics: dict[str, float | bool] = {
        "ball_dropped": dropped,
        "grip_force_mean_N": grip_mean,
        "grip_force_min_N": float(grip.min()) if grip.size else float("nan"),
        "grip_force_max_N": float(grip.max()) if grip.size else float("nan"),
        "hand_tracking_rms_m": hand_rms,
        "ball_path_rms_m": path_rms,
        "longest_contact_gap_s": gap,
        "ball_min_height_m": float(log.ball_position[held, 2].min())
        if held.any()
        else float("nan"),
    }
    metrics["success"] = bool(
        not dropped
        and lo <= grip_mean <= hi
        and path_rms <= criteria.ball_path_rms
        and hand_rms <= criteria.hand_tracking_rms
    )
    return metrics


# -- minimum-jerk targets -------------------------------------------------------------------------
def minimum_jerk_targets(
    robot: RobotModel,
    ball: BallParams | None = None,
    reach_duration: float = 1.5,
    move_duration: float = 3.0,
    clearance: float = 0.05,
    squeeze_radius: float | None = None,
    move_amplitude: tuple[float, float, float] = (0.0, 0.08, 0.10),
    grasp_eea: float = np.deg2rad(25.0),
    bulge: float = 0.04,
    n_frames: int = 101,
    ramp: GraspRamp | None = None,
) -> TaskTargets:
    """Task targets from minimum-jerk hand paths (a stand-in for eigenmotion + EEA).

    Reach: each hand centre moves from its rest position to the ball's side at
    ``radius + clearance`` along a minimum-jerk path bulging ``bulge`` m outward, its orientation
    slerps from the rest orientation to fingers forward / thumb up with the same profile, and the
    hand points follow rigidly; elbows from the link lengths with the elbow elevation angle going
    from its rest value to ``grasp_eea``; shoulders fixed. Move: the ball centre traces the closed
    loop ``(a_x sin 2πs, a_y sin 2πs, a_z (1 − cos 2πs) / 2)`` (s minimum jerk in time, up first)
    with hands rebuilt at ``squeeze_radius`` (default :func:`squeeze_radius_for` the ball) and the
    same elbow angle. The ball is the robot's placed ball unless given.
    """
    ball, _ = placed(robot, ball)
    if squeeze_radius is None:
        squeeze_radius = squeeze_radius_for(ball)
    names = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    if len(names) != 10 or set(robot.hand_offsets) != {"l", "r"}:
        raise InputError("minimum_jerk_targets needs a two-handed robot with the ten points")
    data = robot.create_data()
    q0 = rest_pose(robot)
    rest = dict(zip(robot.point_names, point_positions(robot, data, q0), strict=True))
    l_u, l_f = robot.link_lengths["upper_arm"], robot.link_lengths["forearm"]
    centre = np.asarray(ball.position, dtype=float)
    tau = np.linspace(0.0, 1.0, n_frames)
    b = minimum_jerk_profile(tau)

    def arm_points(side, hand_c, hand_r, eea):
        shoulder = np.broadcast_to(rest[f"{side}_shoulder"], hand_c.shape)
        pts = {
            f"{side}_{p}": hand_c + np.einsum("tij,j->ti", hand_r, robot.hand_offsets[side][p])
            for p in _HAND
        }
        wrist = hand_c + np.einsum("tij,j->ti", hand_r, robot.wrist_offsets[side])
        pts[f"{side}_elbow"] = elbow_position(shoulder, wrist, eea, l_u, l_f, side)
        pts[f"{side}_shoulder"] = shoulder.copy()
        return pts

    reach_pts, move_pts = {}, {}
    s_move = minimum_jerk_profile(tau)
    loop = np.stack(
        [
            move_amplitude[0] * np.sin(2 * np.pi * s_move),
            move_amplitude[1] * np.sin(2 * np.pi * s_move),
            move_amplitude[2] * (1 - np.cos(2 * np.pi * s_move)) / 2,
        ],
        axis=-1,
    )
    for side, sign in (("l", 1.0), ("r", -1.0)):
        rot0, h0 = hand_pose(robot, data, q0, side)
        h1 = centre + [0.0, sign * (ball.radius + clearance), 0.0]
        out = np.array([0.0, sign, 0.0])
        hand_c = h0 + np.outer(b, h1 - h0) + np.outer(4 * b * (1 - b) * bulge, out)
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([rot0, np.eye(3)])))
        hand_r = slerp(b).as_matrix()
        wrist0 = h0 + rot0 @ robot.wrist_offsets[side]
        eea0 = float(
            elbow_elevation_angle(rest[f"{side}_shoulder"], rest[f"{side}_elbow"], wrist0, side)
        )
        reach_pts.update(arm_points(side, hand_c, hand_r, eea0 + (grasp_eea - eea0) * b))
        held_c = centre + loop + [0.0, sign * squeeze_radius, 0.0]
        eye = np.broadcast_to(np.eye(3), (n_frames, 3, 3))
        move_pts.update(arm_points(side, held_c, eye, np.full(n_frames, grasp_eea)))
    # Start the reach exactly at the robot's rest points.
    for n in names:
        reach_pts[n] = reach_pts[n] + (rest[n] - reach_pts[n][0]) * (1 - b)[:, None]
    reach = Trajectory(
        np.stack([reach_pts[n] for n in names], axis=1),
        names,
        reach_duration,
        dataset="minimum-jerk reach",
    )
    move = Trajectory(
        np.stack([move_pts[n] for n in names], axis=1),
        names,
        move_duration,
        dataset="minimum-jerk move",
    )
    return TaskTargets(reach, move, ramp or GraspRamp())


def paper_task_params(**overrides) -> TaskParams:
    """Task parameters with METHOD §12's uniform soft hold gains (k_p = 15 N/m on every point,
    k_d = 2 N·s/m, α = 0.6), for move targets rebuilt at the paper's r_o = 0.05 m.

    About 7 N of grip, but the middle-finger springs put the hand's stiffness centre 2 cm ahead of
    the palm contact: the hands twist (palm tilt up to 60°, wrist roll at its limit) and the ball
    slides down between them on the lift (ball path about 5 cm RMS on the default move), so the
    success criteria fail. Kept for comparison with the default :func:`grasp_hold_gains`.
    """
    return TaskParams(hold_gains=VDMGains.paper(), **overrides)


def stiff_task_params(**overrides) -> TaskParams:
    """The stiff alternative: k_p = 150 N/m, k_d = 6 N·s/m on every point in reach and hold,
    α = 0.6, for move targets rebuilt at :data:`STIFF_SQUEEZE_RADIUS` (hands 17 mm inside the
    ball): about 7.5 N of grip and 5x less sag than the paper's squeeze (ball path about 1.2 cm
    RMS on the default move), but it lost palm contact on wider moves (12-14 cm sideways) where
    the default kept the ball."""
    return TaskParams(hold_gains=VDMGains(k_p=150.0, k_d=6.0, alpha=0.6), **overrides)


def stand_height(robot: RobotModel, params: PlantParams | None = None) -> float:
    """z of the stand supports' centres for ``robot``, m (for plots and checks)."""
    params = params or PlantParams()
    return support_height(*placed(robot, params.ball, params.scene))
