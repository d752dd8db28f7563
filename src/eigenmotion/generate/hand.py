"""Hand frames from the hand triangle (thumb, middle finger, pinky) and wrists derived from them.

The hand frame of one hand: origin at the hand centre ``h = (T + Pk) / 2``, ``z`` from pinky to
thumb, ``x`` towards the middle finger (made orthogonal to ``z``), ``y = z × x``. The ten points of
interest have no wrist; where an elbow model needs one it is ``W = h + R_hand a`` with a constant
offset ``a`` in the hand frame: the robot's own (``RobotModel.wrist_offset``) or one measured from
demonstrations that have a wrist point (docs/method.md §6).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.rotations import normalise
from eigenmotion.types import HAND_POINTS, SIDES, Trajectory, TrialSet

_AXIS_X = np.array([1.0, 0.0, 0.0])


def hand_centre(positions: np.ndarray, names: Sequence[str], side: str) -> np.ndarray:
    """Hand centre ``h = (T + Pk) / 2`` ``(..., 3)`` m of ``side`` from points ``(..., P, 3)``.

    Args:
        positions: points ``(..., P, 3)``, m, named ``names``.
        names: the ``P`` point names; must hold ``{side}_thumb`` and ``{side}_pinky``.
        side: ``"l"`` or ``"r"``.
    Raises:
        InputError: a hand point is missing.
    """
    names = list(names)
    thumb, pinky = f"{side}_thumb", f"{side}_pinky"
    if thumb not in names or pinky not in names:
        raise InputError(f"the hand centre of side {side!r} needs {thumb} and {pinky}; got {names}")
    pos = np.asarray(positions, dtype=float)
    return 0.5 * (pos[..., names.index(thumb), :] + pos[..., names.index(pinky), :])


def hand_frame(
    thumb: np.ndarray, middle: np.ndarray, pinky: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Hand centre ``(..., 3)`` m and rotation ``(..., 3, 3)`` (columns x, y, z) of hand triangles."""
    centre = 0.5 * (thumb + pinky)
    z = normalise(thumb - pinky)
    x = middle - centre
    x = normalise(x - (x * z).sum(axis=-1, keepdims=True) * z, fallback=_AXIS_X)
    return centre, np.stack([x, np.cross(z, x), z], axis=-1)


def _triangle(positions: np.ndarray, names: tuple[str, ...], side: str) -> list[np.ndarray]:
    return [positions[..., names.index(f"{side}_{p}"), :] for p in HAND_POINTS]


def _sides_with_hands(names: tuple[str, ...]) -> list[str]:
    return [s for s in SIDES if all(f"{s}_{p}" in names for p in HAND_POINTS)]


def measure_wrist_offsets(trials: TrialSet) -> dict[str, np.ndarray]:
    """Mean wrist offset ``R_handᵀ (W - h)`` ``(3,)`` m per side, over all frames of ``trials``.

    Raises:
        InputError: no side has both a hand triangle and a wrist point.
    """
    names = trials.point_names
    out = {}
    for side in _sides_with_hands(names):
        if f"{side}_wrist" not in names:
            continue
        centre, rot = hand_frame(*_triangle(trials.positions, names, side))
        rel = trials.point(f"{side}_wrist") - centre
        out[side] = np.einsum("...ji,...j->...i", rot, rel).reshape(-1, 3).mean(axis=0)
    if not out:
        raise InputError(f"{trials.dataset}: needs hand triangles and wrists to measure the wrist")
    return out


def wrists_from_hands(
    trajectory: Trajectory, offsets: dict[str, np.ndarray] | np.ndarray
) -> Trajectory:
    """The trajectory with ``l_wrist`` / ``r_wrist`` added from each hand triangle.

    Args:
        trajectory: motion with the thumb, middle and pinky of one or both hands.
        offsets: wrist offset ``(3,)`` m in the hand frame, one for both sides or per side.
    """
    names = trajectory.point_names
    sides = _sides_with_hands(names)
    if not sides:
        raise InputError(f"no complete hand triangle in {list(names)}")
    wrists = []
    for side in sides:
        offset = offsets[side] if isinstance(offsets, dict) else offsets
        centre, rot = hand_frame(*_triangle(trajectory.positions, names, side))
        wrists.append(centre + rot @ np.asarray(offset, dtype=float))
    return trajectory.with_points([f"{s}_wrist" for s in sides], np.stack(wrists, axis=1))
