"""Coupled, calibrated eigenmotion: one GP over every coordinate's residual (docs/method.md §4).

A motion of ``D`` scalar parameters (``P`` points x 3) on ``f`` frames is written
``p(τ) = b(τ) + r(τ)`` with ``b`` the minimum-jerk blend from the requested start to the requested
goal (:func:`~eigenmotion.generate.eigenmotion_options.boundary_blend`) and ``r`` the residual,
which vanishes at both ends. The residuals of all coordinates and frames are one output vector of a
multi-output GP with a shared kernel over the boundary values
(:func:`~eigenmotion.generate.gp.fit_shared_gp`): x, y, z of every point are predicted jointly,
the predictive band comes with the motion, and far from the training goals (or where the
demonstrations do not predict each other, as judged by leave-one-out on the training trials) the
motion is the prior, the minimum-jerk blend, with the prior's band. Start and goal are met exactly
(``r = 0`` there for every training trial, hence for every prediction).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.chunks import in_chunks
from eigenmotion.generate.eigenmotion_options import boundary_blend
from eigenmotion.generate.gp import SharedKernelGP, fit_shared_gp, recalibrated
from eigenmotion.generate.interior_blend import InteriorChoice
from eigenmotion.generate.linear_residual import LinearResidual
from eigenmotion.generate.local_blend import LocalChoice

#: Input sets of the GP, chosen by leave-one-out: start and goal values, or the goal only.
INPUT_SETS = ("boundary", "goal")
#: Output scalings, chosen by leave-one-out: the residual itself, or over the movement distance
#: ``|g - s|`` (residuals of longer movements are larger).
SCALINGS = ("none", "distance")
#: A later scaling is chosen only if it lowers the leave-one-out error by more than this share:
#: a tie (both GPs the prior, whose motion the scaling does not change) goes to the first, not
#: to the rounding (it changes the band's shape).
TIE_SHARE = 1e-9
#: What gets its own shrinkage towards the prior (:func:`~eigenmotion.generate.gp.block_shrinkage`):
#: each ``"parameter"`` (one coordinate of one point over all frames), each ``"point"`` (its x, y, z
#: over all frames) or ``"none"`` (one factor for everything).
SHRINKAGE_BLOCKS = "parameter"
LINEAR_ARRAYS = ("centre", "scale", "coef")
LOCAL_ARRAYS = ("inputs", "errors", "grid")
INTERIOR_ARRAYS = ("choices", "centre", "axes", "facets")
ARRAYS = ("inputs", "dual", "precision", "output_scale", "levels", "radii", "output_mean")


def motion_inputs(starts: np.ndarray, goals: np.ndarray, input_set: str) -> np.ndarray:
    """GP inputs ``(B, q)`` of flat ``(B, D)`` starts and goals."""
    if input_set == "goal":
        return goals
    if input_set == "boundary":
        return np.concatenate([starts, goals], axis=-1)
    raise InputError(f"input set must be one of {INPUT_SETS}, got {input_set!r}")


def _blocks(n_frames: int, d: int, group_size: int, how: str) -> list[np.ndarray] | None:
    """Output columns of each shrinkage block of ``(f·D,)`` flattened residuals."""
    cols = np.arange(n_frames * d).reshape(n_frames, d)
    if how == "parameter":
        return list(cols.T)
    if how == "point":
        per_point = cols.reshape(n_frames, d // group_size, group_size).transpose(1, 0, 2)
        return list(per_point.reshape(d // group_size, -1))
    return None


def _groups(n_frames: int, d: int, group_size: int) -> list[np.ndarray]:
    """Output columns of each point at each interior frame (the band's calibration groups)."""
    cols = np.arange(n_frames * d).reshape(n_frames, d // group_size, group_size)
    return list(cols[1:-1].reshape(-1, group_size))


@dataclass(frozen=True, eq=False)
class CoupledResidualModel:
    """The fitted coupled model of ``D`` parameters on ``f`` frames.

    Attributes:
        n_frames: ``f``.
        n_parameters: ``D``.
        gp: the shared-kernel GP of the flattened ``(f·D,)`` residuals (over the movement
            distance with ``scaling="distance"``).
        scaling: one of :data:`SCALINGS`, chosen by leave-one-out.
        min_distance: floor of the distance scale, m (1 % of the median training distance).
        kernel_weights: ``(D,)`` ``γ_d``, the weight of the kernel regression's mean in the
            generated mean of each parameter (:mod:`eigenmotion.generate.mean_blend`; the
            eigenmotion model holds that regression); empty: the GP's mean only.
        trust_scale: ``h`` of the trust ``t(x) = exp(-d²/2h²)`` in the kernel regression
            (:func:`~eigenmotion.generate.mean_blend.kernel_trust`), in the units of its inputs.
        linear: the linear regression of the residual on the boundary values
            (:mod:`~eigenmotion.generate.linear_residual`) blended in, or ``None``.
        linear_weights: ``(D,)`` its weight per parameter (empty without it).
        linear_trust_scale: ``h`` of the linear regression's trust (0: :attr:`trust_scale`).
        local: the per-motion choice of the blend weights
            (:mod:`~eigenmotion.generate.local_blend` or
            :mod:`~eigenmotion.generate.interior_blend`), or ``None``: :attr:`kernel_weights` and
            :attr:`linear_weights` everywhere (with a per-motion choice they only mark the
            parameters it may blend).
        reach_scale: the scale of the fade to minimum jerk beyond the demonstrations
            (:func:`~eigenmotion.generate.mean_blend.reach_scale`, fixed at the fit); 0: the
            training inputs' spacing (models saved before it was stored).
    """

    n_frames: int
    n_parameters: int
    gp: SharedKernelGP
    scaling: str = "none"
    min_distance: float = 0.0
    kernel_weights: tuple[float, ...] = ()
    trust_scale: float = 1.0
    linear: LinearResidual | None = None
    linear_weights: tuple[float, ...] = ()
    linear_trust_scale: float = 0.0
    local: LocalChoice | InteriorChoice | None = None
    reach_scale: float = 0.0

    def _scale(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """``(B,)`` factor of the GP output: 1, or the movement distance."""
        if self.scaling == "none":
            return np.ones(starts.shape[0])
        return np.maximum(np.linalg.norm(goals - starts, axis=-1), self.min_distance)

    @staticmethod
    def fit(
        values: np.ndarray,
        group_size: int = 3,
        selection: str = "one-se",
        block_criterion: str = "mean",
    ) -> CoupledResidualModel:
        """Fit on ``(N, f, D)`` training trajectories.

        Args:
            values: demonstrations on normalised time.
            group_size: parameters per point (3: x, y, z) for the band calibration; ``D`` must
                be a multiple of it (use 1 for generic scalars).
            selection: how the GP picks among its candidates
                (:func:`~eigenmotion.generate.gp.fit_shared_gp`); ``block_criterion``: how each
                coordinate's shrinkage is judged (:func:`~eigenmotion.generate.gp.block_shrinkage`).
        """
        values = np.asarray(values, dtype=float)
        n, f, d = values.shape
        if d % group_size:
            raise InputError(f"{d} parameters are not a whole number of {group_size}-groups")
        s, g = values[:, 0], values[:, -1]
        resid = (values - boundary_blend(s, g, f)).reshape(n, f * d)
        groups = _groups(f, d, group_size)
        blocks = _blocks(f, d, group_size, SHRINKAGE_BLOCKS)
        inputs = {k: motion_inputs(s, g, k) for k in INPUT_SETS}
        dist = np.linalg.norm(g - s, axis=-1)
        floor = 0.01 * float(np.median(dist)) + 1e-9
        best: CoupledResidualModel | None = None
        for scaling in SCALINGS:
            model = CoupledResidualModel(f, d, SharedKernelGP.empty(), scaling, floor)
            w = model._scale(s, g)
            y = resid / w[:, None]
            gp = fit_shared_gp(
                inputs, y, groups, w, blocks, selection=selection, block_criterion=block_criterion
            )
            if best is None or gp.loo_error < best.gp.loo_error * (1.0 - TIE_SHARE):
                best = CoupledResidualModel(f, d, gp, scaling, floor)
        assert best is not None
        return best

    @property
    def held_fixed(self) -> np.ndarray:
        """``(D,)`` whether the training data hold each parameter fixed: its residual's variance
        is rounding at every frame (:func:`~eigenmotion.generate.gp.fit_shared_gp` sets it to 0),
        as for a point that does not move."""
        scale = self.gp.output_scale.reshape(self.n_frames, self.n_parameters)
        return ~(scale > 0).any(axis=0)

    def loo_errors(self, values: np.ndarray) -> np.ndarray:
        """Leave-one-out errors ``(N, f, D)`` of the motions on the training trajectories
        ``values`` ``(N, f, D)`` the model was fitted on (same units).

        Raises:
            InputError: a loaded model (the errors are not saved).
        """
        if self.gp.loo_residuals is None:
            raise InputError("leave-one-out errors exist only for a freshly fitted model")
        w = self._scale(values[:, 0], values[:, -1])
        return (self.gp.loo_residuals * w[:, None]).reshape(values.shape)

    def blended(
        self,
        weights: np.ndarray,
        blend_errors: np.ndarray,
        values: np.ndarray,
        group_size: int = 3,
        trust_scale: float = 1.0,
        linear: LinearResidual | None = None,
        linear_weights: np.ndarray | None = None,
        linear_trust_scale: float = 0.0,
        local: LocalChoice | InteriorChoice | None = None,
    ) -> CoupledResidualModel:
        """The model with :attr:`kernel_weights` ``weights`` ``(D,)``, :attr:`trust_scale`,
        :attr:`linear`, :attr:`linear_weights`, :attr:`linear_trust_scale` and :attr:`local`,
        its band re-calibrated on ``blend_errors`` ``(N, f, D)``, the leave-one-out errors of
        the blended mean on the training ``values``
        (:func:`~eigenmotion.generate.mean_blend.blend_errors`)."""
        n, f, d = values.shape
        w = self._scale(values[:, 0], values[:, -1])
        flat = blend_errors.reshape(n, f * d) / w[:, None]
        gp = recalibrated(self.gp, flat, _groups(f, d, group_size))
        has_linear = linear_weights is not None and bool(np.any(linear_weights))
        return replace(
            self,
            gp=gp,
            kernel_weights=tuple(float(x) for x in weights) if np.any(weights) else (),
            trust_scale=float(trust_scale),
            linear=linear if has_linear else None,
            linear_weights=tuple(float(x) for x in linear_weights) if has_linear else (),
            linear_trust_scale=float(linear_trust_scale) if has_linear else 0.0,
            local=local,
        )

    def mean(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """Mean motions ``(B, f, D)`` for flat ``(B, D)`` starts and goals (ends exact)."""
        out = in_chunks(self._mean_chunk, (starts, goals))
        out[:, 0] = starts
        out[:, -1] = goals
        return out

    def _mean_chunk(self, s: np.ndarray, g: np.ndarray) -> np.ndarray:
        """:meth:`mean` of one chunk ``(b, D)``, before the ends are set."""
        r = self.gp.mean(motion_inputs(s, g, self.gp.input_set))
        if self.scaling != "none":
            r *= self._scale(s, g)[:, None]
        out = boundary_blend(s, g, self.n_frames)
        out += r.reshape(s.shape[0], self.n_frames, self.n_parameters)
        return out

    def std(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """Predictive standard deviation ``(B, f, D)`` (zero at both ends)."""
        x = motion_inputs(starts, goals, self.gp.input_set)
        out = self.gp.std(x) * self._scale(starts, goals)[:, None]
        out = out.reshape(-1, self.n_frames, self.n_parameters)
        out[:, 0] = 0.0
        out[:, -1] = 0.0
        return out

    def radius(self, level: float) -> float:
        """Calibrated band radius of ``level`` (standardised error norm of one point)."""
        return self.gp.radius(level)

    # ------------------------------------------------------------------ save / load
    def header(self) -> dict[str, Any]:
        """JSON-able scalars of the model (arrays: :meth:`arrays`)."""
        gp = self.gp
        local = self.local if isinstance(self.local, LocalChoice) else None
        interior = self.local if isinstance(self.local, InteriorChoice) else None
        return {
            "n_frames": self.n_frames,
            "n_parameters": self.n_parameters,
            "input_set": gp.input_set,
            "scaling": self.scaling,
            "min_distance": self.min_distance,
            "kernel_weights": list(self.kernel_weights),
            "trust_scale": self.trust_scale,
            "linear_weights": list(self.linear_weights),
            "linear_ridge": None if self.linear is None else self.linear.ridge,
            "linear_trust_scale": self.linear_trust_scale,
            "local_locality": local.locality if local else None,
            "local_group_size": local.group_size if local else None,
            "interior_min_depth": interior.min_depth if interior else None,
            "reach_scale": self.reach_scale,
            **{
                k: float(getattr(gp, k))
                for k in (
                    "length_scale",
                    "broad_length_scale",
                    "broad_weight",
                    "noise",
                    "shrinkage",
                    "loo_error",
                    "prior_error",
                    "variance_floor",
                    "variance_slope",
                    "min_variance_factor",
                )
            },
            "rank": int(gp.rank),
        }

    def arrays(self, prefix: str) -> dict[str, np.ndarray]:
        """The model's arrays, keys prefixed with ``prefix``."""
        gp = self.gp
        names = ARRAYS
        out = {f"{prefix}{k}": np.asarray(getattr(gp, k)) for k in names}
        if self.linear is not None:
            for k in LINEAR_ARRAYS:
                out[f"{prefix}linear_{k}"] = np.asarray(getattr(self.linear, k))
        if self.local is not None:
            kind = "interior" if isinstance(self.local, InteriorChoice) else "local"
            for k in INTERIOR_ARRAYS if kind == "interior" else LOCAL_ARRAYS:
                out[f"{prefix}{kind}_{k}"] = np.asarray(getattr(self.local, k))
        return out

    @staticmethod
    def from_saved(
        header: dict[str, Any], arrays: dict[str, np.ndarray], prefix: str
    ) -> CoupledResidualModel:
        """Rebuild a model from :meth:`header` and :meth:`arrays` (raises ``KeyError``)."""
        h = dict(header)
        f, d = int(h.pop("n_frames")), int(h.pop("n_parameters"))
        scaling, floor = str(h.pop("scaling")), float(h.pop("min_distance"))
        weights = tuple(float(x) for x in h.pop("kernel_weights", ()))
        trust = float(h.pop("trust_scale", 1.0))
        lin_weights = tuple(float(x) for x in h.pop("linear_weights", ()))
        ridge = h.pop("linear_ridge", None)
        lin_trust = float(h.pop("linear_trust_scale", 0.0))
        locality, local_group = h.pop("local_locality", None), h.pop("local_group_size", None)
        reach = float(h.pop("reach_scale", 0.0))
        depth = h.pop("interior_min_depth", None)
        local: LocalChoice | InteriorChoice | None = None
        if locality is not None:
            parts = {k: arrays[f"{prefix}local_{k}"] for k in LOCAL_ARRAYS}
            local = LocalChoice(**parts, group_size=int(local_group), locality=float(locality))
        elif depth is not None:
            parts = {k: arrays[f"{prefix}interior_{k}"] for k in INTERIOR_ARRAYS}
            local = InteriorChoice(**parts, min_depth=float(depth))
        linear = None
        if lin_weights:
            lin = {k: arrays[f"{prefix}linear_{k}"] for k in LINEAR_ARRAYS}
            linear = LinearResidual(**lin, ridge=float(ridge))
        names = ARRAYS
        gp = SharedKernelGP(**{k: arrays[f"{prefix}{k}"] for k in names}, **h)
        return CoupledResidualModel(
            f,
            d,
            gp,
            scaling,
            floor,
            weights,
            trust,
            linear,
            lin_weights if linear else (),
            lin_trust if linear else 0.0,
            local,
            reach,
        )

    def summary(self) -> dict[str, Any]:
        """What was chosen on the training trials (for reports)."""
        out = self.header()
        out["radius_50"] = self.radius(0.5)
        out["radius_95"] = self.radius(0.95)
        return out


__all__ = ["INPUT_SETS", "CoupledResidualModel", "motion_inputs"]
