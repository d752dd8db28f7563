"""MJCF writers for the project's robots: the 15-DOF upper body after MAHRU and a single arm.

The upper body (docs/method.md §11): a waist pitch joint (forward lean positive) and two 7-DOF arms, the right arm the mirror image
of the left in the sagittal (x-z) plane. Joint order per arm: shoulder pitch (y), shoulder roll
(x, outward positive), upper-arm yaw (along the link), elbow pitch (flexion positive), forearm yaw
(along the link), wrist pitch (flexion/extension), wrist roll (deviation about the palm normal).

Zero configuration: arms hanging straight down, palms facing the body (left palm -y, right palm
+y), thumbs forward. Shoulder pitch is negative forward (-90° holds the arm horizontal in front).
All body frames are parallel to the world frame at q = 0, so the joint axes below are world axes
at q = 0. Mirroring a joint axis a in y gives (-a_x, a_y, -a_z) (an axis is a pseudo-vector), which
keeps the meaning of positive angles identical on both arms.

Hand frame (a site at the hand centre): x = finger direction, y = palm normal axis, z = thumb
direction; at q = 0 it is R_y(90°) in the hand body. The palm's contact face lies in the hand
frame's y = 0 plane, on the -y side for the left hand and the +y side for the right hand, so the
hand points (thumb, middle, pinky, all at y = 0) lie on the contact surface.

Pinocchio pitfall: the root is wrapped in an identity ``base_mount`` body.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.mjcf_xml import sub_element

ARM_JOINTS = (
    "shoulder_pitch",
    "shoulder_roll",
    "upper_arm_yaw",
    "elbow_pitch",
    "forearm_yaw",
    "wrist_pitch",
    "wrist_roll",
)
#: Left-arm joint axes at q = 0 (world = body axes); the right arm uses (-x, y, -z) of these.
LEFT_AXES = {
    "shoulder_pitch": (0.0, 1.0, 0.0),
    "shoulder_roll": (1.0, 0.0, 0.0),
    "upper_arm_yaw": (0.0, 0.0, 1.0),
    "elbow_pitch": (0.0, -1.0, 0.0),
    "forearm_yaw": (0.0, 0.0, 1.0),
    "wrist_pitch": (1.0, 0.0, 0.0),
    "wrist_roll": (0.0, 1.0, 0.0),
}
#: Joint limits in degrees (docs/method.md §11).
LIMITS_DEG = {
    "waist": (-15.0, 45.0),
    "shoulder_pitch": (-180.0, 60.0),
    "shoulder_roll": (-45.0, 160.0),
    "upper_arm_yaw": (-120.0, 120.0),
    "elbow_pitch": (0.0, 145.0),
    "forearm_yaw": (-120.0, 120.0),
    "wrist_pitch": (-90.0, 90.0),
    "wrist_roll": (-75.0, 75.0),
}
#: Rotation of the hand frame in the hand body: R_y(90°) as a (w, x, y, z) quaternion.
HAND_QUAT = (np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0)
_HAND_R = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class HandGeometry:
    """Hand points in the hand frame (origin at the hand centre), m.

    Attributes:
        thumb, middle, pinky: point offsets ``(3,)`` in the hand frame.
        wrist: the wrist centre (F/T sensor) in the hand frame; ``-wrist`` is the hand-centre-to-
            wrist offset r_wh of docs/method.md §6 with the opposite sign (W = h + R_hand @ wrist).
    """

    thumb: tuple[float, float, float] = (0.0, 0.0, 0.04)
    middle: tuple[float, float, float] = (0.06, 0.0, 0.0)
    pinky: tuple[float, float, float] = (0.0, 0.0, -0.04)
    wrist: tuple[float, float, float] = (-0.09, 0.0, 0.0)

    def offsets(self) -> dict[str, np.ndarray]:
        """Point name (``thumb`` ...) -> ``(3,)`` offset in the hand frame, m."""
        return {k: np.asarray(getattr(self, k), dtype=float) for k in ("thumb", "middle", "pinky")}


@dataclass(frozen=True)
class UpperBodyParams:
    """Geometry, inertia and joint parameters of the upper body (docs/method.md §11 defaults).

    Lengths in m, masses in kg, inertias in kg·m², damping in N·m·s/rad, armature in kg·m².
    ``link_mass`` is the small mass given to the massless intermediate joint links (shoulder,
    elbow and wrist links) so every moving body has inertia.
    """

    shoulder_height: float = 0.40
    shoulder_half_width: float = 0.21
    chest_half_depth: float = 0.035
    upper_arm: float = 0.25
    forearm: float = 0.23
    hand: HandGeometry = field(default_factory=HandGeometry)
    torso_mass: float = 10.0
    torso_com: tuple[float, float, float] = (0.0, 0.0, 0.20)
    torso_inertia: tuple[float, float, float] = (0.30, 0.25, 0.30)
    upper_arm_mass: float = 1.8
    forearm_mass: float = 1.2
    hand_mass: float = 0.7
    link_mass: float = 0.05
    upper_arm_radius: float = 0.04
    forearm_radius: float = 0.03
    joint_damping: float = 0.1
    joint_armature: float = 0.01
    waist_armature: float = 0.05


def _mirror_axis(axis: tuple[float, float, float], side: str) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    return (a if side == "l" else np.array([-a[0], a[1], -a[2]])) + 0.0  # no '-0'


def _rod_inertia(mass: float, length: float, radius: float) -> tuple[float, float, float]:
    """Uniform rod along z: (I_xx, I_yy, I_zz) about its centre of mass."""
    transverse = mass * length**2 / 12.0
    return (transverse, transverse, mass * radius**2 / 2.0)


def _rod(body: ET.Element, geom: str, length: float, radius: float, mass: float) -> None:
    """A uniform rod link hanging along -z from the body origin: inertial and capsule geom."""
    sub_element(
        body,
        "inertial",
        pos=(0, 0, -length / 2),
        mass=mass,
        diaginertia=_rod_inertia(mass, length, radius),
    )
    sub_element(
        body,
        "geom",
        name=geom,
        type="capsule",
        fromto=(0, 0, 0, 0, 0, -length),
        size=(radius,),
        contype="0",
        conaffinity="0",
        rgba=(0.55, 0.6, 0.7, 1),
    )


def _joint(
    body: ET.Element,
    name: str,
    axis: np.ndarray,
    limits_deg: tuple[float, float],
    damping: float,
    armature: float,
) -> None:
    lo, hi = np.deg2rad(limits_deg)
    sub_element(
        body,
        "joint",
        name=name,
        type="hinge",
        axis=axis,
        range=(lo, hi),
        damping=damping,
        armature=armature,
        limited="true",
    )


def _link(
    parent: ET.Element,
    body: str,
    joint: str,
    prefix: str,
    axes: dict[str, np.ndarray],
    p: UpperBodyParams,
    pos: object = None,
) -> ET.Element:
    """Body ``{prefix}{body}`` under ``parent`` (at ``pos``) with the hinge ``{prefix}{joint}``."""
    attrs = {"name": f"{prefix}{body}"} if pos is None else {"name": f"{prefix}{body}", "pos": pos}
    link = sub_element(parent, "body", **attrs)
    _joint(
        link, f"{prefix}{joint}", axes[joint], LIMITS_DEG[joint], p.joint_damping, p.joint_armature
    )
    return link


def _small_inertial(body: ET.Element, mass: float) -> None:
    sub_element(body, "inertial", pos=(0, 0, 0), mass=mass, diaginertia=(1e-5, 1e-5, 1e-5))


def _hand_sites(body: ET.Element, prefix: str, hand: HandGeometry, centre: np.ndarray) -> None:
    """Hand centre, thumb/middle/pinky and wrist sites of one hand body."""
    sub_element(
        body,
        "site",
        name=f"{prefix}hand",
        pos=centre,
        quat=HAND_QUAT,
        size=(0.008,),
        rgba=(1, 1, 0, 1),
    )
    for part, offset in hand.offsets().items():
        sub_element(
            body,
            "site",
            name=f"{prefix}{part}",
            pos=centre + _HAND_R @ offset,
            size=(0.008,),
            rgba=(1, 0.3, 0.3, 1),
        )
    sub_element(
        body,
        "site",
        name=f"{prefix}wrist",
        pos=centre + _HAND_R @ np.asarray(hand.wrist),
        quat=HAND_QUAT,
        size=(0.01,),
        rgba=(0.2, 0.9, 0.2, 1),
    )


def _arm(
    parent: ET.Element,
    side: str,
    prefix: str,
    shoulder: np.ndarray,
    p: UpperBodyParams,
    with_hand: bool = True,
    n_dof: int = 7,
) -> None:
    """Append one arm under ``parent``, shoulder joints at ``shoulder`` (parent frame)."""
    axes = {k: _mirror_axis(v, side) for k, v in LEFT_AXES.items()}
    # The right palm faces +y in the hand frame, the left palm -y; the palm box lies behind it.
    back = 1.0 if side == "l" else -1.0

    pitch = _link(parent, "shoulder_pitch_link", "shoulder_pitch", prefix, axes, p, pos=shoulder)
    _small_inertial(pitch, p.link_mass)
    roll = _link(pitch, "shoulder_roll_link", "shoulder_roll", prefix, axes, p)
    _small_inertial(roll, p.link_mass)
    upper = _link(roll, "upper_arm", "upper_arm_yaw", prefix, axes, p)
    _rod(upper, f"{prefix}upper_arm_geom", p.upper_arm, p.upper_arm_radius, p.upper_arm_mass)
    sub_element(
        upper,
        "site",
        name=f"{prefix}elbow",
        pos=(0, 0, -p.upper_arm),
        size=(0.012,),
        rgba=(0.2, 0.4, 1, 1),
    )

    elbow = _link(upper, "elbow_link", "elbow_pitch", prefix, axes, p, pos=(0, 0, -p.upper_arm))
    if n_dof == 4:
        _rod(
            elbow,
            f"{prefix}forearm_geom",
            p.forearm,
            p.forearm_radius,
            p.forearm_mass + p.hand_mass,
        )
        sub_element(
            elbow,
            "site",
            name=f"{prefix}wrist",
            pos=(0, 0, -p.forearm),
            size=(0.01,),
            rgba=(0.2, 0.9, 0.2, 1),
        )
        return
    _small_inertial(elbow, p.link_mass)
    fore = _link(elbow, "forearm", "forearm_yaw", prefix, axes, p)
    _rod(fore, f"{prefix}forearm_geom", p.forearm, p.forearm_radius, p.forearm_mass)

    wrist = _link(fore, "wrist_link", "wrist_pitch", prefix, axes, p, pos=(0, 0, -p.forearm))
    _small_inertial(wrist, p.link_mass)
    hand = _link(wrist, "hand_link", "wrist_roll", prefix, axes, p)
    # Hand + F/T sensor: a 0.14 x 0.02 x 0.09 m box (finger, palm-normal, thumb axes).
    centre = -_HAND_R @ np.asarray(p.hand.wrist)  # wrist site at the body origin
    box = np.array([0.14, 0.02, 0.09])
    m = p.hand_mass
    i_hand = (
        m
        / 12.0
        * np.array(
            [box[1] ** 2 + box[2] ** 2, box[0] ** 2 + box[2] ** 2, box[0] ** 2 + box[1] ** 2]
        )
    )
    sub_element(hand, "inertial", pos=centre, mass=m, diaginertia=np.abs(_HAND_R) @ i_hand)
    if with_hand:
        # Flat palm: contact face in the hand y = 0 plane, box behind it; x from -0.05 to 0.09.
        palm_centre = centre + _HAND_R @ np.array([0.02, back * 0.01, 0.0])
        sub_element(
            hand,
            "geom",
            name=f"{prefix}palm",
            type="box",
            pos=palm_centre,
            size=np.abs(_HAND_R) @ np.array([0.07, 0.01, 0.045]),
            contype="2",
            conaffinity="0",
            condim="4",
            friction=(1.0, 0.01, 0.0001),
            rgba=(0.85, 0.75, 0.65, 1),
        )
    _hand_sites(hand, prefix, p.hand, centre)


def upper_body_mjcf(
    params: UpperBodyParams | None = None, model_name: str = "eigenmotion_upper_body"
) -> str:
    """MJCF text of the robot-only 15-DOF upper body (no world, floor, lights or ball).

    Contains the wrist force and torque sensors (``l_wrist_force``, ``l_wrist_torque`` and the
    same for ``r_``) at the wrist sites; they measure the wrench between the hand body and the
    forearm, expressed in the wrist site frame (= hand frame orientation).
    """
    p = params or UpperBodyParams()
    root = ET.Element("mujoco", model=model_name)
    sub_element(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    world = sub_element(root, "worldbody")
    base = sub_element(world, "body", name="base_mount")
    sub_element(base, "inertial", pos=(0, 0, -0.08), mass=5.0, diaginertia=(0.03, 0.02, 0.03))
    sub_element(
        base,
        "geom",
        name="pelvis",
        type="box",
        pos=(0, 0, -0.08),
        size=(0.10, 0.14, 0.06),
        contype="0",
        conaffinity="0",
        rgba=(0.3, 0.3, 0.35, 1),
    )
    torso = sub_element(base, "body", name="torso")
    lo, hi = np.deg2rad(LIMITS_DEG["waist"])
    sub_element(
        torso,
        "joint",
        name="waist",
        type="hinge",
        axis=(0, 1, 0),
        range=(lo, hi),
        damping=p.joint_damping,
        armature=p.waist_armature,
        limited="true",
    )
    sub_element(torso, "inertial", pos=p.torso_com, mass=p.torso_mass, diaginertia=p.torso_inertia)
    h, w = p.shoulder_height, p.shoulder_half_width
    sub_element(
        torso,
        "geom",
        name="chest",
        type="box",
        pos=(0, 0, h / 2 + 0.02),
        size=(p.chest_half_depth, w - p.upper_arm_radius - 0.015, h / 2 + 0.02),
        contype="0",
        conaffinity="0",
        rgba=(0.75, 0.78, 0.82, 1),
    )
    sub_element(
        torso,
        "geom",
        name="head",
        type="sphere",
        pos=(0, 0, h + 0.2),
        size=(0.1,),
        contype="0",
        conaffinity="0",
        rgba=(0.75, 0.78, 0.82, 1),
    )
    for side, sign in (("l", 1.0), ("r", -1.0)):
        shoulder = np.array([0.0, sign * w, h])
        sub_element(
            torso,
            "site",
            name=f"{side}_shoulder",
            pos=shoulder,
            size=(0.015,),
            rgba=(0.2, 0.4, 1, 1),
        )
        _arm(torso, side, f"{side}_", shoulder, p)
    sensors = sub_element(root, "sensor")
    for side in ("l", "r"):
        sub_element(sensors, "force", name=f"{side}_wrist_force", site=f"{side}_wrist")
        sub_element(sensors, "torque", name=f"{side}_wrist_torque", site=f"{side}_wrist")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


@dataclass(frozen=True)
class ArmParams:
    """A single arm with its shoulder centre at the origin (e.g. a participant's arm).

    Attributes:
        l_upper: shoulder-elbow length, m (> 0).
        l_fore: elbow-wrist length, m (> 0).
        side: ``"l"`` or ``"r"`` (the right arm mirrors the left in y).
        n_dof: 7 (shoulder 3, elbow, forearm yaw, wrist 2) or 4 (shoulder 3, elbow).
        upper_arm_mass, forearm_mass, hand_mass: segment masses, kg (uniform rods).
    """

    l_upper: float
    l_fore: float
    side: str = "r"
    n_dof: int = 7
    upper_arm_mass: float = 1.8
    forearm_mass: float = 1.2
    hand_mass: float = 0.5

    def __post_init__(self) -> None:
        if self.side not in ("l", "r"):
            raise InputError(f"side must be 'l' or 'r', got {self.side!r}")
        if self.n_dof not in (4, 7):
            raise InputError(f"n_dof must be 4 or 7, got {self.n_dof}")
        if not (self.l_upper > 0 and self.l_fore > 0):
            raise InputError(
                f"arm lengths must be > 0 m, got l_upper={self.l_upper}, l_fore={self.l_fore}"
            )


def arm_mjcf(arm: ArmParams) -> str:
    """MJCF text of a single arm with its shoulder centre at the origin.

    Sites ``{side}_shoulder``, ``{side}_elbow``, ``{side}_wrist`` (no hand points); with
    ``n_dof = 7`` the arm has the upper body's joint structure and a hand body (no palm
    geometry), with ``n_dof = 4`` only the shoulder joints and the elbow (the wrist site at the
    forearm end).
    """
    side = arm.side
    p = UpperBodyParams(
        upper_arm=float(arm.l_upper),
        forearm=float(arm.l_fore),
        upper_arm_mass=arm.upper_arm_mass,
        forearm_mass=arm.forearm_mass,
        hand_mass=arm.hand_mass,
    )
    root = ET.Element("mujoco", model=f"arm_{side}")
    sub_element(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    world = sub_element(root, "worldbody")
    base = sub_element(world, "body", name="base_mount")
    _small_inertial(base, p.link_mass)
    sub_element(base, "site", name=f"{side}_shoulder", pos=(0, 0, 0), size=(0.015,))
    _arm(base, side, f"{side}_", np.zeros(3), p, with_hand=False, n_dof=arm.n_dof)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
