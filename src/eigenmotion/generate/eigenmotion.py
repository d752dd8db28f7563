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
    ``p_i(τ) = b_i(τ) + r̄_i(τ) + Σ_j α_ij φ_ij(τ)``, ``b_i`` the minimum-jerk blend from the
    requested start to goal, the PCA taken on each demonstration's residual from its own blend.
    Residuals vanish at both ends: any start and goal are met exactly, with no ill-conditioning.

Coupled, calibrated generation (``conditioning="coupled"``, default; residual representation):
the residuals of all coordinates are one output of a Gaussian process with a shared kernel over
the boundary values (:mod:`eigenmotion.generate.coupled`): x, y, z of every point are predicted
jointly, each motion comes with a calibrated band (:meth:`EigenMotion.predictive_std`), and how far
the learned deviation is trusted is chosen by leave-one-out on the training trials, so far from
the training goals, or where the demonstrations do not predict each other, the motion is the
minimum-jerk prior. The per-parameter PCA of the residuals then only serves extra constraints.

Goal-conditioned coefficients (``conditioning="kernel"``): the PC coefficients of each parameter
are predicted from the requested boundary values by Gaussian-kernel ridge regression (chosen by
leave-one-out on the training trials), so the motion adapts to the goal; ``"none"``: the mean.

Goal-relevant training (``neighbours=k``): a model fitted on the ``k`` demonstrations whose
goals are nearest the requested goal (the paper's protocol uses 8). Extra constraints (zero
velocity at an end, via positions) change the coefficients as little as possible to be met.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion import validate
from eigenmotion.errors import InputError
from eigenmotion.generate.chunks import in_chunks
from eigenmotion.generate.constraints import ConstraintSolver, ConstraintSpec
from eigenmotion.generate.coupled import CoupledResidualModel
from eigenmotion.generate.duration import DurationModel, fit_duration_model, movement_distance
from eigenmotion.generate.eigenmotion_file import (
    FORMAT_VERSION,
    check_saved,
    load_eigenmotion,
    save_eigenmotion,
)
from eigenmotion.generate.eigenmotion_options import (
    AXES,
    CONDITION_INPUTS,
    CONDITIONINGS,
    REPRESENTATIONS,
    WEIGHTINGS,
    EigenMotionOptions,
    as_batch_via,
    as_parameter_boundaries,
    as_points,
    as_via,
    boundary_blend,
    boundary_features,
    check_training,
    flat_boundaries,
    point_parameter_names,
    resolve_options,
    resolve_weighting,
)
from eigenmotion.generate.linear_generator import (
    LinearGenerator,
    build_linear_generator,
    build_pca_solver,
    correct,
    prior_motion,
    warn_conditioning,
)
from eigenmotion.generate.mean_blend import BlendPlan, blend_into, fade_to_prior, fit_blend
from eigenmotion.generate.neighbours import generate_neighbours, neighbour_indices, neighbour_model
from eigenmotion.generate.pca import ParameterPCA, explained_variance_table, fit_pca
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge
from eigenmotion.types import Trajectory, TrialSet

__all__ = [
    "AXES",
    "CONDITIONINGS",
    "CONDITION_INPUTS",
    "FORMAT_VERSION",
    "REPRESENTATIONS",
    "WEIGHTINGS",
    "EigenMotion",
    "EigenMotionOptions",
    "boundary_blend",
    "explained_variance_table",
    "point_parameter_names",
]

_NO_CONSTRAINTS = ConstraintSpec()  # start and goal only (frozen, shared)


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
            resolve_options(options, overrides),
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
            values, durations, names, None, labels, dataset, resolve_options(options, overrides)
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
        check_training(values, options)
        data = values
        if options.representation == "residual":
            data = values - boundary_blend(values[:, 0], values[:, -1], f)
        pca = fit_pca(data, options.npc)
        prior = None
        if options.conditioning == "kernel":
            inputs = boundary_features(values[:, 0], values[:, -1], options.condition_on)
            prior = fit_kernel_ridge(inputs, pca.scores.reshape(n, -1))
        coupled = None
        if options.conditioning == "coupled" and options.neighbours is None:
            group = 3 if point_names is not None else 1
            o = options
            coupled = CoupledResidualModel.fit(values, group, o.gp_selection, o.gp_shrinkage)
            inputs = boundary_features(values[:, 0], values[:, -1], options.condition_on)
            coupled, prior = fit_blend(coupled, values, data, pca, inputs, group, options)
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
        s = as_points(start, p, "start").reshape(1, -1)
        g = as_points(goal, p, "goal").reshape(1, -1)
        spec = constraints or _NO_CONSTRAINTS
        if via_points is None and not spec.via_times and self.options.neighbours is None:
            positions = self._single(s, g, weighting, spec)
        else:
            via = None
            if via_points is not None:
                via = as_via(via_points, spec.via_times, p, batch=None).reshape(1, -1, 3 * p)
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
        s, g, shape = flat_boundaries(starts, goals, self.point_names, self.parameter_names)
        spec = constraints or _NO_CONSTRAINTS
        via = None
        if via_points is not None:
            via = as_batch_via(via_points, s.shape[0], len(spec.via_times), self.n_parameters)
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
        s, g = as_parameter_boundaries(start, goal, self.n_parameters)
        spec = constraints or _NO_CONSTRAINTS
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
        s, g, shape = flat_boundaries(starts, goals, self.point_names, self.parameter_names)
        if self.options.neighbours is not None:
            idx = neighbour_indices(self.values[:, -1], g, int(self.options.neighbours))
            out = np.empty((s.shape[0], self.n_frames, self.n_parameters))
            for b in range(s.shape[0]):
                model = neighbour_model(self, tuple(int(i) for i in idx[b]))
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
        """The coupled model's motions ``(B, f, D)`` (:meth:`_coupled_mean`, a large batch in
        chunks: :mod:`~eigenmotion.generate.chunks`), corrected for any constraints beyond the
        ends."""
        out = in_chunks(lambda st, go: self._coupled_mean(st, go, weighting), (s, g))
        if spec.n_rows > 2:
            solver, bad = self._solver(weighting, spec)
            if bad:
                warn_conditioning(bad, self.options.max_condition)
            out = correct(out, s, g, solver, spec, via)
        out[:, 0] = s
        out[:, -1] = g
        return out

    def _coupled_mean(self, s: np.ndarray, g: np.ndarray, weighting: str) -> np.ndarray:
        """The coupled GP's mean ``(b, f, D)`` blended with the other means of
        :mod:`~eigenmotion.generate.mean_blend` and faded to minimum jerk beyond the
        demonstrations' reach."""
        coupled = self._coupled_model()
        out = coupled.mean(s, g)
        plan = self._blend_plan(weighting)
        if coupled.kernel_weights or coupled.linear_weights:
            return blend_into(out, s, g, coupled, plan, self.options.condition_on)  # and fades
        return fade_to_prior(out, s, g, plan, self.options.condition_on)

    def _blend_plan(self, weighting: str) -> BlendPlan:
        """The cached :class:`~eigenmotion.generate.mean_blend.BlendPlan` of ``weighting``."""
        plan = self._cache.get(("blend", weighting))
        if plan is None:
            kernel = self._linear(weighting, _NO_CONSTRAINTS) if self.prior is not None else None
            v = self.values
            inputs = boundary_features(v[:, 0], v[:, -1], self.options.condition_on)
            plan = BlendPlan.make(self._coupled_model(), kernel, inputs)
            self._cache[("blend", weighting)] = plan
        return plan

    def _require_points(self) -> tuple[str, ...]:
        if self.point_names is None:
            raise InputError(
                "this model has generic parameters, not points: use generate_parameters()"
            )
        return self.point_names

    def _solver(self, weighting: str, spec: ConstraintSpec) -> tuple[ConstraintSolver, list[str]]:
        key = ("solver", weighting, spec)
        hit = self._cache.get(key)
        if hit is None:
            hit = build_pca_solver(self.pca, self.options, weighting, spec, self.parameter_names)
            self._cache[key] = hit
        return hit

    def _coefficients(self, s: np.ndarray, g: np.ndarray) -> np.ndarray | None:
        """Prior PC coefficients ``(B, D, k)`` predicted from the boundary values, or ``None``."""
        if self.prior is None:
            return None
        coeffs = self.prior.predict(boundary_features(s, g, self.options.condition_on))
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
        out = prior_motion(self.pca, self.options.representation, s, g, coeffs)
        return correct(out, s, g, solver, spec, via)

    def _linear(self, weighting: str, spec: ConstraintSpec) -> LinearGenerator:
        """The cached affine map (start, goal, prior coefficients) -> motion for ``spec``."""
        key = ("linear", weighting, spec)
        gen = self._cache.get(key)
        if gen is None:
            solver, bad = self._solver(weighting, spec)
            gen = build_linear_generator(
                self.pca, self.prior, self.options.representation, solver, spec, bad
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
            w = resolve_weighting(weighting, self.options.weighting)
            return self._generate_coupled(s, g, w, spec, None)[0]
        key = ("single", weighting, spec)
        gen = self._cache.get(key)
        if gen is None:
            w = resolve_weighting(weighting, self.options.weighting)
            gen = self._linear(w, spec)
            self._cache[key] = gen
        if gen.bad:
            warn_conditioning(gen.bad, self.options.max_condition)
        out = gen(s, g, self.options.condition_on)[:, 0, :].T.copy()
        out[0] = s[0]
        out[-1] = g[0]
        return out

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
        weighting = resolve_weighting(weighting, self.options.weighting)
        if self.options.neighbours is not None:
            return generate_neighbours(self, s, g, weighting, spec, via)
        if self.coupled is not None:
            return self._generate_coupled(s, g, weighting, spec, via)
        if via is None:
            gen = self._linear(weighting, spec)
            if gen.bad:
                warn_conditioning(gen.bad, self.options.max_condition)
            on = self.options.condition_on
            out = in_chunks(
                lambda st, go: np.ascontiguousarray(gen(st, go, on).transpose(1, 2, 0)), (s, g)
            )
        else:
            solver, bad = self._solver(weighting, spec)
            if bad:
                warn_conditioning(bad, self.options.max_condition)
            out = in_chunks(
                lambda st, go, v: self._constrained(
                    st, go, self._coefficients(st, go), solver, spec, v
                ),
                (s, g, via),
            )
        out[:, 0] = s  # exact ends (the solution meets them up to rounding)
        out[:, -1] = g
        return out

    # ----------------------------------------------------------------------------- save / load
    def save(self, path: str | Path) -> Path:
        """Write the model to ``path`` (``.npz``, no pickle, JSON header). Returns the path."""
        return save_eigenmotion(self, path)

    @staticmethod
    def load(path: str | Path) -> EigenMotion:
        """Read a model written by :meth:`save`.

        Raises:
            DataFormatError: missing file, not an eigenmotion model, an unknown version, or
                arrays that do not match the header (see :mod:`eigenmotion.generate.model_file`).
        """
        return load_eigenmotion(EigenMotion, path)

    def _check_saved(self, path: Path) -> None:
        """The stored PCA and regression inputs must be those of the stored training values."""
        check_saved(self, path)
