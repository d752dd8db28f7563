"""A ridge regression of the motion residual that is linear in the boundary values (docs/method.md §4).

The linear-Gaussian conditioning of a ProMP amounts to a linear regression of the whole motion on
its start and goal, which extrapolates linearly just past the demonstrations, where a local kernel
falls back towards its mean. :class:`LinearResidual` is that regression on the residual from the
minimum-jerk blend: inputs standardised per dimension, a ridge on every coefficient but the
intercept, the ridge chosen by closed-form leave-one-out on the training trials. It is one of the
means :mod:`eigenmotion.generate.mean_blend` may blend into the coupled GP's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError

#: Candidate ridges, relative to the number of training trials (the standardised design's
#: diagonal).
RIDGES = (1e-3, 1e-2, 1e-1, 1.0)


@dataclass(frozen=True, eq=False)
class LinearResidual:
    """A fitted linear regression ``y(x) = [1, (x - c)/s] B``.

    Attributes:
        centre: ``(q,)`` mean training input ``c``.
        scale: ``(q,)`` per-dimension input scale ``s`` (standard deviation, floored).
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


def fit_linear_residual(
    inputs: np.ndarray, outputs: np.ndarray, ridges: tuple[float, ...] = RIDGES
) -> tuple[LinearResidual, np.ndarray]:
    """Fit the regression of ``outputs`` ``(N, M)`` on ``inputs`` ``(N, q)``, the ridge of
    ``ridges`` by the smallest mean per-trial norm of the closed-form leave-one-out errors.

    Returns:
        The model and its leave-one-out errors ``(N, M)`` on the training trials.
    Raises:
        InputError: fewer than 3 trials or mismatched shapes.
    """
    x = np.asarray(inputs, dtype=float)
    y = np.asarray(outputs, dtype=float)
    if x.ndim != 2 or y.ndim != 2 or x.shape[0] != y.shape[0] or x.shape[0] < 3:
        raise InputError(f"linear residual needs (N >= 3, q), (N, M); got {x.shape}, {y.shape}")
    n, q = x.shape
    sd = x.std(axis=0)
    scale = np.maximum(sd, 1e-9 * max(float(sd.max()), 1e-12))
    probe = LinearResidual(x.mean(axis=0), scale, np.zeros((q + 1, y.shape[1])), 0.0)
    z = probe.design(x)
    penalty = np.diag(np.r_[0.0, np.ones(q)])
    best: tuple[float, float, np.ndarray, np.ndarray] | None = None
    for r in ridges:
        inv = np.linalg.inv(z.T @ z + r * n * penalty)
        coef = inv @ z.T @ y
        lever = np.einsum("ij,jk,ik->i", z, inv, z)
        loo = (y - z @ coef) / (1.0 - lever)[:, None]
        err = float(np.linalg.norm(loo, axis=1).mean())
        if best is None or err < best[0]:
            best = (err, float(r), coef, loo)
    assert best is not None
    _, r, coef, loo = best
    return LinearResidual(probe.centre, scale, coef, r), loo


__all__ = ["RIDGES", "LinearResidual", "fit_linear_residual"]
