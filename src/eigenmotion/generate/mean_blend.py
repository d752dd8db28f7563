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
from the nearest demonstration's and ``h`` the demonstrations' spacing (1 on a training input, 0
far from all of them): far from the demonstrations the kernel regression only returns the mean
residual, so its weight goes to zero there and the motion is the GP's, i.e. minimum jerk.
Nothing of a held-out test is used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from eigenmotion.generate.pca import ParameterPCA
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge

if TYPE_CHECKING:
    from eigenmotion.generate.coupled import CoupledResidualModel

#: Candidate weights ``γ`` of the kernel regression's mean (0: the coupled GP only).
BLEND_WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)


def _sq_distances(x: np.ndarray) -> np.ndarray:
    n2 = (x * x).sum(axis=1)
    return np.maximum(n2[:, None] + n2[None, :] - 2.0 * x @ x.T, 0.0)


def spacing(inputs: np.ndarray) -> float:
    """The demonstrations' spacing ``h``: the largest distance of a training input ``(N, q)``
    from its nearest other one."""
    d2 = _sq_distances(np.asarray(inputs, dtype=float)) + np.diag(np.full(len(inputs), np.inf))
    return float(np.sqrt(d2.min(axis=1).max())) or 1.0


def kernel_trust(inputs: np.ndarray, x: np.ndarray, scale: float) -> np.ndarray:
    """``t(x) = exp(-d²/2h²)`` ``(B,)`` for queries ``(B, q)``, ``d`` the distance from the
    nearest training input ``(N, q)`` and ``h`` = ``scale`` (:func:`spacing`): 1 on a training
    input, 0 far from every one."""
    x = np.asarray(x, dtype=float)
    d2 = (x * x).sum(-1)[:, None] + (inputs * inputs).sum(-1)[None] - 2.0 * x @ inputs.T
    return np.exp(-0.5 * np.maximum(d2.min(axis=1), 0.0) / scale**2)


def kernel_loo(
    data: np.ndarray, pca: ParameterPCA, prior: KernelRidge
) -> tuple[np.ndarray, np.ndarray]:
    """Leave-one-out errors ``(N, f, D)`` of the kernel-conditioned model on its training data,
    and each trial's :func:`kernel_trust` ``(N,)`` from the others.

    Args:
        data: ``(N, f, D)`` the data the PCA was fitted on (residuals from the boundary blend).
        pca: the per-parameter PCA of ``data``.
        prior: the kernel ridge regression of the PC scores ``(N, D·k)`` on the boundary values.
    Returns:
        ``data`` minus each trial's prediction from the others (the PCA mean without the
        trial plus the components times the regression's closed-form leave-one-out scores;
        the components are those of all trials, so the errors are slightly optimistic), and
        the trust.
    """
    n = data.shape[0]
    kernel = np.exp(_sq_distances(prior.inputs) * (-0.5 / prior.length_scale**2))
    inv = np.linalg.inv(kernel + prior.ridge * np.eye(n))
    yc = pca.scores.reshape(n, -1) - prior.output_mean
    loo = prior.output_mean + yc - (inv @ yc) / np.diag(inv)[:, None]
    mean = (n * pca.mean[None] - data) / (n - 1)  # the PCA mean without each trial
    pred = mean + np.einsum("dfk,ndk->nfd", pca.components, loo.reshape(pca.scores.shape))
    d2 = _sq_distances(prior.inputs) + np.diag(np.full(n, np.inf))  # the others only
    trust = np.exp(-0.5 * d2.min(axis=1) / spacing(prior.inputs) ** 2)
    return data - pred, trust


def blend_errors(
    coupled_errors: np.ndarray,
    kernel_errors: np.ndarray,
    trust: np.ndarray,
    weights: float | np.ndarray,
) -> np.ndarray:
    """Errors ``(N, f, D)`` of the blended mean: ``(1 - γ_d t) e_GP + γ_d t e_kernel`` per trial
    and parameter ``d`` (``weights``: ``γ``, one or ``(D,)``)."""
    g = trust[:, None, None] * np.asarray(weights, dtype=float)
    return (1.0 - g) * coupled_errors + g * kernel_errors


def trial_error(errors: np.ndarray) -> float:
    """Mean over trials of the norm of each trial's errors ``(N, ...)`` (as the GP's LOO error)."""
    return float(np.linalg.norm(errors.reshape(errors.shape[0], -1), axis=1).mean())


def choose_blend(
    coupled_errors: np.ndarray, kernel_errors: np.ndarray, trust: np.ndarray
) -> np.ndarray:
    """Per parameter ``d`` the weight ``γ_d`` of :data:`BLEND_WEIGHTS` whose blended leave-one-out
    errors (:func:`blend_errors`, ``(N, f, D)``) of that parameter have the smallest
    :func:`trial_error` (ties: the smaller weight); ``(D,)``. Each coordinate is judged on its
    own, as the GP's shrinkage is: where the regression does not predict a coordinate, it keeps
    the GP's (or minimum jerk's) motion."""
    out = np.zeros(coupled_errors.shape[-1])
    for d in range(out.size):
        e_gp, e_k = coupled_errors[..., d : d + 1], kernel_errors[..., d : d + 1]
        scores = [trial_error(blend_errors(e_gp, e_k, trust, g)) for g in BLEND_WEIGHTS]
        out[d] = BLEND_WEIGHTS[int(np.argmin(scores))]
    return out


def fit_blend(
    coupled: CoupledResidualModel,
    values: np.ndarray,
    data: np.ndarray,
    pca: ParameterPCA,
    inputs: np.ndarray,
    group_size: int = 3,
) -> tuple[CoupledResidualModel, KernelRidge | None]:
    """The coupled model with the kernel regression's mean blended in where leave-one-out says
    it predicts better, and that regression (``None`` if no parameter uses it).

    Args:
        coupled: the coupled GP fitted on ``values``.
        values: ``(N, f, D)`` training trajectories; ``data`` their residuals from the boundary
            blend, ``pca`` its per-parameter PCA.
        inputs: ``(N, q)`` the regression's inputs (boundary values) of each trial.
        group_size: parameters per point (the band's calibration groups).
    """
    kernel = fit_kernel_ridge(inputs, pca.scores.reshape(len(values), -1))
    kernel_err, trust = kernel_loo(data, pca, kernel)
    coupled_err = coupled.loo_errors(values)
    weights = choose_blend(coupled_err, kernel_err, trust)
    if not weights.any():
        return coupled, None
    errors = blend_errors(coupled_err, kernel_err, trust, weights)
    blended = coupled.blended(weights, errors, values, group_size, spacing(kernel.inputs))
    return blended, kernel


__all__ = [
    "BLEND_WEIGHTS",
    "blend_errors",
    "choose_blend",
    "fit_blend",
    "kernel_loo",
    "kernel_trust",
    "spacing",
    "trial_error",
]
