"""The MuJoCo scene of the task: robot + stand + free ball + floor, lights and cameras.

Built on the MuJoCo side only, by ``<include>``-ing the robot-only MJCF (Pinocchio reads the robot
file alone: it would drop or choke on the ball). The scene adds one servo
actuator per robot joint (``general`` actuators with position and velocity feedback whose gains
the plant sets), the world options (1 kHz, implicit-in-velocity integration), a stand carrying
the ball on three small supports, and two cameras for 640x480 offscreen rendering (``front`` and
``three_quarter``).

Collision filtering: the ball (contype 1, conaffinity 3) touches the stand and floor (1/1) and
the palms (contype 2, conaffinity 0); nothing else of the robot collides.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.mjcf_xml import sub_element
from eigenmotion.robot.model import RobotModel

ROBOT_FILE = "robot.xml"


@dataclass(frozen=True)
class BallParams:
    """The ball (docs/method.md §12: R = 0.15 m, 0.28 kg; hollow-sphere inertia 2/3 m R²)."""

    radius: float = 0.15
    mass: float = 0.28
    friction: float = 0.8
    position: tuple[float, float, float] = (0.40, 0.0, 0.20)


@dataclass(frozen=True)
class SceneParams:
    """World options and stand geometry.

    Attributes:
        timestep: physics step, s (1 kHz default).
        floor_height: floor z in the robot frame (origin on the waist axis), m.
        support_radius: radius of the circle of the three ball supports on the stand, m.
        support_size: radius of each support sphere, m.
        integrator: MuJoCo integrator name.
    """

    timestep: float = 1e-3
    floor_height: float = -0.95
    support_radius: float = 0.06
    support_size: float = 0.015
    integrator: str = "implicitfast"


def look_at(position: np.ndarray, target: np.ndarray) -> np.ndarray:
    """MuJoCo camera ``xyaxes`` (6,) for a camera at ``position`` looking at ``target``."""
    forward = np.asarray(target, float) - np.asarray(position, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return np.concatenate([right, up])


def support_height(ball: BallParams, scene: SceneParams) -> float:
    """z of the support-sphere centres that hold the ball at ``ball.position``, m."""
    reach = ball.radius + scene.support_size
    if scene.support_radius >= reach:
        raise InputError("the stand supports are wider than the ball")
    return float(ball.position[2] - np.sqrt(reach**2 - scene.support_radius**2))


def scene_mjcf(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> str:
    """MJCF text of the scene; it includes the robot as ``robot.xml`` (see :func:`build_scene`)."""
    if not robot.mjcf_text:
        raise InputError("the MuJoCo scene needs a robot described in MJCF (got a URDF robot)")
    ball = ball or BallParams()
    scene = scene or SceneParams()
    root = ET.Element("mujoco", model="eigenmotion_scene")
    sub_element(root, "include", file=ROBOT_FILE)
    sub_element(
        root,
        "option",
        timestep=(scene.timestep,),
        integrator=scene.integrator,
        gravity=(0, 0, -9.81),
    )
    visual = sub_element(root, "visual")
    sub_element(visual, "global", offwidth="640", offheight="480")
    sub_element(visual, "quality", shadowsize="1024")
    sub_element(visual, "headlight", ambient=(0.35, 0.35, 0.35), diffuse=(0.5, 0.5, 0.5))
    asset = sub_element(root, "asset")
    sub_element(
        asset,
        "texture",
        name="sky",
        type="skybox",
        builtin="gradient",
        width="256",
        height="256",
        rgb1=(0.75, 0.82, 0.9),
        rgb2=(0.35, 0.4, 0.5),
    )
    sub_element(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        width="256",
        height="256",
        rgb1=(0.82, 0.84, 0.86),
        rgb2=(0.7, 0.72, 0.75),
    )
    sub_element(
        asset, "material", name="floor", texture="grid", texrepeat=(6, 6), reflectance="0.05"
    )
    world = sub_element(root, "worldbody")
    sub_element(
        world,
        "light",
        name="key",
        pos=(1.5, 1.0, 2.5),
        dir=(-0.5, -0.3, -1.0),
        diffuse=(0.6, 0.6, 0.6),
        castshadow="false",
    )
    sub_element(
        world,
        "light",
        name="fill",
        pos=(-1.0, -1.5, 2.0),
        dir=(0.4, 0.6, -1.0),
        diffuse=(0.3, 0.3, 0.3),
        castshadow="false",
    )
    sub_element(
        world,
        "geom",
        name="floor",
        type="plane",
        size=(3, 3, 0.1),
        pos=(0, 0, scene.floor_height),
        material="floor",
        contype="1",
        conaffinity="1",
    )
    # Stand: a pillar up to the supports, three small spheres the ball rests on.
    bx, by, _ = ball.position
    z_sup = support_height(ball, scene)
    stand = sub_element(world, "body", name="stand", pos=(bx, by, 0.0))
    sub_element(
        stand,
        "geom",
        name="stand_pillar",
        type="cylinder",
        fromto=(0, 0, scene.floor_height, 0, 0, z_sup),
        size=(scene.support_radius + 0.02,),
        rgba=(0.45, 0.35, 0.25, 1),
        contype="1",
        conaffinity="1",
    )
    for k in range(3):
        ang = 2 * np.pi * k / 3
        sub_element(
            stand,
            "geom",
            name=f"stand_support_{k}",
            type="sphere",
            pos=(scene.support_radius * np.cos(ang), scene.support_radius * np.sin(ang), z_sup),
            size=(scene.support_size,),
            rgba=(0.3, 0.3, 0.3, 1),
            contype="1",
            conaffinity="1",
        )
    body = sub_element(world, "body", name="ball", pos=ball.position)
    sub_element(body, "freejoint", name="ball_free")
    inertia = 2.0 / 3.0 * ball.mass * ball.radius**2
    sub_element(body, "inertial", pos=(0, 0, 0), mass=ball.mass, diaginertia=(inertia,) * 3)
    sub_element(
        body,
        "geom",
        name="ball_geom",
        type="sphere",
        size=(ball.radius,),
        friction=(ball.friction, 0.01, 0.0001),
        rgba=(0.9, 0.35, 0.2, 1),
        contype="1",
        conaffinity="3",
    )
    sub_element(body, "site", name="ball_centre", size=(0.01,), rgba=(1, 1, 1, 1))
    centre = np.array([0.25, 0.0, 0.15])
    for name, pos in (("front", (1.9, 0.0, 0.35)), ("three_quarter", (1.45, 1.25, 0.75))):
        sub_element(
            world, "camera", name=name, pos=pos, xyaxes=look_at(np.array(pos), centre), fovy="45"
        )
    actuators = sub_element(root, "actuator")
    for joint in robot.joint_names:
        sub_element(
            actuators,
            "general",
            name=f"servo_{joint}",
            joint=joint,
            gaintype="fixed",
            gainprm=(400.0,),
            biastype="affine",
            biasprm=(0.0, -400.0, -15.0),
        )
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def build_scene(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> mujoco.MjModel:
    """Compile the scene (robot + stand + free ball + floor + lights + cameras + servos)."""
    xml = scene_mjcf(robot, ball, scene)
    return mujoco.MjModel.from_xml_string(xml, {ROBOT_FILE: robot.mjcf_text.encode()})
