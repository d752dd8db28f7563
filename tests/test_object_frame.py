"""Tests of the held-object transform (docs/method.md §5) and eigenmotion on the 12 object parameters."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.generate import (
    HAND_POINT_NAMES,
    OBJECT_PARAMETERS,
    HandOffsets,
    ObjectMotionModel,
    hand_offsets,
    hands_from_object,
    object_parameters,
    object_pose,
)
from eigenmotion.generate.rotations import rotation_to_rpy, rpy_to_rotation
from eigenmotion.types import TrialSet, normalised_time

NAMES = (*HAND_POINT_NAMES, "l_shoulder", "r_shoulder")


def valid_offsets(rng: np.random.Generator) -> HandOffsets:
    """Offsets consistent with docs/method.md §5: h = (T + Pk)/2 and mean middle direction along +x."""

    def hand(mid_x: float) -> np.ndarray:
        t = rng.normal(0, 0.03, 3)
        t[2] = abs(t[2]) + 0.02
        m = np.array([mid_x, rng.normal(0, 0.01), 0.0])
        return np.stack([t, m, -t])

    a_l, a_r = hand(0.05 + 0.02 * rng.random()), hand(0.05 + 0.02 * rng.random())
    z = 0.5 * (a_l[1, 2] + a_r[1, 2])
    a_l[1, 2] -= z
    a_r[1, 2] -= z
    return HandOffsets(a_l, a_r)


angle = st.floats(-3.0, 3.0)


@settings(max_examples=100, deadline=None)
@given(
    position=st.lists(st.floats(-1, 1), min_size=3, max_size=3),
    roll=angle,
    pitch=st.floats(-1.4, 1.4),
    yaw=angle,
    radius=st.floats(0.02, 0.3),
    seed=st.integers(0, 1000),
)
def test_object_transform_round_trip(position, roll, pitch, yaw, radius, seed):
    offsets = valid_offsets(np.random.default_rng(seed))
    rpy = np.array([roll, pitch, yaw])
    hands = hands_from_object(np.array(position), rpy, radius, offsets)
    pose = object_pose(hands, HAND_POINT_NAMES)
    np.testing.assert_allclose(pose.position, position, atol=1e-9)
    np.testing.assert_allclose(pose.rpy, rpy, atol=1e-9)
    assert pose.radius == pytest.approx(radius, abs=1e-9)
    back = hand_offsets(hands, HAND_POINT_NAMES)
    np.testing.assert_allclose(back.left, offsets.left, atol=1e-9)
    np.testing.assert_allclose(back.right, offsets.right, atol=1e-9)
    again = hands_from_object(pose.position, pose.rpy, pose.radius, back)
    np.testing.assert_allclose(again, hands, atol=1e-9)


def test_rpy_convention_matches_method():
    rpy = np.array([0.3, -0.4, 1.2])
    r = rpy_to_rotation(rpy)

    def rx(a):
        return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])

    def ry(a):
        return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    np.testing.assert_allclose(r, rz(1.2) @ ry(-0.4) @ rx(0.3), atol=1e-15)
    np.testing.assert_allclose(rotation_to_rpy(r), rpy, atol=1e-12)


def test_radius_sets_hand_separation():
    hands = hands_from_object(np.zeros(3), np.array([0.2, 0.1, -0.3]), 0.05, HandOffsets.robot())
    h_l = 0.5 * (hands[0] + hands[2])
    h_r = 0.5 * (hands[3] + hands[5])
    assert np.linalg.norm(h_l - h_r) == pytest.approx(0.10, abs=1e-12)


def holding_trials(seed: int, n: int = 10, f: int = 101) -> TrialSet:
    """Both hands on a 0.15 m ball traced along a closed loop, yaw crossing ±π in some trials."""
    rng = np.random.default_rng(seed)
    tau = normalised_time(f)
    offsets = HandOffsets.robot()
    pos = np.zeros((n, f, 8, 3))
    for i in range(n):
        loop = np.stack(
            [
                0.1 * np.sin(2 * np.pi * tau),
                0.15 * (1 - np.cos(2 * np.pi * tau)),
                0.05 * np.sin(4 * np.pi * tau),
            ],
            1,
        )
        centre = np.array([0.35, 0.0, 0.3]) + rng.normal(0, 0.01, 3) + loop * rng.normal(1, 0.1)
        rpy = np.stack(
            [
                0.2 * np.sin(2 * np.pi * tau),
                0.1 * np.sin(2 * np.pi * tau),
                np.pi - 0.05 + 0.3 * np.sin(2 * np.pi * tau),
            ],
            1,
        )
        pos[i, :, :6] = hands_from_object(centre, rpy, 0.15, offsets)
        pos[i, :, 6] = [0.0, 0.2, 0.4]
        pos[i, :, 7] = [0.0, -0.2, 0.4]
        pos[i, :, 6:] += 0.03 * loop[:, None] * rng.normal(1, 0.1)
    return TrialSet(pos, NAMES, np.full(n, 2.0), dataset="synthetic ball moving", synthetic=True)


def test_object_parameters_are_unwrapped():
    trials = holding_trials(0)
    values = object_parameters(trials.positions, trials.point_names)
    assert values.shape == (10, 101, 12)
    yaw = values[..., OBJECT_PARAMETERS.index("object.yaw")]
    assert np.abs(np.diff(yaw, axis=1)).max() < 0.1  # no 2π jumps over time
    assert np.ptp(yaw[:, 0]) < 0.5  # one branch across trials


def test_object_motion_model_rebuilds_hands_for_any_radius():
    trials = holding_trials(1)
    model = ObjectMotionModel.fit(trials)
    assert model.radius == pytest.approx(0.15, abs=1e-9)
    np.testing.assert_allclose(model.offsets.left, HandOffsets.robot().left, atol=1e-9)
    start = trials.positions[0, 0]
    goal = trials.positions[0, -1]
    traj = model.generate(start, goal, NAMES, radius=0.05)
    assert traj.point_names == NAMES
    # ends: object pose and shoulders as requested, hands squeezed to r_o = 0.05 m
    for k, frame in ((0, start), (-1, goal)):
        want = object_pose(frame, NAMES)
        got = object_pose(traj.positions[k], NAMES)
        np.testing.assert_allclose(got.position, want.position, atol=1e-9)
        np.testing.assert_allclose(np.cos(got.rpy - want.rpy), 1.0, atol=1e-9)
        np.testing.assert_allclose(traj.positions[k, 6:], frame[6:], atol=1e-9)
    h_l = 0.5 * (traj.point("l_thumb") + traj.point("l_pinky"))
    h_r = 0.5 * (traj.point("r_thumb") + traj.point("r_pinky"))
    np.testing.assert_allclose(np.linalg.norm(h_l - h_r, axis=1), 0.10, atol=1e-12)
    # the generated path follows the loop, not a straight line (start == goal here)
    centre = 0.5 * (h_l + h_r)
    assert np.ptp(centre[:, 1]) > 0.2
    with pytest.raises(InputError, match="both hand triangles"):
        ObjectMotionModel.fit(trials.select(["l_thumb", "l_middle", "l_shoulder", "r_shoulder"]))
