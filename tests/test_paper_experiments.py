"""Each of the paper's experiments on small inputs (few frames, a few trials)."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion import synthetic
from eigenmotion.paper.experiments import (
    ExperimentConfig,
    compare,
    hand_centre,
    moving_experiment,
    reaching_experiment,
    split_reaching,
)
from eigenmotion.prepare import robot_scaled
from eigenmotion.types import Trajectory

FRAMES = 31


@pytest.fixture(scope="module")
def reach(robot):
    return robot_scaled(robot, synthetic.reaching_trials(0, n_frames=FRAMES))


def test_compare_measures_each_method_against_the_reference() -> None:
    tau = np.linspace(0.0, 1.0, FRAMES)
    ref = np.outer(tau, [0.2, 0.0, 0.0])
    c = compare("left hand", (ref, 1.0), same=(ref, 1.0), off=(ref + [0.0, 0.0, 0.02], 1.0))
    assert set(c.curves) == {"HM", "same", "off"} and set(c.errors) == {"same", "off"}
    assert c.errors["same"].position == 0.0
    assert c.errors["off"].position == pytest.approx(0.02)


def test_hand_centre_is_the_thumb_pinky_midpoint() -> None:
    names = ("l_thumb", "l_middle", "l_pinky", "r_thumb", "r_middle", "r_pinky")
    pos = np.arange(5 * 6 * 3, dtype=float).reshape(5, 6, 3)
    traj = Trajectory(pos, names, 1.0)
    np.testing.assert_allclose(hand_centre(traj, "l"), 0.5 * (pos[:, 0] + pos[:, 2]))
    np.testing.assert_allclose(hand_centre(traj, "r"), 0.5 * (pos[:, 3] + pos[:, 5]))


def test_split_reaching_takes_the_corners_and_the_centre(reach) -> None:
    train, test = split_reaching(reach)
    assert sorted(map(int, train.labels)) == sorted(synthetic.CORNER_LABELS)
    assert test.n_frames == FRAMES
    centre = reach.labels.index(str(synthetic.CENTRE_LABEL))
    np.testing.assert_array_equal(test.positions, reach.positions[centre])
    with pytest.raises(ValueError, match="missing"):
        split_reaching(reach.subset(range(5)))


@pytest.mark.slow
def test_reaching_experiment(robot, reach) -> None:
    result = reaching_experiment(robot, reach, ExperimentConfig(npc=3))
    assert result.test_label == str(synthetic.CENTRE_LABEL) and len(result.train_labels) == 8
    hands, elbows = result.hands.errors, result.elbows.errors
    assert {"EM", "EM-VDM", "VSDH", "MJ"} <= set(hands)
    assert {"EEA", "EEA-VDM", "VSDH"} <= set(elbows)
    assert all(np.isfinite(e.position) and e.position >= 0 for e in (*hands.values(),))
    # EM meets the test trial's start and goal exactly, and follows the human shape better than MJ
    em, hm = result.trajectories["EM"], result.trajectories["HM"]
    for frame in (0, -1):
        np.testing.assert_allclose(hand_centre(em)[frame], hand_centre(hm)[frame], atol=1e-9)
    assert hands["EM"].position < hands["MJ"].position
    assert result.vsdh_stiffness > 0
    assert 0.0 < result.explained_variance["min"] <= result.explained_variance["mean"] <= 1.0


@pytest.mark.slow
def test_moving_experiment(robot) -> None:
    move = robot_scaled(robot, synthetic.moving_trials(0, n_frames=FRAMES)).subset(range(8))
    result = moving_experiment(robot, move, vsdh_stiffness=100.0, config=ExperimentConfig(npc=3))
    assert result.n_trials == 8
    assert set(result.elbows.errors) == {"EEA", "EEA-VDM", "VSDH"}
    assert set(result.hands.errors) == {"EEA", "EEA-VDM", "VSDH"}
    hm, em = result.trajectories["HM"], result.trajectories["EEA"]
    for frame in (0, -1):  # the object-frame eigenmotion starts and ends near the mean trial
        np.testing.assert_allclose(hand_centre(em)[frame], hand_centre(hm)[frame], atol=1e-3)
    assert all(np.isfinite(e.position) for e in result.elbows.errors.values())
    assert 0.0 < result.explained_variance["min"] <= 1.0
