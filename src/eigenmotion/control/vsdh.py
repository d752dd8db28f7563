"""Virtual spring-damper hypothesis (VSDH) baseline, docs/method.md §9 (Arimoto & Sekimoto 2006).

Point-to-point reaching without a trajectory or inverse kinematics:

    u = −C q̇ − Σ_j J_jᵀ(q) [ k (p_c,j − p_f,j) + ζ √k ṗ_c,j ],

on the same gravity-free nominal model as the VDM (inertia scale 0.1, C = C₀), with final
targets p_f only. Optionally the stiffness is ramped, k(t) = k₀ [1 − (1 + a t + a²t²/2) e^{−a t}]
(Sekimoto & Arimoto 2006), which avoids the large initial acceleration of a constant k.

It runs on any :class:`~eigenmotion.robot.model.RobotModel` with any subset of its points (the
upper body's ten points, or a single human arm's elbow and wrist from
:func:`~eigenmotion.robot.arm.build_arm_model`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from eigenmotion.control.vdm import (
    JOINT_DAMPING,
    VDMGains,
    VDMOptions,
    make_data,
    make_vdm,
    set_gains,
    vdm_step,
)
from eigenmotion.errors import DivergenceError, InputError
from eigenmotion.robot.model import RobotModel, point_positions
from eigenmotion.types import Trajectory, normalised_time


@dataclass(frozen=True)
class VSDHParams:
    """VSDH parameters (docs/method.md §12: ζ = 0.8, C = C₀, k by sweep).

    Attributes:
        k: task stiffness per point (k₀ when ramped), N/m.
        zeta: damping ratio-like factor: the point damper is ζ √k, N·s/m.
        ramp_rate: a of the ramped stiffness, 1/s; ``None`` for a constant k.
        joint_damping: C, as :attr:`VDMOptions.joint_damping`.
        joint_limits: apply the VDM's one-sided joint-limit spring-damper (the robot's limits).
        inertia_scale: nominal inertia = robot inertia × this.
        dt: integration step (RK4), s.
    """

    k: float = 15.0
    zeta: float = 0.8
    ramp_rate: float | None = None
    joint_damping: float | Mapping[str, float] = field(default_factory=lambda: dict(JOINT_DAMPING))
    joint_limits: bool = True
    inertia_scale: float = 0.1
    dt: float = 1e-3

    def stiffness(self, t: float) -> float:
        """k(t), N/m."""
        if self.ramp_rate is None:
            return self.k
        at = self.ramp_rate * t
        return self.k * (1.0 - (1.0 + at + 0.5 * at * at) * np.exp(-at))


@dataclass(frozen=True, eq=False)
class VSDHResult:
    """A simulated VSDH motion.

    Attributes:
        times: ``(T,)`` s, from 0.
        positions: ``(T, R, 3)`` positions of the recorded points, m.
        point_names: the ``R`` recorded point names.
        q: ``(T, nv)`` joint angles, rad.
    """

    times: np.ndarray
    positions: np.ndarray
    point_names: tuple[str, ...]
    q: np.ndarray

    def trajectory(self, duration: float | None = None, n_frames: int = 101) -> Trajectory:
        """The motion over ``[0, duration]`` (default all) on ``n_frames`` normalised frames."""
        duration = float(self.times[-1] if duration is None else duration)
        t = normalised_time(n_frames) * duration
        pos = np.stack(
            [
                np.stack(
                    [np.interp(t, self.times, self.positions[:, p, a]) for a in range(3)], axis=-1
                )
                for p in range(self.positions.shape[1])
            ],
            axis=1,
        )
        return Trajectory(pos, self.point_names, duration, dataset="VSDH")


def _targets(final_targets: Mapping[str, np.ndarray]) -> tuple[tuple[str, ...], np.ndarray]:
    if not final_targets:
        raise InputError("VSDH needs at least one final target point")
    names = tuple(final_targets)
    pos = np.array([np.asarray(final_targets[n], dtype=float).reshape(3) for n in names])
    return names, pos


def simulate_vsdh(
    robot: RobotModel,
    q0: np.ndarray,
    final_targets: Mapping[str, np.ndarray],
    duration: float,
    params: VSDHParams | None = None,
    record: Sequence[str] | None = None,
    record_every: int = 1,
) -> VSDHResult:
    """Run VSDH from ``q0`` (at rest) towards ``final_targets`` for ``duration`` seconds.

    Args:
        robot: the robot (or arm) model.
        q0: ``(nv,)`` start angles, rad.
        final_targets: point name -> final position ``(3,)`` m (the springs).
        duration: simulated time, s.
        params: :class:`VSDHParams`.
        record: points to record (default all the robot's points).
        record_every: record every n-th step.
    """
    params = params or VSDHParams()
    if not duration > 0:
        raise InputError(f"VSDH duration must be > 0 s, got {duration}")
    names, p_f = _targets(final_targets)
    gains = VDMGains(k_p=params.k, k_d=params.zeta * np.sqrt(params.k))
    options = VDMOptions(
        alpha=0.0,
        joint_damping=params.joint_damping,
        limit_stiffness=50.0 if params.joint_limits else 0.0,
        limit_damping=1.0 if params.joint_limits else 0.0,
        inertia_scale=params.inertia_scale,
        dt=params.dt,
        max_kinetic_energy=1e6,
    )
    model = make_vdm(robot, names, gains, options)
    data = make_data(model, q0)
    n_steps = round(duration / params.dt)
    qs = [data.q.copy()]
    times = [0.0]
    for step in range(n_steps):
        if params.ramp_rate is not None:
            k = params.stiffness((step + 0.5) * params.dt)
            set_gains(model, data, k, params.zeta * np.sqrt(k))
        vdm_step(model, data, p_f)
        if (step + 1) % record_every == 0 or step == n_steps - 1:
            qs.append(data.q.copy())
            times.append(data.t)
    record = tuple(robot.point_names if record is None else record)
    rd = robot.create_data()
    positions = np.array([point_positions(robot, rd, q, record) for q in qs])
    return VSDHResult(np.array(times), positions, record, np.array(qs))


def _progress_points(names: Sequence[str], progress: Sequence[str] | None) -> tuple[str, ...]:
    if progress is not None:
        return tuple(progress)
    for group in (("l_thumb", "l_pinky"), ("r_thumb", "r_pinky"), ("l_wrist",), ("r_wrist",)):
        if all(g in names for g in group):
            return group
    return (names[0],)


def reach_progress(
    robot: RobotModel,
    q0: np.ndarray,
    final_targets: Mapping[str, np.ndarray],
    duration: float,
    params: VSDHParams,
    progress: Sequence[str] | None = None,
) -> float:
    """Fraction of the start-goal distance the hand has covered at ``duration``:
    1 − |h(T) − h_f| / |h(0) − h_f|, with h the mean of the ``progress`` points (default the left
    hand centre (thumb + pinky) / 2, else the right, else a wrist)."""
    names = tuple(final_targets)
    pts = _progress_points(names, progress)
    missing = [p for p in pts if p not in names]
    if missing:
        raise InputError(f"progress points {missing} have no final target")
    goal = np.mean([np.asarray(final_targets[p], float) for p in pts], axis=0)
    rd = robot.create_data()
    start = point_positions(robot, rd, q0, pts).mean(axis=0)
    result = simulate_vsdh(
        robot, q0, final_targets, duration, params, record=pts, record_every=10**9
    )
    end = result.positions[-1].mean(axis=0)
    dist = np.linalg.norm(start - goal)
    if dist < 1e-9:
        return 1.0
    return float(1.0 - np.linalg.norm(end - goal) / dist)


def tune_vsdh_stiffness(
    robot: RobotModel,
    q0: np.ndarray,
    final_targets: Mapping[str, np.ndarray],
    duration: float,
    fraction: float = 0.95,
    params: VSDHParams | None = None,
    progress: Sequence[str] | None = None,
    k_range: tuple[float, float] = (1.0, 2000.0),
    xtol: float = 1e-3,
) -> float:
    """The stiffness k (N/m) at which the hand covers ``fraction`` of its distance at
    ``duration`` s (docs/method.md §9: 1-D sweep, 95 % at T_HM), by root finding on log k.

    Raises:
        InputError: no k in ``k_range`` brackets the requested fraction.
    """
    params = params or VSDHParams()

    def gap(log_k: float) -> float:
        trial = VSDHParams(**{**params.__dict__, "k": float(np.exp(log_k))})
        return reach_progress(robot, q0, final_targets, duration, trial, progress) - fraction

    lo, hi = np.log(k_range[0]), np.log(k_range[1])
    g_lo = gap(lo)
    for _ in range(20):  # a stiffness too high for the time step diverges: back off
        try:
            g_hi = gap(hi)
            break
        except DivergenceError:
            hi = 0.5 * (lo + hi)
    else:  # pragma: no cover - k_range[0] itself diverges
        raise InputError(f"VSDH diverges for every stiffness in {k_range} N/m")
    if g_lo > 0 or g_hi < 0:
        raise InputError(
            f"no VSDH stiffness in {k_range} N/m reaches {fraction:.0%} of the "
            f"distance in {duration} s (progress {g_lo + fraction:.2f} .. "
            f"{g_hi + fraction:.2f})"
        )
    return float(np.exp(brentq(gap, lo, hi, xtol=xtol)))
