"""The robot on the MuJoCo side, built from its description with ``mujoco.MjSpec``.

:func:`robot_spec` loads the description (MJCF, or URDF through MuJoCo's URDF import with mesh
paths resolved and static links kept as bodies), welds the locked joints at their configured
values (each locked body gets the pose it has at that value, then its joints are deleted, as
Pinocchio's reduced model does), sets the active joints' rotor inertia from the config, turns off
every collision of the robot except the palms, adds the palm boxes a description lacks, a site
for every point, hand and wrist F/T frame (at the pose Pinocchio gives it) and the wrist force
and torque sensors. :mod:`eigenmotion.robot.scene` adds the world around it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.robot.config import PACKAGE_PREFIX, find_package
from eigenmotion.robot.model import RobotModel

#: Collision bits: the palms are contype 2 (the ball's conaffinity has bit 2); nothing else of
#: the robot collides.
PALM_CONTYPE = 2
#: Mesh formats MuJoCo reads; other meshes (e.g. .dae) are dropped from the scene (visual only).
MESH_FORMATS = (".stl", ".obj", ".msh")


def site_name(frame: str) -> str:
    """MuJoCo site name of a Pinocchio frame in the scene."""
    return "eigenmotion/" + frame.removeprefix("eigenmotion/")


def palm_geom_name(robot: RobotModel, side: str) -> str:
    """The palm geom of ``side`` in the scene (the description's, or the added box)."""
    return robot.hands[side].palm_geom or f"eigenmotion_{side}_palm"


def _mesh_path(filename: str, urdf: Path, robot: RobotModel) -> Path | None:
    packages = robot.config.packages if robot.config else {}
    if filename.startswith(PACKAGE_PREFIX):
        name, _, rest = filename[len(PACKAGE_PREFIX) :].partition("/")
        root = find_package(name, packages)
        if root is None:  # a package that contains the URDF itself
            root = next((p for p in urdf.parents if p.name == name), None)
        return None if root is None else root / rest
    if filename.startswith("file://"):
        return Path(filename[len("file://") :])
    path = Path(filename)
    return path if path.is_absolute() else urdf.parent / path


def _urdf_text(path: Path, robot: RobotModel, meshes: bool = True) -> str:
    """URDF text for MuJoCo's importer: visuals only (the robot does not collide; the palms are
    the config's), with absolute mesh paths (meshes it cannot find or read are dropped), static
    links kept as bodies, inertia only from <inertial>."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise DataFormatError(path, f"cannot read the URDF ({exc})") from None
    for link in root.iter("link"):
        for element in list(link.findall("collision")):  # nothing of the robot collides
            link.remove(element)
        for tag in ("visual",):
            for element in list(link.findall(tag)):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                file = _mesh_path(mesh.get("filename", ""), path, robot)
                if (
                    not meshes
                    or file is None
                    or not file.is_file()
                    or file.suffix.lower() not in MESH_FORMATS
                ):
                    link.remove(element)
                else:
                    mesh.set("filename", str(file))
    for old in root.findall("mujoco"):
        root.remove(old)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(
        ext,
        "compiler",
        strippath="false",
        discardvisual="false",
        fusestatic="false",
        inertiafromgeom="false",
        angle="radian",
    )
    return ET.tostring(root, encoding="unicode")


def _load(robot: RobotModel, meshes: bool = True) -> mujoco.MjSpec:
    try:
        if robot.mjcf_text:
            return mujoco.MjSpec.from_string(robot.mjcf_text)
        path = Path(robot.description)
        if path.suffix.lower() == ".urdf":
            return mujoco.MjSpec.from_string(_urdf_text(path, robot, meshes))
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise DataFormatError(robot.description, f"MuJoCo cannot load it: {exc}") from None


def _compile(spec: mujoco.MjSpec, robot: RobotModel) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise DataFormatError(robot.description, f"MuJoCo cannot compile it: {exc}") from None


def _mat2quat(rot: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot).reshape(9))
    return quat


def _set_pose(element, pos: np.ndarray, rot: np.ndarray) -> None:
    element.pos = np.asarray(pos, float)
    element.quat = _mat2quat(rot)
    element.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT


def _posed(spec: mujoco.MjSpec, robot: RobotModel) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The description compiled once and posed with the locked joints at their values (a free
    root at the origin), the active joints at 0: the pose of Pinocchio's reduced model at q = 0."""
    m = _compile(spec, robot)
    d = mujoco.MjData(m)
    for name, value in robot.locked.items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        one_dof = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        if jid >= 0 and int(m.jnt_type[jid]) in one_dof:
            d.qpos[m.jnt_qposadr[jid]] = value
    for jid in range(m.njnt):  # free and ball joints lock at identity, as Pinocchio's neutral
        adr = m.jnt_qposadr[jid]
        if int(m.jnt_type[jid]) == int(mujoco.mjtJoint.mjJNT_FREE):
            d.qpos[adr : adr + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
        elif int(m.jnt_type[jid]) == int(mujoco.mjtJoint.mjJNT_BALL):
            d.qpos[adr : adr + 4] = (1.0, 0.0, 0.0, 0.0)
    for name in robot.joint_names:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise InputError(f"{robot.description}: MuJoCo has no joint {name!r}")
        d.qpos[m.jnt_qposadr[jid]] = 0.0
    mujoco.mj_kinematics(m, d)
    return m, d


def _lock_joints(
    spec: mujoco.MjSpec, robot: RobotModel, m: mujoco.MjModel, d: mujoco.MjData
) -> None:
    """Weld every joint that is not active: its body keeps the pose it has in ``d``."""
    active = set(robot.joint_names)
    locked = [j for j in spec.joints if j.name not in active]
    bodies = {j.parent.name: j.parent for j in locked}
    for name, body in bodies.items():
        if any(j.name in active for j in body.joints):
            raise InputError(
                f"{robot.description}: body {name!r} has both active and locked joints"
            )
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        p = m.body_parentid[b]
        rot_p = d.xmat[p].reshape(3, 3)
        rot_b = d.xmat[b].reshape(3, 3)
        _set_pose(body, rot_p.T @ (d.xpos[b] - d.xpos[p]), rot_p.T @ rot_b)
    gone = {j.name for j in locked}
    for eq in list(spec.equalities):  # e.g. URDF <mimic> couplings of locked gripper joints
        if eq.type == mujoco.mjtEq.mjEQ_JOINT and {eq.name1, eq.name2} & gone:
            spec.delete(eq)
    for joint in locked:
        spec.delete(joint)


def _joint_bodies(
    spec: mujoco.MjSpec, robot: RobotModel, m: mujoco.MjModel, d: mujoco.MjData
) -> dict[int, tuple[mujoco.MjsBody, pin.SE3]]:
    """Pinocchio joint id -> (MuJoCo body it moves, Pinocchio joint frame in that body)."""
    pm = robot.pin_model
    pd = pm.createData()
    pin.forwardKinematics(pm, pd, np.zeros(pm.nq))
    out = {0: (spec.worldbody, pin.SE3.Identity())}
    for jid in range(1, pm.njoints):
        b = m.jnt_bodyid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, pm.names[jid])]
        body_pose = pin.SE3(d.xmat[b].reshape(3, 3).copy(), d.xpos[b].copy())
        out[jid] = (spec.body(m.body(b).name), body_pose.inverse() * pd.oMi[jid])
    return out


def _frame_in_body(
    robot: RobotModel, frame_id: int, bodies: dict[int, tuple[mujoco.MjsBody, pin.SE3]]
) -> tuple[mujoco.MjsBody, pin.SE3]:
    frame = robot.pin_model.frames[frame_id]
    body, body_from_joint = bodies[frame.parentJoint]
    return body, body_from_joint * frame.placement


#: Mass (kg) and inertia (kg·m²) given to a massless moving link (a URDF link without
#: <inertial> between two joints), which MuJoCo refuses; Pinocchio keeps it massless.
TINY_MASS, TINY_INERTIA = 1e-6, 1e-10


def _massless_moving_links(spec: mujoco.MjSpec) -> None:
    for body in spec.bodies:
        if body.joints and body.mass <= 0.0:
            body.mass = TINY_MASS
            body.inertia = [TINY_INERTIA] * 3
            body.explicitinertial = True


def _strip(spec: mujoco.MjSpec) -> None:
    """Remove what the scene replaces or what no longer fits once joints are locked: the
    description's actuators (the scene adds its servos), keyframes (their qpos size changes) and
    tendons."""
    for element in [*spec.actuators, *spec.keys, *spec.tendons]:
        spec.delete(element)


def robot_spec(robot: RobotModel, meshes: bool = True) -> mujoco.MjSpec:
    """The robot-only MuJoCo spec of ``robot`` (see the module docstring); ``meshes=False``
    drops a URDF's mesh visuals (faster to build when nothing is rendered)."""
    spec = _load(robot, meshes)
    _strip(spec)
    _massless_moving_links(spec)
    posing = _load(robot, meshes=False)
    _strip(posing)
    _massless_moving_links(posing)
    m, d = _posed(posing, robot)
    bodies = _joint_bodies(spec, robot, m, d)
    _lock_joints(spec, robot, m, d)
    for i, name in enumerate(robot.joint_names):
        joint = spec.joint(name)
        if joint is None:
            raise InputError(f"{robot.description}: MuJoCo has no joint {name!r}")
        joint.armature = float(robot.armature[i])
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE  # the plant clips the command
    palms = {palm_geom_name(robot, s) for s in robot.hands}
    for geom in spec.geoms:
        if geom.name not in palms:
            geom.contype, geom.conaffinity = 0, 0
    frames = dict(zip(robot.point_names, robot.point_frame_ids, strict=True))
    for hand in robot.hands.values():
        frames[hand.frame] = hand.frame_id
        frames[hand.wrist_ft] = hand.wrist_frame_id
    for name, fid in frames.items():
        frame_name = robot.pin_model.frames[fid].name
        if spec.site(site_name(frame_name)) is not None:
            continue
        body, pose = _frame_in_body(robot, fid, bodies)
        site = body.add_site(name=site_name(frame_name), size=[0.008, 0.008, 0.008])
        site.rgba = [1.0, 0.3, 0.3, 1.0] if name in robot.point_names else [0.2, 0.9, 0.2, 1.0]
        _set_pose(site, pose.translation, pose.rotation)
    for side, hand in robot.hands.items():
        _palm(spec, robot, side, bodies)
        wrist = site_name(robot.pin_model.frames[hand.wrist_frame_id].name)
        for kind, sensor in (
            (mujoco.mjtSensor.mjSENS_FORCE, hand.force_sensor),
            (mujoco.mjtSensor.mjSENS_TORQUE, hand.torque_sensor),
        ):
            s = spec.add_sensor(name=sensor, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE)
            s.objname = wrist
    return spec


def robot_mujoco_model(robot: RobotModel, meshes: bool = False) -> mujoco.MjModel:
    """The compiled robot-only MuJoCo model of ``robot`` (:func:`robot_spec`), in the same joint
    order and frame names as its Pinocchio model."""
    return _compile(robot_spec(robot, meshes), robot)


def _palm(spec: mujoco.MjSpec, robot: RobotModel, side: str, bodies) -> None:
    hand = robot.hands[side]
    where = f"{robot.config.path if robot.config else robot.description}: hands.{side}"
    if hand.palm_geom:
        geom = spec.geom(hand.palm_geom)
        if geom is None:
            raise InputError(
                f"{where}.palm_geom: geom {hand.palm_geom!r} is not in the description"
            )
        geom.contype, geom.conaffinity = PALM_CONTYPE, 0
        return
    palm = hand.palm
    body, pose = _frame_in_body(robot, hand.frame_id, bodies)
    half = np.asarray(palm.half_size)
    local = np.array([palm.centre[0], -hand.palm_side * half[1], palm.centre[1]])
    geom = body.add_geom(
        name=palm_geom_name(robot, side),
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half,
        contype=PALM_CONTYPE,
        conaffinity=0,
        condim=4,
        friction=[palm.friction, 0.01, 0.0001],
        rgba=[0.85, 0.75, 0.65, 1.0],
    )
    geom.density = 0.0  # no mass where inertia comes from geoms
    _set_pose(geom, pose.translation + pose.rotation @ local, pose.rotation)
