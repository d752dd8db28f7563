"""Robot model: a Pinocchio model plus the map from our point names to its frames.

Pinocchio-style split: :class:`RobotModel` is the immutable description (model, frame ids, limits,
point names, hand geometry); :class:`RobotData` holds the work buffers. Algorithms are functions
``algorithm(model, data, q)``.

A robot is two files: a description (MJCF, or URDF) and a point-map JSON::

    {"format": "eigenmotion-point-map", "version": 1,
     "description": "upper_body.xml",             # relative to the JSON file
     "points": {"l_thumb": "l_thumb_site", ...,   # point name -> frame (MJCF site/body, URDF link)
                "r_elbow": {"frame": "r_forearm", "offset": [0, 0, 0.01]}},
     "hands": {"l": {"frame": "l_hand", "wrist_ft": "l_wrist", "force_sensor": "l_wrist_force",
                     "torque_sensor": "l_wrist_torque", "palm_geom": "l_palm", "palm_side": -1},
               "r": {...}},                       # optional (single arms have none)
     "hand_geometry": {"thumb": [x, y, z], "middle": [...], "pinky": [...], "wrist": [...]},
     "link_lengths": {"upper_arm": 0.25, "forearm": 0.23},
     "rest_pose": {"l_elbow_pitch": 0.35}}        # rad; joints not named are 0 (clipped to limits)

so another humanoid with two 7-DOF arms needs a new pair of files, not new code.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from eigenmotion.errors import DataFormatError, InputError

ASSETS = Path(__file__).resolve().parent / "assets"
DEFAULT_POINT_MAP = ASSETS / "upper_body.points.json"


@dataclass(frozen=True)
class HandInfo:
    """Frames and sensors of one hand.

    Attributes:
        frame_id: Pinocchio frame of the hand centre (x = fingers, y = palm normal, z = thumb).
        wrist_frame_id: Pinocchio frame of the wrist force/torque sensor.
        frame, wrist_ft: their names.
        force_sensor, torque_sensor: MuJoCo sensor names ('' when absent).
        palm_geom: MuJoCo palm geom name ('' when absent).
        palm_side: +1 if the palm faces the hand frame's +y, -1 if it faces -y.
    """

    frame_id: int
    wrist_frame_id: int
    frame: str
    wrist_ft: str
    force_sensor: str = ""
    torque_sensor: str = ""
    palm_geom: str = ""
    palm_side: int = 1


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Immutable robot description.

    Attributes:
        pin_model: the Pinocchio model (with gravity; revolute joints, nq = nv).
        point_names: names of the mapped points (e.g. the ten points of interest + wrists).
        point_frame_ids: ``(P,)`` Pinocchio frame id of each point.
        joint_names: the ``nv`` joint names in configuration order.
        q_min, q_max: ``(nq,)`` joint limits, rad.
        q_rest: ``(nq,)`` rest pose, rad.
        hands: side (``"l"``, ``"r"``) -> :class:`HandInfo`.
        hand_points: hand point (``thumb``, ``middle``, ``pinky``) -> ``(3,)`` offset in the hand
            frame, m.
        wrist_offset: ``(3,)`` wrist centre in the hand frame, m.
        link_lengths: e.g. ``{"upper_arm": 0.25, "forearm": 0.23}``, m.
        description: the robot description file.
        point_map: the point-map file ('' when built in code).
        mjcf_text: the MJCF text when the description is MJCF (for the MuJoCo scene), else ''.
    """

    pin_model: pin.Model
    point_names: tuple[str, ...]
    point_frame_ids: tuple[int, ...]
    joint_names: tuple[str, ...]
    q_min: np.ndarray
    q_max: np.ndarray
    q_rest: np.ndarray
    hands: dict[str, HandInfo] = field(default_factory=dict)
    hand_points: dict[str, np.ndarray] = field(default_factory=dict)
    wrist_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    link_lengths: dict[str, float] = field(default_factory=dict)
    description: str = ""
    point_map: str = ""
    mjcf_text: str = ""

    @property
    def nq(self) -> int:
        return self.pin_model.nq

    @property
    def nv(self) -> int:
        return self.pin_model.nv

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


def _read_json(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text()
    except OSError as exc:
        raise DataFormatError(path, f"cannot read point map ({exc.strerror})") from exc
    try:
        raw = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataFormatError(path, f"not valid JSON (line {exc.lineno}: {exc.msg})") from exc
    if not isinstance(raw, dict) or not isinstance(raw.get("points"), dict) or not raw["points"]:
        raise DataFormatError(path, "point map needs a non-empty 'points' object")
    return raw


def _build_pin_model(description: Path) -> tuple[pin.Model, str]:
    if not description.is_file():
        raise InputError(f"robot description {description} does not exist")
    suffix = description.suffix.lower()
    try:
        if suffix == ".urdf":
            return pin.buildModelFromUrdf(str(description)), ""
        if suffix in (".xml", ".mjcf"):
            return pin.buildModelFromMJCF(str(description)), description.read_text()
    except (ValueError, RuntimeError) as exc:
        raise DataFormatError(description, f"Pinocchio cannot parse it: {exc}") from exc
    raise InputError(f"robot description {description}: expected .urdf, .xml or .mjcf")


def _frame_id(model: pin.Model, name: str, where: str) -> int:
    if not model.existFrame(name):
        raise InputError(f"{where}: frame {name!r} is not in the robot description")
    return model.getFrameId(name)


def _add_point_frame(model: pin.Model, point: str, spec: Any, where: str) -> int:
    """Frame id of a point given as ``"frame"`` or ``{"frame": ..., "offset": [x, y, z]}``."""
    if isinstance(spec, str):
        return _frame_id(model, spec, where)
    if not isinstance(spec, dict) or not isinstance(spec.get("frame"), str):
        raise InputError(
            f"{where}: point {point!r} must map to a frame name or "
            "{'frame': name, 'offset': [x, y, z]}"
        )
    base = model.frames[_frame_id(model, spec["frame"], where)]
    offset = np.asarray(spec.get("offset", [0.0, 0.0, 0.0]), dtype=float).reshape(3)
    placement = base.placement * pin.SE3(np.eye(3), offset)
    name = f"eigenmotion/{point}"
    return model.addFrame(pin.Frame(name, base.parentJoint, placement, pin.FrameType.OP_FRAME))


def _vec3(raw: Any, where: str, key: str) -> np.ndarray:
    try:
        arr = np.asarray(raw, dtype=float).reshape(3)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{where}: {key} must be three numbers, got {raw!r}") from exc
    return arr


def load_robot(point_map: str | Path, description: str | Path | None = None) -> RobotModel:
    """Load a robot from its point-map JSON (and description file, default: the map's own).

    Args:
        point_map: the point-map JSON (see the module docstring).
        description: MJCF (``.xml``) or URDF (``.urdf``); default the map's ``description``
            relative to the map file.
    Raises:
        DataFormatError: unreadable JSON or description.
        InputError: a frame named in the map is missing (the message names file and frame).
    """
    map_path = Path(point_map)
    raw = _read_json(map_path)
    if description is None:
        if not isinstance(raw.get("description"), str):
            raise DataFormatError(map_path, "no 'description' file given")
        description = map_path.parent / raw["description"]
    desc_path = Path(description)
    model, mjcf_text = _build_pin_model(desc_path)
    where = f"{map_path} (description {desc_path.name})"
    return _assemble(model, raw, where, str(desc_path), str(map_path), mjcf_text)


def robot_from_mjcf_text(mjcf: str, point_map: dict[str, Any], name: str = "robot") -> RobotModel:
    """Build a :class:`RobotModel` from MJCF text and a point-map dict (e.g. generated arms)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.xml"
        path.write_text(mjcf)
        model, _ = _build_pin_model(path)
    return _assemble(model, point_map, f"{name} point map", f"<{name}>", "", mjcf)


def _assemble(
    model: pin.Model,
    raw: dict[str, Any],
    where: str,
    description: str,
    point_map: str,
    mjcf_text: str,
) -> RobotModel:
    if model.nq != model.nv:
        raise InputError(f"{where}: only revolute/prismatic joints are supported (nq != nv)")
    names = tuple(raw["points"])
    frame_ids = tuple(_add_point_frame(model, n, raw["points"][n], where) for n in names)
    hands: dict[str, HandInfo] = {}
    for side, h in (raw.get("hands") or {}).items():
        if side not in ("l", "r") or not isinstance(h, dict):
            raise InputError(f"{where}: 'hands' keys must be 'l'/'r' objects, got {side!r}")
        hands[side] = HandInfo(
            frame_id=_frame_id(model, h["frame"], where),
            wrist_frame_id=_frame_id(model, h.get("wrist_ft", h["frame"]), where),
            frame=h["frame"],
            wrist_ft=h.get("wrist_ft", h["frame"]),
            force_sensor=h.get("force_sensor", ""),
            torque_sensor=h.get("torque_sensor", ""),
            palm_geom=h.get("palm_geom", ""),
            palm_side=int(h.get("palm_side", 1)),
        )
    geometry = raw.get("hand_geometry") or {}
    hand_points = {
        k: _vec3(geometry[k], where, f"hand_geometry.{k}")
        for k in ("thumb", "middle", "pinky")
        if k in geometry
    }
    wrist = _vec3(geometry.get("wrist", [0.0, 0.0, 0.0]), where, "hand_geometry.wrist")
    joint_names = tuple(model.names[1:])
    q_min = np.array(model.lowerPositionLimit, dtype=float)
    q_max = np.array(model.upperPositionLimit, dtype=float)
    q_rest = np.zeros(model.nq)
    for joint, value in (raw.get("rest_pose") or {}).items():
        if joint not in joint_names:
            raise InputError(f"{where}: rest_pose names unknown joint {joint!r}")
        q_rest[model.idx_qs[model.getJointId(joint)]] = float(value)
    finite = np.isfinite(q_min) & np.isfinite(q_max)
    q_rest[finite] = np.clip(q_rest[finite], q_min[finite], q_max[finite])
    for arr in (q_min, q_max, q_rest):
        arr.setflags(write=False)
    return RobotModel(
        pin_model=model,
        point_names=names,
        point_frame_ids=frame_ids,
        joint_names=joint_names,
        q_min=q_min,
        q_max=q_max,
        q_rest=q_rest,
        hands=hands,
        hand_points=hand_points,
        wrist_offset=wrist,
        link_lengths={k: float(v) for k, v in (raw.get("link_lengths") or {}).items()},
        description=description,
        point_map=point_map,
        mjcf_text=mjcf_text,
    )


def default_robot() -> RobotModel:
    """The project's 15-DOF upper body (``assets/upper_body.xml`` + its point map)."""
    return load_robot(DEFAULT_POINT_MAP)


def rest_pose(model: RobotModel) -> np.ndarray:
    """The rest pose, ``(nq,)`` rad (a copy).

    For the default robot (its point map's ``rest_pose``): arms hanging, palms to the thighs,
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
