"""Robot models: the 15-DOF upper body after MAHRU, single arms, the MuJoCo task scene."""

from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.mjcf import ArmParams
from eigenmotion.robot.model import (
    HandInfo,
    RobotData,
    RobotModel,
    default_robot,
    hand_pose,
    load_robot,
    point_jacobians,
    point_positions,
    point_velocities,
    rest_pose,
)
from eigenmotion.robot.scene import BallParams, SceneParams, build_scene, scene_mjcf

__all__ = [
    "ArmParams",
    "BallParams",
    "HandInfo",
    "RobotData",
    "RobotModel",
    "SceneParams",
    "build_arm_model",
    "build_scene",
    "default_robot",
    "hand_pose",
    "load_robot",
    "point_jacobians",
    "point_positions",
    "point_velocities",
    "rest_pose",
    "scene_mjcf",
]
