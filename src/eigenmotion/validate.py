"""Argument checks shared by every numeric entry point: finite, in range, right shape.

Each check raises :class:`~eigenmotion.errors.InputError` naming the argument, so a bad call gives
one line instead of a numpy, scipy or MuJoCo exception (or, worse, a silently wrong result).

Plausibility limits of human motion data (no recording of a person exceeds them):
:data:`MAX_COORDINATE` and :data:`MAX_FRAME_RATE`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from eigenmotion.errors import InputError

#: Largest distance of a recorded point from the origin, m.
MAX_COORDINATE = 100.0
#: Largest plausible frame rate of a motion recording, Hz.
MAX_FRAME_RATE = 10_000.0
#: Longest duration of one motion or simulation, s (a day).
MAX_DURATION = 86_400.0
#: Shortest duration of one generated or tracked motion, s (no arm moves in less).
MIN_MOTION_DURATION = 0.01


def max_abs(a: np.ndarray) -> float:
    """Largest magnitude in ``a``, ignoring NaN (0 for an empty or all-NaN array; inf if any)."""
    if a.size == 0:
        return 0.0
    m = float(np.fmax.reduce(np.abs(a), axis=None))
    return 0.0 if math.isnan(m) else m


def finite_within(a: np.ndarray, limit: float) -> bool:
    """Whether every element of ``a`` is finite and at most ``limit`` in magnitude (one pass)."""
    return a.size == 0 or bool(np.abs(a).max() <= limit)  # NaN compares False


def number(
    value: Any,
    name: str,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a finite float in the range ``[low, high]`` (ends open where asked).

    Raises:
        InputError: not a real number (bools are refused), not finite, or out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating)):
        raise InputError(f"{name} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InputError(f"{name} must be finite, got {x}")
    below = x <= low if low_open else x < low
    above = x >= high if high_open else x > high
    if below or above:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        raise InputError(f"{name} must be in {lo}{low:g}, {high:g}{hi}, got {x:g}")
    return x


def positive(value: Any, name: str, high: float = math.inf) -> float:
    """A finite number in ``(0, high]``."""
    return number(value, name, 0.0, high, low_open=True)


def integer(value: Any, name: str, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int in ``[low, high]`` (bools and non-integral numbers are refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        raise InputError(
            f"{name} must be in [{'-inf' if low is None else low}, "
            f"{'inf' if high is None else high}], got {n}"
        )
    return n


def check_frame_rate(value: Any, name: str = "frame_rate") -> float:
    """A frame rate in (0, :data:`MAX_FRAME_RATE`] Hz."""
    return positive(value, f"{name} (Hz)", MAX_FRAME_RATE)


def duration(
    value: Any, name: str = "duration", minimum: float = 0.0, maximum: float = MAX_DURATION
) -> float:
    """A duration in s: finite, > ``minimum`` and at most ``maximum`` (default a day)."""
    return number(value, f"{name} (s)", minimum, maximum, low_open=True)


def motion_duration(value: Any, name: str = "duration") -> float:
    """The duration of one motion, s: at least :data:`MIN_MOTION_DURATION`, at most an hour."""
    return number(value, f"{name} (s)", MIN_MOTION_DURATION, 3600.0)


def array(
    value: Any,
    name: str,
    shape: Sequence[int | None] | None = None,
    *,
    allow_nan: bool = False,
    limit: float | None = None,
) -> np.ndarray:
    """``value`` as a float array, checked.

    Args:
        value: anything ``np.asarray`` turns into numbers.
        name: the argument, for the message.
        shape: expected shape; ``None`` entries match any length.
        allow_nan: NaN (a missing sample) allowed; infinity never is.
        limit: largest allowed magnitude of an element.
    Raises:
        InputError: not numeric, wrong shape, non-finite or too large.
    """
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            f"{name} must be an array of numbers, got {type(value).__name__}"
        ) from None
    if shape is not None and (
        a.ndim != len(shape)
        or any(w is not None and w != n for w, n in zip(shape, a.shape, strict=True))
    ):
        want = "(" + ", ".join("n" if w is None else str(w) for w in shape)
        want += ",)" if len(shape) == 1 else ")"
        raise InputError(f"{name} must have shape {want}, got {a.shape}")
    if allow_nan:
        if np.isinf(a).any():
            raise InputError(f"{name} must be finite or NaN")
        big = max_abs(a)
    else:
        big = float(np.abs(a).max()) if a.size else 0.0  # one pass: NaN and inf show here
        if not math.isfinite(big):
            raise InputError(f"{name} must be finite")
    if limit is not None and big > limit:
        raise InputError(f"{name}: values beyond {limit:g} (got {big:.3g})")
    return a


def positions(value: Any, name: str, shape: Sequence[int | None] | None = None) -> np.ndarray:
    """Point positions in m: finite and within :data:`MAX_COORDINATE` of the origin."""
    return array(value, f"{name} (m)", shape, limit=MAX_COORDINATE)


__all__ = [
    "MAX_COORDINATE",
    "MAX_DURATION",
    "MAX_FRAME_RATE",
    "MIN_MOTION_DURATION",
    "array",
    "check_frame_rate",
    "duration",
    "finite_within",
    "integer",
    "max_abs",
    "motion_duration",
    "number",
    "positions",
    "positive",
]
