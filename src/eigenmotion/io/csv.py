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
import re
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TextIO

import numpy as np
from numpy.typing import ArrayLike

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io._common import (
    check_file,
    check_point_names,
    check_positions,
    require_finite,
    to_frame,
)
from eigenmotion.io._table import check_line, loadtxt, no_infinity, read_table
from eigenmotion.types import Recording
from eigenmotion.validate import check_frame_rate, integer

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
    _check_columns(out, "column map")
    return out


def _check_columns(
    columns: Mapping[str, Sequence[str]], argument: str = "columns"
) -> dict[str, tuple[str, ...]]:
    """Our point -> three distinct column names; every point ours, no column used twice."""
    if not isinstance(columns, Mapping) or not columns:
        raise InputError(f"{argument} is empty: map at least one point to three column names")
    out = {}
    for point, names in columns.items():
        if (
            isinstance(names, str)
            or not isinstance(names, Sequence)
            or len(names) != 3
            or not all(isinstance(n, str) and n for n in names)
        ):
            raise InputError(f"{argument}[{point!r}] must be three column names (x, y, z)")
        out[point] = tuple(names)
    check_point_names(out, argument)
    used = [n for names in out.values() for n in names]
    repeated = sorted({n for n in used if used.count(n) > 1})
    if repeated:
        raise InputError(f"{argument}: column(s) {repeated} used more than once")
    return out


def _check_axes(axes: ArrayLike | None) -> np.ndarray:
    if axes is None:
        return np.eye(3)
    a = np.asarray(axes, dtype=float)
    if a.shape != (3, 3) or not np.isfinite(a).all():
        raise InputError(f"axes must be a finite 3x3 matrix, got shape {a.shape}")
    return a


def _check_arguments(frame_rate: float, units: str, skip_rows: int) -> None:
    check_frame_rate(frame_rate)
    if units not in UNIT_SCALE:
        raise InputError(f"units must be one of {', '.join(UNIT_SCALE)}, got {units!r}")
    integer(skip_rows, "skip_rows", 0)


#: Largest magnitude of a segment label (labels are stored as 32-bit integers).
MAX_LABEL = 2**31 - 1


def _number(path: Path, line: int, column: str, cell: str) -> float:
    text = cell.strip()
    if not text:
        return math.nan
    try:
        value = float(text)
    except ValueError:
        value = None
    if value is None or math.isinf(value):
        what = "is not a number" if value is None else "is not finite"
        raise DataFormatError(path, f"line {line}, column {column!r}: {cell[:24]!r} {what}")
    return value


def _label(path: Path, line: int, column: str, cell: str) -> int:
    text = cell.strip()
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value.is_integer() and abs(value) <= MAX_LABEL):
        raise DataFormatError(
            path, f"line {line}, column {column!r}: label {cell[:24]!r} is not an integer"
        )
    return int(value)


def _header(
    path: Path, lines: Iterator[str], delimiter: str, skip_rows: int
) -> tuple[list[str], int]:
    """The header cells and the line number after it (skipping ``skip_rows`` and blank lines)."""
    n = 0
    for line in lines:
        n += 1
        if n <= skip_rows or not check_line(path, n, line).strip():
            continue
        try:
            header = next(csv.reader([line], delimiter=delimiter))
        except (csv.Error, StopIteration) as err:
            raise DataFormatError(
                path, f"line {n}: CSV syntax error in the header ({err})"
            ) from None
        return [c.strip() for c in header], n + 1
    what = f"after skipping {skip_rows} rows" if skip_rows else "only blank lines"
    raise DataFormatError(path, f"empty file ({what})")


def _column_index(path: Path, header: list[str], wanted: list[str]) -> dict[str, int]:
    missing = [c for c in dict.fromkeys(wanted) if c not in header]
    if missing:
        raise DataFormatError(path, f"column(s) {missing[:8]} not in the header {header[:40]}")
    counts = Counter(header)
    repeated = [c for c in dict.fromkeys(wanted) if counts[c] > 1]
    if repeated:
        raise DataFormatError(path, f"column(s) {repeated} appear more than once in the header")
    return {c: header.index(c) for c in wanted}


_EMPTY_CELL = {
    d: re.compile(f"(^|{re.escape(d)})(?=[ \\t]*({re.escape(d)}|\\r?$))", re.M) for d in ",;\t|"
}


def _fast_rows(lines: list[str] | TextIO, delimiter: str, use: list[int]) -> np.ndarray | None:
    """numpy parse of a chunk (or the whole file) without quotes (empty cells -> NaN), None where
    it does not apply."""
    if not isinstance(lines, list):
        return loadtxt(lines, None, delimiter, use)
    text = "".join(lines)
    if '"' in text:
        return None
    a = loadtxt(lines, None, delimiter, use)
    if a is None and delimiter in _EMPTY_CELL:
        a = loadtxt(_EMPTY_CELL[delimiter].sub(r"\1nan", text).splitlines(), None, delimiter, use)
    return a


def _slow_rows(
    path: Path,
    first: int,
    lines: list[str],
    delimiter: str,
    n_header: int,
    names: list[str],
    index: dict[str, int],
    label_column: str | None,
) -> np.ndarray:
    """Line-by-line parse of a chunk with the csv module (quotes), precise errors."""
    out = []
    try:
        for k, line in enumerate(lines):
            check_line(path, first + k, line)
        reader = csv.reader(lines, delimiter=delimiter)
        for row in reader:
            line = first + reader.line_num - 1
            if not any(c.strip() for c in row):
                continue
            if len(row) < n_header:
                raise DataFormatError(
                    path, f"line {line}: {len(row)} cells, the header has {n_header}"
                )
            values = [_number(path, line, c, row[index[c]]) for c in names]
            if label_column:
                values.append(float(_label(path, line, label_column, row[index[label_column]])))
            out.append(values)
    except csv.Error as err:
        raise DataFormatError(path, f"CSV syntax error near line {first}: {err}") from None
    return np.asarray(out, dtype=float).reshape(-1, len(names) + bool(label_column))


def _labels_ok(a: np.ndarray, n_values: int) -> bool:
    lab = a[:, n_values:]
    return bool(np.all(np.isfinite(lab) & (lab == np.round(lab)) & (np.abs(lab) <= MAX_LABEL)))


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
    names = [c for cols in wanted.values() for c in cols]
    try:
        with p.open(newline="", encoding="utf-8-sig") as f:
            header, first = _header(p, iter(f.readline, ""), delimiter, skip_rows)
            index = _column_index(p, header, names + ([label_column] if label_column else []))
            use = [index[c] for c in names] + ([index[label_column]] if label_column else [])
            table = read_table(
                f,
                first,
                lambda lines: _fast_rows(lines, delimiter, use),
                lambda start, lines: _slow_rows(
                    p, start, lines, delimiter, len(header), names, index, label_column
                ),
                len(use),
                accept=lambda a: no_infinity(a[:, : len(names)]) and _labels_ok(a, len(names)),
            )
    except UnicodeDecodeError:
        raise DataFormatError(p, "not a UTF-8 text file") from None
    if not table.shape[0]:
        raise DataFormatError(p, "header only: no data rows")
    values = table[:, : len(names)]
    labels = table[:, len(names)].astype(np.int64) if label_column else None
    positions = values.reshape(-1, len(wanted), 3) * UNIT_SCALE[units]
    del table, values
    if np.isnan(positions).any():
        positions[np.isnan(positions).any(axis=-1)] = np.nan
    positions = to_frame(positions, matrix)
    point_names = tuple(wanted)
    check_positions(p, positions, point_names)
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
