"""Generic CSV reader: one header row, one row per sample, three columns per point.

The user maps the axes by choosing the columns: ``columns["r_elbow"] = ("ex", "ey", "ez")`` says
which file columns hold our x (forward), y (left) and z (up) of the right elbow. When the file's axes
differ from ours by more than a permutation, ``axes`` gives a ``3x3`` matrix ``A`` applied to every
point: ``ours = A @ (x, y, z)_file`` (identity by default). Empty cells (and ``nan``) are gaps: the
point's whole sample is NaN (preparation fills gaps).
"""

from __future__ import annotations

import csv
import math
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io._common import check_file, require_finite
from eigenmotion.types import Recording

#: Length of one unit in metres.
UNIT_SCALE: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}


def parse_column_map(spec: str) -> dict[str, tuple[str, str, str]]:
    """Parse a command-line column map ``"r_shoulder=sx,sy,sz;r_elbow=ex,ey,ez"``.

    Returns:
        our point name -> (x, y, z) column names, in the order given.
    Raises:
        InputError: empty spec, an entry without ``=``, not exactly three column names, an empty
            name, or a point given twice.
    """
    out: dict[str, tuple[str, str, str]] = {}
    entries = [e.strip() for e in spec.split(";") if e.strip()]
    if not entries:
        raise InputError("column map is empty; expected POINT=X,Y,Z;POINT=X,Y,Z...")
    for entry in entries:
        point, sep, rest = entry.partition("=")
        point = point.strip()
        if not sep or not point:
            raise InputError(f"column map entry {entry!r}: expected POINT=X,Y,Z")
        names = [c.strip() for c in rest.split(",")]
        if len(names) != 3 or not all(names):
            raise InputError(
                f"column map entry {entry!r}: point {point!r} needs 3 column names (x,y,z), "
                f"got {rest.strip()!r}"
            )
        if point in out:
            raise InputError(f"column map: point {point!r} given twice")
        out[point] = (names[0], names[1], names[2])
    return out


def _check_columns(columns: Mapping[str, Sequence[str]]) -> dict[str, tuple[str, ...]]:
    if not columns:
        raise InputError("columns is empty: map at least one point to three column names")
    out = {}
    for point, names in columns.items():
        if (
            isinstance(names, str)
            or not isinstance(names, Sequence)
            or len(names) != 3
            or not all(isinstance(n, str) and n for n in names)
        ):
            raise InputError(f"columns[{point!r}] must be three column names (x, y, z)")
        out[point] = tuple(names)
    return out


def _check_axes(axes: ArrayLike | None) -> np.ndarray:
    if axes is None:
        return np.eye(3)
    a = np.asarray(axes, dtype=float)
    if a.shape != (3, 3) or not np.isfinite(a).all():
        raise InputError(f"axes must be a finite 3x3 matrix, got shape {a.shape}")
    return a


def _check_arguments(frame_rate: float, units: str, skip_rows: int) -> None:
    if isinstance(frame_rate, bool) or not isinstance(frame_rate, numbers.Real):
        raise InputError(f"frame_rate must be a number of Hz, got {frame_rate!r}")
    if not (math.isfinite(frame_rate) and frame_rate > 0):
        raise InputError(f"frame_rate must be > 0 Hz, got {frame_rate}")
    if units not in UNIT_SCALE:
        raise InputError(f"units must be one of {', '.join(UNIT_SCALE)}, got {units!r}")
    if isinstance(skip_rows, bool) or not isinstance(skip_rows, int) or skip_rows < 0:
        raise InputError(f"skip_rows must be an integer >= 0, got {skip_rows!r}")


def _number(path: Path, line: int, column: str, cell: str) -> float:
    text = cell.strip()
    if not text:
        return math.nan
    try:
        value = float(text)
    except ValueError:
        raise DataFormatError(
            path, f"line {line}, column {column!r}: {cell!r} is not a number"
        ) from None
    if math.isinf(value):
        raise DataFormatError(path, f"line {line}, column {column!r}: {cell!r} is not finite")
    return value


def _label(path: Path, line: int, column: str, cell: str) -> int:
    text = cell.strip()
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value.is_integer()):
        raise DataFormatError(
            path, f"line {line}, column {column!r}: label {cell!r} is not an integer"
        )
    return int(value)


def _read_rows(path: Path, delimiter: str, skip_rows: int) -> tuple[list[str], list]:
    """Header cells and the data rows as (line number, cells)."""
    try:
        with path.open(newline="", encoding="utf-8-sig") as f:
            reader = csv.reader(f, delimiter=delimiter)
            rows = [(reader.line_num, row) for row in reader]
    except UnicodeDecodeError:
        raise DataFormatError(path, "not a UTF-8 text file") from None
    except csv.Error as err:
        raise DataFormatError(path, f"CSV syntax error: {err}") from None
    rows = [(n, row) for n, row in rows[skip_rows:] if any(c.strip() for c in row)]
    if not rows:
        what = f"after skipping {skip_rows} rows" if skip_rows else "only blank lines"
        raise DataFormatError(path, f"empty file ({what})")
    (_, header), data = rows[0], rows[1:]
    if not data:
        raise DataFormatError(path, "header only: no data rows")
    return [c.strip() for c in header], data


def _column_index(path: Path, header: list[str], wanted: list[str]) -> dict[str, int]:
    missing = [c for c in dict.fromkeys(wanted) if c not in header]
    if missing:
        raise DataFormatError(path, f"column(s) {missing} not in the header {header}")
    repeated = [c for c in dict.fromkeys(wanted) if header.count(c) > 1]
    if repeated:
        raise DataFormatError(path, f"column(s) {repeated} appear more than once in the header")
    return {c: header.index(c) for c in wanted}


def read_csv(
    path: str | Path,
    columns: Mapping[str, Sequence[str]],
    frame_rate: float,
    units: str = "m",
    delimiter: str = ",",
    label_column: str | None = None,
    skip_rows: int = 0,
    axes: ArrayLike | None = None,
) -> Recording:
    """Read named points from a CSV file with a header row.

    Args:
        path: the file.
        columns: our point name -> the (x, y, z) column names, already in our axes (see module doc).
        frame_rate: samples per second, Hz (CSV files do not state it).
        units: ``"m"``, ``"cm"`` or ``"mm"``.
        delimiter: one character.
        label_column: optional column of integer segment labels (0 = unlabelled).
        skip_rows: rows before the header to skip.
        axes: optional ``3x3`` matrix from file axes to ours (default identity).
    Returns:
        Recording ``(T, P, 3)`` in m (NaN for empty cells), points in the order of ``columns``,
        dataset ``"csv:<stem>"``.
    Raises:
        InputError: bad ``columns``, ``frame_rate``, ``units``, ``skip_rows`` or ``axes``.
        DataFormatError: empty file, header only, missing columns, a non-numeric cell or a
            non-integer label (the message gives line and column), or a point with no sample.
    """
    wanted = _check_columns(columns)
    _check_arguments(frame_rate, units, skip_rows)
    matrix = _check_axes(axes)
    if len(delimiter) != 1:
        raise InputError(f"delimiter must be one character, got {delimiter!r}")
    p = check_file(path)
    header, data = _read_rows(p, delimiter, skip_rows)
    names = [c for cols in wanted.values() for c in cols]
    index = _column_index(p, header, names + ([label_column] if label_column else []))
    values = np.empty((len(data), len(names)))
    labels = np.zeros(len(data), dtype=int) if label_column else None
    for t, (line, row) in enumerate(data):
        if len(row) < len(header):
            raise DataFormatError(p, f"line {line}: {len(row)} cells, the header has {len(header)}")
        values[t] = [_number(p, line, c, row[index[c]]) for c in names]
        if labels is not None and label_column:
            labels[t] = _label(p, line, label_column, row[index[label_column]])
    positions = values.reshape(len(data), len(wanted), 3) * UNIT_SCALE[units]
    positions[np.isnan(positions).any(axis=-1)] = np.nan
    positions = positions @ matrix.T
    point_names = tuple(wanted)
    require_finite(p, positions, point_names)
    return Recording(
        positions=positions,
        point_names=point_names,
        frame_rate=float(frame_rate),
        labels=labels,
        source=str(path),
        dataset=f"csv:{p.stem}",
    )


__all__ = ["UNIT_SCALE", "parse_column_map", "read_csv"]
