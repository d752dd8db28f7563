"""The project's exception and warning types.

Every error a user can cause (a bad file, a bad argument, too little data for a model) is an
:class:`InputError`; the command line prints its message as one line and exits with status 2.
"""

from __future__ import annotations

from os import PathLike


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
        super().__init__(f"{self.path}: {problem}")


class DivergenceError(EigenmotionError):
    """A numerical integration left its valid range (non-finite state or runaway energy)."""


class ConditioningWarning(UserWarning):
    """A linear system was ill-conditioned and a regularised solution was used instead."""
