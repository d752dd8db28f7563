"""Tests of eigenmotion.robot.arm_posture: the elbow a joint-limited arm can have."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.robot.arm_posture import ElbowSearch, feasible_elbow
from eigenmotion.robot.loader import default_robot
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.types import HAND_POINTS


@pytest.fixture(scope="module")
def robot():
    return default_robot()


def _arm(robot, side):
    return [robot.joint_names.index(n) for n in robot.arms[side]]


def _points(robot, q, side):
    names = [f"{side}_{p}" for p in HAND_POINTS] + [f"{side}_elbow"]
    pts = point_positions(robot, robot.create_data(), q, names)
    return pts[:3], pts[3]


def _mid_posture(robot, side, rng):
    """A posture with the arm's joints drawn well inside their limits."""
    q = rest_pose(robot)
    joints = _arm(robot, side)
    lo, hi = robot.q_min[joints], robot.q_max[joints]
    q[joints] = lo + (hi - lo) * rng.uniform(0.35, 0.65, len(joints))
    return q


@pytest.mark.parametrize("side", ["l", "r"])
def test_a_feasible_elbow_is_kept(robot, side):
    """Hand and elbow of a posture well inside the limits: the elbow asked for comes back."""
    rng = np.random.default_rng(3)
    q = _mid_posture(robot, side, rng)
    hand, elbow = _points(robot, q, side)
    found = feasible_elbow(robot, rest_pose(robot), side, hand, elbow)
    assert found is not None
    assert np.linalg.norm(found.elbow - elbow) < 0.01


@pytest.mark.parametrize("side", ["l", "r"])
def test_the_posture_meets_the_hand_inside_the_margins(robot, side):
    """An elbow asked for far above the shoulder: the answer is a posture that meets the hand,
    keeps every arm joint the margin inside its limits and holds the other joints."""
    rng = np.random.default_rng(5)
    q = _mid_posture(robot, side, rng)
    hand, elbow = _points(robot, q, side)
    search = ElbowSearch(limit_margin=np.deg2rad(8.0))
    start = rest_pose(robot)
    found = feasible_elbow(robot, start, side, hand, elbow + [0.0, 0.0, 0.5], search)
    assert found is not None
    joints = _arm(robot, side)
    assert np.all(found.q[joints] >= robot.q_min[joints] + search.limit_margin - 1e-9)
    assert np.all(found.q[joints] <= robot.q_max[joints] - search.limit_margin + 1e-9)
    others = np.setdiff1d(np.arange(robot.nq), joints)
    np.testing.assert_array_equal(found.q[others], start[others])
    got_hand, got_elbow = _points(robot, found.q, side)
    assert np.linalg.norm(got_hand - hand, axis=1).max() <= search.hand_tolerance
    np.testing.assert_allclose(got_elbow, found.elbow, atol=1e-12)


def test_an_unreachable_hand_gives_none(robot):
    q = rest_pose(robot)
    hand, elbow = _points(robot, q, "l")
    assert feasible_elbow(robot, q, "l", hand + [2.0, 0.0, 0.0], elbow) is None


def test_deterministic(robot):
    rng = np.random.default_rng(8)
    q = _mid_posture(robot, "r", rng)
    hand, elbow = _points(robot, q, "r")
    a = feasible_elbow(robot, rest_pose(robot), "r", hand, elbow + [0.0, -0.2, 0.3])
    b = feasible_elbow(robot, rest_pose(robot), "r", hand, elbow + [0.0, -0.2, 0.3])
    assert a is not None and b is not None
    np.testing.assert_array_equal(a.q, b.q)


def test_bad_input(robot):
    q = rest_pose(robot)
    hand, elbow = _points(robot, q, "l")
    with pytest.raises(InputError, match="no arm"):
        feasible_elbow(robot, q, "waist", hand, elbow)
    with pytest.raises(InputError, match="limit_margin"):
        ElbowSearch(limit_margin=-0.1)
    with pytest.raises(InputError, match="limit_margin leaves no range"):
        feasible_elbow(robot, q, "l", hand, elbow, ElbowSearch(limit_margin=1.5))
