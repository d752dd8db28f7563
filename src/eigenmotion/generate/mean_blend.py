"""Which mean to generate: the coupled GP's, the per-coordinate kernel regression's, or a blend,
chosen by leave-one-out on the training trials (docs/method.md §4).

The two conditionings of an eigenmotion model predict the residual from the minimum-jerk blend
differently: the coupled GP (:mod:`eigenmotion.generate.coupled`) jointly over every coordinate,
shrunk towards minimum jerk; the kernel regression (``conditioning="kernel"``) through each
coordinate's principal components. Which one predicts a person's motions better depends on the
demonstrations, so the generated mean is

    ``m_d(x) = (1 - γ_d t(x)) m_GP,d(x) + γ_d t(x) m_kernel,d(x)``

for each parameter ``d`` (a coordinate of a point), with ``γ_d`` chosen from :data:`BLEND_WEIGHTS`
by the leave-one-out errors of both models on the training trials (the error of a blend is the
same blend of the errors), and
``t(x) = exp(-d(x)²/2h²)`` the trust in the regression, ``d`` the distance of the boundary values
from the nearest demonstration's and ``h`` the demonstrations' spacing, at least a fifth of their
movement (:func:`reach_scale`; 1 on a training input, 0 far from all of them): far from the
demonstrations the kernel regression only returns the mean residual, so its weight goes to zero
there and the motion is the GP's, i.e. minimum jerk.
By default (``blend_choice="interior"``, :mod:`eigenmotion.generate.interior_blend`) the
``γ_d`` of a motion whose goal lies inside the demonstrations' goals are chosen on the training
trials inside the other trials' goals; ``"local"`` (:mod:`eigenmotion.generate.local_blend`)
chooses them from the trials near each motion.
Nothing of a held-out test is used.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.distances import others_sq_distances, sq_distances
from eigenmotion.generate.eigenmotion_options import (
    EigenMotionOptions,
    boundary_blend,
    boundary_features,
)
from eigenmotion.generate.interior_blend import InteriorChoice, fit_interior_choice
from eigenmotion.generate.linear_residual import (
    FactoredLinear,
    fit_linear_residual,
    smoothed_boundaries,
)
from eigenmotion.generate.local_blend import LocalChoice, fit_local_choice
from eigenmotion.generate.pca import ParameterPCA
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge

if TYPE_CHECKING:
    from eigenmotion.generate.coupled import CoupledResidualModel
    from eigenmotion.generate.linear_generator import LinearGenerator

#: Candidate weights ``γ`` of the kernel regression's mean (0: the coupled GP only).
BLEND_WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
#: The smallest trust scale, as a share of the demonstrations' movement
#: (:func:`movement_size`): repetitions of one movement, whose boundary values lie closer
#: together than this, are trusted as far as this share of the movement itself.
MOVEMENT_SHARE = 0.2


def spacing(inputs: np.ndarray, floor: float = 0.0) -> float:
    """The demonstrations' spacing ``h``: the largest distance of a training input ``(N, q)``
    from its nearest other one, at least ``floor`` (1 if both are 0 up to rounding: inputs the
    same in every trial have no scale)."""
    x = np.asarray(inputs, dtype=float)
    if not (np.all(np.isfinite(x)) and np.isfinite(floor)):
        raise InputError("spacing: the inputs and the floor must be finite")
    h = max(float(np.sqrt(others_sq_distances(x).min(axis=1).max())), float(floor))
    return h if h > 1e-9 * (1.0 + float(np.abs(x).max(initial=0.0))) else 1.0


def movement_size(values: np.ndarray) -> float:
    """The demonstrations' movement: the median over the trials ``(N, f, D)`` of the distance
    between the first and the last frame over every parameter."""
    v = np.asarray(values, dtype=float)
    return float(np.median(np.linalg.norm(v[:, -1] - v[:, 0], axis=-1)))


def reach_scale(inputs: np.ndarray, values: np.ndarray) -> float:
    """``h`` of the trust and of the fade to the prior: the :func:`spacing` of the training
    inputs ``(N, q)``, at least :data:`MOVEMENT_SHARE` of the :func:`movement_size` of their
    trajectories ``(N, f, D)`` (so that a request a few millimetres from ten repetitions of one
    reach is still that reach, not minimum jerk)."""
    return spacing(inputs, MOVEMENT_SHARE * movement_size(values))


def spread(inputs: np.ndarray) -> float:
    """The demonstrations' spread: the root-mean-square distance of the training inputs
    ``(N, q)`` from their centroid (the trust scale of a model that extrapolates, as a linear
    regression does, over the extent of the demonstrations rather than their spacing)."""
    x = np.asarray(inputs, dtype=float)
    return float(np.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean())) or 1.0


def nearest_sq_distance(inputs: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Squared distance ``(B,)`` of queries ``(B, q)`` from the nearest training input
    ``(N, q)``."""
    return sq_distances(np.asarray(x, dtype=float), inputs).min(axis=1)


def kernel_trust(inputs: np.ndarray, x: np.ndarray, scale: float) -> np.ndarray:
    """``t(x) = exp(-d²/2h²)`` ``(B,)`` for queries ``(B, q)``, ``d`` the distance from the
    nearest training input ``(N, q)`` and ``h`` = ``scale`` (:func:`reach_scale`): 1 on a training
    input, 0 far from every one."""
    return np.exp(-0.5 * nearest_sq_distance(inputs, x) / scale**2)


def kernel_loo(
    data: np.ndarray, pca: ParameterPCA, prior: KernelRidge, scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """Leave-one-out errors ``(N, f, D)`` of the kernel-conditioned model on its training data,
    and each trial's :func:`kernel_trust` ``(N,)`` from the others.

    Args:
        data: ``(N, f, D)`` the data the PCA was fitted on (residuals from the boundary blend).
        pca: the per-parameter PCA of ``data``.
        prior: the kernel ridge regression of the PC scores ``(N, D·k)`` on the boundary values.
        scale: ``h`` of the trust (:func:`reach_scale`).
    Returns:
        ``data`` minus each trial's prediction from the others (the PCA mean without the
        trial plus the components times the regression's closed-form leave-one-out scores;
        the components are those of all trials, so the errors are slightly optimistic), and
        the trust.
    """
    n = data.shape[0]
    kernel = np.exp(sq_distances(prior.inputs) * (-0.5 / prior.length_scale**2))
    inv = np.linalg.inv(kernel + prior.ridge * np.eye(n))
    yc = pca.scores.reshape(n, -1) - prior.output_mean
    loo = prior.output_mean + yc - (inv @ yc) / np.diag(inv)[:, None]
    mean = (n * pca.mean[None] - data) / (n - 1)  # the PCA mean without each trial
    pred = mean + np.einsum("dfk,ndk->nfd", pca.components, loo.reshape(pca.scores.shape))
    d2 = others_sq_distances(prior.inputs)
    trust = np.exp(-0.5 * d2.min(axis=1) / scale**2)
    return data - pred, trust


def blend_errors(
    coupled_errors: np.ndarray,
    others: Sequence[np.ndarray],
    trust: np.ndarray,
    weights: np.ndarray,
) -> np.ndarray:
    """Errors ``(N, f, D)`` of the blended mean ``(1 - Σ_k t_k γ_kd) e_GP + Σ_k t_k γ_kd e_k``
    per trial and parameter ``d`` (``others``: the other models' errors ``e_k``; ``trust``:
    ``t`` ``(N,)`` shared by every model or ``(N, K)`` one per model; ``weights``: ``γ``
    ``(K, D)`` or ``(K,)``)."""
    w = np.asarray(weights, dtype=float).reshape(len(others), -1)
    t = np.asarray(trust, dtype=float)
    t = np.broadcast_to(t[:, None] if t.ndim == 1 else t, (t.shape[0], len(others)))
    g = t[:, :, None, None] * w[None, :, None, :]  # (N, K, 1, D)
    out = (1.0 - g.sum(axis=1)) * coupled_errors
    for k, e in enumerate(others):
        out += g[:, k] * e
    return out


def trial_error(errors: np.ndarray) -> float:
    """Mean over trials of the norm of each trial's errors ``(N, ...)`` (as the GP's LOO error)."""
    return float(np.linalg.norm(errors.reshape(errors.shape[0], -1), axis=1).mean())


def weight_grid(k: int) -> list[tuple[float, ...]]:
    """Every ``k``-tuple of :data:`BLEND_WEIGHTS` summing to at most 1, smallest sums first
    (so ties keep more of the GP)."""
    grid = [w for w in itertools.product(BLEND_WEIGHTS, repeat=k) if sum(w) <= 1.0 + 1e-12]
    return sorted(grid, key=lambda w: (sum(w), w))


def choose_blend(
    coupled_errors: np.ndarray,
    others: Sequence[np.ndarray],
    trust: np.ndarray,
    group_size: int = 1,
) -> np.ndarray:
    """Per group of ``group_size`` consecutive parameters (1: each coordinate; 3: the x, y, z of
    a point) the weights ``γ`` of :func:`weight_grid` whose blended leave-one-out errors
    (:func:`blend_errors`; ``trust`` as there) of that group have the smallest
    :func:`trial_error`; ``(K, D)``. Each group is judged on its own, as the GP's shrinkage
    is: where no other model predicts it better, it keeps the GP's (or minimum jerk's)
    motion."""
    grid = np.asarray(weight_grid(len(others)))
    out = np.zeros((len(others), coupled_errors.shape[-1]))
    for lo in range(0, out.shape[1], group_size):
        cols = slice(lo, lo + group_size)
        e_gp = coupled_errors[..., cols]
        e_o = [e[..., cols] for e in others]
        scores = [trial_error(blend_errors(e_gp, e_o, trust, w)) for w in grid]
        out[:, cols] = grid[int(np.argmin(scores))][:, None]
    return out


def fit_blend(
    coupled: CoupledResidualModel,
    values: np.ndarray,
    data: np.ndarray,
    pca: ParameterPCA,
    inputs: np.ndarray,
    group_size: int = 3,
    options: EigenMotionOptions | None = None,
) -> tuple[CoupledResidualModel, KernelRidge | None]:
    """The coupled model with its :attr:`~.coupled.CoupledResidualModel.reach_scale` and the
    kernel regression's mean (and with ``linear`` the linear regression's,
    :mod:`~eigenmotion.generate.linear_residual`) blended in where leave-one-out says it
    predicts better (``blend="none"``: nothing blended), and the kernel regression (``None`` if
    no parameter uses it).

    Args:
        coupled: the coupled GP fitted on ``values``.
        values: ``(N, f, D)`` training trajectories; ``data`` their residuals from the boundary
            blend, ``pca`` its per-parameter PCA.
        inputs: ``(N, q)`` the regressions' inputs (boundary values) of each trial.
        group_size: parameters per point (the band's calibration groups).
        options: ``blend`` (``"kernel+linear"``: also offer the linear regression),
            ``linear_trust``, ``linear_ridge``, ``linear_inputs``, ``blend_group`` and ``blend_choice`` (default:
            the defaults).
    """
    opt = options or EigenMotionOptions()
    coupled = replace(coupled, reach_scale=reach_scale(inputs, values))
    if opt.blend == "none":
        return coupled, None
    linear = opt.blend == "kernel+linear"
    choice_group = group_size if opt.blend_group == "point" else 1
    n = len(values)
    kernel = fit_kernel_ridge(inputs, pca.scores.reshape(n, -1))
    h = coupled.reach_scale
    kernel_err, trust = kernel_loo(data, pca, kernel, h)
    others = [kernel_err]
    trusts = [trust]
    h_lin = h if opt.linear_trust == "spacing" else max(spread(kernel.inputs), h)
    lin = None
    if linear:
        blocks = data.shape[-1] if opt.linear_ridge == "parameter" else 1
        fit_x = None
        if opt.linear_inputs == "smoothed":
            fit_x = smoothed_boundaries(values)[:, -inputs.shape[1] :]  # goals only: last D
        lin, lin_err = fit_linear_residual(
            inputs, data.reshape(n, -1), blocks=blocks, fit_inputs=fit_x
        )
        others.append(lin_err.reshape(data.shape))
        d2 = others_sq_distances(inputs)
        trusts.append(np.exp(-0.5 * d2.min(axis=1) / h_lin**2))
    coupled_err = coupled.loo_errors(values)
    fixed = coupled.held_fixed
    for err in (coupled_err, *others):  # rounding noise: every mean ties, the GP alone is kept
        err[..., fixed] = 0.0
    t = np.stack(trusts, axis=1)
    local: LocalChoice | InteriorChoice | None = None
    if opt.blend_choice == "local":
        local, errors = _local(coupled_err, others, t, inputs, h, choice_group)
    elif opt.blend_choice == "interior":
        goals = inputs[:, -coupled_err.shape[-1] :]
        made = fit_interior_choice(goals, *_candidates(coupled_err, others, t), choice_group)
        if made is not None:
            local, errors = made
    if isinstance(local, InteriorChoice):
        weights = (local.choices > 0).any(axis=0).astype(float)  # the parameters it may blend
    elif local is not None:
        weights = np.ones((len(others), coupled_err.shape[-1]))  # what the choice may give
    else:
        weights = choose_blend(coupled_err, others, t, choice_group)
        if not weights.any():
            return coupled, None
        errors = blend_errors(coupled_err, others, t, weights)
    lin_w = weights[1] if lin is not None else None
    blended = coupled.blended(weights[0], errors, values, group_size, h, lin, lin_w, h_lin, local)
    return blended, (kernel if weights[0].any() else None)


def _local(
    coupled_err: np.ndarray,
    others: Sequence[np.ndarray],
    trust: np.ndarray,
    inputs: np.ndarray,
    h: float,
    group: int,
) -> tuple[LocalChoice | None, np.ndarray]:
    """The local choice of :mod:`~eigenmotion.generate.local_blend` and its nested errors, or
    ``None`` when the global choice (``H = ∞``) predicts the training trials as well."""
    cand, grid = _candidates(coupled_err, others, trust)
    local, nested = fit_local_choice(inputs, cand, grid, h, group)
    if not np.isfinite(local.locality):
        return None, nested
    return local, nested


def _candidates(
    coupled_err: np.ndarray, others: Sequence[np.ndarray], trust: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The blended leave-one-out errors ``(G, N, f, D)`` under every candidate of
    :func:`weight_grid` and that grid ``(G, K)``."""
    grid = np.asarray(weight_grid(len(others)))
    return np.stack([blend_errors(coupled_err, others, trust, w) for w in grid]), grid


@dataclass(frozen=True, eq=False)
class BlendPlan:
    """What :func:`blend_into` needs of one model, precomputed (cached by the model).

    Attributes:
        kernel_cols, kernel_weights: the parameters with a kernel weight and their ``γ_d``.
        kernel: the kernel-conditioned generator restricted to ``kernel_cols`` (or ``None``).
        prior: the kernel regression (its exponents give the trust), or ``None``.
        trust_scale: ``h``; train_inputs: ``(N, q)`` the training trials' regression inputs.
        linear_trust_scale: ``h`` of the linear regression's trust.
        linear: the linear regression's residual of the parameters it is blended into, each
            scaled by its weight (with a per-motion choice, local or interior, by 1, as the
            choice weighs per motion),
            in low rank (:class:`~eigenmotion.generate.linear_residual.FactoredLinear`), or
            ``None``.
        reach: the training inputs' :func:`reach_scale`, the scale of :func:`reach_fade`.
        sides: with an interior choice (:mod:`~eigenmotion.generate.interior_blend`), the plans
            of its outside and inside weights (the blend is linear in the weights, so a motion
            between the two is the same mix of the two plans' motions), else ``None``.
    """

    kernel_cols: np.ndarray
    kernel_weights: np.ndarray
    kernel: LinearGenerator | None
    prior: KernelRidge | None
    trust_scale: float
    train_inputs: np.ndarray
    linear_trust_scale: float = 0.0
    linear: FactoredLinear | None = None
    reach: float = 1.0
    sides: tuple[BlendPlan, BlendPlan] | None = None

    @staticmethod
    def make(
        coupled: CoupledResidualModel,
        kernel: LinearGenerator | None,
        train_inputs: np.ndarray,
    ) -> BlendPlan:
        """The plan of ``coupled``'s weights with the model's kernel generator ``kernel``
        (``train_inputs`` ``(N, q)``: the training trials' inputs)."""
        if isinstance(coupled.local, InteriorChoice):
            c = coupled.local.choices
            sides = tuple(
                BlendPlan.make(
                    replace(
                        coupled,
                        kernel_weights=tuple(c[e, 0]),
                        linear_weights=tuple(c[e, -1]) if c.shape[1] > 1 else (),
                        local=None,
                    ),
                    kernel,
                    train_inputs,
                )
                for e in (0, 1)
            )
            return replace(sides[0], sides=(sides[0], sides[1]))
        wk = np.asarray(coupled.kernel_weights if kernel is not None else (), dtype=float)
        wl = np.asarray(coupled.linear_weights, dtype=float)
        ck = np.flatnonzero(wk)
        sub = None
        prior = kernel.prior if kernel is not None else None
        if ck.size and kernel is not None and prior is not None:
            n, d = prior.dual.shape[0], kernel.basis.shape[0]
            dual = prior.dual.reshape(n, d, -1)[:, ck].reshape(n, -1)
            mean = prior.output_mean.reshape(d, -1)[ck].reshape(-1)
            restricted = replace(prior, dual=dual, output_mean=mean)
            sub = replace(kernel, basis=kernel.basis[ck], prior=restricted, bad=[])
        return BlendPlan(
            ck,
            wk[ck],
            sub,
            prior,
            coupled.trust_scale,
            train_inputs,
            coupled.linear_trust_scale or coupled.trust_scale,
            _factored_linear(coupled, wl),
            coupled.reach_scale or spacing(train_inputs),
        )

    def trust(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
        """:func:`kernel_trust` ``(B,)`` of inputs ``(B, q)`` at the kernel regression's and at
        the linear regression's scale, the regression's kernel weights ``(B, N)`` (``None``
        without it) and the squared distances ``(B,)`` from the nearest training input."""
        if self.prior is None:
            d2 = nearest_sq_distance(self.train_inputs, x)
            w = None
        else:
            e = self.prior.exponents(x)  # -d²/2ℓ²: the nearest demonstration's d²
            d2 = -2.0 * self.prior.length_scale**2 * e.max(axis=1)
            w = np.exp(e, out=e)
        h_lin = self.linear_trust_scale or self.trust_scale
        t = np.exp(-0.5 * d2[:, None] / np.array([self.trust_scale**2, h_lin**2]))
        return t[:, 0], t[:, 1], w, d2


def _factored_linear(coupled: CoupledResidualModel, weights: np.ndarray) -> FactoredLinear | None:
    """``coupled``'s linear regression of the parameters with a weight in ``weights`` ``(D,)``,
    each scaled by it (with a per-motion choice, local or interior: by 1, as the choice weighs
    per motion), in low rank,
    or ``None``."""
    lin = coupled.linear
    if lin is None or not np.any(weights):
        return None
    w = (weights > 0).astype(float) if coupled.local is not None else weights
    return FactoredLinear.make(lin, w, coupled.n_frames)


def blend_into(
    out: np.ndarray,
    starts: np.ndarray,
    goals: np.ndarray,
    coupled: CoupledResidualModel,
    plan: BlendPlan,
    condition_on: str,
) -> np.ndarray:
    """Blend the other means into the GP's motions ``out`` ``(B, f, D)`` in place, fade the
    result to minimum jerk beyond the demonstrations' reach (:func:`fade_to_prior`) and return
    it. Its temporaries are the batch's size: ``EigenMotion`` passes a large batch in chunks
    (:mod:`~eigenmotion.generate.chunks`).

    Args:
        out: the coupled GP's mean motions for flat ``(B, D)`` ``starts`` and ``goals``.
        coupled: the model with the linear regression.
        plan: the weights and generators (:class:`BlendPlan`).
        condition_on: the regression inputs (``"boundary"`` or ``"goal"``).
    """
    x = boundary_features(starts, goals, condition_on)
    if plan.sides is None or not isinstance(coupled.local, InteriorChoice):  # one plan
        local = coupled.local.weights(x) if coupled.local is not None else None
        d2 = _blend(out, starts, goals, x, plan, local, condition_on)
        return fade_to_prior(out, starts, goals, plan, condition_on, d2)
    depth = coupled.local.depth(x)
    d2 = _blend_sides(out, starts, goals, x, depth, coupled.local, plan, condition_on)
    return fade_to_prior(out, starts, goals, plan, condition_on, d2)


def _blend_sides(
    out: np.ndarray,
    starts: np.ndarray,
    goals: np.ndarray,
    x: np.ndarray,
    depth: np.ndarray,
    choice: InteriorChoice,
    plan: BlendPlan,
    condition_on: str,
) -> np.ndarray:
    """:func:`_blend` with an interior choice: every motion from the outside plan,
    and those inside or on the margin mixed with the inside plan's motion at the choice's
    :meth:`~eigenmotion.generate.interior_blend.InteriorChoice.ramp` (the blend is linear in
    its weights); ``depth`` ``(b,)`` the goals' depths; returns the squared distances ``(b,)``
    from the nearest training input."""
    sides = plan.sides
    assert sides is not None
    lo, hi, margin = depth.min(), depth.max(), choice.min_depth
    deep = lo > margin and lo >= 2.0 * margin  # every motion where the ramp is 1
    if hi <= margin or deep:  # every motion on one side (a single one often is)
        return _blend(out, starts, goals, x, sides[int(deep)], None, condition_on)
    r = choice.ramp_of_depth(depth)
    rows = r > 0.0
    inner = out[rows]  # the GP's mean of the motions inside or on the margin (a copy)
    d2 = _blend(out, starts, goals, x, sides[0], None, condition_on)
    _blend(inner, starts[rows], goals[rows], x[rows], sides[1], None, condition_on)
    out[rows] += r[rows][:, None, None] * (inner - out[rows])
    return d2


def _blend(
    out: np.ndarray,
    starts: np.ndarray,
    goals: np.ndarray,
    x: np.ndarray,
    plan: BlendPlan,
    local: np.ndarray | None,
    condition_on: str,
) -> np.ndarray:
    """The blend of :func:`blend_into` with one plan (``local``: per-motion weights
    ``(B, K, D)`` or ``None``), in place; returns the squared distances ``(B,)`` of the inputs
    ``x`` from the nearest training input."""
    trust, trust_lin, w, d2 = plan.trust(x)
    ck = plan.kernel_cols
    k = None  # (computed from the GP's mean before any write below)
    if plan.kernel is not None:
        ks = plan.kernel(starts[:, ck], goals[:, ck], condition_on, w)
        kw = plan.kernel_weights if local is None else local[:, 0][:, None, ck]
        k = (trust[:, None, None] * kw) * (ks.transpose(1, 2, 0) - out[:, :, ck])
    if plan.linear is not None:
        # [s; g] (B, 2, D): a view of the inputs when they are start and goal
        if condition_on == "goal":
            pair = np.stack((starts, goals), axis=1)
        else:
            pair = x.reshape(-1, 2, starts.shape[1])
        loc = None if local is None else local[:, -1]
        _add_linear(out, pair, x, trust_lin, plan.linear, loc)
    if k is not None:
        out[:, :, ck] += k
    return d2


def reach_fade(d2: np.ndarray, reach: float) -> np.ndarray:
    """Weight ``(B,)`` of the learned deviation at squared distances ``d2`` ``(B,)`` of the
    boundary values from the nearest demonstration's: 1 within ``reach`` (``h``, the
    demonstrations' :func:`reach_scale`), 0 from ``2h`` on, ``1 - m((d - h)/h)`` between (``m`` the
    minimum-jerk profile, so the motion changes smoothly with the goal)."""
    u = np.clip(np.sqrt(np.maximum(d2, 0.0)) / reach - 1.0, 0.0, 1.0)
    return 1.0 - minimum_jerk_profile(u)


def fade_to_prior(
    out: np.ndarray,
    starts: np.ndarray,
    goals: np.ndarray,
    plan: BlendPlan,
    condition_on: str,
    d2: np.ndarray | None = None,
) -> np.ndarray:
    """Fade the learned deviation of the motions ``out`` ``(B, f, D)`` from minimum jerk out
    beyond the demonstrations' reach, in place: ``mj + w (out - mj)``, ``w`` the
    :func:`reach_fade` of the flat ``(B, D)`` ``starts`` and ``goals`` (``d2``: their squared
    distances from the nearest training input, if known). A motion more than twice the
    demonstrations' :func:`reach_scale` from every demonstration is the prior's (minimum jerk)
    whatever the GP's length scale and the other means' extrapolation; within it (where every
    held-out training trial of the leave-one-out choices is: it is at least their spacing)
    nothing changes."""
    if d2 is None:
        d2 = nearest_sq_distance(plan.train_inputs, boundary_features(starts, goals, condition_on))
    far = d2 > plan.reach**2
    if far.any():
        w = reach_fade(d2[far], plan.reach)[:, None, None]
        mj = boundary_blend(starts[far], goals[far], out.shape[1])
        out[far] = mj + w * (out[far] - mj)
    return out


def _add_linear(
    out: np.ndarray,
    pair: np.ndarray,
    x: np.ndarray,
    trust: np.ndarray,
    linear: FactoredLinear,
    local: np.ndarray | None,
) -> None:
    """Blend the linear regression's mean into the GP's motions ``out`` ``(b, f, D)`` in place.

    With ``a_d = t(x) γ_d`` (``t`` the ``trust`` ``(b,)``, times the ``local`` choice's
    ``(b, D)`` weight if any) the motion is ``out + a (s + m (g - s) + r(x) - out)`` =
    ``(1 - a) out + t γ r(x) + [1 - m, m] [a s; a g]``: ``s + m (g - s)`` the boundary blend
    of the starts and goals ``pair`` ``(b, 2, D)`` (:attr:`FactoredLinear.ends`), ``r`` the
    regression's residual for inputs ``x`` ``(b, q)``.
    """
    a = trust[:, None, None] * linear.weights  # (b, 1, D)
    lin = linear.predict(x, trust)  # t γ r, (b, f, D)
    if local is not None:
        a = a * local[:, None]
        lin *= local[:, None]
    lin += linear.ends @ (pair * a)  # (f, 2) @ (b, 2, D)
    out *= 1.0 - a
    out += lin


__all__ = [
    "BLEND_WEIGHTS",
    "MOVEMENT_SHARE",
    "BlendPlan",
    "blend_errors",
    "blend_into",
    "choose_blend",
    "fade_to_prior",
    "fit_blend",
    "kernel_loo",
    "kernel_trust",
    "movement_size",
    "nearest_sq_distance",
    "reach_fade",
    "reach_scale",
    "spacing",
    "spread",
    "trial_error",
    "weight_grid",
]
