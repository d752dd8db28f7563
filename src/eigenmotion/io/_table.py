"""Bounded, fast reading of numeric text tables: the rows of ROAG, OpenPose, CSV and BVH files.

Lines are read in chunks of :data:`CHUNK_LINES`. Each chunk is parsed by numpy's C parser (the fast
path); when that fails or the result breaks a reader's rule (an infinite value, a wrong field
count ...), the chunk is parsed again line by line by the reader's own row parser, which raises the
precise error (file, line, value). Memory stays near the size of the resulting array, and no line
is held longer than its chunk.

Missing samples: a cell ``nan`` (any case) reads as NaN, a gap; ``inf`` and text are errors.
"""

from __future__ import annotations

import io
import math
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from itertools import islice
from pathlib import Path
from typing import TextIO

import numpy as np

from eigenmotion.errors import DataFormatError

#: Lines per chunk (a few MB of text).
CHUNK_LINES = 32768
#: Longest line parsed line by line, characters (no motion-capture row comes near it).
MAX_LINE = 1 << 20

#: ``fast(lines) -> array or None`` and ``slow(first_line_number, lines) -> array``.
FastParser = Callable[[list[str]], np.ndarray | None]
SlowParser = Callable[[int, list[str]], np.ndarray]


def loadtxt(
    lines: Sequence[str] | TextIO,
    n_fields: int | None,
    delimiter: str | None = None,
    usecols: Sequence[int] | None = None,
) -> np.ndarray | None:
    """numpy's parser on ``lines``: a ``(rows, n)`` float array, or None if it fails or if rows
    do not have ``n_fields`` fields (checked only without ``usecols``)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            a = np.loadtxt(
                lines,
                dtype=float,
                delimiter=delimiter,
                usecols=usecols,
                comments=None,
                ndmin=2,
                encoding=None,
            )
    except (ValueError, TypeError, IndexError, OverflowError):
        return None
    if a.shape[0] == 0:
        return None
    if usecols is None and n_fields is not None and a.shape[1] != n_fields:
        return None
    return a


def check_line(path: Path, line_number: int, line: str) -> str:
    """``line``, or an error if it is longer than :data:`MAX_LINE` (a file without line breaks)."""
    if len(line) > MAX_LINE:
        raise DataFormatError(
            path, f"line {line_number}: {len(line)} characters, more than {MAX_LINE} in one line"
        )
    return line


def number(path: Path, line: int, text: str, what: str, allow_nan: bool = True) -> float:
    """One cell as a float: ``nan`` is a gap (if allowed); infinity and text raise."""
    try:
        value = float(text)
    except ValueError:
        raise DataFormatError(path, f"line {line}: {what} {text[:24]!r} is not a number") from None
    if math.isinf(value) or (math.isnan(value) and not allow_nan):
        raise DataFormatError(path, f"line {line}: {what} {text[:24]!r} is not finite")
    return value


def read_table(
    lines: Iterable[str] | TextIO,
    first_line: int,
    fast: FastParser,
    slow: SlowParser,
    n_columns: int,
    accept: Callable[[np.ndarray], bool] | None = None,
) -> np.ndarray:
    """All rows of ``lines`` as a ``(rows, n_columns)`` float array.

    Args:
        lines: the data lines, the first being line ``first_line`` (1-based). An open text file
            (positioned by ``readline``, not iteration) is first parsed whole by ``fast``; if that
            fails it is read again from the same place in chunks.
        fast: the numpy parse of a chunk (a list of lines, or the whole open file), None where it
            fails.
        slow: the reader's line-by-line parse of a chunk (skips blank lines, raises on bad ones).
        n_columns: columns of the result.
        accept: extra rule on a fast-parsed chunk (e.g. no infinity); False -> the slow parse.
    """
    if isinstance(lines, io.TextIOBase) and lines.seekable():
        start_at = lines.tell()
        whole = fast(lines)  # type: ignore[arg-type]
        if whole is not None and (accept is None or accept(whole)):
            return whole
        del whole
        lines.seek(start_at)
    chunks: list[np.ndarray] = []
    it: Iterator[str] = iter(lines)
    start = first_line
    while True:
        chunk = list(islice(it, CHUNK_LINES))
        if not chunk:
            break
        a = fast(chunk)
        if a is None or (accept is not None and not accept(a)):
            a = slow(start, chunk)
        if a.size:
            chunks.append(a)
        start += len(chunk)
        del chunk
    if not chunks:
        return np.empty((0, n_columns))
    return chunks[0] if len(chunks) == 1 else np.concatenate(chunks)


def no_infinity(a: np.ndarray) -> bool:
    """Fast-path rule: no infinite value (NaN gaps are fine)."""
    return not np.isinf(a).any()


def all_finite(a: np.ndarray) -> bool:
    """Fast-path rule: every value finite."""
    return bool(np.isfinite(a).all())


__all__ = [
    "CHUNK_LINES",
    "MAX_LINE",
    "all_finite",
    "check_line",
    "loadtxt",
    "no_infinity",
    "number",
    "read_table",
]
