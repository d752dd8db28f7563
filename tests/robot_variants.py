"""Generated robot variants for the generality tests: the built-in upper body rewritten as URDF
or MJCF with renamed joints and frames, scaled links, rotated joint frames (so the joint axes are
no longer x/y/z), asymmetric hands and extra joints to lock (a gripper finger per hand, a
prismatic head slide), plus the robot config that describes it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from eigenmotion.robot.model import ASSETS


@dataclass(frozen=True)
class Variant:
    """How to rewrite the built-in robot."""

    fmt: str = "urdf"  # or "mjcf"
    scale: float = 1.0
    rotate_seed: int | None = None  # random rotation of every joint frame
    asymmetric: bool = False  # right hand triangle of another size and offset
    extra_joints: bool = True  # gripper fingers and a head slide, to be locked


def rename(name: str) -> str:
    """``l_shoulder_pitch`` -> ``LeftShoulderPitchJ``; other names -> ``WaistJ`` etc."""
    parts = name.split("_")
    side = {"l": "Left", "r": "Right"}.get(parts[0], "")
    body = parts[1:] if side else parts
    return side + "".join(p.title() for p in body) + "J"


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in np.atleast_1d(v))


def _model() -> pin.Model:
    return pin.buildModelFromMJCF(str(ASSETS / "upper_body.xml"))


def _rotations(model: pin.Model, seed: int | None) -> list[pin.SE3]:
    rng = np.random.default_rng(seed)
    out = [pin.SE3.Identity()]
    for _ in range(1, model.njoints):
        rot = Rotation.random(random_state=rng).as_matrix() if seed is not None else np.eye(3)
        out.append(pin.SE3(rot, np.zeros(3)))
    return out


def _scaled(m: pin.SE3, s: float) -> pin.SE3:
    return pin.SE3(m.rotation, m.translation * s)


def _links(model: pin.Model, v: Variant):
    """Per joint: (name, parent index, placement in parent, axis, mass, com, inertia, frames)."""
    q = _rotations(model, v.rotate_seed)
    s = v.scale
    out = []
    for i in range(1, model.njoints):
        j = model.joints[i]
        kind = j.shortname()
        axes = {"JointModelRX": (1, 0, 0), "JointModelRY": (0, 1, 0), "JointModelRZ": (0, 0, 1)}
        axis = axes[kind] if kind in axes else tuple(j.extract().axis)
        rot = q[i].rotation
        placement = q[model.parents[i]].inverse() * _scaled(model.jointPlacements[i], s) * q[i]
        body = model.inertias[i]
        mass = body.mass * s**3
        com = rot.T @ body.lever * s
        inertia = rot.T @ body.inertia @ rot * s**5
        frames = []
        for f in model.frames:
            if f.parentJoint == i and f.type == pin.FrameType.OP_FRAME:
                frames.append((f.name, q[i].inverse() * _scaled(f.placement, s)))
        out.append(
            (
                model.names[i],
                model.parents[i],
                placement,
                rot.T @ np.array(axis, float),
                mass,
                com,
                inertia,
                frames,
            )
        )
    shoulders = [
        (f.name, _scaled(f.placement, s))
        for f in model.frames
        if f.type == pin.FrameType.OP_FRAME and f.name.endswith("_shoulder")
    ]
    return out, shoulders, q


def _link_name(joint: str) -> str:
    return rename(joint)[:-1] + "Link"


def _urdf(model: pin.Model, v: Variant) -> str:
    links, _, _ = _links(model, v)
    robot = ET.Element("robot", name="variant")
    ET.SubElement(robot, "link", name="BaseLink")

    def link(name, mass=0.0, com=None, inertia=None):
        el = ET.SubElement(robot, "link", name=name)
        if mass > 0:
            inert = ET.SubElement(el, "inertial")
            ET.SubElement(inert, "origin", xyz=_fmt(com), rpy="0 0 0")
            ET.SubElement(inert, "mass", value=repr(float(mass)))
            ET.SubElement(
                inert,
                "inertia",
                ixx=repr(float(inertia[0, 0])),
                ixy=repr(float(inertia[0, 1])),
                ixz=repr(float(inertia[0, 2])),
                iyy=repr(float(inertia[1, 1])),
                iyz=repr(float(inertia[1, 2])),
                izz=repr(float(inertia[2, 2])),
            )

    def joint(name, kind, parent, child, m: pin.SE3, axis=None, limits=None):
        el = ET.SubElement(robot, "joint", name=name, type=kind)
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=child)
        rpy = pin.rpy.matrixToRpy(m.rotation)
        ET.SubElement(el, "origin", xyz=_fmt(m.translation), rpy=_fmt(rpy))
        if axis is not None:
            ET.SubElement(el, "axis", xyz=_fmt(axis))
        if limits is not None:
            ET.SubElement(
                el,
                "limit",
                lower=repr(float(limits[0])),
                upper=repr(float(limits[1])),
                effort="200",
                velocity="10",
            )

    for k, (name, parent, m, axis, mass, com, inertia, frames) in enumerate(links):
        i = k + 1
        link(_link_name(name), mass, com, inertia)
        parent_link = "BaseLink" if parent == 0 else _link_name(model.names[parent])
        lo, hi = model.lowerPositionLimit[i - 1], model.upperPositionLimit[i - 1]
        joint(rename(name), "revolute", parent_link, _link_name(name), m, axis, (lo, hi))
        for fname, fm in frames:
            link(rename(fname)[:-1] + "Frame")
            joint(
                rename(fname)[:-1] + "Fixed",
                "fixed",
                _link_name(name),
                rename(fname)[:-1] + "Frame",
                fm,
            )
        if v.extra_joints and name.endswith("wrist_roll"):
            side = name[0]
            finger = f"{side}_finger"
            link(_link_name(finger), 0.01, np.zeros(3), np.eye(3) * 1e-6)
            joint(
                rename(finger),
                "revolute",
                _link_name(name),
                _link_name(finger),
                pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.1 * v.scale])),
                (1.0, 0.0, 0.0),
                (0.0, 0.8),
            )
    if v.extra_joints:
        link("HeadLink", 0.5, np.zeros(3), np.eye(3) * 1e-3)
        joint(
            "HeadSlideJ",
            "prismatic",
            _link_name("waist"),
            "HeadLink",
            pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.6 * v.scale])),
            (0.0, 0.0, 1.0),
            (-0.05, 0.05),
        )
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode")


def _mjcf(model: pin.Model, v: Variant) -> str:
    links, _, _ = _links(model, v)
    root = ET.Element("mujoco", model="variant")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    world = ET.SubElement(root, "worldbody")
    base = ET.SubElement(world, "body", name="BaseMount")
    ET.SubElement(base, "inertial", pos="0 0 0", mass="1", diaginertia="0.01 0.01 0.01")
    bodies = {0: base}

    def quat(rot):
        w, x, y, z = Rotation.from_matrix(rot).as_quat(scalar_first=True)
        return _fmt([w, x, y, z])

    for k, (name, parent, m, axis, mass, com, inertia, frames) in enumerate(links):
        i = k + 1
        body = ET.SubElement(
            bodies[parent],
            "body",
            name=_link_name(name),
            pos=_fmt(m.translation),
            quat=quat(m.rotation),
        )
        lo, hi = model.lowerPositionLimit[i - 1], model.upperPositionLimit[i - 1]
        ET.SubElement(
            body, "joint", name=rename(name), type="hinge", axis=_fmt(axis), range=_fmt([lo, hi])
        )
        full = [
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        ]
        ET.SubElement(
            body, "inertial", pos=_fmt(com), mass=repr(float(mass)), fullinertia=_fmt(full)
        )
        for fname, fm in frames:
            ET.SubElement(
                body,
                "site",
                name=rename(fname)[:-1] + "Frame",
                pos=_fmt(fm.translation),
                quat=quat(fm.rotation),
            )
        bodies[i] = body
        if v.extra_joints and name.endswith("wrist_roll"):
            finger = ET.SubElement(
                body, "body", name=_link_name(f"{name[0]}_finger"), pos=_fmt([0, 0, -0.1 * v.scale])
            )
            ET.SubElement(
                finger,
                "joint",
                name=rename(f"{name[0]}_finger"),
                type="hinge",
                axis="1 0 0",
                range="0 0.8",
            )
            ET.SubElement(
                finger, "inertial", pos="0 0 0", mass="0.01", diaginertia="1e-6 1e-6 1e-6"
            )
    if v.extra_joints:
        head = ET.SubElement(bodies[1], "body", name="HeadLink", pos=_fmt([0, 0, 0.6 * v.scale]))
        ET.SubElement(
            head, "joint", name="HeadSlideJ", type="slide", axis="0 0 1", range="-0.05 0.05"
        )
        ET.SubElement(head, "inertial", pos="0 0 0", mass="0.5", diaginertia="1e-3 1e-3 1e-3")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


_ARM = (
    "shoulder_pitch",
    "shoulder_roll",
    "upper_arm_yaw",
    "elbow_pitch",
    "forearm_yaw",
    "wrist_pitch",
    "wrist_roll",
)


def write_variant(folder: Path, v: Variant) -> Path:
    """Write the description and its config into ``folder``; returns the config path."""
    model = _model()
    folder.mkdir(parents=True, exist_ok=True)
    if v.fmt == "urdf":
        desc = folder / "variant.urdf"
        desc.write_text(_urdf(model, v))
    else:
        desc = folder / "variant.xml"
        desc.write_text(_mjcf(model, v))
    _, _, rots = _links(model, v)
    frame = lambda n: rename(n)[:-1] + "Frame"  # noqa: E731
    hand_link = {s: _link_name(f"{s}_wrist_roll") for s in "lr"}
    wrist_joint = {s: model.getJointId(f"{s}_wrist_roll") for s in "lr"}
    lines = [
        'name = "generated variant"',
        f'description = "{desc.name}"',
        "[joints]",
        f'waist = ["{rename("waist")}"]',
        "left_arm = [" + ", ".join(f'"{rename("l_" + j)}"' for j in _ARM) + "]",
        "right_arm = [" + ", ".join(f'"{rename("r_" + j)}"' for j in _ARM) + "]",
        "[joints.locked]",
        '"*FingerJ" = 0.0',
        "HeadSlideJ = 0.02",
        "[joints.rest]",
        '"*ShoulderRollJ" = 0.0873',
        '"*ElbowPitchJ" = 0.3491',
        "[joints.armature]",
        '"*" = 0.01',
        "[joints.vdm_damping]",
        '"*WristPitchJ" = 0.005',
        '"*WristRollJ" = 0.005',
        '"*ForearmYawJ" = 0.005',
        "[points]",
    ]
    for side in "lr":
        for p in ("elbow", "shoulder", "wrist"):
            lines.append(f'{side}_{p} = "{frame(side + "_" + p)}"')
        hand = model.frames[model.getFrameId(f"{side}_hand")].placement
        q = rots[wrist_joint[side]]
        for p, offset in (
            ("thumb", (0, 0, 0.04)),
            ("middle", (0.06, 0, 0)),
            ("pinky", (0, 0, -0.04)),
        ):
            off = np.array(offset, float)
            if v.asymmetric and side == "r":
                off = {
                    "thumb": np.array([0.01, 0, 0.05]),
                    "middle": np.array([0.085, 0, 0.005]),
                    "pinky": np.array([0.01, 0, -0.035]),
                }[p]
            local = q.inverse() * _scaled(hand, v.scale) * pin.SE3(np.eye(3), off * v.scale)
            lines.append(
                f'{side}_{p} = {{ frame = "{hand_link[side]}", translation = [{_fmt(local.translation).replace(" ", ", ")}] }}'
            )
    for side in "lr":
        lines += [
            f"[hands.{side}]",
            f'frame = "{hand_link[side]}"',
            f'wrist_ft = "{frame(side + "_wrist")}"',
        ]
    lines += ["[scene]", "forward = 0.8333", "below = 0.4167", "floor_below = 2.8"]
    config = folder / "variant.toml"
    config.write_text("\n".join(lines) + "\n")
    return config
