"""Robot model: a Pinocchio model plus the map from our point names to its frames.

Pinocchio-style split: :class:`RobotModel` is the immutable description (model, frame ids, limits,
point names, hands, per-joint settings); :class:`RobotData` holds the work buffers. Algorithms
are functions ``algorithm(model, data, q)``.

A robot is one config file (TOML, :mod:`eigenmotion.robot.config`) naming its description (URDF
or MJCF), the active joints (waist + two arms; the rest are locked, and the Pinocchio model is the
reduced one), the point map and the hands; :func:`eigenmotion.robot.loader.load_robot` reads it
(:mod:`eigenmotion.robot.loader`), and the built-in robot is ``assets/upper_body.toml``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from eigenmotion.errors import InputError

if TYPE_CHECKING:
    from eigenmotion.robot.config import PalmSpec, RobotConfig

ASSETS = Path(__file__).resolve().parent / "assets"
DEFAULT_CONFIG = ASSETS / "upper_body.toml"


@dataclass(frozen=True)
class HandInfo:
    """Frames and contact geometry of one hand.

    Attributes:
        frame_id: Pinocchio frame of the hand (x = fingers, z = thumb, y = z × x; origin on the
            palm's contact surface).
        wrist_frame_id: Pinocchio frame of the wrist force/torque sensor.
        frame, wrist_ft: their Pinocchio frame names.
        palm_geom: the description's palm geom ('' when the palm box is added).
        palm_side: +1 if the palm faces the hand frame's +y, -1 if it faces -y.
        palm: the palm box added when ``palm_geom`` is ''.
        force_sensor, torque_sensor: MuJoCo sensor names of the task scene.
    """

    frame_id: int
    wrist_frame_id: int
    frame: str
    wrist_ft: str
    palm_geom: str = ""
    palm_side: int = 1
    palm: PalmSpec | None = None
    force_sensor: str = ""
    torque_sensor: str = ""


@dataclass(frozen=True)
class TaskPlacement:
    """Where the task scene goes for this robot (robot frame, m).

    Attributes:
        ball_position: ``(3,)`` ball centre on the stand.
        floor_height: floor z.
        ball_radius: ball radius, or ``None`` for the task default.
    """

    ball_position: tuple[float, float, float]
    floor_height: float
    ball_radius: float | None = None


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Immutable robot description.

    Attributes:
        pin_model: the Pinocchio model of the active joints (locked joints welded; with
            gravity; revolute joints, nq = nv).
        point_names: names of the mapped points (e.g. the ten points of interest + wrists).
        point_frame_ids: ``(P,)`` Pinocchio frame id of each point.
        joint_names: the ``nv`` active joint names in configuration order.
        q_min, q_max: ``(nq,)`` joint limits, rad.
        q_rest: ``(nq,)`` rest pose, rad.
        hands: side (``"l"``, ``"r"``) -> :class:`HandInfo`.
        hand_offsets: side -> hand point (``thumb``, ``middle``, ``pinky``) -> ``(3,)`` offset
            in that hand's frame, m.
        wrist_offsets: side -> ``(3,)`` wrist centre in that hand's frame, m.
        link_lengths: ``upper_arm``, ``forearm`` (and ``shoulder_width`` when measurable), m.
        arms: ``"waist"``, ``"l"``, ``"r"`` -> the active joints of each part.
        locked: locked joint name -> value (1-DOF joints; rad or m).
        armature: ``(nv,)`` rotor inertia of the active joints, kg·m².
        vdm_damping: ``(nv,)`` joint damping C₀ of the VDM, N·m·s/rad.
        servo_kp, servo_kd: ``(nv,)`` joint servo gains, N·m/rad and N·m·s/rad.
        effort_limit: ``(nv,)`` joint effort limits, N·m (inf: none).
        placement: where the task scene goes (``None``: nowhere; give the ball's position).
        description: the robot description file ('' for text).
        config: the parsed robot config.
        mjcf_text: MJCF text of a robot built in code, else ''.
    """

    pin_model: pin.Model
    point_names: tuple[str, ...]
    point_frame_ids: tuple[int, ...]
    joint_names: tuple[str, ...]
    q_min: np.ndarray
    q_max: np.ndarray
    q_rest: np.ndarray
    hands: dict[str, HandInfo] = field(default_factory=dict)
    hand_offsets: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    wrist_offsets: dict[str, np.ndarray] = field(default_factory=dict)
    link_lengths: dict[str, float] = field(default_factory=dict)
    arms: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    locked: Mapping[str, float] = field(default_factory=dict)
    armature: np.ndarray = field(default_factory=lambda: np.zeros(0))
    vdm_damping: np.ndarray = field(default_factory=lambda: np.zeros(0))
    servo_kp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    servo_kd: np.ndarray = field(default_factory=lambda: np.zeros(0))
    effort_limit: np.ndarray = field(default_factory=lambda: np.zeros(0))
    placement: TaskPlacement | None = None
    description: str = ""
    config: RobotConfig | None = None
    mjcf_text: str = ""

    @property
    def nq(self) -> int:
        return self.pin_model.nq

    @property
    def nv(self) -> int:
        return self.pin_model.nv

    @property
    def hand_points(self) -> dict[str, np.ndarray]:
        """The left hand's point offsets (see :attr:`hand_offsets` for each hand)."""
        return self.hand_offsets.get("l") or next(iter(self.hand_offsets.values()), {})

    def point_index(self, names: Sequence[str] | None = None) -> np.ndarray:
        """Indices into :attr:`point_names` of ``names`` (all points when ``None``), ``(k,)``."""
        if names is None:
            return np.arange(len(self.point_names))
        missing = [n for n in names if n not in self.point_names]
        if missing:
            raise InputError(
                f"robot has no point(s) {missing}; available: {list(self.point_names)}"
            )
        return np.array([self.point_names.index(n) for n in names], dtype=int)

    def frame_ids(self, names: Sequence[str] | None = None) -> list[int]:
        """Pinocchio frame ids of the points ``names`` (all points when ``None``)."""
        return [self.point_frame_ids[i] for i in self.point_index(names)]

    def create_data(self) -> RobotData:
        """A fresh :class:`RobotData` for this model."""
        return RobotData(self.pin_model.createData())


@dataclass(eq=False)
class RobotData:
    """Work buffers of a :class:`RobotModel` (a ``pinocchio.Data``)."""

    pin_data: pin.Data


def rest_pose(model: RobotModel) -> np.ndarray:
    """The rest pose, ``(nq,)`` rad (a copy).

    The config's ``[joints.rest]``; for the built-in robot arms hanging, palms to the thighs,
    thumbs forward, shoulder roll 5° outward (hands clear of the torso) and elbows bent 20°, so
    no joint starts inside the 5° margin where the VDM's joint-limit torque acts.
    """
    return np.array(model.q_rest)


def update_kinematics(model: RobotModel, data: RobotData, q: np.ndarray) -> None:
    """Forward kinematics and joint Jacobians at ``q`` (for the point functions below)."""
    pin.computeJointJacobians(model.pin_model, data.pin_data, np.asarray(q, dtype=float))
    pin.updateFramePlacements(model.pin_model, data.pin_data)


def point_positions(
    model: RobotModel, data: RobotData, q: np.ndarray, names: Sequence[str] | None = None
) -> np.ndarray:
    """World positions of the points ``names`` (all when ``None``) at ``q``, ``(P, 3)`` m."""
    update_kinematics(model, data, q)
    return np.array([data.pin_data.oMf[f].translation for f in model.frame_ids(names)])


def point_jacobians(
    model: RobotModel, data: RobotData, q: np.ndarray, names: Sequence[str] | None = None
) -> np.ndarray:
    """Translational Jacobians of the points at ``q``, ``(P, 3, nv)`` (m/rad, world axes)."""
    update_kinematics(model, data, q)
    return np.array(
        [
            pin.getFrameJacobian(model.pin_model, data.pin_data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
            for f in model.frame_ids(names)
        ]
    )


def point_velocities(
    model: RobotModel,
    data: RobotData,
    q: np.ndarray,
    v: np.ndarray,
    names: Sequence[str] | None = None,
) -> np.ndarray:
    """World velocities of the points, ``(P, 3)`` m/s (``J(q) v``)."""
    return point_jacobians(model, data, q, names) @ np.asarray(v, dtype=float)


def frame_pose(
    model: RobotModel, data: RobotData, q: np.ndarray, frame_id: int
) -> tuple[np.ndarray, np.ndarray]:
    """Rotation ``(3, 3)`` and position ``(3,)`` m of a Pinocchio frame at ``q``."""
    pin.framesForwardKinematics(model.pin_model, data.pin_data, np.asarray(q, dtype=float))
    oMf = data.pin_data.oMf[frame_id]
    return np.array(oMf.rotation), np.array(oMf.translation)


def hand_pose(
    model: RobotModel, data: RobotData, q: np.ndarray, side: str
) -> tuple[np.ndarray, np.ndarray]:
    """Hand-frame rotation ``(3, 3)`` and hand-centre position ``(3,)`` m of ``side``."""
    if side not in model.hands:
        raise InputError(f"robot has no hand {side!r}; hands: {sorted(model.hands)}")
    return frame_pose(model, data, q, model.hands[side].frame_id)
