"""The robot's visual geometry and its pose by forward kinematics.

The shapes come from the robot's MJCF as MuJoCo compiles it (boxes, capsules, cylinders,
spheres, ellipsoids; ``fromto`` already turned into a local pose), each attached to its body;
the bodies are posed by Pinocchio's forward kinematics, whose MJCF parser makes one frame per
body with the body's name. A robot without MJCF text (URDF) gets frames and no shapes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from eigenmotion.robot.model import RobotModel


@dataclass(frozen=True, eq=False)
class Shape:
    """One visual shape, as a triangle mesh in its body's frame.

    Attributes:
        name: the geom name (``geom<i>`` when unnamed).
        body: index into :attr:`RobotGeometry.bodies` (-1: fixed in the world).
        vertices: ``(V, 3)`` m, in the body frame (the world frame when fixed).
        faces: ``(F, 3)`` vertex indices.
        rgb: ``(3,)`` colour, 0..255.
        kind: ``box``, ``capsule``, ``cylinder``, ``sphere`` or ``ellipsoid``.
    """

    name: str
    body: int
    vertices: np.ndarray
    faces: np.ndarray
    rgb: tuple[int, int, int]
    kind: str


@dataclass(frozen=True, eq=False)
class RobotGeometry:
    """The bodies (Pinocchio frames) of a robot and the shapes attached to them.

    Attributes:
        bodies: body names, parents before children.
        frame_ids: ``(B,)`` Pinocchio frame id of each body.
        shapes: the visual shapes.
    """

    bodies: tuple[str, ...]
    frame_ids: tuple[int, ...]
    shapes: tuple[Shape, ...]


def _mesh(kind: str, size: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of a MuJoCo primitive of ``size`` (MuJoCo's half-size conventions)."""
    import trimesh

    if kind == "box":
        m = trimesh.creation.box(extents=2 * size[:3])
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=size[0])
    elif kind == "ellipsoid":
        m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        m.apply_scale(size[:3])
    elif kind == "capsule":
        m = trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[24, 12])
    elif kind == "cylinder":
        m = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=24)
    else:
        raise ValueError(kind)
    return np.asarray(m.vertices, float), np.asarray(m.faces, np.int32)


_KINDS = {"box", "sphere", "ellipsoid", "capsule", "cylinder"}


def robot_geometry(robot: RobotModel) -> RobotGeometry:
    """The bodies and primitive shapes of ``robot`` (as MuJoCo compiles its description; mesh
    visuals are not drawn)."""
    import mujoco

    from eigenmotion.robot.mjspec import robot_mujoco_model

    model = robot.pin_model
    bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    mj = robot_mujoco_model(robot)
    shapes = []
    for g in range(mj.ngeom):
        kind = mujoco.mjtGeom(mj.geom_type[g]).name.removeprefix("mjGEOM_").lower()
        body = mj.body(mj.geom_bodyid[g]).name
        if kind not in _KINDS or body not in bodies:
            continue
        vertices, faces = _mesh(kind, np.asarray(mj.geom_size[g], float))
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, mj.geom_quat[g])
        vertices = vertices @ rot.reshape(3, 3).T + mj.geom_pos[g]
        rgb = tuple(round(float(255 * c)) for c in mj.geom_rgba[g][:3])
        name = mj.geom(g).name or f"geom{g}"
        shapes.append(Shape(name, bodies.index(body), vertices, faces, rgb, kind))
    ids = tuple(model.getFrameId(b) for b in bodies)
    return RobotGeometry(tuple(bodies), ids, tuple(shapes))


def body_poses(
    robot: RobotModel, geometry: RobotGeometry, data: pin.Data, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """World poses of the bodies at ``q`` (rad): ``(B, 4)`` quaternions (w, x, y, z), ``(B, 3)`` m."""
    pin.framesForwardKinematics(robot.pin_model, data, np.asarray(q, dtype=float))
    wxyz = np.empty((len(geometry.bodies), 4))
    pos = np.empty((len(geometry.bodies), 3))
    for i, f in enumerate(geometry.frame_ids):
        placement = data.oMf[f]
        xyzw = pin.Quaternion(placement.rotation).coeffs()
        wxyz[i] = [xyzw[3], xyzw[0], xyzw[1], xyzw[2]]
        pos[i] = placement.translation
    return wxyz, pos


def task_scene_shapes(
    robot: RobotModel, ball_position: np.ndarray, ball_radius: float
) -> tuple[tuple[Shape, ...], float]:
    """The task scene's fixed shapes around the robot (the ball's stand and its supports) in
    world coordinates, for a ball starting at ``ball_position`` ``(3,)`` m, and the floor's z, m.

    Built from the same MuJoCo scene the task runs in (:func:`~eigenmotion.robot.scene.build_scene`).
    """
    import mujoco

    from eigenmotion.robot.scene import BallParams, build_scene, placed

    position = tuple(float(x) for x in ball_position)
    ball, scene = placed(robot, BallParams(radius=ball_radius, position=position))
    model = build_scene(robot, ball, scene)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    robot_bodies = {f.name for f in robot.pin_model.frames if f.type == pin.FrameType.BODY}
    shapes = []
    for g in range(model.ngeom):
        body = model.body(model.geom_bodyid[g]).name
        kind = mujoco.mjtGeom(model.geom_type[g]).name.removeprefix("mjGEOM_").lower()
        if body in robot_bodies or body in ("world", "ball") or kind not in _KINDS:
            continue
        vertices, faces = _mesh(kind, np.asarray(model.geom_size[g], float))
        vertices = vertices @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        rgb = tuple(round(float(255 * c)) for c in model.geom_rgba[g][:3])
        shapes.append(Shape(model.geom(g).name or f"geom{g}", -1, vertices, faces, rgb, kind))
    return tuple(shapes), float(scene.floor_height)
