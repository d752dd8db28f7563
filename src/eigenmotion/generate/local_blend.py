"""Blend weights chosen per motion from the leave-one-out errors of the nearby training trials
(docs/method.md §4).

With ``blend_choice="global"`` :mod:`eigenmotion.generate.mean_blend` gives each coordinate one
weight ``γ`` for the whole workspace, chosen by the leave-one-out errors of all training trials
(the default, :mod:`eigenmotion.generate.interior_blend`, tells the inside of the
demonstrations' goals from the rest). Which mean predicts a
person's motion best may differ across the workspace (a linear trend in one region, the kernel
regression's local deviations or the GP's shrunk mean elsewhere). With a local choice the weights
of a motion are the candidates of :func:`~eigenmotion.generate.mean_blend.weight_grid` with the
smallest leave-one-out error over the training trials near its boundary values ``x``, each trial
``i`` weighted

    ``ω_i(x) = exp(-(d_i² - min_j d_j²) / 2H²)``

with ``d_i`` the distance of ``x`` from trial ``i``'s boundary values (the nearest trial has
weight 1). The locality ``H`` is chosen from :data:`LOCALITIES` times the demonstrations' spacing
(:func:`~eigenmotion.generate.mean_blend.reach_scale`),
or ``H = ∞`` (every trial alike: the global choice of :mod:`~.mean_blend`), by nested
leave-one-out on the training trials: each trial's weights are chosen from the other trials'
errors alone and judged on that trial. Ties keep the candidate with the most GP (the grid's
order), and ties between localities keep the wider one, so where nothing predicts better the
motion stays the GP's. Far from every demonstration
the blend's trust goes to zero anyway (:func:`~eigenmotion.generate.mean_blend.kernel_trust`), so
the motion returns to the GP's and then to minimum jerk.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.distances import others_sq_distances, sq_distances

#: Candidate localities ``H``, in units of the demonstrations' spacing (and ``∞``).
LOCALITIES = (float("inf"), 4.0, 2.0, 1.0)


def locality_weights(d2: np.ndarray, locality: float) -> np.ndarray:
    """``ω`` ``(B, N)`` of squared distances ``d2`` ``(B, N)`` (``inf`` entries: weight 0)."""
    if not np.isfinite(locality):
        return np.where(np.isfinite(d2), 1.0, 0.0)
    shifted = d2 - d2.min(axis=1, keepdims=True)
    return np.exp(-0.5 * shifted / locality**2)


@dataclass(frozen=True, eq=False)
class LocalChoice:
    """Per-motion blend weights from the training trials' leave-one-out errors.

    Attributes:
        inputs: ``(N, q)`` the training trials' boundary values (the blend's inputs).
        errors: ``(N, G, C)`` the norm of each trial's leave-one-out error under each candidate
            ``g`` of ``grid``, per group ``c`` of ``group_size`` parameters.
        grid: ``(G, K)`` the candidate weights of the ``K`` other means.
        group_size: parameters per group (1: each coordinate; 3: each point).
        locality: ``H``, in the units of ``inputs`` (``inf``: the global choice).
    """

    inputs: np.ndarray
    errors: np.ndarray
    grid: np.ndarray
    group_size: int
    locality: float

    def choice(self, x: np.ndarray) -> np.ndarray:
        """The chosen candidate ``(B, C)`` (index into :attr:`grid`) for inputs ``(B, q)``."""
        w = locality_weights(sq_distances(np.asarray(x, dtype=float), self.inputs), self.locality)
        n, g, c = self.errors.shape
        score = (w @ self.errors.reshape(n, g * c)).reshape(-1, g, c)
        return np.argmin(score, axis=1)

    def weights(self, x: np.ndarray) -> np.ndarray:
        """The blend weights ``γ`` ``(B, K, D)`` for inputs ``(B, q)``."""
        per_group = self.grid[self.choice(x)]  # (B, C, K)
        return np.repeat(per_group.transpose(0, 2, 1), self.group_size, axis=2)


def group_errors(candidates: np.ndarray, group_size: int) -> np.ndarray:
    """``(N, G, C)`` norms over frames and each group's parameters of ``(G, N, f, D)`` errors."""
    g, n, f, d = candidates.shape
    sq = (candidates**2).reshape(g, n, f, d // group_size, group_size).sum(axis=(2, 4))
    return np.sqrt(sq).transpose(1, 0, 2)


def fit_local_choice(
    inputs: np.ndarray,
    candidates: np.ndarray,
    grid: np.ndarray,
    scale: float,
    group_size: int = 1,
    localities: Sequence[float] = LOCALITIES,
) -> tuple[LocalChoice, np.ndarray]:
    """Choose the locality by nested leave-one-out and return the choice and its errors.

    Args:
        inputs: ``(N, q)`` the training trials' boundary values.
        candidates: ``(G, N, f, D)`` each trial's leave-one-out error under each candidate of
            ``grid`` ``(G, K)`` (:func:`~eigenmotion.generate.mean_blend.blend_errors`).
        scale: the demonstrations' spacing (:func:`~eigenmotion.generate.mean_blend.reach_scale`);
            the localities are ``localities`` times it.
        group_size: parameters sharing one weight.
    Returns:
        The :class:`LocalChoice` of the locality with the smallest mean per-trial norm of the
        nested errors, and those errors ``(N, f, D)`` (each trial under the candidates chosen
        from the other trials' errors).
    Raises:
        InputError: mismatched shapes or fewer than 3 trials.
    """
    x = np.asarray(inputs, dtype=float)
    g, n, f, d = candidates.shape
    if x.shape[0] != n or grid.shape[0] != g or n < 3 or d % group_size:
        raise InputError(f"local blend: inputs {x.shape}, candidates {candidates.shape}")
    errors = group_errors(candidates, group_size)
    d2 = others_sq_distances(x)  # each trial from the others
    rows = np.arange(n)[:, None]
    cols = np.arange(errors.shape[2])[None]
    best: tuple[float, float, np.ndarray] | None = None
    for factor in localities:
        h = factor * scale
        w = locality_weights(d2, h)
        score = (w @ errors.reshape(n, -1)).reshape(n, g, -1)
        pick = np.argmin(score, axis=1)  # (N, C)
        err = float(np.sqrt((errors[rows, pick, cols] ** 2).sum(axis=1)).mean())
        if best is None or err < best[0] - 1e-12 * abs(best[0]):
            best = (err, h, pick)
    assert best is not None
    _, h, pick = best
    chosen = np.repeat(pick, group_size, axis=1)  # (N, D)
    trial, frame, param = np.ix_(np.arange(n), np.arange(f), np.arange(d))
    nested = candidates[chosen[:, None, :], trial, frame, param]
    return LocalChoice(x, errors, np.asarray(grid, dtype=float), group_size, h), nested


__all__ = ["LOCALITIES", "LocalChoice", "fit_local_choice", "group_errors", "locality_weights"]
