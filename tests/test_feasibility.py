"""Requests refused before the simulation."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.robot.scene import BallParams
from eigenmotion.sim.feasibility import check_request, grasp_posture


@pytest.mark.parametrize("radius", [0.12, 0.18])
def test_the_whole_grid_box_is_accepted(robot, radius):
    """Corners of the box x 0.25-0.60, y ±0.14, z 0.10-0.40 m, with 3 cm placement errors."""
    for x in (0.22, 0.25, 0.425, 0.6, 0.63):
        for y in (-0.17, 0.17):
            for z in (0.07, 0.43):
                check_request(robot, BallParams(position=(x, y, z), radius=radius))


def test_the_trunk_leans_only_as_far_as_the_reach_needs(robot):
    arm = robot.link_lengths["upper_arm"] + robot.link_lengths["forearm"]
    waist = robot.joint_names.index(robot.arms["waist"][0])
    near = grasp_posture(robot, np.array([0.30, 0.0, 0.30]), 0.15)
    assert near[waist] == rest_pose(robot)[waist]  # within reach upright: no lean
    leans = []
    for z in (0.40, 0.10):
        centre = np.array([0.60, 0.0, z])
        q = grasp_posture(robot, centre, 0.15)
        shoulders = point_positions(robot, robot.create_data(), q, ["l_shoulder", "r_shoulder"])
        for (side, sign), shoulder in zip((("l", 1), ("r", -1)), shoulders, strict=True):
            wrist = centre + [0.0, sign * 0.15, 0.0] + robot.wrist_offsets[side]
            assert np.linalg.norm(wrist - shoulder) <= 0.9 * arm + 1e-9
        leans.append(q[waist])
    assert 0 < leans[0] < leans[1] <= robot.q_max[waist]  # lower and farther: more lean


@pytest.mark.parametrize(
    ("position", "radius", "reason"),
    [
        ((1.2, 0.0, 0.2), 0.15, "unreachable"),
        ((0.9, 0.0, 0.1), 0.15, "unreachable"),  # beyond the arm even with the trunk leaning
        ((0.15, 0.0, 0.2), 0.15, "colliding"),
    ],
)
def test_refused_with_one_line(robot, position, radius, reason):
    with pytest.raises(InputError) as info:
        check_request(robot, BallParams(position=position, radius=radius))
    message = str(info.value)
    assert message.startswith(reason) and "\n" not in message
