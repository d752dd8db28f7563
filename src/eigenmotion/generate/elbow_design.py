"""Polynomial regression of a signal over stacked motions, with trial-wise cross-validation
(docs/method.md §6.5).

The design is the response surface of docs/method.md §6.3 (every monomial of the standardised
regressors up to an order) evaluated at every frame of every motion; the outputs are ``k`` values
per frame (``k = 1`` for an angle, ``k = 3`` for a direction). Folds hold whole motions, so a
cross-validated error is an out-of-motion error. The start correction of a motion, ``ψ(τ)``
times the error at ``τ = 0``, is the regression of the training errors at ``τ`` on those at
``τ = 0``.
"""

from __future__ import annotations

import numpy as np

from eigenmotion.generate.elbow import response_surface_features, wrap


def decay(resid: np.ndarray) -> np.ndarray:
    """``ψ(τ)`` ``(f,)`` of residuals ``(M, f)`` or ``(M, f, k)``: least squares of the errors at
    ``τ`` on those at ``τ = 0`` (one factor for all ``k`` outputs)."""
    r = resid if resid.ndim == 3 else resid[..., None]
    r0 = r[:, :1]
    den = float((r0 * r0).sum())
    if den <= 0:
        return np.zeros(r.shape[1])
    return (r0 * r).sum(axis=(0, 2)) / den


def design_features(x: np.ndarray, order: int, n_linear: int = 0) -> np.ndarray:
    """Columns ``(..., p)`` of regressors ``(..., q)``: the response surface
    (:func:`~eigenmotion.generate.elbow.response_surface_features`, constant first) of the first
    ``q - n_linear`` regressors up to ``order``, then the last ``n_linear`` regressors as they
    are (they enter linearly only)."""
    x = np.asarray(x, dtype=float)
    if not 0 <= n_linear < x.shape[-1]:
        raise ValueError(f"n_linear must be in [0, {x.shape[-1]}), got {n_linear}")
    if n_linear == 0:
        return response_surface_features(x, order)
    surface = response_surface_features(x[..., :-n_linear], order)
    return np.concatenate([surface, x[..., -n_linear:]], axis=-1)


class PolynomialDesign:
    """Polynomial design of stacked motions ``(M, f, q)`` with cross-validation helpers.

    Args:
        x: regressors ``(M, f, q)``.
        order: polynomial order.
        n_linear: trailing regressors that enter linearly only (:func:`design_features`).
    Attributes:
        mean, scale: ``(p - 1,)`` standardisation of the non-constant columns.
    """

    def __init__(self, x: np.ndarray, order: int, n_linear: int = 0) -> None:
        m, f, _ = x.shape
        raw = design_features(x.reshape(m * f, -1), order, n_linear)[:, 1:]
        self.mean = raw.mean(axis=0)
        scale = raw.std(axis=0)
        self.scale = np.where(scale > 1e-12, scale, 1.0)
        features = np.column_stack([np.ones(m * f), (raw - self.mean) / self.scale])
        self.shape = (m, f)
        self.n_features = features.shape[1]
        self.blocks = features.reshape(m, f, self.n_features)
        self.gram = np.matmul(self.blocks.transpose(0, 2, 1), self.blocks)  # per motion

    def solve(self, rows: np.ndarray, y: np.ndarray, ridge: float) -> np.ndarray:
        """Coefficients ``(p, k)`` fitted on the motions ``rows`` (bool ``(M,)``) of ``y``
        ``(M, f, k)``; the ridge ``ridge · (frames used)`` spares the intercept."""
        f, p = self.shape[1], self.n_features
        gram = self.gram[rows].sum(axis=0)
        rhs = self.blocks[rows].reshape(-1, p).T @ y[rows].reshape(-1, y.shape[-1])
        reg = ridge * rows.sum() * f * np.eye(p)
        reg[0, 0] = 0.0
        return np.linalg.lstsq(gram + reg, rhs, rcond=None)[0]

    def predict(self, coef: np.ndarray) -> np.ndarray:
        """Fitted values ``(M, f, k)`` of every motion."""
        return self.blocks @ coef

    def cv_predictions(
        self, y: np.ndarray, folds: np.ndarray, ridge: float, circular: bool
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Out-of-fold predictions ``(M, f, k)`` of ``y`` ``(M, f, k)``, without and with the
        start correction (the motion's own error at ``τ = 0`` times the ``ψ(τ)`` of its training
        folds); ``circular`` wraps errors (angles). ``None`` when a fold leaves too few frames
        for an unregularised fit."""
        f, p = self.shape[1], self.n_features
        plain = np.empty(y.shape)
        corrected = np.empty(y.shape)
        diff = wrap if circular else (lambda a: a)
        for k in np.unique(folds):
            test = folds == k
            if ridge == 0 and (~test).sum() * f <= 2 * p:
                return None
            pred = self.predict(self.solve(~test, y, ridge))
            psi = decay(diff(y[~test] - pred[~test]))
            err0 = diff(y[test, :1] - pred[test, :1])
            plain[test] = pred[test]
            corrected[test] = pred[test] + err0 * psi[None, :, None]
        return plain, corrected


__all__ = ["PolynomialDesign", "decay", "design_features"]
