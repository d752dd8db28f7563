"""Argument validation: the helpers, and the entry points that use them (one InputError each)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from eigenmotion import synthetic
from eigenmotion.errors import InputError
from eigenmotion.generate import ElbowElevationModel
from eigenmotion.generate.elbow import ElbowOptions, elbow_position
from eigenmotion.types import Trajectory, TrialSet
from eigenmotion.validate import (
    MAX_COORDINATE,
    MAX_FRAME_RATE,
    array,
    check_frame_rate,
    duration,
    finite_within,
    integer,
    max_abs,
    number,
    positions,
    positive,
)

BAD_NUMBERS = [math.nan, math.inf, -math.inf, "1", None, True, [1.0], 1j]


@pytest.mark.parametrize("value", BAD_NUMBERS)
def test_number_refuses_non_finite_and_non_numbers(value):
    with pytest.raises(InputError, match="speed"):
        number(value, "speed")


def test_number_bounds_exact():
    assert number(0.0, "x", 0.0, 1.0) == 0.0 and number(1.0, "x", 0.0, 1.0) == 1.0
    with pytest.raises(InputError, match=r"x must be in \(0, 1\]"):
        number(0.0, "x", 0.0, 1.0, low_open=True)
    with pytest.raises(InputError, match=r"x must be in \[0, 1\)"):
        number(1.0, "x", 0.0, 1.0, high_open=True)
    assert number(np.float32(0.5), "x") == 0.5 and number(np.int64(3), "x") == 3.0


def test_frame_rate_and_duration_limits():
    assert check_frame_rate(MAX_FRAME_RATE) == MAX_FRAME_RATE
    assert check_frame_rate(1e-3) == 1e-3
    for bad in (0.0, -1.0, MAX_FRAME_RATE * (1 + 1e-12), math.inf, math.nan):
        with pytest.raises(InputError, match="frame_rate"):
            check_frame_rate(bad)
    for bad in (0.0, -1.0, math.inf, math.nan, 1e300):
        with pytest.raises(InputError, match="duration"):
            duration(bad)
    assert positive(1e-300, "p") == 1e-300


def test_integer_refuses_bools_and_fractions():
    assert integer(np.int32(4), "n", 1, 4) == 4
    for bad in (True, 2.0, 2.5, "2", None):
        with pytest.raises(InputError, match="n must be a whole number"):
            integer(bad, "n")
    with pytest.raises(InputError, match=r"n must be in \[1, 4\], got 5"):
        integer(5, "n", 1, 4)


@given(st.lists(st.floats(allow_nan=True, allow_infinity=False, width=64), max_size=20))
def test_max_abs_matches_nanmax(values):
    a = np.array(values, dtype=float)
    finite = a[np.isfinite(a)]
    assert max_abs(a) == (np.abs(finite).max() if finite.size else 0.0)


@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), max_size=20),
    st.floats(0.0, 1e6),
)
def test_finite_within_is_finite_and_bounded(values, limit):
    a = np.array(values, dtype=float)
    expected = bool(np.isfinite(a).all() and (a.size == 0 or np.abs(a).max() <= limit))
    assert finite_within(a, limit) is expected


def test_array_shape_finiteness_and_limit():
    assert array([[1, 2, 3]], "p", (None, 3)).shape == (1, 3)
    with pytest.raises(InputError, match=r"p must have shape \(n, 3\), got \(3,\)"):
        array([1, 2, 3], "p", (None, 3))
    with pytest.raises(InputError, match="p must be finite"):
        array([1, math.nan], "p")
    with pytest.raises(InputError, match="p must be finite"):
        array([1, -math.inf], "p", limit=10.0)
    assert np.isnan(array([1, math.nan], "p", allow_nan=True)[1])
    with pytest.raises(InputError, match="must be finite or NaN"):
        array([1, math.inf], "p", allow_nan=True)
    with pytest.raises(InputError, match="must be an array of numbers"):
        array(["a"], "p")
    with pytest.raises(InputError, match=r"goal \(m\): values beyond 100"):
        positions([0, 0, 1e3], "goal")
    assert positions([0, 0, MAX_COORDINATE], "goal")[2] == MAX_COORDINATE


# ---------------------------------------------------------------------------------------------
# Entry points


def test_trial_sets_and_trajectories_refuse_garbage():
    good = np.zeros((2, 5, 1, 3))
    TrialSet(good, ("r_wrist",), np.ones(2))
    for bad in (math.nan, math.inf, 1e300, 101.0):
        pos = good.copy()
        pos[1, 2, 0, 1] = bad
        with pytest.raises(InputError, match="positions must be finite"):
            TrialSet(pos, ("r_wrist",), np.ones(2))
    for durations in ([1.0, math.nan], [1.0, math.inf], [1.0, 0.0], [1.0, 1e300]):
        with pytest.raises(InputError, match="durations"):
            TrialSet(good, ("r_wrist",), np.array(durations))
    for d in (math.inf, math.nan, 0.0, -1.0, 1e300):
        with pytest.raises(InputError, match="trajectory duration"):
            Trajectory(good[0], ("r_wrist",), d)
    with pytest.raises(InputError, match=r"trajectory .*positions must be finite"):
        Trajectory(good[0] + 1e200, ("r_wrist",), 1.0)


@pytest.fixture(scope="module")
def reaches():
    return synthetic.reaching_trials(seed=0)


def test_elbow_options_and_fit_refuse_bad_values(reaches):
    for ridge in (math.inf, math.nan, -1.0, "0.1"):
        with pytest.raises(InputError, match="ridge"):
            ElbowOptions(ridge=ridge)
    with pytest.raises(InputError, match="order"):
        ElbowOptions(order=2.5)
    pos = reaches.positions.copy()
    pos[0, 3, reaches.point_names.index("r_wrist")] = 1e300
    with pytest.raises(InputError, match="positions must be finite"):
        TrialSet(pos, reaches.point_names, reaches.durations)


def test_elbow_reconstruction_refuses_bad_arguments(reaches):
    model = ElbowElevationModel.fit(reaches)
    names = reaches.point_names
    frame = reaches.positions[0, :2]
    assert np.isfinite(model.elbows(frame, names, "r")).all()
    for link in (math.inf, math.nan, 0.0, -0.3):
        with pytest.raises(InputError, match="upper_arm"):
            model.elbows(frame, names, "r", upper_arm=link)
        with pytest.raises(InputError, match="forearm"):
            elbow_position(np.zeros(3), np.ones(3) * 0.3, 0.0, 0.3, link, "r")
    bad = frame.copy()
    bad[0, names.index("r_wrist")] = math.nan
    with pytest.raises(InputError, match="positions"):
        model.elbows(bad, names, "r")
    with pytest.raises(InputError, match=r"angle \(rad\) must be finite"):
        elbow_position(np.zeros(3), np.ones(3) * 0.3, math.nan, 0.3, 0.3, "r")
