"""Hand frames and wrists from the hand triangle, against the robot's own kinematics and data."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion import synthetic
from eigenmotion.errors import InputError
from eigenmotion.generate.hand import hand_frame, measure_wrist_offsets, wrists_from_hands
from eigenmotion.robot.loader import default_robot
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.types import Trajectory

HANDS = ("l_thumb", "l_middle", "l_pinky", "r_thumb", "r_middle", "r_pinky")


def test_wrists_match_robot_forward_kinematics() -> None:
    robot = default_robot()
    rng = np.random.default_rng(0)
    data = robot.create_data()
    qs = [rest_pose(robot) + rng.uniform(-0.4, 0.4, robot.nv) for _ in range(5)]
    pts = np.array([point_positions(robot, data, q, HANDS) for q in qs])
    out = wrists_from_hands(Trajectory(pts, HANDS, 1.0), robot.wrist_offsets)
    wrists = np.array([point_positions(robot, data, q, ["l_wrist", "r_wrist"]) for q in qs])
    np.testing.assert_allclose(out.point("l_wrist"), wrists[:, 0], atol=1e-12)
    np.testing.assert_allclose(out.point("r_wrist"), wrists[:, 1], atol=1e-12)


def test_measured_offsets_rebuild_the_data_wrists() -> None:
    trials = synthetic.reaching_trials(seed=1)
    offsets = measure_wrist_offsets(trials)
    demo = synthetic.Demonstrator()
    for side in "lr":
        np.testing.assert_allclose(offsets[side], [-demo.wrist_to_hand, 0, 0], atol=1e-9)
    trial = trials.trial(3)
    rebuilt = wrists_from_hands(trial.select(HANDS), offsets)
    np.testing.assert_allclose(rebuilt.point("l_wrist"), trial.point("l_wrist"), atol=1e-9)


def test_hand_frame_is_a_rotation() -> None:
    rng = np.random.default_rng(2)
    t, m, p = rng.normal(size=(3, 50, 3))
    _, rot = hand_frame(t, m, p)
    np.testing.assert_allclose(
        rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(rot), 1.0, atol=1e-12)


def test_errors() -> None:
    with pytest.raises(InputError, match="hand triangle"):
        wrists_from_hands(Trajectory(np.zeros((2, 1, 3)), ("l_elbow",), 1.0), np.zeros(3))
    trials = synthetic.reaching_trials(seed=0).select(list(HANDS))
    with pytest.raises(InputError, match="wrists"):
        measure_wrist_offsets(trials)
