"""Error measures on normalised time: ``curve_error`` against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.evaluate.metrics import curve_error, path_error, rms, rms_per_axis

TAU = np.linspace(0.0, 1.0, 51)


def _line(direction: np.ndarray) -> np.ndarray:
    return np.outer(TAU, direction)


def test_identical_curves_have_no_error() -> None:
    c = np.stack([np.sin(TAU), TAU**2, np.cos(3 * TAU)], axis=1)
    e = curve_error(c, 2.0, c, 2.0)
    assert e.position == 0.0 and e.velocity == 0.0
    assert np.all(e.position_per_axis == 0.0) and np.all(e.velocity_per_axis == 0.0)


def test_constant_offset_is_a_position_error_only() -> None:
    ref = _line(np.array([0.3, 0.0, 0.1]))
    e = curve_error(ref + [0.03, -0.04, 0.0], 1.5, ref, 1.5)
    assert e.position == pytest.approx(0.05)  # |(3, -4, 0)| cm
    np.testing.assert_allclose(e.position_per_axis, [0.03, 0.04, 0.0], atol=1e-12)
    assert e.velocity == pytest.approx(0.0, abs=1e-12)


def test_same_path_at_another_duration_is_a_velocity_error_only() -> None:
    """A straight 0.3 m line in 1 s against the same line in 2 s: speeds 0.3 and 0.15 m/s."""
    ref = _line(np.array([0.3, 0.0, 0.0]))
    e = curve_error(ref, 1.0, ref, 2.0)
    assert e.position == 0.0
    assert e.velocity == pytest.approx(0.15)
    np.testing.assert_allclose(e.velocity_per_axis, [0.15, 0.0, 0.0], atol=1e-12)


def test_a_curve_is_resampled_to_the_reference_frames() -> None:
    ref = _line(np.array([0.0, 0.2, 0.0]))
    coarse = np.outer(np.linspace(0.0, 1.0, 11), [0.0, 0.2, 0.0])
    e = curve_error(coarse, 1.0, ref, 1.0)
    assert e.position == pytest.approx(0.0, abs=1e-12)
    assert e.position_per_axis.shape == (3,)


def test_bad_shapes_are_input_errors() -> None:
    with pytest.raises(InputError, match=r"\(f, 3\)"):
        curve_error(np.zeros((5, 2)), 1.0, np.zeros((5, 3)), 1.0)
    with pytest.raises(InputError, match=r"\(f, 3\)"):
        curve_error(np.zeros(5), 1.0, np.zeros((5, 3)), 1.0)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 5.0))
def test_error_is_symmetric_in_position_and_matches_rms(seed: int, duration: float) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(2, 21, 3))
    ab, ba = curve_error(a, duration, b, duration), curve_error(b, duration, a, duration)
    assert ab.position == pytest.approx(ba.position) and ab.velocity == pytest.approx(ba.velocity)
    assert ab.position == pytest.approx(rms(a - b))
    np.testing.assert_allclose(ab.position_per_axis, rms_per_axis(a - b))
    # the overall RMS is the root of the summed squared per-axis RMS
    assert ab.position == pytest.approx(np.sqrt(np.sum(ab.position_per_axis**2)))


def test_path_error_ignores_timing_and_measures_the_offset() -> None:
    """One curved path timed three ways (and sampled on other grids) has one path error against
    a straight reference, and none against itself, though its position errors differ; a copy
    moved 2 cm out of the path's plane is 2 cm off; a hand-computed case for a path that
    stops short."""
    s = 10 * TAU**3 - 15 * TAU**4 + 6 * TAU**5

    def bump(u: np.ndarray) -> np.ndarray:  # a 5 cm bump over a 40 cm line, progress u
        return np.stack([0.4 * u, 0.05 * np.sin(np.pi * u), np.zeros_like(u)], axis=1)

    line = np.outer(s, [0.4, 0.0, 0.0])
    fine = np.linspace(0.0, 1.0, 400)
    timings = [bump(s), bump(TAU**2), bump(np.sqrt(TAU)), bump(fine)]
    errors = [path_error(t, line) for t in timings]
    assert max(errors) - min(errors) < 1e-3 * errors[0] and errors[0] > 0.02
    assert max(path_error(t, bump(s)) for t in timings) < 1e-3
    assert curve_error(timings[1], 1.0, bump(s), 1.0).position > 0.02
    assert path_error(bump(s) + [0.0, 0.0, 0.02], bump(s)) == pytest.approx(0.02, rel=1e-9)
    # half of a straight 1 m path against the whole: from the half, every point is on the
    # whole (0); from the whole, the far half is 0...0.5 m away: mean d² = (1/2)(0.5²/3)
    half, whole = np.outer(TAU, [0.5, 0, 0]), np.outer(TAU, [1.0, 0, 0])
    assert path_error(half, whole) == pytest.approx(np.sqrt(0.5 * 0.5 * 0.25 / 3), rel=1e-3)
    with pytest.raises(InputError):
        path_error(line[:1], line)
    with pytest.raises(InputError):
        path_error(np.full((5, 3), np.nan), line)
