"""Duration of a motion from its start and goal, learned from the demonstrations.

Model: ``T = a + b · d`` with ``d`` the movement distance (RMS over points of ``|goal - start|``),
least squares over the training trials (Fitts-like: longer reaches take longer). When the slope
comes out negative, or the distances do not vary, the mean duration is used. Predictions are
clipped to ``[0.5 min(T_n), 2 max(T_n)]`` of the training durations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError


def movement_distance(starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """RMS point distance between ``(..., D)`` flat start and goal values (D = 3 x points), m.

    For point parameters this is ``sqrt(mean_p |goal_p - start_p|²)``.
    """
    diff = np.asarray(goals, dtype=float) - np.asarray(starts, dtype=float)
    return np.sqrt(3.0 * np.mean(diff**2, axis=-1))


@dataclass(frozen=True)
class DurationModel:
    """``T(d) = intercept + slope · d``, clipped to ``[min_duration, max_duration]`` (s, m)."""

    intercept: float
    slope: float
    min_duration: float
    max_duration: float

    def __call__(self, distance: np.ndarray | float) -> np.ndarray:
        """Duration(s) in s for movement distance(s) in m."""
        if np.ndim(distance) == 0:  # one motion: the same numbers without array overhead
            t1 = self.intercept + self.slope * float(distance)
            return np.float64(min(max(t1, self.min_duration), self.max_duration))
        t = self.intercept + self.slope * np.asarray(distance, dtype=float)
        return np.clip(t, self.min_duration, self.max_duration)


def fit_duration_model(distances: np.ndarray, durations: np.ndarray) -> DurationModel:
    """Least-squares linear duration model over training trials.

    Args:
        distances: ``(N,)`` movement distances, m.
        durations: ``(N,)`` durations, s (positive).
    """
    d = np.asarray(distances, dtype=float).reshape(-1)
    t = np.asarray(durations, dtype=float).reshape(-1)
    if d.shape != t.shape or d.size == 0 or not np.all(t > 0):
        raise InputError(f"duration model needs N distances and N positive durations, got {d}, {t}")
    lo, hi = 0.5 * float(t.min()), 2.0 * float(t.max())
    if d.size >= 3 and np.ptp(d) > 1e-9:
        slope, intercept = np.polyfit(d, t, 1)
        if slope > 0:
            return DurationModel(float(intercept), float(slope), lo, hi)
    return DurationModel(float(t.mean()), 0.0, lo, hi)
