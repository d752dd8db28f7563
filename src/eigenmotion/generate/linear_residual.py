"""A ridge regression of the motion residual that is linear in the boundary values (docs/method.md §4).

The linear-Gaussian conditioning of a ProMP amounts to a linear regression of the whole motion on
its start and goal, which extrapolates linearly just past the demonstrations, where a local kernel
falls back towards its mean. :class:`LinearResidual` is that regression on the residual from the
minimum-jerk blend: inputs standardised per dimension (an input the same in every trial up to
rounding is left unscaled), a ridge on every coefficient but the
intercept, the ridge chosen by closed-form leave-one-out on the training trials. It is one of the
means :mod:`eigenmotion.generate.mean_blend` may blend into the coupled GP's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.eigenmotion_options import blend_ends

#: Candidate ridges, relative to the number of training trials (the standardised design's
#: diagonal).
RIDGES = (1e-3, 1e-2, 1e-1, 1.0)


@dataclass(frozen=True, eq=False)
class LinearResidual:
    """A fitted linear regression ``y(x) = [1, (x - c)/s] B``.

    Attributes:
        centre: ``(q,)`` mean training input ``c``.
        scale: ``(q,)`` per-dimension input scale ``s`` (standard deviation; 1 for an input
            the same in every trial up to rounding).
        coef: ``(q + 1, M)`` ``B``.
        ridge: the chosen ridge (relative to the number of trials).
    """

    centre: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    ridge: float

    def design(self, x: np.ndarray) -> np.ndarray:
        """``[1, (x - c)/s]`` ``(B, q + 1)`` of inputs ``(B, q)``."""
        z = (np.asarray(x, dtype=float) - self.centre) / self.scale
        return np.concatenate([np.ones((z.shape[0], 1)), z], axis=1)

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted outputs ``(B, M)`` for inputs ``(B, q)``."""
        return self.design(x) @ self.coef


@dataclass(frozen=True, eq=False)
class FactoredLinear:
    """The weighted prediction of a :class:`LinearResidual` of ``(f, D)`` motions in low rank
    (the fast form of generation, derived from the fitted coefficients when a model is built or
    loaded).

    The coefficients of a ridge regression with one ridge are ``B = A Y`` with ``Y`` ``(N, M)``
    the training outputs, so ``B`` has rank ``r <= min(N, q + 1)``: with ``B_w`` the
    coefficients with each parameter's outputs scaled by its weight ``w_d`` and
    ``B_w = U S Vᵀ`` its thin SVD truncated at its rank,
    ``[1, (x - c)/s] B_w = (x G + o) Vᵀ`` with ``G = (U S)[1:] / s`` and
    ``o = (U S)[0] - (c/s)(U S)[1:]``: ``r·(q + f·D)`` multiplications per motion in place of
    ``(q + 1)·f·D``, and half the memory read for 27 trials and 48 inputs, the same numbers up
    to rounding.

    Attributes:
        gain: ``(q, r)`` ``G``.
        offset: ``(r,)`` ``o``.
        basis: ``(r, f·D)`` ``Vᵀ`` (orthonormal rows; exactly 0 in the parameters of weight 0).
        weights: ``(D,)`` the weights ``w``.
        ends: ``(f, 2)`` ``[1 - m(τ), m(τ)]``, the minimum-jerk profile's weights of start and
            goal in the boundary blend.
    """

    gain: np.ndarray
    offset: np.ndarray
    basis: np.ndarray
    weights: np.ndarray
    ends: np.ndarray

    @staticmethod
    def make(linear: LinearResidual, weights: np.ndarray, n_frames: int) -> FactoredLinear:
        """The factored form of ``linear`` (outputs: flattened ``(f, D)`` motions on
        ``n_frames`` frames) with each parameter's outputs scaled by ``weights`` ``(D,)``."""
        w = np.asarray(weights, dtype=float)
        coef = linear.coef.reshape(linear.coef.shape[0], n_frames, w.size) * w
        u, sv, vt = np.linalg.svd(coef.reshape(coef.shape[0], -1), False)
        rank = int((sv > sv[0] * max(u.shape[0], vt.shape[1]) * np.finfo(float).eps).sum())
        us = u[:, :rank] * sv[:rank]
        gain = us[1:] / linear.scale[:, None]
        offset = us[0] - (linear.centre / linear.scale) @ us[1:]
        ends = blend_ends(n_frames)
        basis = vt[:rank].reshape(rank, n_frames, w.size)
        basis[:, :, w == 0.0] = 0.0  # rounding of the SVD: parameters not blended stay exact
        return FactoredLinear(gain, offset, basis.reshape(rank, -1), w, ends)

    def predict(self, x: np.ndarray, factor: np.ndarray) -> np.ndarray:
        """The weighted predictions ``w ⊙ r(x)`` ``(B, f, D)`` for inputs ``x`` ``(B, q)``, each
        motion's times ``factor`` ``(B,)``."""
        z = x @ self.gain
        z += self.offset
        z *= factor[:, None]
        return (z @ self.basis).reshape(x.shape[0], -1, self.weights.size)


def smoothed_boundaries(values: np.ndarray, n_basis: int = 10, overlap: float = 0.7) -> np.ndarray:
    """Start and goal ``(N, 2D)`` of ``(N, f, D)`` trajectories as a ProMP sees them.

    Each trajectory is fitted by least squares with ``n_basis`` normalised Gaussian basis
    functions of normalised time (centres evenly on [0, 1], width from ``overlap``, as the ProMP
    baseline's), and the fit is read at τ = 0 and τ = 1: the ends of the smooth motion, without
    the noise of the first and last frames.
    """
    v = np.asarray(values, dtype=float)
    n, f, d = v.shape
    width = -1.0 / (8.0 * n_basis**2 * np.log(overlap))
    centres = np.linspace(0.0, 1.0, n_basis)

    def basis(t: np.ndarray) -> np.ndarray:
        a = np.exp(-((t[:, None] - centres[None]) ** 2) / (2.0 * width))
        return a / a.sum(axis=1, keepdims=True)

    a = basis(np.linspace(0.0, 1.0, f))  # (f, n_basis)
    w = np.linalg.lstsq(a, v.transpose(1, 0, 2).reshape(f, n * d), rcond=None)[0]
    ends = (basis(np.array([0.0, 1.0])) @ w).reshape(2, n, d)
    return np.concatenate([ends[0], ends[1]], axis=1)


def fit_linear_residual(
    inputs: np.ndarray,
    outputs: np.ndarray,
    ridges: tuple[float, ...] = RIDGES,
    blocks: int = 1,
    fit_inputs: np.ndarray | None = None,
) -> tuple[LinearResidual, np.ndarray]:
    """Fit the regression of ``outputs`` ``(N, M)`` on ``inputs`` ``(N, q)``, the ridge of
    ``ridges`` by the smallest mean per-trial norm of the closed-form leave-one-out errors.

    Args:
        blocks: with ``blocks > 1`` each output ``m`` belongs to block ``m mod blocks`` (the
            parameter of a flattened ``(f, D)`` motion, ``blocks = D``) and each block gets its
            own ridge; :attr:`LinearResidual.ridge` is then the largest chosen.
        fit_inputs: ``(N, q)`` inputs to fit the coefficients on in place of ``inputs`` (e.g.
            :func:`smoothed_boundaries`); the leave-one-out errors are then those of each
            trial predicted from ``inputs`` by the coefficients of the other trials.
    Returns:
        The model and its leave-one-out errors ``(N, M)`` on the training trials.
    Raises:
        InputError: fewer than 3 trials or mismatched shapes.
    """
    x = np.asarray(inputs, dtype=float)
    y = np.asarray(outputs, dtype=float)
    if x.ndim != 2 or y.ndim != 2 or x.shape[0] != y.shape[0] or x.shape[0] < 3:
        raise InputError(f"linear residual needs (N >= 3, q), (N, M); got {x.shape}, {y.shape}")
    xf = x if fit_inputs is None else np.asarray(fit_inputs, dtype=float)
    if xf.shape != x.shape:
        raise InputError(f"linear residual: fit_inputs {xf.shape} must be {x.shape}")
    n, q = x.shape
    sd = xf.std(axis=0)
    # an input the same in every trial up to rounding carries no trend: unscaled, its column
    # stays at the rounding's size and the ridge keeps its coefficient at zero (standardised,
    # the rounding would become a trend, and any other value of that input a huge one)
    constant = sd <= 1e-9 * (1.0 + np.abs(xf).max(axis=0))
    scale = np.where(constant, 1.0, sd)
    probe = LinearResidual(xf.mean(axis=0), scale, np.zeros((q + 1, y.shape[1])), 0.0)
    z, z_eval = probe.design(xf), probe.design(x)
    penalty = np.diag(np.r_[0.0, np.ones(q)])
    if y.shape[1] % blocks:
        raise InputError(f"linear residual: {y.shape[1]} outputs are not {blocks} blocks")
    block = np.arange(y.shape[1]) % blocks
    fits = []
    for r in ridges:
        inv = np.linalg.inv(z.T @ z + r * n * penalty)
        coef = inv @ z.T @ y
        lever = np.einsum("ij,jk,ik->i", z, inv, z)
        # the other trials' coefficients B - A z_i e_i / (1 - h_i), read at the trial's inputs
        cross = np.einsum("ij,jk,ik->i", z_eval, inv, z)
        e = (y - z @ coef) / (1.0 - lever)[:, None]
        loo = y - z_eval @ coef + cross[:, None] * e
        sq = np.stack([(loo[:, block == b] ** 2).sum(axis=1) for b in range(blocks)], axis=1)
        fits.append((coef, loo, sq))
    if blocks == 1:  # one ridge: by the mean per-trial norm of all outputs' errors
        scores = np.array([[np.sqrt(sq[:, 0]).mean()] for _, _, sq in fits])
    else:
        scores = np.array([np.sqrt(sq).mean(axis=0) for _, _, sq in fits])  # (R, blocks)
    pick = np.argmin(scores, axis=0)[block]  # the ridge of each output
    cols = np.arange(y.shape[1])
    coef = np.stack([f[0] for f in fits])[pick, :, cols].T
    loo = np.stack([f[1] for f in fits])[pick, :, cols].T
    ridge = float(max(ridges[i] for i in set(pick.tolist())))
    return LinearResidual(probe.centre, scale, coef, ridge), loo


__all__ = ["RIDGES", "FactoredLinear", "LinearResidual", "fit_linear_residual"]
