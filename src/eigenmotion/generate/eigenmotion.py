"""Eigenmotion: PCA of demonstrations and boundary-constrained generation (docs/method.md §4, eqs. 1-8).

Model / generation split (as in Pinocchio): :meth:`EigenMotion.fit` builds an immutable model
from a :class:`~eigenmotion.types.TrialSet`; :meth:`EigenMotion.generate` and
:meth:`EigenMotion.generate_batch` produce motions for any start and goal. Per constraint set the
model precomputes (and caches) the linear map from boundary errors to the trajectory, so a call
does no decomposition.

Every scalar parameter ``i`` (a coordinate of a point, or any scalar such as an object angle) is
modelled on its own. Two representations (``EigenMotionOptions.representation``):

``"absolute"`` (the paper)
    ``p_i(τ) = p̄_i(τ) + Σ_j α_ij φ_ij(τ)``: PCA of the trajectories themselves; the coefficients
    of smallest weighted norm that meet the start and goal (eq. 8). With ``weighting="uniform"``
    this is the paper's "closest to the mean" solution, with ``"eigenvalue"`` the coefficients are
    penalised by ``1/λ`` (the most probable motion under the PCA model). When all demonstrations
    share a start the components vanish there and eq. 8 needs huge coefficients; past
    ``max_condition`` the solver drops those directions, blends the remaining boundary error in
    with a polynomial and warns (:class:`~eigenmotion.errors.ConditioningWarning`).

``"residual"`` (default)
    ``p_i(τ) = b_i(τ) + r̄_i(τ) + Σ_j α_ij φ_ij(τ)`` with ``b_i`` the minimum-jerk blend from
    the requested start to the requested goal, and the PCA taken on each demonstration's
    residual from its own blend. Residuals vanish at both ends, so any start and goal are met
    exactly with no ill-conditioning, whatever the demonstrations' starts.

Coupled, calibrated generation (``conditioning="coupled"``, default; residual representation):
the residuals of all coordinates are one output of a Gaussian process with a shared kernel over
the boundary values (:mod:`eigenmotion.generate.coupled`): x, y, z of every point are predicted
jointly, each motion comes with a calibrated band (:meth:`EigenMotion.predictive_std`), and how far
the learned deviation is trusted is chosen by leave-one-out on the training trials, so far from
the training goals, or where the demonstrations do not predict each other, the motion is the
minimum-jerk prior. The per-parameter PCA of the residuals then only serves extra constraints.

Goal-conditioned coefficients (``conditioning="kernel"``): the PC coefficients of each parameter
are predicted from the requested boundary values by Gaussian-kernel ridge regression over the
training trials (hyper-parameters by leave-one-out on the training trials), so the motion adapts
to the goal instead of staying at the mean. With ``conditioning="none"`` the prior is the mean.

Goal-relevant training (``neighbours=k``): generate from a model fitted on the ``k``
demonstrations whose goals are nearest the requested goal (the paper's protocol uses 8).

Extra constraints: zero velocity at the start and / or end, and via positions at normalised
times; the coefficients change as little as possible (weighted by ``weighting``) to meet them.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion import validate
from eigenmotion.errors import ConditioningWarning, DataFormatError, InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.constraints import (
    ConstraintSolver,
    ConstraintSpec,
    build_solver,
    constraint_rows,
)
from eigenmotion.generate.coupled import CoupledResidualModel, motion_inputs
from eigenmotion.generate.duration import DurationModel, fit_duration_model, movement_distance
from eigenmotion.generate.model_file import check_eigenmotion, read_npz
from eigenmotion.generate.pca import ParameterPCA, explained_variance, fit_pca
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge
from eigenmotion.types import Trajectory, TrialSet, normalised_time

FORMAT_VERSION = 1
REPRESENTATIONS = ("residual", "absolute")
WEIGHTINGS = ("uniform", "eigenvalue")
CONDITIONINGS = ("coupled", "kernel", "none")
CONDITION_INPUTS = ("boundary", "goal")
AXES = "xyz"
_CHUNK = 512
_NEIGHBOUR_CACHE = 256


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
    """

    npc: int = 4
    representation: str = "residual"
    weighting: str = "uniform"
    conditioning: str = "coupled"
    condition_on: str = "boundary"
    neighbours: int | None = None
    max_condition: float = 1e8

    def __post_init__(self) -> None:
        choices = {
            "representation": REPRESENTATIONS,
            "weighting": WEIGHTINGS,
            "conditioning": CONDITIONINGS,
            "condition_on": CONDITION_INPUTS,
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

    Written ``(1 - m(τ)) s + m(τ) g`` so it equals ``s`` and ``g`` exactly at the ends.
    """
    m = minimum_jerk_profile(normalised_time(n_frames))[:, None]
    return (1.0 - m) * starts[:, None, :] + m * goals[:, None, :]


@dataclass(frozen=True, eq=False)
class _LinearGenerator:
    """Precomputed affine map of one model and constraint set (the fast path).

    Per parameter ``d``: ``p_d(τ) = Σ_j basis[d, j, τ] c_j`` with inputs
    ``c = [1, start_d, goal_d, α̂_d1 .. α̂_dk]`` (``α̂`` the kernel-predicted coefficients minus
    their mean, absent without a prior).
    """

    basis: np.ndarray  # (D, J, f)
    prior: KernelRidge | None
    bad: list[str]

    def __call__(self, s: np.ndarray, g: np.ndarray, condition_on: str) -> np.ndarray:
        """Motions ``(D, B, f)`` for flat ``(B, D)`` starts and goals."""
        d, j, _ = self.basis.shape
        coef = np.empty((d, s.shape[0], j))
        coef[:, :, 0] = 1.0
        coef[:, :, 1] = s.T
        coef[:, :, 2] = g.T
        if self.prior is not None:
            x = _features(s, g, condition_on)
            w = self.prior.weights(x)  # (B, N)
            coef[:, :, 3:] = (w @ self.prior.dual).reshape(s.shape[0], d, j - 3).transpose(1, 0, 2)
        return np.matmul(coef, self.basis)


@dataclass(frozen=True, eq=False)
class EigenMotion:
    """A fitted eigenmotion model of ``D`` scalar parameters (``P`` points x 3, or generic).

    Build it with :meth:`fit` (from a :class:`TrialSet`) or :meth:`fit_parameters` (from an
    ``(N, f, D)`` array); load a saved one with :meth:`load`.

    Attributes:
        options: the :class:`EigenMotionOptions` it was fitted with.
        parameter_names: the ``D`` scalar parameter names.
        point_names: the ``P`` point names (``D = 3P``), or ``None`` for generic parameters.
        values: ``(N, f, D)`` training trajectories.
        durations: ``(N,)`` training durations, s.
        labels: training trial labels.
        pca: per-parameter PCA of the representation's data (trajectories or residuals).
        prior: the kernel regression of the PC scores on the boundary values, or ``None``.
        duration_model: duration from movement distance, used when no duration is given.
        dataset: name of the training data set.
        coupled: the coupled residual GP (``conditioning="coupled"``), else ``None``.
    """

    options: EigenMotionOptions
    parameter_names: tuple[str, ...]
    point_names: tuple[str, ...] | None
    values: np.ndarray
    durations: np.ndarray
    labels: tuple[str, ...]
    pca: ParameterPCA
    prior: KernelRidge | None
    duration_model: DurationModel
    dataset: str = ""
    coupled: CoupledResidualModel | None = None
    _cache: dict[Any, Any] = field(default_factory=dict, repr=False, compare=False)

    # ----------------------------------------------------------------------------- fitting
    @staticmethod
    def fit(
        trials: TrialSet,
        points: Sequence[str] | None = None,
        options: EigenMotionOptions | None = None,
        **overrides: Any,
    ) -> EigenMotion:
        """Fit on the points ``points`` (default: all) of ``trials``.

        Args:
            trials: N demonstrations, ``(N, f, P, 3)`` m.
            points: point names to model (e.g. hands and shoulders; elbows come from the EEA).
            options: fitting / generation options; keyword ``overrides`` replace single fields,
                e.g. ``EigenMotion.fit(trials, npc=4, representation="absolute")``.
        Raises:
            InputError: unknown points, too few trials for ``npc`` or ``neighbours``.
        """
        if not isinstance(trials, TrialSet):
            raise InputError(f"trials must be a TrialSet, got {type(trials).__name__}")
        if points is not None and not list(points):
            raise InputError("points is empty: name at least one point to model")
        sel = trials if points is None else trials.select(list(points))
        n, f, p, _ = sel.positions.shape
        return EigenMotion._fit_values(
            sel.positions.reshape(n, f, 3 * p),
            sel.durations,
            point_parameter_names(sel.point_names),
            sel.point_names,
            sel.labels,
            sel.dataset,
            _options(options, overrides),
        )

    @staticmethod
    def fit_parameters(
        values: np.ndarray,
        durations: np.ndarray,
        parameter_names: Sequence[str] | None = None,
        options: EigenMotionOptions | None = None,
        dataset: str = "",
        **overrides: Any,
    ) -> EigenMotion:
        """Fit on generic scalar parameter trajectories.

        Args:
            values: ``(N, f, D)`` trajectories on normalised time (any units).
            durations: ``(N,)`` durations, s.
            parameter_names: the ``D`` names (default ``"p0".."p{D-1}"``).
            options, overrides: as in :meth:`fit`.
        """
        values = validate.array(values, "values", (None, None, None))
        n, _, d = values.shape
        if d == 0:
            raise InputError("values has no parameters (D = 0)")
        names = (
            tuple(parameter_names)
            if parameter_names is not None
            else tuple(f"p{i}" for i in range(d))
        )
        if len(names) != d:
            raise InputError(f"{len(names)} parameter names for {d} parameters")
        durations = validate.array(durations, "durations", (n,))
        for k, t in enumerate(durations):
            validate.duration(t, f"durations[{k}]")
        labels = tuple(str(i) for i in range(n))
        return EigenMotion._fit_values(
            values, durations, names, None, labels, dataset, _options(options, overrides)
        )

    @staticmethod
    def _fit_values(
        values: np.ndarray,
        durations: np.ndarray,
        parameter_names: tuple[str, ...],
        point_names: tuple[str, ...] | None,
        labels: tuple[str, ...],
        dataset: str,
        options: EigenMotionOptions,
    ) -> EigenMotion:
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
        data = values
        if options.representation == "residual":
            data = values - boundary_blend(values[:, 0], values[:, -1], f)
        pca = fit_pca(data, options.npc)
        prior = None
        if options.conditioning == "kernel":
            inputs = _features(values[:, 0], values[:, -1], options.condition_on)
            prior = fit_kernel_ridge(inputs, pca.scores.reshape(n, -1))
        coupled = None
        if options.conditioning == "coupled" and options.neighbours is None:
            coupled = CoupledResidualModel.fit(values, 3 if point_names is not None else 1)
        durations_model = fit_duration_model(
            movement_distance(values[:, 0], values[:, -1]), durations
        )
        return EigenMotion(
            options=options,
            parameter_names=parameter_names,
            point_names=point_names,
            values=values,
            durations=np.asarray(durations, dtype=float),
            labels=labels,
            pca=pca,
            prior=prior,
            duration_model=durations_model,
            dataset=dataset,
            coupled=coupled,
        )

    # ----------------------------------------------------------------------------- properties
    @property
    def n_frames(self) -> int:
        return self.values.shape[1]

    @property
    def n_parameters(self) -> int:
        return self.values.shape[2]

    @property
    def n_trials(self) -> int:
        return self.values.shape[0]

    @property
    def explained_variance(self) -> np.ndarray:
        """``(D,)`` fraction of the variance of each parameter's data explained by ``npc`` PCs.

        Of the trajectories (``"absolute"``) or of the residuals (``"residual"``); for the
        paper's Table I on trajectories use :func:`explained_variance_table`.
        """
        return self.pca.explained

    def mean_trajectory(self) -> np.ndarray:
        """Mean of the training trajectories, ``(f, D)``."""
        return self.values.mean(axis=0)

    # ----------------------------------------------------------------------------- generation
    def generate(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        duration: float | None = None,
        *,
        weighting: str | None = None,
        constraints: ConstraintSpec | None = None,
        via_points: np.ndarray | None = None,
    ) -> Trajectory:
        """One motion of the modelled points from ``start`` to ``goal``.

        Args:
            start: ``(P, 3)`` start positions, m.
            goal: ``(P, 3)`` goal positions, m.
            duration: motion duration, s; default: the learned duration model.
            weighting: override the model's ``"uniform"`` / ``"eigenvalue"`` weighting.
            constraints: constraints besides start and goal (zero end velocities, via times);
                default none (:meth:`ConstraintSpec.make` builds one).
            via_points: ``(len(constraints.via_times), P, 3)`` via positions, m.
        Returns:
            A :class:`Trajectory` ``(f, P, 3)`` meeting ``start`` and ``goal`` exactly.
        """
        names = self._require_points()
        p = len(names)
        s = _as_points(start, p, "start").reshape(1, -1)
        g = _as_points(goal, p, "goal").reshape(1, -1)
        spec = constraints or ConstraintSpec()
        if via_points is None and not spec.via_times and self.options.neighbours is None:
            positions = self._single(s, g, weighting, spec)
        else:
            via = None
            if via_points is not None:
                via = _as_via(via_points, spec.via_times, p, batch=None).reshape(1, -1, 3 * p)
            positions = self._generate_flat(s, g, weighting, spec, via)[0]
        if duration is None:
            duration = float(self.duration_model(movement_distance(s[0], g[0])))
        duration = validate.motion_duration(duration)
        return Trajectory(positions.reshape(self.n_frames, p, 3), names, duration, "EM")

    def generate_batch(
        self,
        starts: np.ndarray,
        goals: np.ndarray,
        *,
        weighting: str | None = None,
        constraints: ConstraintSpec | None = None,
        via_points: np.ndarray | None = None,
    ) -> np.ndarray:
        """Many motions in one vectorised call.

        Args:
            starts: ``(B, P, 3)`` start positions, m (``(B, D)`` for a generic parameter model).
            goals: goal positions of the same shape.
            via_points: ``(B, len(constraints.via_times), P, 3)`` (or ``(B, n, D)``) via values.
            weighting, constraints: as in :meth:`generate`.
        Returns:
            ``(B, f, P, 3)`` positions, m (``(B, f, D)`` for a generic model). Durations:
            :meth:`predict_duration`.
        """
        s, g, shape = self._flat_batch(starts, goals)
        spec = constraints or ConstraintSpec()
        via = None
        if via_points is not None:
            via = validate.array(via_points, "via_points")
            n_via = len(spec.via_times)
            if via.shape[:2] != (s.shape[0], n_via) or via[0, 0].size != self.n_parameters:
                raise InputError(
                    f"via_points must be (B={s.shape[0]}, {n_via}, ...) with "
                    f"{self.n_parameters} values each, got {via.shape}"
                )
            via = via.reshape(s.shape[0], n_via, self.n_parameters)
        out = self._generate_flat(s, g, weighting, spec, via)
        return out.reshape((s.shape[0], self.n_frames, *shape))

    def generate_parameters(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        *,
        weighting: str | None = None,
        constraints: ConstraintSpec | None = None,
        via_points: np.ndarray | None = None,
    ) -> np.ndarray:
        """One motion of the scalar parameters: ``(D,)`` start and goal -> ``(f, D)``.

        ``weighting`` and ``constraints`` as in :meth:`generate`; ``via_points``
        ``(len(constraints.via_times), D)``.
        """
        s = validate.array(start, "start").reshape(1, -1)
        g = validate.array(goal, "goal").reshape(1, -1)
        if s.shape[1] != self.n_parameters or g.shape[1] != self.n_parameters:
            raise InputError(
                f"start and goal need {self.n_parameters} values, got {np.shape(start)}, "
                f"{np.shape(goal)}"
            )
        if not (np.isfinite(s).all() and np.isfinite(g).all()):
            raise InputError("start and goal must be finite")
        spec = constraints or ConstraintSpec()
        if via_points is None and not spec.via_times and self.options.neighbours is None:
            return self._single(s, g, weighting, spec)
        via = None
        if via_points is not None:
            via = validate.array(via_points, "via_points").reshape(1, -1, self.n_parameters)
        return self._generate_flat(s, g, weighting, spec, via)[0]

    def predict_duration(self, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Duration(s) in s from the learned model; ``start``/``goal`` ``(..., P, 3)`` or ``(..., D)``."""
        s = validate.array(start, "start")
        g = validate.array(goal, "goal")
        if s.shape != g.shape:
            raise InputError(f"start {s.shape} and goal {g.shape} must have the same shape")
        if self.point_names is not None and s.ndim >= 2 and s.shape[-1] == 3:
            s = s.reshape(*s.shape[:-2], -1)
            g = g.reshape(*g.shape[:-2], -1)
        return self.duration_model(movement_distance(s, g))

    def predictive_std(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """Predictive standard deviation of the unconstrained motion, per frame and coordinate.

        Args:
            starts, goals: ``(B, P, 3)`` m (``(B, D)`` for a generic parameter model).
        Returns:
            ``(B, f, P, 3)`` (or ``(B, f, D)``), zero at both ends. The calibrated band of level
            ``p`` holds the points whose standardised error norm ``|(x - mean) / std|`` is at
            most :meth:`band_radius` ``(p)``.
        Raises:
            InputError: the model has no band (``conditioning`` other than ``"coupled"``).
        """
        s, g, shape = self._flat_batch(starts, goals)
        if self.options.neighbours is not None:
            idx = self._neighbour_indices(g)
            out = np.empty((s.shape[0], self.n_frames, self.n_parameters))
            for b in range(s.shape[0]):
                model = self._neighbour_model(tuple(int(i) for i in idx[b]))
                out[b] = model._coupled_model().std(s[b : b + 1], g[b : b + 1])[0]
        else:
            out = self._coupled_model().std(s, g)
        return out.reshape((s.shape[0], self.n_frames, *shape))

    def band_radius(self, level: float) -> float:
        """Calibrated radius of the band of ``level`` (e.g. 0.5, 0.95), see :meth:`predictive_std`."""
        if self.options.neighbours is not None:
            raise InputError("band_radius: the radius of a neighbours model depends on the goal")
        return self._coupled_model().radius(level)

    # ----------------------------------------------------------------------------- internals
    def _coupled_model(self) -> CoupledResidualModel:
        if self.coupled is None:
            raise InputError(
                f"this model (conditioning={self.options.conditioning!r}) has no predictive "
                "band; fit it with conditioning='coupled'"
            )
        return self.coupled

    def _generate_coupled(
        self,
        s: np.ndarray,
        g: np.ndarray,
        weighting: str,
        spec: ConstraintSpec,
        via: np.ndarray | None,
    ) -> np.ndarray:
        """The coupled GP's mean ``(B, f, D)``, corrected for any constraints beyond the ends."""
        out = self._coupled_model().mean(s, g)
        if spec.n_rows > 2:
            solver, bad = self._solver(weighting, spec)
            if bad:
                self._warn(bad)
            out = self._correct(out, s, g, solver, spec, via)
        out[:, 0] = s
        out[:, -1] = g
        return out

    def _require_points(self) -> tuple[str, ...]:
        if self.point_names is None:
            raise InputError(
                "this model has generic parameters, not points: use generate_parameters()"
            )
        return self.point_names

    def _flat_batch(
        self, starts: Any, goals: Any
    ) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
        s = validate.array(starts, "starts")
        g = validate.array(goals, "goals")
        if s.shape != g.shape:
            raise InputError(f"starts {s.shape} and goals {g.shape} must have the same shape")
        if s.ndim == 0 or s.shape[0] == 0:
            raise InputError("starts and goals are empty: give at least one (B >= 1)")
        if self.point_names is not None:
            shape: tuple[int, ...] = (len(self.point_names), 3)
        else:
            shape = (self.n_parameters,)
        if s.ndim != 1 + len(shape) or s.shape[1:] != shape:
            raise InputError(
                f"starts and goals must be (B, {', '.join(map(str, shape))}) for points "
                f"{self.point_names or self.parameter_names}, got {s.shape}"
            )
        if self.point_names is not None:
            validate.positions(s, "starts")
            validate.positions(g, "goals")
        b = s.shape[0]
        return s.reshape(b, -1), g.reshape(b, -1), shape

    def _solver(self, weighting: str, spec: ConstraintSpec) -> tuple[ConstraintSolver, list[str]]:
        key = ("solver", weighting, spec)
        hit = self._cache.get(key)
        if hit is None:
            rows = constraint_rows(self.n_frames, spec)
            active = np.ones(rows.shape[0], dtype=bool)
            if self.options.representation == "residual":
                active[:2] = False  # the blend meets start and goal by construction
            solver = build_solver(
                self.pca.components,
                self.pca.eigenvalues,
                rows,
                active,
                weighting,
                self.options.max_condition,
            )
            bad = [self.parameter_names[i] for i in np.flatnonzero(solver.truncated)]
            hit = (solver, bad)
            self._cache[key] = hit
        return hit

    def _coefficients(self, s: np.ndarray, g: np.ndarray) -> np.ndarray | None:
        """Prior PC coefficients ``(B, D, k)`` predicted from the boundary values, or ``None``."""
        if self.prior is None:
            return None
        coeffs = self.prior.predict(_features(s, g, self.options.condition_on))
        return coeffs.reshape(s.shape[0], self.n_parameters, self.pca.npc)

    def _constrained(
        self,
        s: np.ndarray,
        g: np.ndarray,
        coeffs: np.ndarray | None,
        solver: ConstraintSolver,
        spec: ConstraintSpec,
        via: np.ndarray | None,
    ) -> np.ndarray:
        """The general solution ``(B, f, D)``: prior trajectory, then the constraint correction."""
        if self.options.representation == "residual":
            out = boundary_blend(s, g, self.n_frames)
            out += self.pca.mean
        else:
            out = np.repeat(self.pca.mean[None], s.shape[0], axis=0)
        if coeffs is not None:
            out += np.einsum("dfk,bdk->bfd", self.pca.components, coeffs)
        return self._correct(out, s, g, solver, spec, via)

    def _correct(
        self,
        out: np.ndarray,
        s: np.ndarray,
        g: np.ndarray,
        solver: ConstraintSolver,
        spec: ConstraintSpec,
        via: np.ndarray | None,
    ) -> np.ndarray:
        """``out`` ``(B, f, D)`` changed as little as possible (in the PCA) to meet ``spec``."""
        targets = np.zeros((s.shape[0], spec.n_rows, self.n_parameters))
        targets[:, 0] = s
        targets[:, 1] = g
        if via is not None:
            targets[:, spec.n_rows - via.shape[1] :] = via
        errors = targets - np.einsum("mf,bfd->bmd", solver.rows, out)
        out += np.einsum("mfd,bmd->bfd", solver.gain, errors)
        return out

    def _linear(self, weighting: str, spec: ConstraintSpec) -> _LinearGenerator:
        """The cached affine map (start, goal, prior coefficients) -> motion for ``spec``."""
        key = ("linear", weighting, spec)
        gen = self._cache.get(key)
        if gen is None:
            solver, bad = self._solver(weighting, spec)
            k, d = self.pca.npc, self.n_parameters
            n_in = 3 + (k if self.prior is not None else 0)
            s = np.zeros((n_in, d))
            g = np.zeros((n_in, d))
            s[1] = 1.0
            g[2] = 1.0
            coeffs = np.zeros((n_in, d, k))
            for j in range(n_in - 3):
                coeffs[3 + j, :, j] = 1.0
            resp = self._constrained(s, g, coeffs, solver, spec, None)  # (n_in, f, D)
            basis = resp - resp[0] * (np.arange(n_in) > 0)[:, None, None]
            if self.prior is not None:  # fold the prior mean into the constant term
                mean = self.prior.output_mean.reshape(d, k)
                basis[0] += np.einsum("jfd,dj->fd", basis[3:], mean)
            gen = _LinearGenerator(
                basis=np.ascontiguousarray(basis.transpose(2, 0, 1)),  # (D, J, f)
                prior=self.prior,
                bad=bad,
            )
            self._cache[key] = gen
        return gen

    def _single(
        self,
        s: np.ndarray,
        g: np.ndarray,
        weighting: str | None,
        spec: ConstraintSpec,
    ) -> np.ndarray:
        """Fast path for one motion without via points: ``(1, D)`` inputs -> ``(f, D)``."""
        if self.coupled is not None:
            w = self.options.weighting if weighting is None else weighting
            if w not in WEIGHTINGS:
                raise InputError(f"weighting must be one of {WEIGHTINGS}, got {w!r}")
            return self._generate_coupled(s, g, w, spec, None)[0]
        key = ("single", weighting, spec)
        gen = self._cache.get(key)
        if gen is None:
            w = self.options.weighting if weighting is None else weighting
            if w not in WEIGHTINGS:
                raise InputError(f"weighting must be one of {WEIGHTINGS}, got {w!r}")
            gen = self._linear(w, spec)
            self._cache[key] = gen
        if gen.bad:
            self._warn(gen.bad)
        out = gen(s, g, self.options.condition_on)[:, 0, :].T.copy()
        out[0] = s[0]
        out[-1] = g[0]
        return out

    def _warn(self, bad: list[str]) -> None:
        shown = ", ".join(bad[:6]) + (" ..." if len(bad) > 6 else "")
        warnings.warn(
            f"eigenmotion: the {len(bad)} parameter(s) {shown} cannot meet their constraints "
            f"with well-conditioned components (cond > {self.options.max_condition:g}, e.g. all "
            "demonstrations share a start, or more constraints than components); used the "
            "regularised solution plus a polynomial blend (constraints still met exactly). "
            "representation='residual' avoids the start/goal part of this.",
            ConditioningWarning,
            stacklevel=4,
        )

    def _generate_flat(
        self,
        s: np.ndarray,
        g: np.ndarray,
        weighting: str | None,
        spec: ConstraintSpec,
        via: np.ndarray | None,
    ) -> np.ndarray:
        n_via = len(spec.via_times)
        if (via is None) != (n_via == 0) or (via is not None and via.shape[1] != n_via):
            raise InputError(
                f"via_points must give {n_via} via values per motion to match via_times"
            )
        weighting = self.options.weighting if weighting is None else weighting
        if weighting not in WEIGHTINGS:
            raise InputError(f"weighting must be one of {WEIGHTINGS}, got {weighting!r}")
        if self.options.neighbours is not None:
            return self._generate_neighbours(s, g, weighting, spec, via)
        if self.coupled is not None:
            return self._generate_coupled(s, g, weighting, spec, via)
        b = s.shape[0]
        out = np.empty((b, self.n_frames, self.n_parameters))
        if via is None:
            gen = self._linear(weighting, spec)
            if gen.bad:
                self._warn(gen.bad)
            for lo in range(0, b, _CHUNK):
                hi = min(lo + _CHUNK, b)
                out[lo:hi] = gen(s[lo:hi], g[lo:hi], self.options.condition_on).transpose(1, 2, 0)
        else:
            solver, bad = self._solver(weighting, spec)
            if bad:
                self._warn(bad)
            for lo in range(0, b, _CHUNK):
                hi = min(lo + _CHUNK, b)
                sl, gl = s[lo:hi], g[lo:hi]
                out[lo:hi] = self._constrained(
                    sl, gl, self._coefficients(sl, gl), solver, spec, via[lo:hi]
                )
        out[:, 0] = s  # exact ends (the solution meets them up to rounding)
        out[:, -1] = g
        return out

    def _neighbour_indices(self, g: np.ndarray) -> np.ndarray:
        """Indices ``(B, k)`` of the ``k`` training trials whose goals are nearest ``g`` (B, D)."""
        k = int(self.options.neighbours or 0)
        goals = self.values[:, -1]
        d2 = ((g[:, None, :] - goals[None]) ** 2).sum(axis=-1)
        idx = np.argsort(d2, axis=1, kind="stable")[:, :k]
        return np.sort(idx, axis=1)

    def _neighbour_model(self, idx: tuple[int, ...]) -> EigenMotion:
        key = ("neighbours", idx)
        model = self._cache.get(key)
        if model is None:
            sub = np.asarray(idx)
            model = EigenMotion._fit_values(
                self.values[sub],
                self.durations[sub],
                self.parameter_names,
                self.point_names,
                tuple(self.labels[i] for i in sub),
                self.dataset,
                replace(self.options, neighbours=None),
            )
            if sum(1 for k in self._cache if k[0] == "neighbours") >= _NEIGHBOUR_CACHE:
                for k in [k for k in self._cache if k[0] == "neighbours"]:
                    del self._cache[k]
            self._cache[key] = model
        return model

    def _generate_neighbours(
        self,
        s: np.ndarray,
        g: np.ndarray,
        weighting: str,
        spec: ConstraintSpec,
        via: np.ndarray | None,
    ) -> np.ndarray:
        idx = self._neighbour_indices(g)
        out = np.empty((s.shape[0], self.n_frames, self.n_parameters))
        groups, inverse = np.unique(idx, axis=0, return_inverse=True)
        for j, row in enumerate(groups):
            rows = np.flatnonzero(inverse.reshape(-1) == j)
            model = self._neighbour_model(tuple(int(i) for i in row))
            out[rows] = model._generate_flat(
                s[rows], g[rows], weighting, spec, None if via is None else via[rows]
            )
        return out

    # ----------------------------------------------------------------------------- save / load
    def save(self, path: str | Path) -> Path:
        """Write the model to ``path`` (``.npz``, no pickle, JSON header). Returns the path."""
        path = Path(path)
        header = {
            "format": "eigenmotion.EigenMotion",
            "version": FORMAT_VERSION,
            "options": asdict(self.options),
            "parameter_names": list(self.parameter_names),
            "point_names": None if self.point_names is None else list(self.point_names),
            "labels": list(self.labels),
            "dataset": self.dataset,
            "duration_model": asdict(self.duration_model),
            "prior": None
            if self.prior is None
            else {
                "length_scale": self.prior.length_scale,
                "ridge": self.prior.ridge,
                "loo_error": self.prior.loo_error,
            },
            "coupled": None if self.coupled is None else self.coupled.header(),
        }
        arrays = {
            "header": np.array(json.dumps(header)),
            "values": self.values,
            "durations": self.durations,
            "pca_mean": self.pca.mean,
            "pca_components": self.pca.components,
            "pca_eigenvalues": self.pca.eigenvalues,
            "pca_scores": self.pca.scores,
            "pca_explained": self.pca.explained,
        }
        if self.prior is not None:
            arrays.update(
                prior_inputs=self.prior.inputs,
                prior_dual=self.prior.dual,
                prior_output_mean=self.prior.output_mean,
            )
        if self.coupled is not None:
            arrays.update(self.coupled.arrays("coupled_"))
        with path.open("wb") as fh:
            np.savez(fh, **arrays)
        return path

    @staticmethod
    def load(path: str | Path) -> EigenMotion:
        """Read a model written by :meth:`save`.

        Raises:
            DataFormatError: missing file, not an eigenmotion model, an unknown version, or
                arrays that do not match the header (see :mod:`eigenmotion.generate.model_file`).
        """
        path = Path(path)
        header, raw = read_npz(path, "eigenmotion.EigenMotion", FORMAT_VERSION)
        data = check_eigenmotion(path, header, raw)
        try:
            prior = None
            if header["prior"] is not None:
                prior = KernelRidge(
                    inputs=data["prior_inputs"],
                    dual=data["prior_dual"],
                    output_mean=data["prior_output_mean"],
                    **header["prior"],
                )
            pca = ParameterPCA(
                mean=data["pca_mean"],
                components=data["pca_components"],
                eigenvalues=data["pca_eigenvalues"],
                scores=data["pca_scores"],
                explained=data["pca_explained"],
            )
            points = header["point_names"]
            coupled = None
            if header.get("coupled") is not None:
                coupled = CoupledResidualModel.from_saved(header["coupled"], data, "coupled_")
            model = EigenMotion(
                options=EigenMotionOptions(**header["options"]),
                parameter_names=tuple(header["parameter_names"]),
                point_names=None if points is None else tuple(points),
                values=data["values"],
                durations=data["durations"],
                labels=tuple(header["labels"]),
                pca=pca,
                prior=prior,
                duration_model=DurationModel(**header["duration_model"]),
                dataset=header["dataset"],
                coupled=coupled,
            )
        except (KeyError, TypeError, ValueError, InputError) as exc:
            raise DataFormatError(path, f"inconsistent eigenmotion model ({exc})") from None
        model._check_saved(path)
        return model

    def _check_saved(self, path: Path) -> None:
        """The stored PCA and regression inputs must be those of the stored training values."""
        v, opt = self.values, self.options
        data = (
            v - boundary_blend(v[:, 0], v[:, -1], v.shape[1])
            if opt.representation == "residual"
            else v
        )
        fresh = fit_pca(data, opt.npc)
        scale = max(1.0, float(np.abs(data).max()))
        same = np.allclose(fresh.mean, self.pca.mean, rtol=1e-6, atol=1e-9 * scale) and np.allclose(
            fresh.eigenvalues, self.pca.eigenvalues, rtol=1e-5, atol=1e-12 * scale**2
        )
        if self.prior is not None:
            inputs = _features(v[:, 0], v[:, -1], opt.condition_on)
            same = same and np.allclose(inputs, self.prior.inputs, rtol=1e-9, atol=1e-12 * scale)
        if self.coupled is not None:
            flat = v.reshape(v.shape[0], v.shape[1], -1)
            inputs = motion_inputs(flat[:, 0], flat[:, -1], self.coupled.gp.input_set)
            same = same and np.allclose(
                inputs, self.coupled.gp.inputs, rtol=1e-9, atol=1e-12 * scale
            )
        if not same:
            raise DataFormatError(
                path, "the stored PCA or regression does not match the stored training values"
            )


def explained_variance_table(
    trials: TrialSet, npc: int = 4, points: Sequence[str] | None = None
) -> dict[str, float]:
    """The paper's Table I: fraction of the variance of each trajectory coordinate explained by
    ``npc`` components, plus ``"mean"`` and ``"min"`` over coordinates.

    Args:
        trials: demonstrations ``(N, f, P, 3)``.
        npc: number of components.
        points: points to include (default: all).
    """
    sel = trials if points is None else trials.select(list(points))
    n, f, p, _ = sel.positions.shape
    if n - 1 < npc:
        raise InputError(
            f"{n} trials give only {n - 1} meaningful components, fewer than npc={npc}"
        )
    ev = explained_variance(sel.positions.reshape(n, f, 3 * p), npc)
    table = dict(zip(point_parameter_names(sel.point_names), map(float, ev), strict=True))
    table["mean"] = float(ev.mean())
    table["min"] = float(ev.min())
    return table


def _options(options: EigenMotionOptions | None, overrides: dict[str, Any]) -> EigenMotionOptions:
    base = options or EigenMotionOptions()
    unknown = set(overrides) - set(EigenMotionOptions.__dataclass_fields__)
    if unknown:
        raise InputError(f"unknown eigenmotion option(s) {sorted(unknown)}")
    return replace(base, **overrides) if overrides else base


def _features(starts: np.ndarray, goals: np.ndarray, condition_on: str) -> np.ndarray:
    if condition_on == "goal":
        return goals
    return np.concatenate([starts, goals], axis=-1)


def _as_points(x: Any, p: int, what: str) -> np.ndarray:
    return validate.positions(x, what, (p, 3))


def _as_via(via_points: Any, via_times: Sequence[float], p: int, batch: int | None) -> np.ndarray:
    n = len(via_times)
    a = validate.positions(via_points, "via_points")
    want = (n, p, 3) if batch is None else (batch, n, p, 3)
    if a.shape != want:
        raise InputError(f"via_points must be {want} to match via_times, got {a.shape}")
    return a
