"""Blend weights chosen on the training trials in the motion's situation: inside the
demonstrations' goals, or not (docs/method.md §4.4).

:func:`~eigenmotion.generate.mean_blend.choose_blend` picks each coordinate's blend weights by
the leave-one-out errors of all training trials. Left out, a trial at the edge of the
demonstrations' goals is an extrapolation, one surrounded by other goals an interpolation, and
which mean predicts best differs between the two (a linear trend or the kernel regression's
local deviations between demonstrations, the GP shrunk towards minimum jerk past them). A
motion whose goal lies inside the demonstrations' goals is an interpolation, so its weights
are chosen on the interior trials' errors alone; every other motion keeps the weights of all
trials. A parameter for which all trials choose the GP alone keeps it inside too: the
demonstrations do not predict it, and a subset of them must not bring a learned mean back.
This is cross-validation matched to the situation of the prediction, as importance-weighted
cross-validation matches it to a shifted input distribution (Sugiyama, Krauledat & Müller,
JMLR 8, 2007), with a weight of 1 or 0.

*Inside* is measured in the goals' principal plane: the goals' principal directions whose
singular value is at least :data:`AXIS_SHARE` of the largest (at most :data:`MAX_AXES`; a
reaching grid gives its two), the convex hull of the projected goals, and the depth of a point
inside it (its distance from the nearest facet, negative outside). A goal is inside when its
depth exceeds :data:`DEPTH_SHARE` of the goals' spacing (:func:`goal_spacing`: the median
distance of a projected goal from its nearest other one, repetitions of one target left out):
a goal on the hull's edge is not. A motion's weights go from the outside ones to the inside
ones as its goal's depth goes from that margin to twice it, smoothly (the minimum-jerk
profile). A training trial is interior when it is inside the hull of the *other* trials'
goals, as its leave-one-out prediction is made without it. The interior choice
is made only with at least :data:`MIN_INTERIOR` interior trials and at least
:data:`MIN_EXTERIOR_SHARE` of the trials exterior: where nearly every trial is interior (the
goals of a cloud of short segments rather than a grid of reaches), all trials' choice already is
nearly theirs.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.distances import others_sq_distances
from eigenmotion.generate.local_blend import group_errors

#: A principal direction of the goals spans the hull when its singular value is at least this
#: share of the largest.
AXIS_SHARE = 0.5
#: At most this many principal directions span the hull.
MAX_AXES = 3
#: A goal is inside when it lies deeper than this share of the goals' spacing.
DEPTH_SHARE = 0.5
#: Goals closer together than this share of the goals' extent count as repetitions of one
#: target when the spacing is measured.
REPEAT_SHARE = 0.05
#: Fewest interior training trials whose errors may choose the interior weights.
MIN_INTERIOR = 3
#: Smallest share of exterior training trials for which the interior choice is made: with
#: fewer, all trials' choice already is nearly the interior trials' one, and choosing on fewer
#: trials only adds variance.
MIN_EXTERIOR_SHARE = 0.25


def goal_axes(goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre ``(g,)`` and principal directions ``(k, g)`` of goals ``(N, g)`` (``k`` the
    directions with at least :data:`AXIS_SHARE` of the largest singular value, at most
    :data:`MAX_AXES`; ``k = 0`` when the goals do not vary)."""
    x = np.asarray(goals, dtype=float)
    centre = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - centre, full_matrices=False)
    if s.size == 0 or s[0] <= 1e-12 * (1.0 + float(np.abs(x).max(initial=0.0))):
        return centre, np.zeros((0, x.shape[1]))
    k = min(int(np.sum(s >= AXIS_SHARE * s[0])), MAX_AXES)
    return centre, vt[:k]


def hull_facets(points: np.ndarray) -> np.ndarray | None:
    """Facets ``(F, k + 1)`` of the convex hull of ``points`` ``(M, k)``, each row ``[n, c]``
    with ``n · z + c <= 0`` inside and ``|n| = 1``; ``None`` when the points span less than
    ``k`` dimensions."""
    z = np.asarray(points, dtype=float)
    if z.shape[1] == 1:
        lo, hi = float(z.min()), float(z.max())
        return None if hi <= lo else np.array([[1.0, -hi], [-1.0, lo]])
    if z.shape[0] <= z.shape[1]:
        return None
    try:
        return np.asarray(ConvexHull(z).equations)
    except QhullError:
        return None


def hull_depth(facets: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Depth ``(B,)`` of points ``z`` ``(B, k)`` inside the hull of ``facets``: the distance
    from the nearest facet plane inside, minus the largest distance past a facet plane
    outside."""
    return -(np.asarray(z, dtype=float) @ facets[:, :-1].T + facets[:, -1]).max(axis=1)


def goal_spacing(z: np.ndarray) -> float:
    """The median over the projected goals ``z`` ``(N, k)`` of the distance to the nearest other
    goal that is not a repetition of the same target (at least :data:`REPEAT_SHARE` of the
    goals' extent away); ``inf`` when every goal repeats one target."""
    d = np.sqrt(others_sq_distances(z))
    extent = float(d[np.isfinite(d)].max(initial=0.0))
    d[d < REPEAT_SHARE * extent] = np.inf
    nearest = d.min(axis=1)
    return float(np.median(nearest)) if extent > 0 and np.isfinite(nearest).any() else np.inf


def interior_trials(z: np.ndarray, min_depth: float) -> np.ndarray:
    """``(N,)`` whether each projected goal ``z`` ``(N, k)`` lies deeper than ``min_depth``
    inside the hull of the others."""
    out = np.zeros(z.shape[0], dtype=bool)
    for i in range(z.shape[0]):
        facets = hull_facets(np.delete(z, i, axis=0))
        out[i] = facets is not None and hull_depth(facets, z[i : i + 1])[0] > min_depth
    return out


@dataclass(frozen=True, eq=False)
class InteriorChoice:
    """Blend weights per motion: the interior trials' choice for a goal inside the
    demonstrations' goals, all trials' choice otherwise.

    Attributes:
        choices: ``(2, K, D)`` the weights ``γ`` of the ``K`` other means for a goal outside
            (``[0]``) and inside (``[1]``).
        centre: ``(g,)`` the training goals' centre (``g`` = ``D``, the goals' dimensions).
        axes: ``(k, g)`` their principal directions (:func:`goal_axes`).
        facets: ``(F, k + 1)`` the hull of the projected training goals (:func:`hull_facets`).
        min_depth: the depth beyond which a goal is inside, in the units of the goals; the
            weights change from the outside ones to the inside ones as a goal's depth goes from
            ``min_depth`` to twice it (the minimum-jerk profile: the motion changes smoothly
            with the goal).
    """

    choices: np.ndarray
    centre: np.ndarray
    axes: np.ndarray
    facets: np.ndarray
    min_depth: float

    @cached_property
    def _affine(self) -> tuple[np.ndarray, np.ndarray]:
        """The facet planes on the goals themselves: ``(F, g)`` normals and ``(F,)`` offsets."""
        normals = self.facets[:, :-1] @ self.axes
        return normals, self.facets[:, -1] - normals @ self.centre

    def depth(self, x: np.ndarray) -> np.ndarray:
        """``(B,)`` the depth of the goals of regression inputs ``x`` ``(B, q)`` (their last
        ``g`` columns: the goal with either ``condition_on``) in the training goals' hull."""
        normals, offsets = self._affine
        goals = np.asarray(x, dtype=float)[:, -self.centre.shape[0] :]
        return -(goals @ normals.T + offsets).max(axis=1)

    def inside(self, x: np.ndarray) -> np.ndarray:
        """``(B,)`` whether the goals of inputs ``x`` ``(B, q)`` lie inside."""
        return self.depth(x) > self.min_depth

    def ramp(self, x: np.ndarray) -> np.ndarray:
        """``(B,)`` the share of the inside weights for inputs ``(B, q)``: 0 up to a depth of
        :attr:`min_depth`, 1 from twice it, the minimum-jerk profile between."""
        return self.ramp_of_depth(self.depth(x))

    def ramp_of_depth(self, depth: np.ndarray) -> np.ndarray:
        """:meth:`ramp` of goals at depths ``depth`` ``(B,)``."""
        if self.min_depth <= 0:
            return (depth > 0).astype(float)
        return minimum_jerk_profile(np.clip(depth / self.min_depth - 1.0, 0.0, 1.0))

    def weights(self, x: np.ndarray) -> np.ndarray:
        """The blend weights ``γ`` ``(B, K, D)`` for inputs ``(B, q)``."""
        r = self.ramp(x)[:, None, None]
        return self.choices[0] + r * (self.choices[1] - self.choices[0])


def _interior_pick(errors: np.ndarray, pick_all: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Each group's candidate ``(C,)`` with the smallest mean of the interior trials' error
    norms ``(M, G, C)``, where all trials' choice ``pick_all`` ``(C,)`` blends any other mean;
    ``pick_all`` where it is the GP's alone (all trials say the other means do not predict that
    group, and a subset of them does not overrule it)."""
    pick = np.argmin(errors.mean(axis=0), axis=0)
    return np.where(grid[pick_all].sum(axis=1) > 0, pick, pick_all)


def fit_interior_choice(
    goals: np.ndarray, candidates: np.ndarray, grid: np.ndarray, group_size: int = 1
) -> tuple[InteriorChoice, np.ndarray] | None:
    """The interior choice and the blended leave-one-out errors it gives the training trials.

    Args:
        goals: ``(N, D)`` the training trials' goal values.
        candidates: ``(G, N, f, D)`` each trial's leave-one-out error under each candidate of
            ``grid`` ``(G, K)`` (:func:`~eigenmotion.generate.mean_blend.blend_errors`).
        group_size: parameters sharing one weight.
    Returns:
        The choice and the errors ``(N, f, D)`` of each trial under the weights of its own
        situation (the band is calibrated on them; they are not nested: the interior trials'
        errors also chose their weights), or ``None`` when fewer than :data:`MIN_INTERIOR`
        trials are interior, fewer than :data:`MIN_EXTERIOR_SHARE` of them exterior, or both
        choices agree (every motion then gets the global weights of
        :func:`~eigenmotion.generate.mean_blend.choose_blend`).
        Each group's weights are the candidate with the smallest mean error norm over the
        trials that choose them; ties keep the first candidate (the most GP).
    Raises:
        InputError: mismatched shapes.
    """
    g = np.asarray(goals, dtype=float)
    n_cand, n, f, d = candidates.shape
    if g.shape != (n, d) or grid.shape[0] != n_cand or d % group_size:
        raise InputError(f"interior blend: goals {g.shape}, candidates {candidates.shape}")
    errors = group_errors(candidates, group_size)  # (N, G, C)
    pick_all = np.argmin(errors.mean(axis=0), axis=0)  # (C,)
    inner = np.zeros(n, dtype=bool)
    centre, axes = goal_axes(g)
    z = (g - centre) @ axes.T
    facets = hull_facets(z) if axes.shape[0] else None
    if facets is not None:
        min_depth = DEPTH_SHARE * goal_spacing(z)
        inner = interior_trials(z, min_depth) if np.isfinite(min_depth) else inner
    enough = inner.sum() >= MIN_INTERIOR and (~inner).mean() >= MIN_EXTERIOR_SHARE
    pick_in = _interior_pick(errors[inner], pick_all, grid) if enough else None
    if pick_in is None or np.array_equal(pick_in, pick_all):
        return None
    chosen = np.where(inner[:, None], pick_in, pick_all)
    chosen = np.repeat(chosen, group_size, axis=1)  # (N, D)
    trial, frame, param = np.ix_(np.arange(n), np.arange(f), np.arange(d))
    blended = candidates[chosen[:, None, :], trial, frame, param]
    choices = np.stack([np.asarray(grid, dtype=float)[p].T for p in (pick_all, pick_in)])
    choices = np.repeat(choices, group_size, axis=2)
    assert facets is not None
    return InteriorChoice(choices, centre, axes, facets, min_depth), blended


__all__ = [
    "AXIS_SHARE",
    "DEPTH_SHARE",
    "MAX_AXES",
    "MIN_EXTERIOR_SHARE",
    "MIN_INTERIOR",
    "REPEAT_SHARE",
    "InteriorChoice",
    "fit_interior_choice",
    "goal_axes",
    "goal_spacing",
    "hull_depth",
    "hull_facets",
    "interior_trials",
]
