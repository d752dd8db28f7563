"""Goal-conditioned coefficients: Gaussian-kernel ridge regression with leave-one-out selection.

Used by :mod:`eigenmotion.generate.eigenmotion` to predict the PC coefficients of a new motion
from its boundary values (start and goal), so the generated motion adapts to the goal instead of
staying at the mean. Hyper-parameters (length scale, ridge) are chosen by closed-form
leave-one-out cross-validation on the training trials only; nothing is tuned on test data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.distances import sq_distances

#: Candidate length scales, as multiples of the median pairwise distance of the training inputs.
LENGTH_SCALE_FACTORS = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0)
#: Candidate ridge terms, relative to the unit kernel diagonal.
RIDGE_VALUES = (1e-3, 1e-2, 1e-1, 1.0)


@dataclass(frozen=True, eq=False)
class KernelRidge:
    """A fitted kernel ridge regression ``y(x) = ȳ + k(x, X) c``, Gaussian kernel.

    Attributes:
        inputs: ``(N, q)`` training inputs.
        dual: ``(N, M)`` dual coefficients ``c = (K + ridge I)⁻¹ (Y - ȳ)``.
        output_mean: ``(M,)`` mean training output ``ȳ``.
        length_scale: Gaussian kernel length scale, in the units of the inputs.
        ridge: ridge term added to the kernel diagonal.
        loo_error: mean squared leave-one-out error (summed over outputs) at the chosen values.
    """

    inputs: np.ndarray
    dual: np.ndarray
    output_mean: np.ndarray
    length_scale: float
    ridge: float
    loo_error: float

    def __post_init__(self) -> None:
        gamma = -0.5 / self.length_scale**2
        # exp(γ |x - X_n|²) = exp(x · (-2γ X_n) + γ|X_n|² + γ|x|²), clamped at exp(0).
        object.__setattr__(self, "_gamma", gamma)
        object.__setattr__(self, "_lin", np.ascontiguousarray(-2.0 * gamma * self.inputs.T))
        object.__setattr__(self, "_const", gamma * (self.inputs**2).sum(axis=1))

    def exponents(self, x: np.ndarray) -> np.ndarray:
        """``-|x - X_n|² / 2ℓ²`` ``(..., N)`` for queries ``(..., q)`` (the log kernel weights)."""
        e = x @ self._lin
        e += self._const
        e += self._gamma * (x * x).sum(axis=-1, keepdims=True)
        return np.minimum(e, 0.0, out=e)

    def weights(self, x: np.ndarray) -> np.ndarray:
        """Kernel weights ``k(x, X)`` for queries ``(..., q)``; ``(..., N)``."""
        e = self.exponents(x)
        return np.exp(e, out=e)

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted outputs for queries ``(..., q)``; ``(..., M)``."""
        return self.output_mean + self.weights(np.asarray(x, dtype=float)) @ self.dual


def fit_kernel_ridge(
    inputs: np.ndarray,
    outputs: np.ndarray,
    length_scales: tuple[float, ...] | None = None,
    ridges: tuple[float, ...] = RIDGE_VALUES,
) -> KernelRidge:
    """Fit a Gaussian kernel ridge regression, choosing its hyper-parameters by leave-one-out.

    Args:
        inputs: ``(N, q)`` training inputs (e.g. boundary values of each trial).
        outputs: ``(N, M)`` training outputs (e.g. PC scores).
        length_scales: candidate length scales in input units; default: the median pairwise
            distance times :data:`LENGTH_SCALE_FACTORS`.
        ridges: candidate ridge terms (the kernel diagonal is 1).
    Returns:
        The regression with the smallest closed-form leave-one-out squared error.
    Raises:
        InputError: fewer than 2 trials or mismatched shapes.
    """
    x = np.asarray(inputs, dtype=float)
    y = np.asarray(outputs, dtype=float)
    if x.ndim != 2 or y.ndim != 2 or x.shape[0] != y.shape[0]:
        raise InputError(
            f"kernel regression needs (N, q) inputs and (N, M) outputs, got {x.shape}, {y.shape}"
        )
    n = x.shape[0]
    if n < 2:
        raise InputError(f"kernel regression needs at least 2 trials, got {n}")
    d2 = sq_distances(x)
    if length_scales is None:
        off = np.sqrt(d2[np.triu_indices(n, 1)])
        median = float(np.median(off)) if np.any(off > 0) else 1.0
        median = median if median > 0 else float(off.max() or 1.0)
        length_scales = tuple(f * median for f in LENGTH_SCALE_FACTORS)
    y_mean = y.mean(axis=0)
    yc = y - y_mean
    best: tuple[float, float, float, np.ndarray] | None = None
    for ell in length_scales:
        kernel = np.exp(d2 * (-0.5 / ell**2))
        for ridge in ridges:
            inv = np.linalg.inv(kernel + ridge * np.eye(n))
            dual = inv @ yc
            loo = dual / np.diag(inv)[:, None]
            err = float((loo**2).sum(axis=1).mean())
            if best is None or err < best[0]:
                best = (err, float(ell), float(ridge), dual)
    assert best is not None
    err, ell, ridge, dual = best
    return KernelRidge(
        inputs=x, dual=dual, output_mean=y_mean, length_scale=ell, ridge=ridge, loo_error=err
    )
