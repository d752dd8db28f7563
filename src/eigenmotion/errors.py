"""The project's exception and warning types.

Every error a user can cause (a bad file, a bad argument, too little data for a model) is an
:class:`InputError`; the command line prints its message as one line and exits with status 2.
"""

from __future__ import annotations

from os import PathLike


def one_line(text: str) -> str:
    """``text`` printable on one line: control characters, newlines and undecodable bytes
    (surrogate escapes) are written as Python escapes (``\\n``, ``\\x00``, ``\\udcff``)."""
    if all(c.isprintable() for c in text):
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class EigenmotionError(Exception):
    """Base class of every error raised by eigenmotion."""


class InputError(EigenmotionError):
    """Bad input from the user: a file, an argument or data that cannot be used as given."""


class DataFormatError(InputError):
    """A file that cannot be read: names the file and what is wrong with it.

    Args:
        path: the offending file.
        problem: what is wrong, in a few words (e.g. ``"line 7: expected 18 numbers, got 12"``).
    """

    def __init__(self, path: str | PathLike[str], problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{one_line(self.path)}: {one_line(problem)}")


class GapError(InputError):
    """Samples are missing over a run too long (or too close to an end) to be filled.

    Attributes:
        point: the point's name.
        frames: ``(first, last)`` frame of the gap, inclusive.
    """

    def __init__(self, message: str, point: str, frames: tuple[int, int]) -> None:
        self.point = point
        self.frames = frames
        super().__init__(message)


class DivergenceError(EigenmotionError):
    """A numerical integration left its valid range (non-finite state or runaway energy)."""


class GapWarning(UserWarning):
    """Part of the data was skipped because samples are missing (a gap too long to fill)."""


class ConditioningWarning(UserWarning):
    """A linear system was ill-conditioned and a regularised solution was used instead."""
