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


def trunk_posture(
    robot: RobotModel,
    wrists: Mapping[str, np.ndarray],
    comfort: float = 0.9,
    samples: int = 256,
) -> np.ndarray:
    """The rest pose with the waist joints set so that each wrist lies within ``comfort`` times
    its arm's length (upper arm + forearm) of its shoulder, ``(nq,)`` rad.

    A person leans in only as far as the reach needs (docs/method.md §11): among waist postures
    on a grid over the waist joints' limits (about ``samples`` of them) the one closest to the rest
    pose that meets the bound for every wrist; when none does, the one with the smallest worst
    ratio of wrist distance to arm length. Robots without waist joints keep the rest pose.

    Args:
        wrists: side (``"l"``, ``"r"``) -> the wrist target ``(3,)``, m.
    """
    q = rest_pose(robot)
    waist = [robot.joint_names.index(n) for n in robot.arms.get("waist", ())]
    if not waist or not wrists:
        return q
    arm = robot.link_lengths["upper_arm"] + robot.link_lengths["forearm"]
    per_joint = max(2, round(samples ** (1.0 / len(waist))))
    axes = [np.linspace(robot.q_min[i], robot.q_max[i], per_joint) for i in waist]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(waist))
    grid = np.concatenate([q[waist][None], grid])
    sides = sorted(wrists)
    names = [f"{s}_shoulder" for s in sides]
    target = np.stack([np.asarray(wrists[s], dtype=float) for s in sides])
    data = robot.create_data()
    ratio = np.empty(len(grid))
    for k, values in enumerate(grid):
        q[waist] = values
        shoulders = point_positions(robot, data, q, names)
        ratio[k] = float(np.linalg.norm(target - shoulders, axis=-1).max()) / arm
    ok = ratio <= comfort
    if ok.any():
        offset = np.linalg.norm(grid - rest_pose(robot)[waist], axis=-1)
        best = int(np.argmin(np.where(ok, offset, np.inf)))
    else:
        best = int(np.argmin(ratio))
    q[waist] = grid[best]
    return q


__all__ = ["TRUNK_SLACK", "arm_reach", "check_reachable", "trunk_posture"]
