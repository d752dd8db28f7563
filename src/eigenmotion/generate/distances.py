"""Squared Euclidean distances between boundary inputs: the one form the kernels, trusts and
locality weights of :mod:`eigenmotion.generate` use (the nearest-goal search of
:mod:`~eigenmotion.generate.neighbours` takes direct differences, so its order never depends on
rounding)."""

from __future__ import annotations

import numpy as np


def sq_distances(
    a: np.ndarray, b: np.ndarray | None = None, b_norms: np.ndarray | None = None
) -> np.ndarray:
    """``|a_i - b_j|²`` ``(A, B)`` of inputs ``a`` ``(A, q)`` and ``b`` ``(B, q)`` (default
    ``a``), clamped at 0 (``|a|² + |b|² - 2 a·b`` rounds below 0 for near-equal inputs).

    Args:
        b_norms: ``(B,)`` ``|b_j|²`` when already known (e.g. a model's training inputs).
    """
    b = a if b is None else b
    nb = (b * b).sum(-1) if b_norms is None else b_norms
    d = (a * a).sum(-1)[:, None] + nb[None] - 2.0 * a @ b.T
    return np.maximum(d, 0.0, out=d)


def others_sq_distances(x: np.ndarray) -> np.ndarray:
    """``(N, N)`` :func:`sq_distances` of ``x`` ``(N, q)`` with ``inf`` on the diagonal: each
    input's distances to the others only (for leave-one-out)."""
    d = sq_distances(x)
    d[np.diag_indices_from(d)] = np.inf
    return d


__all__ = ["others_sq_distances", "sq_distances"]
