"""C3D reader (through ``ezc3d``): marker trajectories mapped to our points, in metres, our frame.

* Markers: ``data.points`` ``(4, M, T)``, labels ``POINT:LABELS`` (+ ``LABELS2`` ...), unit
  ``POINT:UNITS`` (mm, cm or m), rate ``POINT:RATE`` (Hz).
* Labels may carry a subject prefix (``"Anna:LSHO"``): a map entry ``LSHO`` matches the part after
  the last ``':'`` (two subjects with the same marker make it ambiguous: name one in full).
* A point may be the mean of several markers (the wrist is the midpoint of ``LWRA`` and ``LWRB``).
* Missing samples stay NaN (gap filling belongs to preparation): a sample is missing when ezc3d
  gives NaN in any coordinate, its residual is negative (the C3D "invalid" flag), or all three
  coordinates are exactly 0 (how several writers store gaps). A mean of markers is missing where
  any of them is.
* Axes: ``up_axis``/``forward_axis`` name the lab axes that become our +z/+x (our y = z × x), as in
  :func:`eigenmotion.io._common.axes_matrix`. Lab frames vary; the default is z up, x forward.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io._common import (
    axes_matrix,
    check_file,
    check_point_names,
    check_positions,
    find_name,
    reader_frame_rate,
    require_arm,
    to_frame,
)
from eigenmotion.io.c3d_guard import C3dContent, check_structure, read_in_child
from eigenmotion.types import Recording

#: Length of one C3D ``POINT:UNITS`` unit in metres.
UNIT_SCALE: dict[str, float] = {"mm": 0.001, "cm": 0.01, "m": 1.0}

Markers = str | tuple[str, ...]


def _sided(side: str) -> dict[str, tuple[Markers, ...]]:
    s = side.upper()
    return {
        f"{side}_middle": (f"{s}FIN",),
        f"{side}_elbow": (f"{s}ELB",),
        f"{side}_shoulder": (f"{s}SHO",),
    }


#: Default point map for Plug-in-Gait style labels (also HDM05): our point -> candidates, the first
#: candidate whose markers are all present (and not all missing) wins; a tuple means the mean of its
#: markers. Plug-in-Gait has no thumb or pinky marker. The wrist falls back to one wrist marker.
DEFAULT_POINT_MAP: dict[str, tuple[Markers, ...]] = {
    **_sided("l"),
    **_sided("r"),
    "l_wrist": (("LWRA", "LWRB"), "LWRA", "LWRB"),
    "r_wrist": (("RWRA", "RWRB"), "RWRA", "RWRB"),
}


def _declared_frames(path: Path) -> int | None:
    """Frame count stated by the raw C3D header (words 4 and 5), or None if it cannot be read."""
    with path.open("rb") as f:
        header = f.read(512)
        if len(header) < 512 or header[0] < 1:
            return None
        f.seek((header[0] - 1) * 512 + 3)
        processor = f.read(1)
    endian = ">" if processor == bytes([86]) else "<"  # 84 Intel, 85 DEC, 86 MIPS (big endian)
    first, last = struct.unpack(endian + "HH", header[6:10])
    return last - first + 1 if last >= first >= 1 else None


def _units(path: Path, stated: str, units: str | None) -> float:
    if units is not None:
        if units not in UNIT_SCALE:
            raise InputError(f"units must be one of {', '.join(UNIT_SCALE)}, got {units!r}")
        return UNIT_SCALE[units]
    text = stated.strip().lower()
    if text not in UNIT_SCALE:
        raise DataFormatError(
            path,
            f"POINT:UNITS is {text[:20]!r}, expected one of {', '.join(UNIT_SCALE)}; pass units=",
        )
    return UNIT_SCALE[text]


def marker_positions(path: Path, content: C3dContent) -> np.ndarray:
    """Marker positions ``(T, M, 3)`` in file units and lab axes; missing samples NaN."""
    points = content.points
    if points.ndim != 3 or points.shape[0] < 3:
        raise DataFormatError(path, f"marker data of shape {points.shape}, expected (4, M, T)")
    xyz = points[:3].transpose(2, 1, 0).copy()
    missing = np.isnan(xyz).any(axis=-1) | (xyz == 0.0).all(axis=-1)
    residuals = content.residuals
    if residuals is not None and np.shape(residuals)[1:] == points.shape[1:]:
        missing |= (np.asarray(residuals)[0] < 0).T
    xyz[missing] = np.nan
    return xyz


def _markers_of(point: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, str):
        markers: tuple[Any, ...] = (value,)
    elif isinstance(value, Sequence):
        markers = tuple(value)
    else:
        markers = ()
    if not markers or not all(isinstance(m, str) for m in markers):
        raise InputError(f"point_map[{point!r}] must be a marker name or a list of them")
    return markers


def _mean(xyz: np.ndarray, indices: Sequence[int]) -> np.ndarray:
    return xyz[:, list(indices)].mean(axis=1)


def _resolve_default(path: Path, labels: list[str], xyz: np.ndarray) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for point, candidates in DEFAULT_POINT_MAP.items():
        for candidate in candidates:
            markers = _markers_of(point, candidate)
            indices = [find_name(path, labels, m, "marker") for m in markers]
            if None in indices:
                continue
            track = _mean(xyz, indices)
            if np.isfinite(track).any():
                out[point] = track
                break
    require_arm(path, out, labels, "marker")
    return out


def _resolve_explicit(
    path: Path, labels: list[str], xyz: np.ndarray, point_map: Mapping[str, Any]
) -> dict[str, np.ndarray]:
    if not point_map:
        raise InputError("point_map is empty")
    wanted = {point: _markers_of(point, value) for point, value in point_map.items()}
    indices = {p: [find_name(path, labels, m, "marker") for m in ms] for p, ms in wanted.items()}
    missing = [
        m for p, ms in wanted.items() for m, i in zip(ms, indices[p], strict=True) if i is None
    ]
    if missing:
        raise DataFormatError(path, f"marker(s) {missing} of point_map not in the file")
    out = {point: _mean(xyz, idx) for point, idx in indices.items()}
    empty = [f"{p} ({', '.join(wanted[p])})" for p, t in out.items() if not np.isfinite(t).any()]
    if empty:
        raise DataFormatError(path, f"no valid sample (all missing) for {', '.join(empty)}")
    return out


def read_c3d(
    path: str | Path,
    point_map: Mapping[str, str | Sequence[str]] | None = None,
    up_axis: str = "z",
    forward_axis: str = "x",
    units: str | None = None,
) -> Recording:
    """Read a C3D file's markers as our points, in metres in our frame.

    Args:
        path: the ``.c3d`` file.
        point_map: our point name -> marker label, or a list of labels meaning their mean. ``None``
            uses :data:`DEFAULT_POINT_MAP` (points without their markers, or whose markers are never
            valid, are left out, but one arm must be found). An explicit map must be complete:
            missing markers and markers with no valid sample raise.
        up_axis: lab axis that is our +z, e.g. ``"z"``, ``"y"``, ``"-x"``.
        forward_axis: lab axis that is our +x.
        units: override ``POINT:UNITS`` (``"mm"``, ``"cm"`` or ``"m"``); ``None`` reads it.
    Returns:
        Recording ``(T, P, 3)`` in m (NaN where a marker is missing), frame rate ``POINT:RATE`` in
        Hz, dataset ``"c3d:<stem>"``.
    Raises:
        DataFormatError: not a C3D file, empty, truncated, no markers or frames, unknown units, or
            markers of an explicit map missing / never valid; no arm found with the default map.
        InputError: bad axes, units or ``point_map``.
    """
    rotation = axes_matrix(up_axis, forward_axis)
    if point_map is not None:
        check_point_names(point_map)
    p = check_file(path)
    check_structure(p)
    content = read_in_child(p)
    labels = list(content.labels)
    xyz = marker_positions(p, content)
    n_frames, n_markers = xyz.shape[:2]
    if n_markers == 0:
        raise DataFormatError(p, "no markers (3-D points)")
    if n_frames == 0:
        raise DataFormatError(p, "no frames")
    declared = _declared_frames(p)
    if declared is not None and n_frames < declared:
        raise DataFormatError(
            p, f"truncated: the header declares {declared} frames, the file holds {n_frames}"
        )
    if len(labels) != n_markers:
        raise DataFormatError(p, f"{len(labels)} POINT:LABELS for {n_markers} markers")
    if np.isinf(xyz).any():
        raise DataFormatError(p, "infinite marker coordinate")
    scale = _units(p, content.units, units)
    rate = reader_frame_rate(p, content.rate, "POINT:RATE")
    tracks = (
        _resolve_default(p, labels, xyz)
        if point_map is None
        else _resolve_explicit(p, labels, xyz, point_map)
    )
    positions = to_frame(np.stack(list(tracks.values()), axis=1), rotation * scale)
    check_positions(p, positions, tuple(tracks))
    return Recording(
        positions=positions,
        point_names=tuple(tracks),
        frame_rate=rate,
        source=str(path),
        dataset=f"c3d:{p.stem}",
    )


__all__ = ["DEFAULT_POINT_MAP", "UNIT_SCALE", "marker_positions", "read_c3d"]
