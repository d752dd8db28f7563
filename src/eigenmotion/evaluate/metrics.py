"""Error measures between motions on normalised time (docs/method.md §10.2).

The RMS error of a point is ``sqrt(mean_k |x(τ_k) - x_ref(τ_k)|^2)`` over the common normalised grid
(Euclidean, "overall"), and per axis ``sqrt(mean_k (x_i(τ_k) - x_ref,i(τ_k))^2)``. Velocities are
compared in m/s, each motion differentiated with its own duration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.prepare import resample
from eigenmotion.types import Trajectory, time_derivative


def rms(error: np.ndarray) -> float:
    """RMS of the Euclidean norm of ``error`` ``(..., f, 3)`` over all leading axes and frames."""
    return float(np.sqrt(np.mean(np.sum(np.square(error), axis=-1))))


def rms_per_axis(error: np.ndarray) -> np.ndarray:
    """RMS of each coordinate of ``error`` ``(f, 3)``, ``(3,)``."""
    return np.sqrt(np.mean(np.square(error.reshape(-1, error.shape[-1])), axis=0))


@dataclass(frozen=True)
class PointError:
    """Position and velocity RMS error of one point against a reference motion.

    Attributes:
        position: overall position RMS, m.
        velocity: overall velocity RMS, m/s.
        position_per_axis: ``(3,)`` x, y, z position RMS, m.
        velocity_per_axis: ``(3,)`` x, y, z velocity RMS, m/s.
    """

    position: float
    velocity: float
    position_per_axis: np.ndarray
    velocity_per_axis: np.ndarray

    def as_dict(self) -> dict[str, object]:
        return {
            "position_m": self.position,
            "velocity_mps": self.velocity,
            "position_per_axis_m": self.position_per_axis.tolist(),
            "velocity_per_axis_mps": self.velocity_per_axis.tolist(),
        }


def curve_error(
    curve: np.ndarray, duration: float, reference: np.ndarray, reference_duration: float
) -> PointError:
    """Errors of a ``(f, 3)`` curve against a ``(f_ref, 3)`` reference, both on normalised time.

    The curve is resampled to the reference's frame count when they differ.
    """
    curve = np.asarray(curve, dtype=float)
    reference = np.asarray(reference, dtype=float)
    if curve.ndim != 2 or reference.ndim != 2 or curve.shape[1] != 3 or reference.shape[1] != 3:
        raise InputError(f"curves must be (f, 3), got {curve.shape} and {reference.shape}")
    if curve.shape[0] != reference.shape[0]:
        curve = resample(curve, reference.shape[0])
    dp = curve - reference
    dv = time_derivative(curve, duration, axis=0) - time_derivative(
        reference, reference_duration, axis=0
    )
    return PointError(rms(dp), rms(dv), rms_per_axis(dp), rms_per_axis(dv))


def _to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance ``(n,)`` of each of ``points`` ``(n, 3)`` from the polyline through ``line``
    ``(m, 3)`` (its segments, ends included)."""
    a, ab = line[:-1], np.diff(line, axis=0)  # (m-1, 3)
    ap = points[:, None] - a[None]  # (n, m-1, 3)
    den = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum(ap * ab, axis=-1) / den, 0.0, 1.0)
    return np.sqrt(np.min(np.sum(np.square(ap - t[..., None] * ab), axis=-1), axis=1))


def _along_length(curve: np.ndarray, n: int) -> np.ndarray:
    """``n`` points ``(n, 3)`` evenly spaced along the length of the polyline through ``curve``
    ``(f, 3)`` (its first point repeated when it does not move)."""
    length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    if length[-1] <= 0.0:
        return np.repeat(curve[:1], n, axis=0)
    at = np.linspace(0.0, length[-1], n)
    return np.stack([np.interp(at, length, curve[:, k]) for k in range(3)], axis=1)


def path_error(curve: np.ndarray, reference: np.ndarray) -> float:
    """The distance between the paths of a ``(f, 3)`` curve and a ``(f_ref, 3)`` reference,
    whatever their timing, m: ``sqrt((mean d(c_k, R)² + mean d(r_k, C)²)/2)``, the ``c_k`` and
    ``r_k`` evenly spaced along each path's length (as many as the longer curve has samples; the
    means by the trapezoidal rule) and ``d(x, R)`` the distance of a point from the other path's
    polyline. It is 0 for the reference re-timed and the offset for a parallel copy, and it does
    not change with the speed along either path; symmetric, so a path that stops short or
    overshoots is not free.
    """
    c = np.asarray(curve, dtype=float)
    r = np.asarray(reference, dtype=float)
    if c.ndim != 2 or r.ndim != 2 or c.shape[1] != 3 or r.shape[1] != 3 or min(len(c), len(r)) < 2:
        raise InputError(f"paths must be (f >= 2, 3), got {c.shape} and {r.shape}")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r))):
        raise InputError("paths must be finite")
    n = max(len(c), len(r))
    w = np.full(n, 1.0 / (n - 1))
    w[[0, -1]] *= 0.5  # the trapezoidal rule: a mean over the length, not over the samples
    to_ref = _to_polyline(_along_length(c, n), r)
    to_curve = _to_polyline(_along_length(r, n), c)
    return float(np.sqrt(0.5 * (w @ to_ref**2 + w @ to_curve**2)))


def point_error(motion: Trajectory, reference: Trajectory, point: str) -> PointError:
    """Errors of ``point`` of ``motion`` against the same point of ``reference``."""
    return curve_error(
        motion.point(point), motion.duration, reference.point(point), reference.duration
    )


@dataclass(frozen=True)
class Summary:
    """Median, mean and count of a list of values."""

    median: float
    mean: float
    n: int

    @staticmethod
    def of(values: np.ndarray | list[float]) -> Summary:
        v = np.asarray(values, dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            return Summary(float("nan"), float("nan"), 0)
        return Summary(float(np.median(v)), float(np.mean(v)), int(v.size))

    def as_dict(self) -> dict[str, float]:
        return {"median": self.median, "mean": self.mean, "n": self.n}
