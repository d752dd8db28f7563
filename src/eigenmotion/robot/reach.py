"""Whether target points are within the robot's reach, checked before a controller runs.

A target of an arm point (elbow, wrist, hand points) farther from that arm's shoulder than the arm
can stretch is unreachable: the springs would pull the arm straight and the simulation would end
in a divergence that names the symptom, not the cause. The bound is generous (the arm's upper
arm + forearm, plus the hand's extent beyond the wrist and :data:`TRUNK_SLACK` for the trunk
joints), so only targets that no posture reaches are refused.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel, point_positions, rest_pose

#: How far the trunk joints can carry a shoulder, m (allowance on top of the arm's length).
TRUNK_SLACK = 0.3


def arm_reach(robot: RobotModel, side: str) -> tuple[np.ndarray, float] | None:
    """``(shoulder at rest (3,), reach m)`` of one arm, or None if the robot has no such shoulder."""
    names = robot.point_names
    if f"{side}_shoulder" not in names:
        return None
    lengths = robot.link_lengths
    arm = float(lengths.get("upper_arm", 0.0) + lengths.get("forearm", 0.0))
    data = robot.create_data()
    q = rest_pose(robot)
    shoulder = point_positions(robot, data, q, [f"{side}_shoulder"])[0]
    hand = [n for n in names if n.startswith(f"{side}_") and n not in (f"{side}_shoulder",)]
    wrist = f"{side}_wrist" if f"{side}_wrist" in names else None
    extent = 0.0
    if wrist and hand:
        pts = point_positions(robot, data, q, [wrist, *hand])
        extent = float(np.linalg.norm(pts[1:] - pts[0], axis=-1).max())
    return shoulder, arm + extent + TRUNK_SLACK


def check_reachable(robot: RobotModel, targets: Mapping[str, np.ndarray]) -> None:
    """Raise if a target ``(..., 3)`` m of an arm point lies beyond that arm's reach.

    Raises:
        InputError: names the point, its farthest distance from the shoulder and the reach.
    """
    reach = {s: arm_reach(robot, s) for s in ("l", "r")}
    for name, target in targets.items():
        side = name.split("_", 1)[0]
        if reach.get(side) is None or name == f"{side}_shoulder":
            continue
        shoulder, limit = reach[side]
        distance = float(
            np.linalg.norm(np.asarray(target, float).reshape(-1, 3) - shoulder, axis=-1).max()
        )
        if distance > limit:
            raise InputError(
                f"target of {name} is unreachable: {distance:.2f} m from the {side} shoulder, "
                f"the arm reaches at most {limit:.2f} m"
            )


__all__ = ["TRUNK_SLACK", "arm_reach", "check_reachable"]
