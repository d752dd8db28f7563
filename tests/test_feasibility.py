"""Requests refused before the simulation."""

from __future__ import annotations

import pytest

from eigenmotion.errors import InputError
from eigenmotion.robot.scene import BallParams
from eigenmotion.sim.feasibility import check_request


def test_near_and_middle_grid_rows_are_accepted(robot):
    for x in (0.25, 0.425):
        for y in (-0.14, 0.14):
            for z in (0.1, 0.4):
                check_request(robot, BallParams(position=(x, y, z), radius=0.15))


@pytest.mark.parametrize(
    ("position", "radius", "reason"),
    [
        ((1.2, 0.0, 0.2), 0.15, "unreachable"),
        ((0.6, 0.0, 0.1), 0.15, "unreachable"),  # wrist 0.58 m from the shoulder, arm 0.48 m
        ((0.15, 0.0, 0.2), 0.15, "colliding"),
    ],
)
def test_refused_with_one_line(robot, position, radius, reason):
    with pytest.raises(InputError) as info:
        check_request(robot, BallParams(position=position, radius=radius))
    message = str(info.value)
    assert message.startswith(reason) and "\n" not in message
