"""A single arm (e.g. a participant's arm) as a :class:`RobotModel` with points shoulder, elbow
and wrist, for baselines that run on a human-sized arm (VSDH in the human-likeness benchmark)."""

from __future__ import annotations

import numpy as np

from eigenmotion.robot.mjcf import ArmParams, arm_mjcf
from eigenmotion.robot.model import RobotModel, robot_from_mjcf_text


def build_arm_model(arm: ArmParams) -> RobotModel:
    """The arm ``arm`` (7 or 4 DOF) as a robot, its shoulder centre at the origin of its frame.

    Joint structure and axes as the upper body's arm (x forward, y left, z up; arm hanging at
    q = 0); points ``{side}_shoulder`` (fixed), ``{side}_elbow`` and ``{side}_wrist``. The rest
    pose bends the elbow by 20°.
    """
    mjcf = arm_mjcf(arm)
    side, l_upper, l_fore = arm.side, arm.l_upper, arm.l_fore
    point_map = {
        # Pinocchio 4.1 drops sites of the fixed root body: the shoulder is the root body frame.
        "points": {
            f"{side}_shoulder": {"frame": "base_mount", "offset": [0.0, 0.0, 0.0]},
            f"{side}_elbow": f"{side}_elbow",
            f"{side}_wrist": f"{side}_wrist",
        },
        "link_lengths": {"upper_arm": float(l_upper), "forearm": float(l_fore)},
        "rest_pose": {f"{side}_elbow_pitch": float(np.deg2rad(20.0))},
    }
    return robot_from_mjcf_text(mjcf, point_map, name=f"arm_{side}")
