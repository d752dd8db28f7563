"""The BVH file format: the skeleton and motion data types and a streaming, iterative parser.

The HIERARCHY is parsed with an explicit stack (any nesting depth, linear time in the number of
joints); the MOTION rows are read in bounded chunks by numpy (see :mod:`eigenmotion.io._table`),
so a large file costs about the memory of its channel values. Errors name the file and the line.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np

from eigenmotion.errors import DataFormatError
from eigenmotion.io._common import check_file
from eigenmotion.io._table import all_finite, check_line, loadtxt, number, read_table
from eigenmotion.validate import MAX_FRAME_RATE

CHANNELS = tuple(f"{a}{kind}" for kind in ("position", "rotation") for a in "XYZ")
#: More joints than any skeleton has (a hand-tracked body has a few hundred).
MAX_JOINTS = 10_000

# ----------------------------------------------------------------------------------------------
# Model: the skeleton; data: the channel values.


@dataclass(frozen=True)
class BvhJoint:
    """One joint or End Site of a BVH hierarchy.

    Attributes:
        name: joint name; End Sites are ``<Parent>_End``.
        parent: index of the parent joint, -1 for a root.
        offset: ``(3,)`` offset from the parent, file units and axes.
        channels: channel names in file order (``()`` for End Sites and fixed joints).
        first_channel: column of the first channel in a frame row.
        end_site: whether this is an End Site.
    """

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]
    first_channel: int
    end_site: bool = False


@dataclass(frozen=True)
class BvhSkeleton:
    """A BVH hierarchy: joints in file order (every parent before its children)."""

    joints: tuple[BvhJoint, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def n_channels(self) -> int:
        return sum(len(j.channels) for j in self.joints)


@dataclass(frozen=True)
class BvhMotion:
    """The MOTION section.

    Attributes:
        values: ``(T, C)`` channel values per frame: file units and degrees.
        frame_time: seconds per frame.
    """

    values: np.ndarray
    frame_time: float


# ----------------------------------------------------------------------------------------------
# Parsing


class _Tokens:
    """Whitespace tokens of the HIERARCHY section with their 1-based line numbers, read lazily.

    Stops at the line ``MOTION`` (:attr:`motion_found`); the line iterator then continues with the
    MOTION section.
    """

    def __init__(self, path: Path, lines: Iterator[tuple[int, str]]) -> None:
        self.path = path
        self._lines = lines
        self._pending: list[tuple[str, int]] = []
        self._pos = 0
        self.motion_found = False
        self.any_text = False

    def _fill(self) -> bool:
        while self._pos >= len(self._pending):
            if self.motion_found:
                return False
            item = next(self._lines, None)
            if item is None:
                return False
            n, line = item
            if line.strip():
                self.any_text = True
            if line.strip() == "MOTION":
                self.motion_found = True
                return False
            self._pending = [(tok, n) for tok in check_line(self.path, n, line).split()]
            self._pos = 0
        return True

    def peek(self) -> str | None:
        return self._pending[self._pos][0] if self._fill() else None

    def next(self, what: str) -> tuple[str, int]:
        if not self._fill():
            raise DataFormatError(self.path, f"unexpected end of HIERARCHY, expected {what}")
        item = self._pending[self._pos]
        self._pos += 1
        return item

    def expect(self, word: str) -> int:
        tok, line = self.next(repr(word))
        if tok != word:
            raise DataFormatError(self.path, f"line {line}: expected {word!r}, got {tok[:40]!r}")
        return line

    def number(self, what: str) -> float:
        tok, line = self.next(what)
        return number(self.path, line, tok, what, allow_nan=False)


@dataclass
class _Open:
    """A joint whose braces are open."""

    index: int
    name: str
    open_line: int
    offset: np.ndarray | None = None
    channels: tuple[str, ...] | None = None
    n_ends: int = 0
    children: list[int] = field(default_factory=list)


class _HierarchyParser:
    def __init__(self, tokens: _Tokens) -> None:
        self.t = tokens
        self.path = tokens.path
        self.joints: list[BvhJoint] = []
        self.n_channels = 0

    def parse(self) -> BvhSkeleton:
        tok, line = self.t.next("'HIERARCHY'")
        if tok != "HIERARCHY":
            raise DataFormatError(
                self.path, f"line {line}: no HIERARCHY section (found {tok[:40]!r})"
            )
        if self.t.peek() != "ROOT":
            tok, line = self.t.next("'ROOT'")
            raise DataFormatError(self.path, f"line {line}: expected 'ROOT', got {tok[:40]!r}")
        while self.t.peek() == "ROOT":
            self.t.next("'ROOT'")
            self._joints(parent=-1)
        if self.t.peek() is not None:
            tok, line = self.t.next("")
            hint = " (unbalanced braces)" if tok in "{}" else ""
            raise DataFormatError(self.path, f"line {line}: unexpected {tok[:40]!r}{hint}")
        counts = Counter(j.name for j in self.joints)
        dup = sorted(n for n, c in counts.items() if c > 1)
        if dup:
            shown = ", ".join(repr(n[:40]) for n in dup[:5]) + (", ..." if len(dup) > 5 else "")
            raise DataFormatError(self.path, f"duplicate joint name(s) [{shown}]")
        return BvhSkeleton(tuple(self.joints))

    def _open(self, parent: int) -> _Open:
        name, line = self.t.next("a joint name")
        if name in ("{", "}"):
            raise DataFormatError(self.path, f"line {line}: joint without a name")
        open_line = self.t.expect("{")
        if len(self.joints) >= MAX_JOINTS:
            raise DataFormatError(
                self.path, f"line {line}: more than {MAX_JOINTS} joints (not a body skeleton)"
            )
        self.joints.append(BvhJoint(name, parent, np.zeros(3), (), self.n_channels))
        return _Open(len(self.joints) - 1, name, open_line)

    def _joints(self, parent: int) -> None:
        """One joint and everything inside its braces, with an explicit stack (no recursion)."""
        stack = [self._open(parent)]
        while stack:
            j = stack[-1]
            if self.t.peek() is None:
                raise DataFormatError(
                    self.path,
                    f"unbalanced braces: joint {j.name[:40]!r} opened at line {j.open_line} is "
                    "never closed",
                )
            tok, line = self.t.next("")
            if tok == "}":
                self._close(stack.pop())
            elif tok == "OFFSET":
                if j.offset is not None:
                    raise DataFormatError(self.path, f"line {line}: second OFFSET in {j.name!r}")
                j.offset = self._offset()
            elif tok == "CHANNELS":
                if j.channels is not None:
                    raise DataFormatError(self.path, f"line {line}: second CHANNELS in {j.name!r}")
                if len(self.joints) != j.index + 1:
                    raise DataFormatError(
                        self.path, f"line {line}: CHANNELS of {j.name!r} after its child joints"
                    )
                j.channels = self._channels(line)
            elif tok == "JOINT":
                stack.append(self._open(j.index))
            elif tok == "End":
                j.n_ends += 1
                self._end_site(j.index, j.name, j.n_ends)
            else:
                raise DataFormatError(
                    self.path, f"line {line}: unexpected {tok[:40]!r} in {j.name[:40]!r}"
                )

    def _close(self, j: _Open) -> None:
        if j.offset is None:
            raise DataFormatError(
                self.path, f"joint {j.name[:40]!r} (line {j.open_line}) has no OFFSET"
            )
        old = self.joints[j.index]
        self.joints[j.index] = BvhJoint(
            j.name, old.parent, j.offset, j.channels or (), old.first_channel
        )

    def _offset(self) -> np.ndarray:
        return np.array([self.t.number("OFFSET value") for _ in range(3)])

    def _channels(self, line: int) -> tuple[str, ...]:
        tok, _ = self.t.next("the channel count")
        try:
            count = int(tok)
        except ValueError:
            count = -1
        if count < 0 or count > 6:
            raise DataFormatError(
                self.path, f"line {line}: bad CHANNELS count {tok!r} (expected 0 to 6)"
            )
        names = []
        for _ in range(count):
            if self.t.peek() in (None, "{", "}", "JOINT", "End", "OFFSET", "CHANNELS"):
                raise DataFormatError(
                    self.path, f"line {line}: CHANNELS count {count} but {len(names)} channel names"
                )
            name, n = self.t.next("a channel name")
            if name not in CHANNELS:
                raise DataFormatError(
                    self.path, f"line {n}: unknown channel {name!r} (expected one of {CHANNELS})"
                )
            if name in names:
                raise DataFormatError(self.path, f"line {n}: channel {name!r} repeated")
            names.append(name)
        if self.t.peek() in CHANNELS:
            raise DataFormatError(
                self.path, f"line {line}: CHANNELS count {count} but more channel names follow"
            )
        self.n_channels += count
        return tuple(names)

    def _end_site(self, parent: int, parent_name: str, n: int) -> None:
        site_line = self.t.expect("Site")
        if len(self.joints) >= MAX_JOINTS:
            raise DataFormatError(
                self.path, f"line {site_line}: more than {MAX_JOINTS} joints (not a body skeleton)"
            )
        open_line = self.t.expect("{")
        offset: np.ndarray | None = None
        while True:
            if self.t.peek() is None:
                raise DataFormatError(
                    self.path,
                    f"unbalanced braces: End Site of {parent_name!r} opened at line "
                    f"{open_line} is never closed",
                )
            tok, line = self.t.next("")
            if tok == "}":
                break
            if tok == "OFFSET" and offset is None:
                offset = self._offset()
            else:
                raise DataFormatError(
                    self.path, f"line {line}: unexpected {tok!r} in End Site of {parent_name!r}"
                )
        if offset is None:
            raise DataFormatError(self.path, f"line {open_line}: End Site without OFFSET")
        name = f"{parent_name}_End" if n == 1 else f"{parent_name}_End{n}"
        self.joints.append(BvhJoint(name, parent, offset, (), self.n_channels, end_site=True))


def _motion_header(path: Path, lines: Iterator[tuple[int, str]], key: str) -> tuple[str, int]:
    for n, line in lines:
        text = line.strip()
        if not text:
            continue
        if not text.startswith(key):
            raise DataFormatError(path, f"line {n}: expected {key!r}, got {text[:40]!r}")
        return text[len(key) :].strip(), n
    raise DataFormatError(path, f"MOTION section has no {key!r} line")


def _frame_time(path: Path, text: str, n: int) -> float:
    try:
        frame_time = float(text)
    except ValueError:
        raise DataFormatError(
            path, f"line {n}: 'Frame Time:' {text[:40]!r} is not a number"
        ) from None
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise DataFormatError(path, f"line {n}: 'Frame Time:' must be > 0 s, got {text[:40]!r}")
    if 1.0 / frame_time > MAX_FRAME_RATE:
        raise DataFormatError(
            path,
            f"line {n}: 'Frame Time:' {text[:40]} s is a frame rate above "
            f"{MAX_FRAME_RATE:g} Hz (not a motion recording)",
        )
    return frame_time


def _rows(path: Path, first: int, lines: list[str], n_channels: int) -> np.ndarray:
    """Line-by-line parse of a chunk of frame rows (precise errors)."""
    rows = []
    for n, line in enumerate(lines, start=first):
        values = check_line(path, n, line).split()
        if not values:
            continue
        if len(values) != n_channels:
            raise DataFormatError(
                path, f"line {n}: expected {n_channels} channel values, got {len(values)}"
            )
        rows.append(
            [number(path, n, v, f"value {k}", allow_nan=False) for k, v in enumerate(values, 1)]
        )
    return np.asarray(rows, dtype=float).reshape(-1, n_channels)


def _parse_motion(
    path: Path, fh: TextIO, lines: Iterator[tuple[int, str]], n_channels: int
) -> BvhMotion:
    """The MOTION section; ``lines`` numbers the lines of ``fh`` (read by ``readline``)."""
    text, n = _motion_header(path, lines, "Frames:")
    try:
        n_frames = int(text)
    except ValueError:
        raise DataFormatError(
            path, f"line {n}: 'Frames:' {text[:40]!r} is not an integer"
        ) from None
    if n_frames <= 0:
        raise DataFormatError(path, f"line {n}: no frames (Frames: {text[:40]})")
    text, n = _motion_header(path, lines, "Frame Time:")
    frame_time = _frame_time(path, text, n)
    values = read_table(
        fh,
        n + 1,
        lambda chunk: loadtxt(chunk, n_channels),
        lambda first, chunk: _rows(path, first, chunk, n_channels),
        n_channels,
        accept=all_finite,
    )
    if values.shape[0] < n_frames:
        raise DataFormatError(
            path, f"truncated: 'Frames:' says {n_frames} frames, the file has {values.shape[0]}"
        )
    if values.shape[0] > n_frames:
        raise DataFormatError(path, f"{values.shape[0]} frame rows but 'Frames:' says {n_frames}")
    return BvhMotion(values, frame_time)


def parse_bvh(path: str | Path) -> tuple[BvhSkeleton, BvhMotion]:
    """Parse a BVH file into its skeleton (model) and channel values (data).

    Raises:
        DataFormatError: the file is empty or malformed; the message names the file and, where it
            helps, the line.
    """
    p = check_file(path)
    with p.open("r", encoding="utf-8", errors="replace", newline=None) as fh:
        lines = enumerate(iter(fh.readline, ""), start=1)
        tokens = _Tokens(p, lines)
        if tokens.peek() is None and not tokens.motion_found:
            raise DataFormatError(p, "empty file (only white space)")
        skeleton = _HierarchyParser(tokens).parse()
        if not tokens.motion_found:
            raise DataFormatError(p, "no MOTION section")
        if skeleton.n_channels == 0:
            raise DataFormatError(p, "the hierarchy has no channels")
        return skeleton, _parse_motion(p, fh, lines, skeleton.n_channels)


__all__ = ["CHANNELS", "MAX_JOINTS", "BvhJoint", "BvhMotion", "BvhSkeleton", "parse_bvh"]
