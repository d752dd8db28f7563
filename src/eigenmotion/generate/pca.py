"""Principal component analysis of scalar trajectories, one PCA per parameter (docs/method.md §4).

Each scalar parameter ``i`` (a coordinate of a point, an object angle, ...) has its own data matrix
``P_i`` (f frames x N demonstrations); its principal components are the left singular vectors of
the centred matrix, its eigenvalues the squared singular values over ``N - 1``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.eigenmotion_options import point_parameter_names
from eigenmotion.types import TrialSet

#: Singular values below this fraction of the largest count as zero variance.
_RANK_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class ParameterPCA:
    """Per-parameter PCA of ``N`` trajectories of ``D`` scalar parameters on ``f`` frames.

    Attributes:
        mean: ``(f, D)`` mean trajectory of each parameter.
        components: ``(D, f, k)`` unit-norm principal components (columns sorted by eigenvalue).
        eigenvalues: ``(D, k)`` sample-covariance eigenvalues (variance along each component).
        scores: ``(N, D, k)`` coefficients of each training trajectory on the components.
        explained: ``(D,)`` fraction of the variance explained by the ``k`` components.
    """

    mean: np.ndarray
    components: np.ndarray
    eigenvalues: np.ndarray
    scores: np.ndarray
    explained: np.ndarray

    @property
    def npc(self) -> int:
        return self.components.shape[2]

    def reconstruct(self, coefficients: np.ndarray) -> np.ndarray:
        """Trajectories ``mean + Σ_j α_j φ_j`` for coefficients ``(..., D, k)``; ``(..., f, D)``."""
        return self.mean + np.einsum("dfk,...dk->...fd", self.components, coefficients)


def explained_variance(values: np.ndarray, npc: int) -> np.ndarray:
    """Fraction of the variance of each parameter explained by its first ``npc`` components.

    Args:
        values: ``(N, f, D)`` trajectories of ``D`` scalar parameters.
        npc: number of components.
    Returns:
        ``(D,)`` fractions in [0, 1]; 1 for a parameter with no variance.
    """
    values = np.asarray(values, dtype=float)
    centred = values - values.mean(axis=0)
    s = np.linalg.svd(centred.transpose(2, 1, 0), compute_uv=False)  # (D, min(f, N))
    power = s**2
    total = power.sum(axis=1)
    kept = power[:, :npc].sum(axis=1)
    return np.divide(kept, total, out=np.ones_like(total), where=total > 0)


def fit_pca(values: np.ndarray, npc: int) -> ParameterPCA:
    """PCA of each scalar parameter by SVD of its centred data matrix.

    Args:
        values: ``(N, f, D)`` trajectories (N demonstrations, f frames, D parameters).
        npc: number of components kept; needs ``N - 1 >= npc`` and ``f >= npc``.
    Raises:
        InputError: too few trials or frames for ``npc``.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 3:
        raise InputError(f"PCA needs (N, f, D) trajectories, got shape {values.shape}")
    n, f, _ = values.shape
    if npc < 1:
        raise InputError(f"npc must be >= 1, got {npc}")
    if n - 1 < npc:
        raise InputError(
            f"{n} trials give only {n - 1} meaningful components, fewer than npc={npc}; "
            f"use at least {npc + 1} trials or a smaller npc"
        )
    if f < npc:
        raise InputError(f"{f} frames are fewer than npc={npc}")
    mean = values.mean(axis=0)
    centred = values - mean
    u, s, _ = np.linalg.svd(centred.transpose(2, 1, 0), full_matrices=False)  # (D,f,r), (D,r)
    components = np.ascontiguousarray(u[:, :, :npc])
    # Components without variance (a parameter that never changes, or N - 1 < k directions) are
    # arbitrary singular vectors: zero them so they are never used to meet constraints.
    tol = _RANK_TOL * max(float(s[:, 0].max()) if s.size else 0.0, np.finfo(float).tiny)
    empty = (s[:, :npc] <= tol) | (s[:, :npc] <= _RANK_TOL * s[:, :1])
    components[np.broadcast_to(empty[:, None, :], components.shape)] = 0.0
    # Deterministic sign: the largest-magnitude entry of each component is positive.
    big = np.take_along_axis(components, np.abs(components).argmax(axis=1)[:, None, :], axis=1)
    components *= np.where(big < 0, -1.0, 1.0)
    power = np.where(empty, 0.0, s[:, :npc]) ** 2
    power = np.concatenate([power, s[:, npc:] ** 2], axis=1)
    total = power.sum(axis=1)
    explained = np.divide(
        power[:, :npc].sum(axis=1), total, out=np.ones_like(total), where=total > 0
    )
    scores = np.einsum("dfk,nfd->ndk", components, centred)
    return ParameterPCA(
        mean=mean,
        components=components,
        eigenvalues=power[:, :npc] / (n - 1),
        scores=scores,
        explained=explained,
    )


def explained_variance_table(
    trials: TrialSet, npc: int = 4, points: Sequence[str] | None = None
) -> dict[str, float]:
    """The paper's Table I: fraction of the variance of each trajectory coordinate explained by
    ``npc`` components, plus ``"mean"`` and ``"min"`` over coordinates.

    Args:
        trials: demonstrations ``(N, f, P, 3)``.
        npc: number of components.
        points: points to include (default: all).
    """
    sel = trials if points is None else trials.select(list(points))
    n, f, p, _ = sel.positions.shape
    if n - 1 < npc:
        raise InputError(
            f"{n} trials give only {n - 1} meaningful components, fewer than npc={npc}"
        )
    ev = explained_variance(sel.positions.reshape(n, f, 3 * p), npc)
    table = dict(zip(point_parameter_names(sel.point_names), map(float, ev), strict=True))
    table["mean"] = float(ev.mean())
    table["min"] = float(ev.min())
    return table
