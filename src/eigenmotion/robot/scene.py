"""The MuJoCo scene of the task: robot + stand + free ball + floor, lights and cameras.

Built on the MuJoCo side only, with ``mujoco.MjSpec`` around the robot of
:func:`eigenmotion.robot.mjspec.robot_spec` (made from the robot's own URDF or MJCF; Pinocchio
reads the robot alone: it would drop or choke on the ball, see docs/method.md). The scene adds one
servo actuator per active joint (``general`` actuators with position and velocity feedback whose
gains the plant sets; the plant keeps the whole command within the effort limits), the world options (2 kHz,
implicit-in-velocity integration), a stand carrying the ball on three small supports and two
cameras for 640x480 offscreen rendering (``front`` and ``three_quarter``), all placed from the
robot's :class:`~eigenmotion.robot.model.TaskPlacement` unless given. A contact sensor per hand
reports the ball's contacts with its palm (:func:`palm_contact_sensors`; the plant's grip metric
reads them inside its compiled physics step).

Collision filtering: the ball (contype 1, conaffinity 3) touches the stand and floor (1/1) and
the palms (contype 2, conaffinity 0); nothing else of the robot collides.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from eigenmotion import validate
from eigenmotion.errors import InputError
from eigenmotion.robot.mjspec import palm_geom_name, robot_spec
from eigenmotion.robot.model import RobotModel


@dataclass(frozen=True)
class BallParams:
    """The ball (docs/method.md §12: R = 0.15 m, 0.28 kg; hollow-sphere inertia 2/3 m R²).

    ``friction`` is the sliding friction of every contact of the ball (palms, stand, floor) and
    ``torsional_friction`` (m) its torsional friction (the torque about the contact normal it
    resists per N of normal force): the ball geom has the higher MuJoCo priority, so its
    friction and contact dimension (sliding + torsional) are used for the pair.
    ``position`` (robot frame, m): where it rests on the stand; ``None`` places it from the
    robot's reach (:func:`placed`).
    """

    radius: float = 0.15
    mass: float = 0.28
    friction: float = 0.8
    position: tuple[float, float, float] | None = None
    torsional_friction: float = 0.01

    def __post_init__(self) -> None:
        validate.positive(self.radius, "ball radius (m)", 5.0)
        validate.positive(self.mass, "ball mass (kg)", 1000.0)
        validate.number(self.friction, "ball friction", 0.0, 10.0)
        validate.number(self.torsional_friction, "ball torsional friction (m)", 0.0, 1.0)
        if self.position is not None:
            validate.positions(self.position, "ball position", (3,))


@dataclass(frozen=True)
class SceneParams:
    """World options and stand geometry.

    Attributes:
        timestep: physics step, s (2 kHz default: two steps per 1 ms control period,
            ``PlantParams.substeps``; docs/method.md §7.6).
        floor_height: floor z in the robot frame (origin on the waist axis), m; ``None``: from
            the robot's placement.
        support_radius: radius of the circle of the three ball supports on the stand, m.
        support_size: radius of each support sphere, m.
        integrator: MuJoCo integrator name.
        meshes: load the robot description's mesh visuals (only rendering needs them).
    """

    timestep: float = 5e-4
    floor_height: float | None = None
    support_radius: float = 0.06
    support_size: float = 0.015
    integrator: str = "implicitfast"
    meshes: bool = True

    def __post_init__(self) -> None:
        validate.positive(self.timestep, "timestep (s)", 0.1)
        if self.floor_height is not None:
            validate.number(self.floor_height, "floor_height (m)", -100.0, 100.0)
        validate.positive(self.support_radius, "support_radius (m)", 5.0)
        validate.positive(self.support_size, "support_size (m)", 5.0)


def placed(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> tuple[BallParams, SceneParams]:
    """``ball`` and ``scene`` with what they leave open taken from the robot's
    :class:`~eigenmotion.robot.model.TaskPlacement`: the ball position and floor height when
    ``None``, the ball radius when it is the default one and the robot's config gives one."""
    ball = ball or BallParams()
    scene = scene or SceneParams()
    where = robot.placement
    if where is None:
        if ball.position is None or scene.floor_height is None:
            raise InputError(
                f"{robot.description}: no task placement; give the ball position and floor"
            )
        return ball, scene
    if ball.position is None:
        ball = replace(ball, position=tuple(where.ball_position))
    if where.ball_radius is not None and ball.radius == BallParams().radius:
        ball = replace(ball, radius=where.ball_radius)
    if scene.floor_height is None:
        scene = replace(scene, floor_height=where.floor_height)
    return ball, scene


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
    if ball.position is None:
        raise InputError("the ball has no position: place it with scene.placed(robot, ball)")
    reach = ball.radius + scene.support_size
    if scene.support_radius >= reach:
        raise InputError("the stand supports are wider than the ball")
    return float(ball.position[2] - np.sqrt(reach**2 - scene.support_radius**2))


def _world(spec: mujoco.MjSpec, scene: SceneParams) -> None:
    spec.option.timestep = scene.timestep
    try:
        spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{scene.integrator.upper()}")
    except AttributeError:
        raise InputError(f"unknown MuJoCo integrator {scene.integrator!r}") from None
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 640, 480
    spec.visual.quality.shadowsize = 1024
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    tex = mujoco.mjtTexture
    spec.add_texture(
        name="eigenmotion_sky",
        type=tex.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=256,
        height=256,
        rgb1=[0.75, 0.82, 0.9],
        rgb2=[0.35, 0.4, 0.5],
    )
    spec.add_texture(
        name="eigenmotion_grid",
        type=tex.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.82, 0.84, 0.86],
        rgb2=[0.7, 0.72, 0.75],
    )
    floor = spec.add_material(name="eigenmotion_floor", texrepeat=[6, 6], reflectance=0.05)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "eigenmotion_grid"


def _stand_and_ball(world: mujoco.MjsBody, ball: BallParams, scene: SceneParams) -> None:
    box = mujoco.mjtGeom
    world.add_geom(
        name="floor",
        type=box.mjGEOM_PLANE,
        size=[3.0, 3.0, 0.1],
        pos=[0.0, 0.0, scene.floor_height],
        material="eigenmotion_floor",
        contype=1,
        conaffinity=1,
    )
    bx, by, _ = ball.position
    z_sup = support_height(ball, scene)
    stand = world.add_body(name="stand", pos=[bx, by, 0.0])
    stand.add_geom(
        name="stand_pillar",
        type=box.mjGEOM_CYLINDER,
        fromto=[0.0, 0.0, scene.floor_height, 0.0, 0.0, z_sup],
        size=[scene.support_radius + 0.02, 0.0, 0.0],
        rgba=[0.45, 0.35, 0.25, 1.0],
        contype=1,
        conaffinity=1,
    )
    for k in range(3):
        ang = 2 * np.pi * k / 3
        stand.add_geom(
            name=f"stand_support_{k}",
            type=box.mjGEOM_SPHERE,
            pos=[scene.support_radius * np.cos(ang), scene.support_radius * np.sin(ang), z_sup],
            size=[scene.support_size, 0.0, 0.0],
            rgba=[0.3, 0.3, 0.3, 1.0],
            contype=1,
            conaffinity=1,
        )
    body = world.add_body(name="ball", pos=list(ball.position))
    body.add_freejoint(name="ball_free")
    body.mass = ball.mass
    body.inertia = [2.0 / 3.0 * ball.mass * ball.radius**2] * 3
    body.ipos = [0.0, 0.0, 0.0]
    body.explicitinertial = True
    body.add_geom(
        name="ball_geom",
        type=box.mjGEOM_SPHERE,
        size=[ball.radius, 0.0, 0.0],
        friction=[ball.friction, ball.torsional_friction, 0.0001],
        rgba=[0.9, 0.35, 0.2, 1.0],
        contype=1,
        conaffinity=3,
        density=0.0,
        # The higher priority makes MuJoCo use this geom's contact parameters for every pair:
        # its friction (not the max of both geoms'), and its condim, so condim=4 keeps the
        # torsional friction the palms ask for (with condim=3 a ball squeezed between two
        # palms spins freely about the palm-to-palm axis and rolls out of the grasp).
        priority=1,
        condim=4,
    )
    site = body.add_site(name="ball_centre", size=[0.01, 0.01, 0.01])
    site.rgba = [1.0, 1.0, 1.0, 1.0]


def _lights_and_cameras(world: mujoco.MjsBody, robot: RobotModel, ball: BallParams) -> None:
    """Lights and cameras placed around the ball and the robot, scaled by its reach."""
    target = np.asarray(ball.position, float)
    reach = robot.link_lengths.get("upper_arm", 0.25) + robot.link_lengths.get("forearm", 0.23)
    centre = 0.5 * target + 0.5 * np.array([0.0, 0.0, target[2]])  # between robot and ball
    scale = reach / 0.48
    world.add_light(
        name="key",
        pos=list(target + scale * np.array([1.1, 1.0, 2.3])),
        dir=[-0.5, -0.3, -1.0],
        diffuse=[0.6, 0.6, 0.6],
        castshadow=False,
    )
    world.add_light(
        name="fill",
        pos=list(target + scale * np.array([-1.4, -1.5, 1.8])),
        dir=[0.4, 0.6, -1.0],
        diffuse=[0.3, 0.3, 0.3],
        castshadow=False,
    )
    for name, offset in (("front", (1.65, 0.0, 0.2)), ("three_quarter", (1.2, 1.25, 0.6))):
        pos = centre + scale * np.array(offset)
        camera = world.add_camera(name=name, pos=list(pos), fovy=45.0)
        camera.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
        camera.alt.xyaxes = look_at(pos, centre)


def _servos(spec: mujoco.MjSpec, robot: RobotModel) -> None:
    for i, joint in enumerate(robot.joint_names):
        k_p, k_d = float(robot.servo_kp[i]), float(robot.servo_kd[i])
        act = spec.add_actuator(
            name=f"servo_{joint}",
            target=joint,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
        )
        act.gainprm[0] = k_p
        act.biasprm[:3] = [0.0, -k_p, -k_d]


def scene_spec(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> mujoco.MjSpec:
    """The scene's ``MjSpec``: robot + stand + free ball + floor + lights + cameras + servos."""
    ball, scene = placed(robot, ball, scene)
    spec = robot_spec(robot, scene.meshes)
    _world(spec, scene)
    _stand_and_ball(spec.worldbody, ball, scene)
    _lights_and_cameras(spec.worldbody, robot, ball)
    _servos(spec, robot)
    palm_contact_sensors(spec, robot)
    return spec


#: Slots of each palm contact sensor (contacts it reports; the ball touches a palm at one point,
#: a concave or multi-contact palm at a few).
PALM_CONTACT_SLOTS = 4


def palm_contact_sensor_name(side: str) -> str:
    """Name of the contact sensor between the ball and the palm of ``side`` in the scene."""
    return f"eigenmotion_{side}_palm_contact"


def palm_contact_sensors(spec: mujoco.MjSpec, robot: RobotModel) -> None:
    """One contact sensor per hand (:func:`palm_contact_sensor_name`): the ball's contacts with
    the palm geom, :data:`PALM_CONTACT_SLOTS` slots of ``found force`` in MuJoCo's contact order
    (``reduce="none"``): the number of matched contacts, then each one's force in its contact
    frame (``mj_contactForce``, normal first)."""
    fields = mujoco.mjtConDataField
    data = (1 << int(fields.mjCONDATA_FOUND)) | (1 << int(fields.mjCONDATA_FORCE))
    for side in robot.hands:
        spec.add_sensor(
            name=palm_contact_sensor_name(side),
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_GEOM,
            objname="ball_geom",
            reftype=mujoco.mjtObj.mjOBJ_GEOM,
            refname=palm_geom_name(robot, side),
            intprm=[data, 0, PALM_CONTACT_SLOTS],
        )


def scene_mjcf(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> str:
    """MJCF text of the scene (for inspection; meshes are referenced by absolute path)."""
    spec = scene_spec(robot, ball, scene)
    spec.compile()
    return spec.to_xml()


def build_scene(
    robot: RobotModel, ball: BallParams | None = None, scene: SceneParams | None = None
) -> mujoco.MjModel:
    """Compile the scene (robot + stand + free ball + floor + lights + cameras + servos)."""
    try:
        return scene_spec(robot, ball, scene).compile()
    except ValueError as exc:
        raise InputError(f"{robot.description}: MuJoCo cannot compile the scene: {exc}") from None
