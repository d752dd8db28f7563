"""VDM rollouts with an ideal servo: settling onto a posture and following a trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.control.rollout import settle, track
from eigenmotion.errors import InputError
from eigenmotion.generate import minimum_jerk_trajectory
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.types import POINTS_OF_INTEREST


def test_settle_reaches_a_reachable_posture(robot) -> None:
    rng = np.random.default_rng(3)
    q_goal = rest_pose(robot) + rng.uniform(-0.3, 0.3, robot.nv)
    q_goal = np.clip(q_goal, robot.q_min + 0.15, robot.q_max - 0.15)
    goal = point_positions(robot, robot.create_data(), q_goal, POINTS_OF_INTEREST)
    q = settle(robot, rest_pose(robot), dict(zip(POINTS_OF_INTEREST, goal, strict=True)))
    reached = point_positions(robot, robot.create_data(), q, POINTS_OF_INTEREST)
    assert np.abs(reached - goal).max() < 0.01


def test_track_follows_a_moving_target(robot) -> None:
    data = robot.create_data()
    q0 = rest_pose(robot)
    start = point_positions(robot, data, q0, POINTS_OF_INTEREST)
    goal = start.copy()
    goal[:3] += np.array([0.15, -0.05, 0.20])  # left hand points move forward and up
    targets = minimum_jerk_trajectory(start, goal, 1.5, POINTS_OF_INTEREST)
    motion, q = track(robot, q0, targets)
    assert motion.positions.shape == targets.positions.shape and q.shape == (101, robot.nv)
    err = np.linalg.norm(motion.positions[:, :3] - targets.positions[:, :3], axis=-1)
    assert err.max() < 0.03 and err[-1].max() < 0.01
    # the recorded points are the forward kinematics of the returned joint angles
    np.testing.assert_allclose(
        motion.positions[50], point_positions(robot, data, q[50], POINTS_OF_INTEREST), atol=1e-12
    )
    # without springs on the left hand it does not follow
    lazy, _ = track(robot, q0, targets, springs=POINTS_OF_INTEREST[3:])
    assert np.linalg.norm(lazy.positions[-1, :3] - goal[:3], axis=-1).min() > 0.1


def test_errors(robot) -> None:
    with pytest.raises(InputError):
        settle(robot, rest_pose(robot), {})
    targets = minimum_jerk_trajectory(np.zeros((1, 3)), np.ones((1, 3)), 1.0, ["l_elbow"])
    with pytest.raises(InputError, match="no target"):
        track(robot, rest_pose(robot), targets, springs=["l_thumb"])
