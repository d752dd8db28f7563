"""VSDH baseline (METHOD §9) on the upper body and on a single human-sized arm."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.control.vsdh import (
    VSDHParams,
    reach_progress,
    simulate_vsdh,
    tune_vsdh_stiffness,
)
from eigenmotion.errors import InputError
from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.mjcf import ArmParams
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.types import POINTS_OF_INTEREST


@pytest.fixture(scope="module")
def reach_goal(robot):
    q_goal = rest_pose(robot)
    for side in ("l", "r"):
        q_goal[robot.joint_names.index(f"{side}_shoulder_pitch")] = -1.0
        q_goal[robot.joint_names.index(f"{side}_elbow_pitch")] = 1.0
    pts = point_positions(robot, robot.create_data(), q_goal, POINTS_OF_INTEREST)
    return dict(zip(POINTS_OF_INTEREST, pts, strict=True))


def test_vsdh_converges_to_the_final_points(robot, reach_goal):
    result = simulate_vsdh(
        robot, rest_pose(robot), reach_goal, 4.0, VSDHParams(k=30.0), record=POINTS_OF_INTEREST
    )
    final = result.positions[-1]
    goal = np.array([reach_goal[n] for n in POINTS_OF_INTEREST])
    assert np.linalg.norm(final - goal, axis=1).max() < 5e-3
    assert result.positions.shape == (4001, 10, 3)
    np.testing.assert_allclose(result.times[[0, -1]], [0.0, 4.0])
    # The hand path is nearly straight (Arimoto & Sekimoto): small deviation from the chord.
    hand = result.positions[:, [0, 2]].mean(axis=1)
    chord = hand[-1] - hand[0]
    off_line = hand - hand[0] - np.outer((hand - hand[0]) @ chord / (chord @ chord), chord)
    assert np.linalg.norm(off_line, axis=1).max() < 0.25 * np.linalg.norm(chord)


def test_stiffness_sweep_hits_95_percent(robot, reach_goal):
    params = VSDHParams(dt=2e-3)
    k = tune_vsdh_stiffness(robot, rest_pose(robot), reach_goal, 1.2, params=params)
    trial = VSDHParams(k=k, dt=2e-3)
    progress = reach_progress(robot, rest_pose(robot), reach_goal, 1.2, trial)
    np.testing.assert_allclose(progress, 0.95, atol=2e-3)
    # Stiffer reaches further in the same time.
    stiffer = VSDHParams(k=2 * k, dt=2e-3)
    assert reach_progress(robot, rest_pose(robot), reach_goal, 1.2, stiffer) > progress


def test_ramped_stiffness_starts_gently(robot, reach_goal):
    constant = simulate_vsdh(
        robot, rest_pose(robot), reach_goal, 0.2, VSDHParams(k=30.0), record=["l_middle"]
    )
    ramped = simulate_vsdh(
        robot,
        rest_pose(robot),
        reach_goal,
        0.2,
        VSDHParams(k=30.0, ramp_rate=8.0),
        record=["l_middle"],
    )
    moved_constant = np.linalg.norm(constant.positions[100, 0] - constant.positions[0, 0])
    moved_ramped = np.linalg.norm(ramped.positions[100, 0] - ramped.positions[0, 0])
    assert moved_ramped < 0.2 * moved_constant
    params = VSDHParams(k=10.0, ramp_rate=4.0)
    assert params.stiffness(0.0) == 0.0
    np.testing.assert_allclose(params.stiffness(100.0), 10.0)


def test_vsdh_on_a_human_arm():
    arm = build_arm_model(ArmParams(0.31, 0.26, "r", n_dof=4))
    q_goal = rest_pose(arm)
    q_goal[0], q_goal[3] = -1.2, 1.3
    goal = dict(
        zip(
            ["r_elbow", "r_wrist"],
            point_positions(arm, arm.create_data(), q_goal, ["r_elbow", "r_wrist"]),
            strict=True,
        )
    )
    k = tune_vsdh_stiffness(arm, rest_pose(arm), goal, 1.0, progress=["r_wrist"])
    result = simulate_vsdh(arm, rest_pose(arm), goal, 1.0, VSDHParams(k=k))
    traj = result.trajectory(n_frames=101)
    assert traj.point_names == ("r_shoulder", "r_elbow", "r_wrist")
    assert traj.positions.shape == (101, 3, 3)
    start = point_positions(arm, arm.create_data(), rest_pose(arm), ["r_wrist"])[0]
    covered = 1 - np.linalg.norm(traj.positions[-1, 2] - goal["r_wrist"]) / np.linalg.norm(
        start - goal["r_wrist"]
    )
    np.testing.assert_allclose(covered, 0.95, atol=3e-3)


def test_bad_inputs(robot):
    with pytest.raises(InputError, match="at least one"):
        simulate_vsdh(robot, rest_pose(robot), {}, 1.0)
    with pytest.raises(InputError, match="duration"):
        simulate_vsdh(robot, rest_pose(robot), {"l_middle": np.zeros(3)}, 0.0)
    with pytest.raises(InputError, match="no VSDH stiffness"):
        far = {"l_middle": np.array([0.3, 0.2, 0.1])}
        tune_vsdh_stiffness(
            robot, rest_pose(robot), far, 0.05, progress=["l_middle"], k_range=(1.0, 2.0)
        )
