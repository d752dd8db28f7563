"""Preparation: gaps, smoothing, segmentation, time normalisation, human-to-robot scaling."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.prepare import (
    ArmDimensions,
    PrepareOptions,
    fill_gaps,
    label_segments,
    measure_arms,
    resample,
    scale_to_robot,
    speed_segments,
    trials_from_labels,
    trials_from_speed,
)
from eigenmotion.synthetic import reaching_trials
from eigenmotion.types import Recording


def _smooth_curve(n: int, rng: np.random.Generator) -> np.ndarray:
    t = np.linspace(0, 1, n)[:, None, None]
    c = rng.normal(size=(3, 2, 3))
    return c[0] + c[1] * np.sin(2 * t) + c[2] * t**2


def test_fill_gaps_interpolates_short_runs() -> None:
    rng = np.random.default_rng(1)
    truth = _smooth_curve(100, rng)
    holed = truth.copy()
    holed[40:46, 1] = np.nan
    filled = fill_gaps(holed, max_gap=10)
    assert np.isfinite(filled).all()
    assert np.abs(filled - truth).max() < 1e-4
    assert np.array_equal(filled[:40], truth[:40])


@pytest.mark.parametrize(("a", "b"), [(40, 60), (0, 3), (97, 100)])
def test_fill_gaps_rejects_long_or_edge_gaps(a: int, b: int) -> None:
    pos = _smooth_curve(100, np.random.default_rng(2))
    pos[a:b, 0] = np.nan
    with pytest.raises(InputError, match=f"frames {a}-{b - 1}") as err:
        fill_gaps(pos, max_gap=10, name="trial 7")
    assert "trial 7" in str(err.value)


@given(st.integers(5, 300), st.integers(2, 200))
@settings(max_examples=30, deadline=None)
def test_resample_keeps_end_points(n: int, f: int) -> None:
    pos = _smooth_curve(n, np.random.default_rng(n))
    out = resample(pos, f)
    assert out.shape == (f, *pos.shape[1:])
    assert np.allclose(out[0], pos[0]) and np.allclose(out[-1], pos[-1])


def test_label_segments() -> None:
    labels = np.array([0, 1, 1, 2, 2, 2, 0, 0, 3])
    assert label_segments(labels) == [(1, 1, 3), (2, 3, 6), (3, 8, 9)]


def _rest_move_rest(rate: float = 100.0) -> tuple[Recording, list[tuple[int, int]]]:
    """Two minimum-jerk moves of 1 s separated by rest."""
    tau = np.linspace(0, 1, int(rate) + 1)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    rest = np.zeros(int(rate))
    x = np.concatenate([rest, 0.4 * s, 0.4 + rest, 0.4 - 0.3 * s, 0.1 + rest])
    pos = np.zeros((x.size, 1, 3))
    pos[:, 0, 0] = x
    starts = [int(rate), 2 * int(rate) + tau.size]
    truth = [(a, a + tau.size) for a in starts]
    return Recording(pos, ("r_wrist",), rate, source="mem"), truth


def test_speed_segmentation_finds_onsets_and_offsets() -> None:
    rec, truth = _rest_move_rest()
    segs = speed_segments(rec)
    assert len(segs) == 2
    for (a, b), (ta, tb) in zip(segs, truth, strict=True):
        assert abs(a - ta) <= 12 and abs(b - tb) <= 12
    trials = trials_from_speed(rec, PrepareOptions(n_frames=51))
    assert trials.positions.shape == (2, 51, 1, 3)
    assert np.allclose(trials.durations, 1.0, atol=0.25)


def test_trials_from_labels_keeps_targets_and_durations() -> None:
    rec, truth = _rest_move_rest()
    labels = np.zeros(rec.n_samples, dtype=int)
    for k, (a, b) in enumerate(truth, start=1):
        labels[a:b] = k
    rec = Recording(
        rec.positions,
        rec.point_names,
        rec.frame_rate,
        labels=labels,
        targets={1: np.array([9.0, 9, 9])},
    )
    trials = trials_from_labels(rec, PrepareOptions(n_frames=21, smooth=False))
    assert trials.labels == ("1", "2")
    assert np.allclose(trials.durations, 1.0)
    assert np.allclose(trials.targets[0], 9.0)
    assert np.allclose(trials.targets[1], rec.positions[truth[1][1] - 1, 0])


def test_too_short_trial_is_an_error() -> None:
    rec = Recording(
        np.zeros((4, 1, 3)), ("r_wrist",), 100.0, labels=np.ones(4, int), source="x.csv"
    )
    with pytest.raises(InputError, match=r"x\.csv trial 1: only 4 samples"):
        trials_from_labels(rec)


def test_scaling_to_robot_sets_robot_lengths() -> None:
    human = reaching_trials(seed=3)
    robot = ArmDimensions(0.25, 0.23, 0.42, np.array([0.0, 0.0, 0.40]))
    scaled = scale_to_robot(human, robot)
    h, r = measure_arms(human), measure_arms(scaled)
    ratio = robot.reach / h.reach
    assert np.isclose(r.upper_arm, h.upper_arm * ratio, rtol=1e-9)
    assert np.isclose(r.forearm, h.forearm * ratio, rtol=1e-9)
    assert np.isclose(r.shoulder_width, 0.42, rtol=1e-9)
    assert np.allclose(r.shoulder_centre, [0.0, 0.0, 0.40], atol=1e-9)
    # directions from the shoulder are kept
    for side in "lr":
        d_h = human.point(f"{side}_middle") - human.point(f"{side}_shoulder")
        d_r = scaled.point(f"{side}_middle") - scaled.point(f"{side}_shoulder")
        assert np.allclose(d_r, ratio * d_h)
    assert "robot-scaled" in scaled.dataset


def test_scaling_one_arm_data() -> None:
    human = reaching_trials(seed=0).select(["r_shoulder", "r_elbow", "r_wrist"])
    robot = ArmDimensions(0.25, 0.23, 0.0, np.array([0.0, -0.21, 0.4]))
    scaled = scale_to_robot(human, robot)
    assert np.allclose(measure_arms(scaled).shoulder_centre, [0.0, -0.21, 0.4], atol=1e-9)


def test_options_are_validated() -> None:
    with pytest.raises(InputError):
        PrepareOptions(n_frames=1)
    with pytest.raises(InputError):
        PrepareOptions(smooth_window=8)
