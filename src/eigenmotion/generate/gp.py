"""Multi-output Gaussian-process regression with a shared kernel, cross-validated shrinkage and
calibrated bands (docs/method.md §4).

All outputs (every frame of every coordinate of a motion's residual) share one kernel over the
inputs (the boundary values of a motion), so they are predicted jointly: the posterior mean of a
new input is one weighted combination of the training outputs, and its variance one shared factor
times a per-output scale. The prior mean is zero (for motion residuals: the minimum-jerk blend),
so far from every training input the prediction returns to the prior and the band to the prior's
band.

Kernel (unit prior variance): ``k(x, x') = (1 - ρ) exp(-|x - x'|²/2ℓ²) + ρ exp(-|x - x'|²/2ℓ_b²)``,
a local and a broad Gaussian; observations add ``λ`` (the trial-to-trial variability). Everything
is chosen on the training data only, by closed-form leave-one-out (LOO):

* the input set (e.g. start and goal, or the goal only), ``ℓ``, ``ℓ_b``, ``ρ`` and ``λ``;
* the prior mean: zero, or the training mean ``ȳ`` (then far from the data the prediction is
  the shrunk mean ``β ȳ``, for motions the mean demonstrated deviation from minimum jerk);
* the rank: the posterior mean is kept in the first ``K`` principal directions of the training
  outputs (a PCA across all outputs, i.e. across coordinates and frames), the rest is noise;
* the simplest of the near-best: of every candidate whose per-trial LOO errors are, paired
  with the best candidate's, within one standard error of them, the one with the fewest
  effective degrees of freedom (the trace of the posterior mean's smoother matrix), the
  one-standard-error rule of Hastie, Tibshirani & Friedman (ESL §7.10); with few trials many
  candidates fit the held-out trials about equally well, and the rougher ones are the best by
  chance (``selection="best"`` keeps the smallest LOO error);
* a shrinkage factor ``β ∈ [0, 1]`` on the posterior mean (least squares of the LOO
  predictions against the held-out outputs): ``β = 0`` is the prior. The LOO error of the chosen
  model is therefore never above the prior's; the pure prior is itself a candidate, and it is
  kept unless the learned model's per-trial LOO gain over it exceeds one standard error (the
  best of many candidates is optimistic);
* the band radii: the per-output variance ``s_m² (a + b v(x))`` with the GP's variance factor
  ``v = 1 + λ - kᵀ(K + λI)⁻¹k`` (``s_m²`` the maximum-likelihood scale of output ``m``, ``a`` and
  ``b`` least squares on the LOO errors) standardises the LOO errors; the radius of a level
  is the empirical quantile of the standardised error norm of each output group (a point's x, y,
  z), with the split-conformal finite-sample correction (and a small-sample Student-t tail beyond the levels the
  training trials can support), so the bands are calibrated on held-out training trials, not
  assumed Gaussian.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.stats import f as f_dist

from eigenmotion.errors import InputError
from eigenmotion.generate.distances import sq_distances

#: Candidate local length scales, as multiples of the median pairwise input distance.
LOCAL_SCALES = (0.25, 0.5, 1.0, 2.0)
#: Candidate broad length scales (same units).
BROAD_SCALES = (2.0,)
#: Candidate weights ρ of the broad kernel.
BROAD_WEIGHTS = (0.0, 0.5, 0.9)
#: Candidate observation noise λ (the kernel has unit variance).
NOISES = (1e-3, 1e-2, 1e-1, 1.0, 10.0)
#: How :func:`fit_shared_gp` picks among its candidates: the simplest within one standard error
#: of the smallest leave-one-out error, or the smallest.
SELECTIONS = ("one-se", "best")
#: Levels whose band radii are calibrated.
LEVELS = (0.5, 0.68, 0.8, 0.9, 0.95, 0.99)
#: How :func:`block_shrinkage` judges a block's shrinkage on the training trials: by the mean
#: (default) or the median of their leave-one-out error norms.
SHRINKAGE_CRITERIA = ("mean", "median")
#: An output variance below this share of the largest is rounding (a standard deviation below
#: 1e-8 of the largest): :func:`_without_rounding`.
ROUNDING_SHARE = 1e-16


@dataclass(frozen=True, eq=False)
class SharedKernelGP:
    """A fitted multi-output GP (see the module docstring).

    Attributes:
        inputs: ``(N, q)`` training inputs.
        input_set: name of the chosen input set.
        dual: ``(N, M)`` ``β (K + λI)⁻¹ Y``: the posterior mean is ``k(x, X) @ dual``.
        precision: ``(N, N)`` ``(K + λI)⁻¹`` (for the posterior variance).
        output_scale: ``(M,)`` maximum-likelihood prior variance ``s_m²`` of each output.
        length_scale, broad_length_scale, broad_weight, noise: kernel ``ℓ``, ``ℓ_b``, ``ρ``, ``λ``
            (``broad_weight = -1`` marks the pure prior: no kernel, ``dual = 0``).
        shrinkage: ``β`` (with per-block shrinkage, the largest ``β_b``; 0 only for the prior).
        loo_error, prior_error: mean over trials of the norm of the LOO error (over all
            outputs) of the chosen model and of the prior (zero).
        levels, radii: calibrated band radius of each level (standardised error norm per group).
        variance_floor, variance_slope: the predictive variance of output ``m`` is
            ``s_m² (a + b v(x))`` with ``v`` the GP's variance factor; ``a`` and ``b`` are fitted
            on the LOO errors (the GP alone, ``a = 0, b = 1``, is over-confident between
            close demonstrations).
        rank: number of principal directions of the training outputs the mean is kept in.
        output_mean: ``(M,)`` ``β ȳ`` when the GP was fitted on centred outputs (the prior
            mean is then the shrunk training mean), else ``None`` (zero prior mean).
        min_variance_factor: the smallest variance factor of a held-out training trial: the
            band is calibrated on held-out trials only down to it, so it is never narrowed
            below it (a goal between close demonstrations gets no tighter band than they did).
        loo_residuals: ``(N, M)`` the training outputs' leave-one-out errors under the chosen
            model (for model selection on the training trials; not saved).
    """

    inputs: np.ndarray
    input_set: str
    dual: np.ndarray
    precision: np.ndarray
    output_scale: np.ndarray
    length_scale: float
    broad_length_scale: float
    broad_weight: float
    noise: float
    shrinkage: float
    loo_error: float
    prior_error: float
    levels: np.ndarray
    radii: np.ndarray
    variance_floor: float = 0.0
    variance_slope: float = 1.0
    rank: int = 0
    output_mean: np.ndarray | None = None
    min_variance_factor: float = 0.0
    loo_residuals: np.ndarray | None = None

    def __post_init__(self) -> None:
        # |X_n|² of the training inputs, for the distances of every query
        object.__setattr__(self, "_input_norms", (self.inputs * self.inputs).sum(-1))

    @staticmethod
    def empty() -> SharedKernelGP:
        """A placeholder prior model without data (used before fitting)."""
        z = np.zeros((0, 0))
        return SharedKernelGP(
            z, "", z, z, np.zeros(0), 1.0, 1.0, -1.0, 0.0, 0.0, 0.0, 0.0, np.zeros(0), np.zeros(0)
        )

    @property
    def is_prior(self) -> bool:
        """Whether the model is the prior (no learned deviation)."""
        return self.shrinkage == 0.0

    def weights(self, x: np.ndarray) -> np.ndarray:
        """Kernel weights ``k(x, X)`` ``(B, N)`` for queries ``(B, q)``."""
        return _kernel(
            sq_distances(x, self.inputs, self._input_norms),
            self.length_scale,
            self.broad_length_scale,
            self.broad_weight,
        )

    def mean(self, x: np.ndarray) -> np.ndarray:
        """Posterior mean ``(B, M)`` for queries ``(B, q)``."""
        if self.is_prior:
            return np.zeros((x.shape[0], self.dual.shape[1]))
        out = self.weights(x) @ self.dual
        if self.output_mean is not None:
            out += self.output_mean
        return out

    def variance_factor(self, x: np.ndarray) -> np.ndarray:
        """``1 + λ - kᵀ(K + λI)⁻¹k`` ``(B,)``: 1 + λ far from the data, about λ on it."""
        if self.is_prior:
            return np.full(x.shape[0], 1.0 + self.noise)
        k = self.weights(x)
        return 1.0 + self.noise - np.einsum("bn,nm,bm->b", k, self.precision, k)

    def std(self, x: np.ndarray) -> np.ndarray:
        """Predictive standard deviation ``(B, M)`` of a new observation at ``x``."""
        factor = np.maximum(self.variance_factor(x), self.min_variance_factor)
        v = self.variance_floor + self.variance_slope * factor
        return np.sqrt(v[:, None] * self.output_scale[None])

    def radius(self, level: float) -> float:
        """Calibrated band radius at ``level`` (interpolated in the calibrated levels)."""
        if not (self.levels[0] <= level <= self.levels[-1]):
            raise InputError(
                f"band level must be in [{self.levels[0]}, {self.levels[-1]}], got {level}"
            )
        return float(np.interp(level, self.levels, self.radii))


def _kernel(d2: np.ndarray, ell: float, ell_b: float, rho: float) -> np.ndarray:
    if rho < 0:
        return np.zeros_like(d2)
    k = (1.0 - rho) * np.exp(d2 * (-0.5 / ell**2))
    if rho > 0:
        k += rho * np.exp(d2 * (-0.5 / ell_b**2))
    return k


def _median_distance(d2: np.ndarray) -> float:
    n = d2.shape[0]
    off = np.sqrt(d2[np.triu_indices(n, 1)])
    pos = off[off > 0]
    return float(np.median(pos)) if pos.size else 1.0


def _loo(
    eigval: np.ndarray, eigvec: np.ndarray, uty: np.ndarray, noise: float
) -> tuple[np.ndarray, np.ndarray]:
    """LOO residuals ``(N, r)`` of the rotated outputs and ``diag((K + λI)⁻¹)`` ``(N,)``."""
    inv = 1.0 / (eigval + noise)
    dual = eigvec @ (uty * inv[:, None])
    diag = (eigvec**2) @ inv
    return dual / diag[:, None], diag


#: Shrinkage factors tried.
SHRINKAGES = np.linspace(0.0, 1.0, 21)
#: Ranks (output directions of the training outputs' PCA) the prediction may be kept in.
RANKS: tuple[int, ...] = ()  # () = full rank only (truncation measured no better on ROAG)


def _shrink(
    y: np.ndarray, resid: np.ndarray, w2: np.ndarray, ranks: Sequence[int]
) -> tuple[float, float, int, np.ndarray]:
    """Best shrinkage ``β`` of :data:`SHRINKAGES` and rank ``K`` of ``ranks`` for LOO
    predictions ``y - resid`` of rotated outputs ``y`` ``(N, r)`` (rows weighted by ``w2``), the
    prediction kept in the first ``K`` output directions; returns ``(β, error, K, per-trial
    error norms (N,))``, the error the mean per-trial error norm (robust to a few large
    trials, like the median per-test errors a motion is judged by)."""
    pred = y - resid
    a = w2 * (y * y).sum(axis=1)
    beta = SHRINKAGES[:, None]
    best = (np.inf, 0.0, ranks[0], np.zeros(len(y)))
    for k in ranks:
        b = w2 * (y[:, :k] * pred[:, :k]).sum(axis=1)
        c = w2 * (pred[:, :k] ** 2).sum(axis=1)
        norms = np.sqrt(np.maximum(a - 2 * beta * b + beta**2 * c, 0.0))  # (β, N)
        err = norms.mean(axis=1)
        i = int(np.argmin(err))
        if err[i] < best[0]:
            best = (float(err[i]), float(SHRINKAGES[i]), k, norms[i])
    return best[1], best[0], best[2], best[3]


def degrees_of_freedom(
    eigval: np.ndarray, eigvec: np.ndarray, noise: float, centred: bool
) -> float:
    """Effective degrees of freedom of one output's posterior mean: the trace of its smoother
    matrix, ``tr K(K + λI)⁻¹`` for a zero prior mean, ``1 + tr S(I - 11ᵀ/N)`` with the
    training mean (``eigval``, ``eigvec``: the kernel's ``(N,)`` eigenvalues and ``(N, N)``
    eigenvectors; ``λ`` = ``noise``)."""
    shrunk = eigval / (eigval + noise)
    if not centred:
        return float(shrunk.sum())
    ones = eigvec.sum(axis=0) ** 2 / eigval.size  # (u_jᵀ1)²/N
    return float(1.0 + shrunk.sum() - shrunk @ ones)


def simplest_within_se(errors: np.ndarray, dof: np.ndarray) -> int:
    """Index of the candidate the one-standard-error rule keeps: of the candidates whose
    per-trial errors ``errors`` ``(C, N)`` exceed the best candidate's (smallest mean) by at
    most one standard error of the paired differences on average, the one with the fewest
    degrees of freedom ``dof`` ``(C,)`` (ties: the smaller mean error). Candidates with a
    non-finite error are never kept (index 0 if every candidate has one)."""
    e = np.asarray(errors, dtype=float)
    finite = np.isfinite(e).all(axis=1)
    if not finite.any():
        return 0
    mean = np.where(finite, e.mean(axis=1), np.inf)
    diff = e - e[int(np.argmin(mean))]
    se = diff.std(axis=1, ddof=1) / np.sqrt(e.shape[1])
    near = np.flatnonzero(finite & (diff.mean(axis=1) <= se))
    return int(near[np.lexsort((mean[near], np.asarray(dof)[near]))[0]])


def fit_shared_gp(
    inputs: Mapping[str, np.ndarray],
    outputs: np.ndarray,
    groups: Sequence[Sequence[int]],
    row_weights: np.ndarray | None = None,
    blocks: Sequence[Sequence[int]] | None = None,
    selection: str = "one-se",
    block_criterion: str = "mean",
) -> SharedKernelGP:
    """Fit the GP of ``outputs`` on one of ``inputs``, every choice by leave-one-out.

    Args:
        inputs: candidate input sets, name -> ``(N, q)`` (e.g. ``{"boundary": ..., "goal": ...}``).
        outputs: ``(N, M)`` training outputs (zero prior mean).
        groups: output column indices of each group whose standardised error norm calibrates
            the bands (e.g. the x, y, z of one point at one frame); columns with zero prior
            variance (exact boundary values) are skipped.
        row_weights: ``(N,)`` factors turning each row's outputs into the units the LOO error is
            measured in (outputs normalised per trial are compared in the original units);
            default 1.
        blocks: output column indices of blocks (e.g. one coordinate over all frames) that get
            their own shrinkage ``β_b`` (:func:`block_shrinkage`) once the kernel is chosen;
            default one ``β`` for all outputs.
        selection: ``"one-se"`` (the simplest candidate within one standard error of the
            smallest LOO error, :func:`simplest_within_se`) or ``"best"`` (the smallest).
        block_criterion: how each block's ``β_b`` is judged, one of :data:`SHRINKAGE_CRITERIA`
            (:func:`block_shrinkage`).
    Returns:
        The chosen model (the prior if it does not beat the prior).
    Raises:
        InputError: fewer than 3 training outputs, mismatched shapes or an unknown selection or
            criterion.
    """
    if selection not in SELECTIONS:
        raise InputError(f"selection must be one of {SELECTIONS}, got {selection!r}")
    if block_criterion not in SHRINKAGE_CRITERIA:
        raise InputError(
            f"block_criterion must be one of {SHRINKAGE_CRITERIA}, got {block_criterion!r}"
        )
    y = np.asarray(outputs, dtype=float)
    n = y.shape[0]
    if y.ndim != 2 or n < 3:
        raise InputError(f"the GP needs (N >= 3, M) outputs, got shape {y.shape}")
    # Rotate the outputs into their row space: LOO errors summed over outputs are invariant.
    _, _, vt = np.linalg.svd(y, full_matrices=False)
    yr = y @ vt.T  # (N, r)
    yr_mean = yr.mean(axis=0)
    w2 = np.ones(n) if row_weights is None else np.asarray(row_weights, dtype=float) ** 2
    prior_err = float(np.sqrt(w2 * (y**2).sum(axis=1)).mean())
    r = yr.shape[1]
    ranks = sorted({min(k, r) for k in RANKS} | {r})
    cands: list[tuple[str, float, float, float, float, float, float, int, bool]] = []
    errors, dof = [], []
    for name, x in inputs.items():
        x = np.asarray(x, dtype=float)
        if x.shape[0] != n:
            raise InputError(f"input set {name!r} has {x.shape[0]} rows for {n} outputs")
        d2 = sq_distances(x)
        med = _median_distance(d2)
        for rho in BROAD_WEIGHTS:
            for fl in LOCAL_SCALES:
                for fb in BROAD_SCALES if rho > 0 else (BROAD_SCALES[0],):
                    ell, ell_b = fl * med, max(fb, fl) * med
                    eigval, eigvec = np.linalg.eigh(_kernel(d2, ell, ell_b, rho))
                    eigval = np.maximum(eigval, 0.0)
                    for centred in (False, True):
                        yc = yr - yr_mean if centred else yr
                        uty = eigvec.T @ yc
                        for noise in NOISES:
                            resid, _ = _loo(eigval, eigvec, uty, noise)
                            if centred:  # the LOO mean leaves the trial out as well
                                resid = resid + yc / (n - 1)
                            beta, err, rank, norms = _shrink(yr, resid, w2, ranks)
                            cands.append((name, err, ell, ell_b, rho, noise, beta, rank, centred))
                            errors.append(norms)
                            df = degrees_of_freedom(eigval, eigvec, noise, centred)
                            dof.append(beta * rank * df)
    if selection == "best":  # the first of the smallest errors, never a non-finite one
        pick = int(np.argmin([c[1] if np.isfinite(c[1]) else np.inf for c in cands]))
    else:
        pick = simplest_within_se(np.array(errors), np.array(dof))
    name, err, ell, ell_b, rho, noise, beta, rank, centred = cands[pick]
    x = np.asarray(inputs[name], dtype=float)
    k = _kernel(sq_distances(x), ell, ell_b, rho)
    precision = np.linalg.inv(k + noise * np.eye(n))
    precision = 0.5 * (precision + precision.T)
    y_kept = yr[:, :rank] @ vt[:rank]  # the outputs in their first `rank` directions
    mean = y_kept.mean(axis=0) if centred else np.zeros(y.shape[1])
    yc = y_kept - mean
    scale = _without_rounding(
        np.maximum((precision @ (y - mean) * (y - mean)).sum(axis=0) / n, 0.0)
    )
    alpha = precision @ yc
    diag = np.diag(precision)
    loo_pred = mean - yc / (n - 1) * centred + yc - alpha / diag[:, None]
    loo_err = y - beta * loo_pred
    if beta == 0.0 or not _beats_prior(y, loo_err, w2):
        return _prior_model(x, name, y, groups, prior_err)
    betas = np.full(y.shape[1], beta)
    if blocks is not None:
        betas = block_shrinkage(y, loo_pred, w2, blocks, beta, block_criterion)
        if not betas.any():
            return _prior_model(x, name, y, groups, prior_err)
        loo_err = y - betas * loo_pred
        beta = float(betas.max())
    floor, slope = _variance_calibration(loo_err, scale, 1.0 / diag)
    loo_var = scale[None] * (floor + slope / diag)[:, None]
    return SharedKernelGP(
        inputs=x,
        input_set=name,
        dual=betas * alpha,
        output_mean=betas * mean,
        precision=precision,
        output_scale=scale,
        length_scale=float(ell),
        broad_length_scale=float(ell_b),
        broad_weight=float(rho),
        noise=float(noise),
        shrinkage=float(beta),
        loo_error=float(err),
        prior_error=prior_err,
        levels=np.asarray(LEVELS),
        radii=_radii(loo_err, loo_var, groups),
        variance_floor=floor,
        variance_slope=slope,
        rank=int(rank),
        min_variance_factor=float(np.min(1.0 / diag)),
        loo_residuals=loo_err,
    )


def _beats_prior(y: np.ndarray, loo_err: np.ndarray, w2: np.ndarray) -> bool:
    """One-standard-error rule against the prior: the learned deviation is kept only if its
    per-trial LOO gain (rows weighted by ``w2``) is larger than its own standard error (the
    choice among many candidates is itself fitted to the LOO errors)."""
    gain = np.sqrt(w2) * (np.linalg.norm(y, axis=1) - np.linalg.norm(loo_err, axis=1))
    return bool(gain.mean() > gain.std(ddof=1) / np.sqrt(len(gain)))


def block_shrinkage(
    y: np.ndarray,
    loo_pred: np.ndarray,
    w2: np.ndarray,
    blocks: Sequence[Sequence[int]],
    default: float,
    criterion: str = "mean",
) -> np.ndarray:
    """Per-output shrinkage ``(M,)``: for each block the ``β_b`` of :data:`SHRINKAGES` with the
    smallest mean (``criterion="mean"``) or median (``"median"``) per-trial LOO error norm of its
    outputs ``y[:, block]`` (LOO predictions ``loo_pred``), set to 0 (the prior) unless the
    ``β_b`` of the smallest mean beats the prior by the one-standard-error rule on that block
    alone; columns in no block keep ``default``. Where one coordinate's learned deviation does
    not predict the held-out trials, that coordinate follows the prior, by either criterion. The
    median judges how much of the deviation to keep by the typical trial, as a motion is judged
    by the median of its tests' errors, and not by the few trials a leave-one-out prediction
    extrapolates to (docs/method.md §4.4)."""
    out = np.full(y.shape[1], float(default))
    beta = SHRINKAGES[:, None]
    for cols in blocks:
        cols = np.asarray(cols)
        yb, pb = y[:, cols], loo_pred[:, cols]
        a = w2 * (yb * yb).sum(axis=1)
        b = w2 * (yb * pb).sum(axis=1)
        c = w2 * (pb * pb).sum(axis=1)
        norms = np.sqrt(np.maximum(a - 2 * beta * b + beta**2 * c, 0.0))  # (β, N)
        learned = float(SHRINKAGES[int(np.argmin(norms.mean(axis=1)))])
        keep = learned > 0 and _beats_prior(yb, yb - learned * pb, w2)
        if criterion == "median":
            learned = float(SHRINKAGES[int(np.argmin(np.median(norms, axis=1)))])
        out[cols] = learned if keep else 0.0
    return out


def _variance_calibration(
    errors: np.ndarray, scale: np.ndarray, factor: np.ndarray
) -> tuple[float, float]:
    """``(a, b) >= 0`` of the variance model ``s_m² (a + b v)``: least squares of each held-out
    trial's mean squared standardised LOO error on its GP variance factor ``v``."""
    ok = scale > 0
    if not ok.any():
        return 1.0, 0.0
    q = (errors[:, ok] ** 2 / scale[ok]).mean(axis=1)
    design = np.column_stack([np.ones_like(factor), factor])
    a, b = np.linalg.lstsq(design, q, rcond=None)[0]
    if a < 0:
        a, b = 0.0, float(factor @ q / (factor @ factor))
    if b < 0:
        a, b = float(q.mean()), 0.0
    return float(max(a, 0.0)), float(max(b, 0.0))


def _without_rounding(scale: np.ndarray) -> np.ndarray:
    """Output variances ``(M,)`` with those at the level of rounding set to 0 (below
    :data:`ROUNDING_SHARE` of the largest): an output the data holds fixed, such as a point that
    does not move (OpenPose's fitted shoulder), gets no band and no part in its calibration,
    as the motion's exact ends do, instead of its rounding noise standardised by itself."""
    out = scale.copy()
    out[scale <= ROUNDING_SHARE * scale.max(initial=0.0)] = 0.0
    return out


def _prior_model(
    x: np.ndarray, name: str, y: np.ndarray, groups: Sequence[Sequence[int]], prior_err: float
) -> SharedKernelGP:
    """The prior as a model: zero mean, the outputs' own second moment as the variance."""
    n = y.shape[0]
    scale = _without_rounding((y**2).mean(axis=0))
    noise = 0.0
    return SharedKernelGP(
        inputs=x,
        input_set=name,
        dual=np.zeros_like(y),
        precision=np.zeros((n, n)),
        output_scale=scale,
        length_scale=1.0,
        broad_length_scale=1.0,
        broad_weight=-1.0,
        noise=noise,
        shrinkage=0.0,
        loo_error=prior_err,
        prior_error=prior_err,
        levels=np.asarray(LEVELS),
        radii=_radii(y, np.broadcast_to(scale * (n / max(n - 1, 1)), y.shape), groups),
        variance_floor=1.0,
        variance_slope=0.0,
        output_mean=np.zeros(y.shape[1]),
        loo_residuals=y,
    )


def recalibrated(
    gp: SharedKernelGP, errors: np.ndarray, groups: Sequence[Sequence[int]]
) -> SharedKernelGP:
    """``gp`` with its variance model and band radii re-fitted on other leave-one-out errors
    ``(N, M)`` of its training outputs (e.g. of a mean that blends ``gp``'s with another
    model's), so the band stays calibrated for the mean actually generated."""
    n = errors.shape[0]
    if gp.is_prior:
        var = np.broadcast_to(gp.output_scale * (n / max(n - 1, 1)), errors.shape)
        return replace(gp, radii=_radii(errors, var, groups), loo_residuals=errors)
    factor = 1.0 / np.diag(gp.precision)
    floor, slope = _variance_calibration(errors, gp.output_scale, factor)
    var = gp.output_scale[None] * (floor + slope * factor)[:, None]
    return replace(
        gp,
        variance_floor=floor,
        variance_slope=slope,
        radii=_radii(errors, var, groups),
        loo_residuals=errors,
    )


def _radii(
    errors: np.ndarray, variances: np.ndarray, groups: Sequence[Sequence[int]]
) -> np.ndarray:
    """Empirical quantiles at :data:`LEVELS` of the standardised error norm of each group (over
    its coordinates with a variance, as :func:`band_coverage` counts them), with the
    split-conformal finite-sample correction over the ``N`` held-out trials (level ``p`` read at
    ``p (N + 1) / N``). Levels the ``N`` trials cannot support (``p (N + 1) / N > 1``) use the
    tail of the standardised norm of a ``k``-group (``k`` the most coordinates with a variance
    in a group) whose variance is estimated from ``N`` trials: ``sqrt(k F_{k, N-1})`` (the
    multivariate Student-t, :func:`error_norm_ppf`; the χ of ``k`` degrees of freedom as ``N``
    grows), scaled to the empirical quantile at the highest supported level ``N / (N + 1)``."""
    norms, dof = [], 0
    for cols in groups:
        cols = np.asarray(cols)
        v = variances[:, cols]
        live = v > 0  # a coordinate without variance (an exact end, a fixed one) has no part
        ok = live.any(axis=1)
        if not ok.any():
            continue
        z2 = np.where(live, errors[:, cols] ** 2 / np.where(live, v, 1.0), 0.0).sum(axis=1)
        norms.append(np.sqrt(z2[ok]))
        dof = max(dof, int(live.sum(axis=1).max()))
    if not norms:
        return np.zeros(len(LEVELS))
    n = errors.shape[0]
    levels = np.asarray(LEVELS)
    adjusted = levels * (n + 1) / n
    all_norms = np.concatenate(norms)
    radii = np.quantile(all_norms, np.minimum(adjusted, 1.0))
    beyond = adjusted > 1.0
    if beyond.any():
        top = n / (n + 1)
        scale = float(np.quantile(all_norms, top)) / error_norm_ppf(top, dof, n)
        radii[beyond] = np.maximum(radii[beyond], scale * error_norm_ppf(levels[beyond], dof, n))
    return radii


def error_norm_ppf(level: float | np.ndarray, dof: int, n: int) -> np.ndarray:
    """Quantile of the norm of a ``dof``-dimensional Gaussian error standardised by a variance
    estimated from ``n`` trials: ``sqrt(dof F⁻¹_{dof, n-1}(level))`` (``n - 1`` degrees of freedom
    of the estimate; tends to the χ quantile of ``dof`` degrees of freedom as ``n`` grows)."""
    return np.sqrt(dof * f_dist.ppf(level, dof, max(n - 1, 1)))


def band_coverage(truth: np.ndarray, mean: np.ndarray, std: np.ndarray, radius: float) -> float:
    """Share of points inside the band: ``Σ_c ((truth - mean)/std)² ≤ radius²`` per point.

    Args:
        truth, mean, std: ``(..., 3)`` arrays (the last axis: one point's coordinates). Points
            whose ``std`` is zero in every coordinate (exact boundary values) are left out.
        radius: the band radius (standardised error norm).
    Returns:
        The share in [0, 1] (NaN if no point has a band).
    """
    e = np.asarray(truth, dtype=float) - np.asarray(mean, dtype=float)
    s = np.asarray(std, dtype=float)
    keep = (s > 0).any(axis=-1)
    if not keep.any():
        return float("nan")
    with np.errstate(divide="ignore", invalid="ignore"):
        z2 = np.where(s > 0, (e / np.where(s > 0, s, 1.0)) ** 2, 0.0).sum(axis=-1)
    return float(np.mean(z2[keep] <= radius**2))
