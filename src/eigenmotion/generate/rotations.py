"""Roll-pitch-yaw angles and frames built from points (docs/method.md §5 convention).

``R = R_z(ψ) R_y(θ) R_x(φ)``; ``φ = atan2(R32, R33)``, ``θ = -asin(R31)``, ``ψ = atan2(R21, R11)``.
All functions are vectorised over leading axes.
"""

from __future__ import annotations

import numpy as np

#: Below this norm a direction counts as undefined and a fallback is used.
TINY = 1e-12


def normalise(v: np.ndarray, fallback: np.ndarray | None = None) -> np.ndarray:
    """Unit vectors along ``v`` ``(..., 3)``; ``fallback`` (default +x) where ``|v|`` is ~0."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    fb = np.array([1.0, 0.0, 0.0]) if fallback is None else np.asarray(fallback, dtype=float)
    return np.where(n > TINY, v / np.where(n > TINY, n, 1.0), fb)


def rotation_to_rpy(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw ``(..., 3)`` rad of rotation matrices ``(..., 3, 3)``."""
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    pitch = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def rpy_to_rotation(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of roll, pitch, yaw ``(..., 3)`` rad."""
    rpy = np.asarray(rpy, dtype=float)
    cr, cp, cy = np.cos(rpy[..., 0]), np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sr, sp, sy = np.sin(rpy[..., 0]), np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    r = np.empty((*rpy.shape[:-1], 3, 3))
    r[..., 0, 0] = cy * cp
    r[..., 0, 1] = cy * sp * sr - sy * cr
    r[..., 0, 2] = cy * sp * cr + sy * sr
    r[..., 1, 0] = sy * cp
    r[..., 1, 1] = sy * sp * sr + cy * cr
    r[..., 1, 2] = sy * sp * cr - cy * sr
    r[..., 2, 0] = -sp
    r[..., 2, 1] = cp * sr
    r[..., 2, 2] = cp * cr
    return r


def frame_from_axes(x_axis: np.ndarray, y_hint: np.ndarray) -> np.ndarray:
    """Right-handed frames ``[x y z]`` (columns) from an x direction and a y hint, ``(..., 3, 3)``.

    ``y`` is ``y_hint`` made orthogonal to ``x`` (``x`` is kept as given, normalised).
    """
    x = normalise(x_axis)
    y = y_hint - (y_hint * x).sum(axis=-1, keepdims=True) * x
    y = normalise(y, fallback=np.array([0.0, 1.0, 0.0]))
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=-1)


def unwrap_angles(angles: np.ndarray, time_axis: int = -2) -> np.ndarray:
    """Unwrap angle trajectories over time (``np.unwrap``) and move each trajectory to the 2π branch
    whose first value is nearest the first trajectory's, so trials are comparable for PCA.

    Args:
        angles: ``(N, f, k)`` (or ``(f, k)``) angles, rad; ``time_axis`` is the frame axis.
    """
    a = np.unwrap(np.asarray(angles, dtype=float), axis=time_axis)
    if a.ndim < 3:
        return a
    first = np.take(a, [0], axis=time_axis)  # (N, 1, k)
    ref = first[:1]
    shift = np.round((first - ref) / (2 * np.pi)) * 2 * np.pi
    return a - shift
