"""Which mean to generate: the coupled GP's, the per-coordinate kernel regression's, or a blend,
chosen by leave-one-out on the training trials (docs/method.md §4).

The two conditionings of an eigenmotion model predict the residual from the minimum-jerk blend
differently: the coupled GP (:mod:`eigenmotion.generate.coupled`) jointly over every coordinate,
shrunk towards minimum jerk; the kernel regression (``conditioning="kernel"``) through each
coordinate's principal components. Which one predicts a person's motions better depends on the
demonstrations (how many, how they are spread), so the blend weight ``γ`` of the generated mean
``(1 - γ) m_GP + γ m_kernel`` is chosen from :data:`BLEND_WEIGHTS` by the leave-one-out errors of
both on the training trials (errors of a blend are the same blend of the errors). Nothing of a
held-out test is used.
"""

from __future__ import annotations

import numpy as np

from eigenmotion.generate.pca import ParameterPCA
from eigenmotion.generate.regression import KernelRidge, _sq_distances

#: Candidate weights ``γ`` of the kernel regression's mean (0: the coupled GP only).
BLEND_WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)


def kernel_loo_errors(data: np.ndarray, pca: ParameterPCA, prior: KernelRidge) -> np.ndarray:
    """Leave-one-out errors ``(N, f, D)`` of the kernel-conditioned model on its training data.

    Args:
        data: ``(N, f, D)`` the data the PCA was fitted on (residuals from the boundary blend).
        pca: the per-parameter PCA of ``data``.
        prior: the kernel ridge regression of the PC scores ``(N, D·k)`` on the boundary values.
    Returns:
        ``data`` minus each trial's prediction from the others: the regression's closed-form
        leave-one-out scores (its mean left out as well) and the PCA mean without the trial.
        The components are those of all trials, so the errors are slightly optimistic.
    """
    n = data.shape[0]
    kernel = np.exp(_sq_distances(prior.inputs) * (-0.5 / prior.length_scale**2))
    inv = np.linalg.inv(kernel + prior.ridge * np.eye(n))
    scores = pca.scores.reshape(n, -1)
    yc = scores - prior.output_mean
    dual = inv @ yc
    loo = prior.output_mean + yc - dual / np.diag(inv)[:, None] - yc / (n - 1)
    coeffs = loo.reshape(pca.scores.shape)  # (N, D, k)
    mean = (n * pca.mean[None] - data) / (n - 1)  # the PCA mean without each trial
    pred = mean + np.einsum("dfk,ndk->nfd", pca.components, coeffs)
    return data - pred


def trial_error(errors: np.ndarray) -> float:
    """Mean over trials of the norm of each trial's errors ``(N, ...)`` (as the GP's LOO error)."""
    return float(np.linalg.norm(errors.reshape(errors.shape[0], -1), axis=1).mean())


def choose_blend(coupled_errors: np.ndarray, kernel_errors: np.ndarray) -> float:
    """The weight of :data:`BLEND_WEIGHTS` whose blended LOO errors are smallest (ties: the
    smaller weight, i.e. the coupled GP)."""
    scores = [trial_error((1 - g) * coupled_errors + g * kernel_errors) for g in BLEND_WEIGHTS]
    return float(BLEND_WEIGHTS[int(np.argmin(scores))])


__all__ = ["BLEND_WEIGHTS", "choose_blend", "kernel_loo_errors", "trial_error"]
