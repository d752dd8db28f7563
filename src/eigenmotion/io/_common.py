"""Helpers shared by the readers: file checks, plausibility limits and point-map handling.

Limits every reader applies (no human recording exceeds them): coordinates within
:data:`MAX_COORDINATE` m of the origin and frame rates in (0, :data:`MAX_FRAME_RATE`] Hz. Files
larger than :func:`max_file_bytes` are refused before they are read (set the environment variable
``EIGENMOTION_MAX_FILE_MB`` to change the limit).
"""

from __future__ import annotations

import errno
import math
import os
import stat
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.types import HAND_POINTS
from eigenmotion.validate import MAX_COORDINATE, MAX_FRAME_RATE, check_frame_rate, max_abs

#: Default largest file a reader accepts, MB (10^6 bytes).
DEFAULT_MAX_FILE_MB = 1024.0
MAX_FILE_ENV = "EIGENMOTION_MAX_FILE_MB"

__all__ = ["MAX_COORDINATE", "MAX_FRAME_RATE", "check_frame_rate"]


def max_file_bytes() -> int:
    """Largest file size a reader accepts, bytes: ``$EIGENMOTION_MAX_FILE_MB`` MB, default 1024.

    Raises:
        InputError: the variable is set but is not a number > 0.
    """
    text = os.environ.get(MAX_FILE_ENV, "").strip()
    if not text:
        return int(DEFAULT_MAX_FILE_MB * 1e6)
    try:
        mb = float(text)
    except ValueError:
        mb = math.nan
    if not (math.isfinite(mb) and mb > 0):
        raise InputError(f"{MAX_FILE_ENV} must be a number of MB > 0, got {text!r}")
    return int(mb * 1e6)


def check_file(path: str | Path) -> Path:
    """Return ``path`` as a :class:`Path` if it is a readable, non-empty file within the size limit.

    Raises:
        DataFormatError: the file does not exist, is a directory, is empty, is larger than
            :func:`max_file_bytes`, or its path cannot be followed (symlink loop, permissions).
    """
    p = Path(path)
    try:
        st = p.stat()
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise DataFormatError(p, "symbolic link loop") from None
        if err.errno in (errno.ENOENT, errno.ENOTDIR):
            raise DataFormatError(p, "no such file") from None
        raise DataFormatError(p, f"cannot read ({os.strerror(err.errno or 0)})") from None
    except ValueError as err:  # embedded NUL byte
        raise DataFormatError(p, f"bad path ({err})") from None
    if stat.S_ISDIR(st.st_mode):
        raise DataFormatError(p, "is a directory, expected a file")
    if not stat.S_ISREG(st.st_mode):
        raise DataFormatError(p, "not a regular file (a device, pipe or socket)")
    if st.st_size == 0:
        raise DataFormatError(p, "empty file")
    limit = max_file_bytes()
    if st.st_size > limit:
        raise DataFormatError(
            p,
            f"file is {st.st_size / 1e6:.1f} MB, above the {limit / 1e6:g} MB limit "
            f"(set {MAX_FILE_ENV} to raise it)",
        )
    if not os.access(p, os.R_OK):
        raise DataFormatError(p, "cannot read (permission denied)")
    return p


def check_positions(path: str | Path, positions: np.ndarray, names: Sequence[str]) -> None:
    """Raise unless every sample of ``positions`` ``(T, P, 3)`` (m) is missing (NaN) or plausible.

    Raises:
        DataFormatError: an infinite coordinate or one beyond :data:`MAX_COORDINATE` m; the
            message gives the point and the sample index.
    """
    if max_abs(positions) <= MAX_COORDINATE:
        return
    with np.errstate(invalid="ignore"):
        bad = np.isinf(positions) | (np.abs(positions) > MAX_COORDINATE)
    if bad.any():
        t, i, k = (int(v) for v in np.argwhere(bad)[0])
        raise DataFormatError(
            path,
            f"point {names[i]} at sample {t}: coordinate {positions[t, i, k]:.4g} m is beyond "
            f"{MAX_COORDINATE:g} m (not a human recording; check the units)",
        )


def to_frame(positions: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``positions @ matrix.T`` for ``(..., 3)`` positions (an einsum: no BLAS threads, fast for
    long recordings on a busy machine)."""
    return np.einsum("...j,ij->...i", positions, np.asarray(matrix, dtype=float))


def reader_frame_rate(path: str | Path, value: float, what: str = "frame rate") -> float:
    """A frame rate stated by a file, checked against (0, :data:`MAX_FRAME_RATE`] Hz."""
    try:
        return check_frame_rate(value, what)
    except InputError as err:
        raise DataFormatError(path, str(err)) from None


def merge_point_map(
    default: Mapping[str, str], override: Mapping[str, str] | None
) -> dict[str, str]:
    """Point map ``our point name -> source name``: ``default`` with the entries of ``override``
    added or replacing the default's for the same point (``None``: the default)."""
    return {**default, **(override or {})}


def check_point_names(points: Iterable[str], argument: str = "point_map") -> None:
    """Raise unless every key of a user's point map is one of our point names.

    Raises:
        InputError: names a key that is not in :data:`~eigenmotion.types.KNOWN_POINTS`.
    """
    from eigenmotion.types import KNOWN_POINTS

    unknown = [p for p in points if p not in KNOWN_POINTS]
    if unknown:
        raise InputError(
            f"{argument}: unknown point name(s) {unknown}; ours are {', '.join(KNOWN_POINTS)}"
        )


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
