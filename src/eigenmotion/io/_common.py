"""Helpers shared by the readers: file checks and point-map handling."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.types import HAND_POINTS


def check_file(path: str | Path) -> Path:
    """Return ``path`` as a :class:`Path` if it is a readable, non-empty file.

    Raises:
        DataFormatError: the file does not exist, is a directory or is empty.
    """
    p = Path(path)
    if not p.exists():
        raise DataFormatError(p, "no such file")
    if p.is_dir():
        raise DataFormatError(p, "is a directory, expected a file")
    if p.stat().st_size == 0:
        raise DataFormatError(p, "empty file")
    return p


def merge_point_map(
    default: Mapping[str, str], override: Mapping[str, str] | None
) -> dict[str, str]:
    """Point map ``our point name -> source name``: ``default`` with the entries of ``override``
    added or replacing the default's for the same point (``None``: the default)."""
    return {**default, **(override or {})}


def require_finite(path: str | Path, positions: np.ndarray, names: tuple[str, ...]) -> None:
    """Raise if any point is never finite (a missing or empty joint / marker)."""
    never = [n for i, n in enumerate(names) if not np.isfinite(positions[:, i]).any()]
    if never:
        raise DataFormatError(path, f"no finite samples for point(s) {never}")


def _axis_vector(spec: str, argument: str) -> np.ndarray:
    text = spec.strip().lower()
    sign = -1.0 if text.startswith("-") else 1.0
    letter = text.lstrip("+-")
    if letter not in ("x", "y", "z") or len(text) - len(letter) > 1:
        raise InputError(f"{argument} must be 'x', 'y' or 'z' with an optional sign, got {spec!r}")
    v = np.zeros(3)
    v["xyz".index(letter)] = sign
    return v


def axes_matrix(up_axis: str, forward_axis: str) -> np.ndarray:
    """Rotation from file axes to ours, ``(3, 3)``: ``ours = M @ file``.

    Args:
        up_axis: the file axis that becomes our +z, e.g. ``"y"`` or ``"-z"``.
        forward_axis: the file axis that becomes our +x.
    Returns:
        ``M`` with rows (forward, up × forward, up) in file coordinates; our y = z × x (left).
    Raises:
        InputError: an axis is not ``x``/``y``/``z`` (with optional sign) or the two are parallel.
    """
    up = _axis_vector(up_axis, "up_axis")
    forward = _axis_vector(forward_axis, "forward_axis")
    if abs(up @ forward) > 0:
        raise InputError(f"up_axis {up_axis!r} and forward_axis {forward_axis!r} are parallel")
    return np.stack([forward, np.cross(up, forward), up])


def find_name(path: str | Path, names: Sequence[str], name: str, what: str = "joint") -> int | None:
    """Index of ``name`` in ``names``; a name with a ``prefix:`` also matches its part after ':'.

    Returns None when absent. Raises DataFormatError when only prefixed names match, several.
    """
    if name in names:
        return names.index(name)
    hits = [i for i, n in enumerate(names) if n.rsplit(":", 1)[-1] == name]
    if len(hits) > 1:
        raise DataFormatError(
            path, f"{what} {name!r} is ambiguous: {[names[i] for i in hits]}; name one in point_map"
        )
    return hits[0] if hits else None


def require_arm(path: str | Path, points: Iterable[str], sources: Sequence[str], what: str) -> None:
    """Raise unless ``points`` hold a shoulder, an elbow and a wrist or hand point of one side."""
    found = set(points)
    for side in ("l", "r"):
        hand = {f"{side}_wrist", *(f"{side}_{p}" for p in HAND_POINTS)}
        if {f"{side}_shoulder", f"{side}_elbow"} <= found and hand & found:
            return
    shown = ", ".join(sources[:25]) + (", ..." if len(sources) > 25 else "")
    raise DataFormatError(
        path,
        f"no arm found with the default {what} map (need shoulder, elbow and wrist or hand of one "
        f"side; found points {sorted(found)}); pass point_map. {what.capitalize()}s: {shown}",
    )
