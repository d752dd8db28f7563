"""Options of an eigenmotion model and its small pure helpers (docs/method.md §4).

:class:`EigenMotionOptions` says how an :class:`~eigenmotion.generate.eigenmotion.EigenMotion`
is fitted and generates; :func:`boundary_blend` is the minimum-jerk blend the residual
representation subtracts; the rest coerce and check user input.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from eigenmotion import validate
from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.gp import SELECTIONS, SHRINKAGE_CRITERIA
from eigenmotion.types import normalised_time

REPRESENTATIONS = ("residual", "absolute")
WEIGHTINGS = ("uniform", "eigenvalue")
CONDITIONINGS = ("coupled", "kernel", "none")
CONDITION_INPUTS = ("boundary", "goal")
BLENDS = ("kernel", "kernel+linear", "none")
LINEAR_TRUSTS = ("spacing", "spread")
LINEAR_RIDGES = ("shared", "parameter")
LINEAR_INPUTS = ("boundary", "smoothed")
BLEND_GROUPS = ("parameter", "point")
BLEND_CHOICES = ("interior", "global", "local")
GP_SELECTIONS = SELECTIONS  # the GP owns its selection rules
GP_SHRINKAGES = SHRINKAGE_CRITERIA
AXES = "xyz"


@dataclass(frozen=True)
class EigenMotionOptions:
    """How an :class:`EigenMotion` model is fitted and generates.

    Attributes:
        npc: principal components per parameter (the paper: 4); needs ``N - 1 >= npc`` trials.
        representation: ``"residual"`` (PCA of the residual from a minimum-jerk boundary blend;
            well-conditioned for any start) or ``"absolute"`` (the paper's eqs. 1-8).
        weighting: cost of the coefficients when constraints must be met: ``"uniform"`` (the
            paper, ``½|α|²``) or ``"eigenvalue"`` (``½ Σ α_j²/λ_j``).
        conditioning: ``"coupled"`` (all coordinates' residuals from one calibrated GP over the
            boundary values, shrunk to minimum jerk by leave-one-out; needs the residual
            representation), ``"kernel"`` (each parameter's coefficients predicted from the
            boundary values by kernel ridge regression) or ``"none"`` (prior = the mean, as in
            the paper).
        condition_on: inputs of the regression and of the neighbour search:
            ``"boundary"`` (start and goal values) or ``"goal"`` (goal values only). The
            neighbour search always uses the goal.
        neighbours: if set, generate from a model fitted on this many demonstrations whose goals
            are nearest the requested goal.
        max_condition: largest condition number of the boundary system ``C W⁻¹ Cᵀ`` accepted
            before the guard of docs/method.md §4 takes over (1e8).
        blend: with ``conditioning="coupled"``, the other means that may be blended into the
            coupled GP's, each coordinate's weights chosen by leave-one-out on the training
            trials (0, the GP alone, included) and tapered to zero away from the training
            boundaries (:mod:`eigenmotion.generate.mean_blend`; the band is re-calibrated for
            the blend): ``"kernel"`` (the kernel regression of ``conditioning="kernel"``),
            ``"kernel+linear"`` (default: and a ridge regression linear in the boundary values,
            :mod:`eigenmotion.generate.linear_residual`) or ``"none"``.
        linear_trust: how far from the demonstrations the linear regression's mean is kept
            (:mod:`~eigenmotion.generate.mean_blend`): ``"spacing"`` (default: as the kernel
            regression's, over the demonstrations' spacing) or ``"spread"`` (over their
            extent).
        linear_ridge: the linear regression's ridge, chosen by leave-one-out: one
            ``"shared"`` by every output or one per ``"parameter"``.
        linear_inputs: what the linear regression is fitted on: the demonstrations' first and
            last frames (``"boundary"``) or the ends of a smooth basis fit of each
            (``"smoothed"``, as a ProMP conditions;
            :func:`~eigenmotion.generate.linear_residual.smoothed_boundaries`); it is always
            applied to the requested start and goal.
        blend_group: what shares one blend weight: each ``"parameter"`` or each ``"point"``
            (its x, y, z).
        blend_choice: ``"interior"`` (default: the weights of a motion whose goal lies inside
            the demonstrations' goals chosen on the training trials inside the others' goals,
            every other motion's on all trials, :mod:`eigenmotion.generate.interior_blend`),
            ``"global"`` (one set of weights for every motion) or ``"local"`` (per motion, from
            the leave-one-out errors of the training trials near its boundary values,
            :mod:`eigenmotion.generate.local_blend`).
        gp_selection: how the coupled GP's kernel, noise and shrinkage are picked among its
            candidates by leave-one-out (:func:`~eigenmotion.generate.gp.fit_shared_gp`):
            ``"one-se"`` (default: the one with the fewest effective degrees of freedom within
            one standard error of the smallest error) or ``"best"`` (the smallest error).
        gp_shrinkage: how much of each coordinate's learned deviation the coupled GP keeps,
            judged on the training trials (:func:`~eigenmotion.generate.gp.block_shrinkage`):
            by the median of their leave-one-out error norms (``"median"``, default) or by their
            mean (``"mean"``); whether a coordinate is learned at all is the mean's either way.
    """

    npc: int = 4
    representation: str = "residual"
    weighting: str = "uniform"
    conditioning: str = "coupled"
    condition_on: str = "boundary"
    neighbours: int | None = None
    max_condition: float = 1e8
    blend: str = "kernel+linear"
    linear_trust: str = "spacing"
    linear_ridge: str = "shared"
    linear_inputs: str = "boundary"
    blend_group: str = "parameter"
    blend_choice: str = "interior"
    gp_selection: str = "one-se"
    gp_shrinkage: str = "median"

    def __post_init__(self) -> None:
        choices = {
            "representation": REPRESENTATIONS,
            "weighting": WEIGHTINGS,
            "conditioning": CONDITIONINGS,
            "condition_on": CONDITION_INPUTS,
            "blend": BLENDS,
            "linear_trust": LINEAR_TRUSTS,
            "linear_ridge": LINEAR_RIDGES,
            "linear_inputs": LINEAR_INPUTS,
            "blend_group": BLEND_GROUPS,
            "blend_choice": BLEND_CHOICES,
            "gp_selection": GP_SELECTIONS,
            "gp_shrinkage": GP_SHRINKAGES,
        }
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise InputError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.conditioning == "coupled" and self.representation != "residual":
            raise InputError(
                "conditioning='coupled' needs representation='residual'; use conditioning="
                "'kernel' or 'none' with the absolute representation"
            )
        if int(self.npc) != self.npc or self.npc < 1:
            raise InputError(f"npc must be a positive integer, got {self.npc}")
        if self.neighbours is not None and (int(self.neighbours) != self.neighbours):
            raise InputError(f"neighbours must be an integer or None, got {self.neighbours}")
        if self.neighbours is not None and self.neighbours - 1 < self.npc:
            raise InputError(
                f"neighbours={self.neighbours} gives only {self.neighbours - 1} components, "
                f"fewer than npc={self.npc}"
            )
        if not self.max_condition > 1:
            raise InputError(f"max_condition must be > 1, got {self.max_condition}")

    @staticmethod
    def paper(neighbours: int | None = None, weighting: str = "uniform") -> EigenMotionOptions:
        """The paper's plain method: absolute PCA, coefficients closest to the mean."""
        return EigenMotionOptions(
            representation="absolute",
            weighting=weighting,
            conditioning="none",
            neighbours=neighbours,
        )


def point_parameter_names(point_names: Sequence[str]) -> tuple[str, ...]:
    """Scalar parameter names ``"<point>.<axis>"`` of points, in ``(P, 3)`` flattening order."""
    return tuple(f"{p}.{a}" for p in point_names for a in AXES)


def boundary_blend(starts: np.ndarray, goals: np.ndarray, n_frames: int) -> np.ndarray:
    """Minimum-jerk blend from ``(B, D)`` starts to goals on normalised time, ``(B, f, D)``.

    Written ``(1 - m(τ)) s + m(τ) g`` (:func:`blend_ends` times ``[s; g]``, one product) so it
    equals ``s`` and ``g`` exactly at the ends.

    Raises:
        InputError: ``starts`` and ``goals`` are not ``(B, D)`` arrays of one shape.
    """
    if starts.ndim != 2 or starts.shape != goals.shape:
        raise InputError(
            f"starts and goals must be (B, D) arrays of one shape, got {starts.shape} and "
            f"{goals.shape}"
        )
    return blend_ends(n_frames) @ np.stack((starts, goals), axis=1)


@functools.lru_cache(maxsize=64)
def blend_profile(n_frames: int) -> np.ndarray:
    """The minimum-jerk profile ``m(τ)`` ``(f,)`` on ``n_frames`` normalised times (cached,
    read-only)."""
    m = minimum_jerk_profile(normalised_time(n_frames))
    m.setflags(write=False)
    return m


@functools.lru_cache(maxsize=64)
def blend_ends(n_frames: int) -> np.ndarray:
    """``[1 - m(τ), m(τ)]`` ``(f, 2)``: the weights of start and goal in :func:`boundary_blend`
    on ``n_frames`` normalised times (cached, read-only)."""
    m = blend_profile(n_frames)
    ends = np.stack((1.0 - m, m), axis=1)
    ends.setflags(write=False)
    return ends


def resolve_options(
    options: EigenMotionOptions | None, overrides: dict[str, Any]
) -> EigenMotionOptions:
    """``options`` (default: the defaults) with the keyword ``overrides`` replacing fields.

    Raises:
        InputError: an override names no field of :class:`EigenMotionOptions`.
    """
    base = options or EigenMotionOptions()
    unknown = set(overrides) - set(EigenMotionOptions.__dataclass_fields__)
    if unknown:
        raise InputError(f"unknown eigenmotion option(s) {sorted(unknown)}")
    return replace(base, **overrides) if overrides else base


def boundary_features(starts: np.ndarray, goals: np.ndarray, condition_on: str) -> np.ndarray:
    """Regression inputs from ``(B, D)`` boundary values: goals, or starts and goals ``(B, 2D)``."""
    if condition_on == "goal":
        return goals
    return np.concatenate([starts, goals], axis=-1)


def as_points(x: Any, p: int, what: str) -> np.ndarray:
    """``x`` checked as ``(p, 3)`` positions, m (``what`` names it in errors)."""
    return validate.positions(x, what, (p, 3))


def as_via(via_points: Any, via_times: Sequence[float], p: int, batch: int | None) -> np.ndarray:
    """Via positions checked as ``(n, p, 3)`` (or ``(batch, n, p, 3)``), ``n = len(via_times)``."""
    n = len(via_times)
    a = validate.positions(via_points, "via_points")
    want = (n, p, 3) if batch is None else (batch, n, p, 3)
    if a.shape != want:
        raise InputError(f"via_points must be {want} to match via_times, got {a.shape}")
    return a


def resolve_weighting(weighting: str | None, default: str) -> str:
    """``weighting``, or ``default`` when it is ``None``; checked against :data:`WEIGHTINGS`."""
    w = default if weighting is None else weighting
    if w not in WEIGHTINGS:
        raise InputError(f"weighting must be one of {WEIGHTINGS}, got {w!r}")
    return w


def check_training(values: np.ndarray, options: EigenMotionOptions) -> None:
    """Check ``(N, f, D)`` training trajectories against ``options``.

    Raises:
        InputError: non-finite values, fewer than 4 frames, fewer trials than ``neighbours``
            or than ``npc + 1``.
    """
    n, f, _ = values.shape
    if not np.all(np.isfinite(values)):
        raise InputError("training trajectories contain non-finite values")
    if f < 4:
        raise InputError(f"trials need at least 4 frames, got {f}")
    if options.neighbours is not None and options.neighbours > n:
        raise InputError(f"neighbours={options.neighbours} but only {n} training trials")
    if n - 1 < options.npc:
        raise InputError(
            f"{n} trials give only {n - 1} meaningful components, fewer than "
            f"npc={options.npc}; use at least {options.npc + 1} trials or a smaller npc"
        )


def flat_boundaries(
    starts: Any,
    goals: Any,
    point_names: tuple[str, ...] | None,
    parameter_names: tuple[str, ...],
) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Batched starts and goals checked and flattened to ``(B, D)``, with their item shape.

    Args:
        starts, goals: ``(B, P, 3)`` positions, m, for a point model (``point_names`` given),
            else ``(B, D)`` with ``D = len(parameter_names)``.
    Returns:
        ``(starts (B, D), goals (B, D), item shape (P, 3) or (D,))``.
    """
    s = validate.array(starts, "starts")
    g = validate.array(goals, "goals")
    if s.shape != g.shape:
        raise InputError(f"starts {s.shape} and goals {g.shape} must have the same shape")
    if s.ndim == 0 or s.shape[0] == 0:
        raise InputError("starts and goals are empty: give at least one (B >= 1)")
    if point_names is not None:
        shape: tuple[int, ...] = (len(point_names), 3)
    else:
        shape = (len(parameter_names),)
    if s.ndim != 1 + len(shape) or s.shape[1:] != shape:
        raise InputError(
            f"starts and goals must be (B, {', '.join(map(str, shape))}) for points "
            f"{point_names or parameter_names}, got {s.shape}"
        )
    if point_names is not None:
        validate.positions(s, "starts")
        validate.positions(g, "goals")
    b = s.shape[0]
    return s.reshape(b, -1), g.reshape(b, -1), shape


def as_batch_via(via_points: Any, b: int, n_via: int, d: int) -> np.ndarray:
    """Batched via values checked as ``(b, n_via, ...)`` with ``d`` values each -> ``(b, n_via, d)``."""
    via = validate.array(via_points, "via_points")
    if via.shape[:2] != (b, n_via) or via[0, 0].size != d:
        raise InputError(
            f"via_points must be (B={b}, {n_via}, ...) with {d} values each, got {via.shape}"
        )
    return via.reshape(b, n_via, d)


def as_parameter_boundaries(start: Any, goal: Any, d: int) -> tuple[np.ndarray, np.ndarray]:
    """One start and goal of ``d`` scalar parameters, checked finite, as ``(1, d)`` rows."""
    s = validate.array(start, "start").reshape(1, -1)
    g = validate.array(goal, "goal").reshape(1, -1)
    if s.shape[1] != d or g.shape[1] != d:
        raise InputError(f"start and goal need {d} values, got {np.shape(start)}, {np.shape(goal)}")
    if not (np.isfinite(s).all() and np.isfinite(g).all()):
        raise InputError("start and goal must be finite")
    return s, g
