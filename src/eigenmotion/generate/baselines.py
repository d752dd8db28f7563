"""Baselines: point-to-point minimum jerk (Flash & Hogan 1985, docs/method.md §9), DMP and ProMP adapters.

Every baseline returns the same shapes as :class:`~eigenmotion.generate.eigenmotion.EigenMotion`:
one motion ``(f, P, 3)`` (as a :class:`~eigenmotion.types.Trajectory`) or a batch ``(B, f, P, 3)``.
The DMP and ProMP adapters wrap ``movement_primitives`` (an optional extra, imported lazily).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.types import DEFAULT_FRAMES, Trajectory, TrialSet, normalised_time


def minimum_jerk_profile(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk position profile ``10τ³ - 15τ⁴ + 6τ⁵`` (0 at τ = 0, 1 at τ = 1)."""
    tau = np.asarray(tau, dtype=float)
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def minimum_jerk_parameters(
    start: np.ndarray, goal: np.ndarray, n_frames: int = DEFAULT_FRAMES
) -> np.ndarray:
    """Minimum-jerk motions of scalar parameters: ``(..., D)`` start and goal -> ``(..., f, D)``."""
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if start.shape != goal.shape or start.ndim < 1:
        raise InputError(f"start {start.shape} and goal {goal.shape} must have the same shape")
    profile = minimum_jerk_profile(normalised_time(n_frames))[:, None]
    s = start[..., None, :]
    return s + (goal[..., None, :] - s) * profile


def minimum_jerk(start: np.ndarray, goal: np.ndarray, n_frames: int = DEFAULT_FRAMES) -> np.ndarray:
    """Minimum-jerk straight-line motions of points from ``start`` to ``goal``.

    Args:
        start: ``(..., P, 3)`` start positions, m (any leading batch axes).
        goal: ``(..., P, 3)`` goal positions, m.
        n_frames: frames on normalised time τ ∈ [0, 1].
    Returns:
        ``(..., f, P, 3)`` positions, m.
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    if start.shape != goal.shape or start.ndim < 2 or start.shape[-1] != 3:
        raise InputError(
            f"start and goal must be (..., P, 3) arrays of one shape, got {start.shape}, {goal.shape}"
        )
    profile = minimum_jerk_profile(normalised_time(n_frames))[:, None, None]
    s = start[..., None, :, :]
    return s + (goal[..., None, :, :] - s) * profile


def minimum_jerk_trajectory(
    start: np.ndarray,
    goal: np.ndarray,
    duration: float,
    point_names: Sequence[str],
    n_frames: int = DEFAULT_FRAMES,
) -> Trajectory:
    """Minimum-jerk motion of named points ``(P, 3)`` from ``start`` to ``goal`` over ``duration`` s."""
    start = np.asarray(start, dtype=float).reshape(len(point_names), 3)
    goal = np.asarray(goal, dtype=float).reshape(len(point_names), 3)
    return Trajectory(minimum_jerk(start, goal, n_frames), tuple(point_names), duration, "MJ")


def _movement_primitives(module: str) -> Any:
    """Import ``movement_primitives.<module>`` lazily, with a clear error when it is missing."""
    import importlib

    try:
        return importlib.import_module(f"movement_primitives.{module}")
    except ImportError as exc:
        raise InputError(
            "the DMP / ProMP baselines need the optional package movement-primitives "
            "(pip install 'eigenmotion[bench]', or movement-primitives pytransform3d)"
        ) from exc


def _flat_trials(trials: TrialSet, points: Sequence[str] | None) -> tuple[TrialSet, np.ndarray]:
    if not isinstance(trials, TrialSet):
        raise InputError(f"trials must be a TrialSet, got {type(trials).__name__}")
    sel = trials if points is None else trials.select(list(points))
    n, f, p, _ = sel.positions.shape
    if n < 1:
        raise InputError("baselines need at least one trial")
    return sel, sel.positions.reshape(n, f, 3 * p)


def _check_boundary(x: Any, p: int, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.shape != (p, 3) or not np.isfinite(a).all():
        raise InputError(f"{what} must be a finite ({p}, 3) array, got shape {a.shape}")
    return a.reshape(-1)


class _PrimitiveBaseline:
    """Shared generation of the movement-primitive baselines (subclasses define
    ``generate_positions(start (D,), goal (D,)) -> (f, D)``, ``point_names``, ``n_frames``,
    ``mean_duration`` and ``name``)."""

    name = ""

    def generate(
        self, start: np.ndarray, goal: np.ndarray, duration: float | None = None
    ) -> Trajectory:
        """Motion ``(f, P, 3)`` from ``start`` to (or, for a DMP, towards) ``goal`` (``(P, 3)`` m)."""
        p = len(self.point_names)
        s = _check_boundary(start, p, "start")
        g = _check_boundary(goal, p, "goal")
        pos = self.generate_positions(s, g).reshape(self.n_frames, p, 3)
        return Trajectory(pos, self.point_names, duration or self.mean_duration, self.name)

    def generate_batch(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """Motions ``(B, f, P, 3)`` for ``(B, P, 3)`` starts and goals (one at a time)."""
        s = np.asarray(starts, dtype=float)
        g = np.asarray(goals, dtype=float)
        p = len(self.point_names)
        if s.shape != g.shape or s.ndim != 3 or s.shape[1:] != (p, 3):
            raise InputError(f"starts and goals must be (B, {p}, 3), got {s.shape}, {g.shape}")
        out = [
            self.generate_positions(a.reshape(-1), b.reshape(-1)) for a, b in zip(s, g, strict=True)
        ]
        return np.array(out).reshape(s.shape[0], self.n_frames, p, 3)


@dataclass(frozen=True, eq=False)
class ProMPBaseline(_PrimitiveBaseline):
    """A ProMP (``movement_primitives.promp.ProMP``) of the trials, conditioned on start and goal.

    Training: per-trial ridge-regression weights (``ProMP.weights``), then their mean and
    covariance (``from_weight_distribution``; the covariance gets ``regularisation`` times its
    mean diagonal added so conditioning stays well-posed with few trials). Generation:
    ``condition_position`` at τ = 0 on the start and at τ = 1 on the goal, then the mean.

    Attributes:
        promp: the fitted ``ProMP`` over the ``D = 3P`` coordinates.
        point_names: the ``P`` point names.
        n_frames: frames of the generated motions.
        mean_duration: mean training duration, s (used when no duration is given).
    """

    promp: Any
    point_names: tuple[str, ...]
    n_frames: int
    mean_duration: float
    name = "ProMP"

    @staticmethod
    def fit(
        trials: TrialSet,
        points: Sequence[str] | None = None,
        n_weights_per_dim: int = 10,
        regularisation: float = 1e-6,
    ) -> ProMPBaseline:
        """Fit on the points ``points`` (default: all) of ``trials``."""
        promp_module = _movement_primitives("promp")
        sel, values = _flat_trials(trials, points)
        n, f, d = values.shape
        tau = normalised_time(f)
        promp = promp_module.ProMP(n_dims=d, n_weights_per_dim=n_weights_per_dim)
        weights = np.array([promp.weights(tau, values[i]) for i in range(n)])
        mean = weights.mean(axis=0)
        cov = np.cov(weights, rowvar=False) if n > 1 else np.zeros((weights.shape[1],) * 2)
        cov = np.atleast_2d(cov)
        scale = float(np.mean(np.diag(cov))) or 1.0
        cov = cov + regularisation * scale * np.eye(cov.shape[0])
        promp.from_weight_distribution(mean, cov)
        return ProMPBaseline(promp, sel.point_names, f, float(sel.durations.mean()))

    def generate_positions(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Mean of the ProMP conditioned on flat ``(D,)`` start and goal, ``(f, D)``."""
        cond = self.promp.condition_position(start, t=0.0, t_max=1.0)
        cond = cond.condition_position(goal, t=1.0, t_max=1.0)
        return cond.mean_trajectory(normalised_time(self.n_frames))


@dataclass(frozen=True, eq=False)
class DMPBaseline(_PrimitiveBaseline):
    """A DMP (``movement_primitives.dmp.DMP``) imitating the mean trial, re-targeted per motion.

    The DMP runs on normalised time (execution time 1, step ``1/(f-1)``), imitates the mean of
    the training trials, and is configured with the requested start and goal. A DMP converges to
    its goal rather than meeting it at τ = 1, so its end point is only close to the goal.

    Attributes:
        dmp: the fitted ``DMP`` over the ``D = 3P`` coordinates.
        point_names: the ``P`` point names.
        n_frames: frames of the generated motions.
        mean_duration: mean training duration, s.
    """

    dmp: Any
    point_names: tuple[str, ...]
    n_frames: int
    mean_duration: float
    name = "DMP"

    @staticmethod
    def fit(
        trials: TrialSet, points: Sequence[str] | None = None, n_weights_per_dim: int = 10
    ) -> DMPBaseline:
        """Fit on the mean of the points ``points`` (default: all) of ``trials``."""
        dmp_module = _movement_primitives("dmp")
        sel, values = _flat_trials(trials, points)
        _, f, d = values.shape
        tau = normalised_time(f)
        dmp = dmp_module.DMP(
            n_dims=d, execution_time=1.0, dt=1.0 / (f - 1), n_weights_per_dim=n_weights_per_dim
        )
        dmp.imitate(tau, values.mean(axis=0))
        return DMPBaseline(dmp, sel.point_names, f, float(sel.durations.mean()))

    def generate_positions(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Open-loop DMP rollout from flat ``(D,)`` start towards goal, ``(f, D)``."""
        self.dmp.configure(
            start_y=np.asarray(start, dtype=float), goal_y=np.asarray(goal, dtype=float)
        )
        t, y = self.dmp.open_loop()
        tau = normalised_time(self.n_frames)
        if len(t) == self.n_frames:
            return np.asarray(y)
        return np.stack([np.interp(tau, t / t[-1], y[:, i]) for i in range(y.shape[1])], axis=1)
