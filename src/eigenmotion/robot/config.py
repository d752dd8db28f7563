"""Robot config files: one TOML file describing a humanoid for eigenmotion.

A config names a robot description (URDF or MJCF), which of its joints the task drives (the
waist and two arms; every other joint is locked), how our point names map to its frames, the
hands (frame, wrist force/torque frame, palm contact geometry), per-joint settings given by name
or by glob pattern (rotor inertia, VDM joint damping, servo gains, effort limits, rest pose) and
where the task scene goes. The commented example is the built-in robot's config,
``eigenmotion/robot/assets/upper_body.toml``; the README documents every key.

Parsing is strict: an unknown key, a wrong type or a missing file raises
:class:`~eigenmotion.errors.InputError` with one line naming the file, the key and the problem.
The frames and joints named here are checked against the description by
:func:`eigenmotion.robot.model.load_robot`.
"""

from __future__ import annotations

import fnmatch
import os
import sys
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import InputError

PACKAGE_PREFIX = "package://"
SIDES = ("l", "r")


@dataclass(frozen=True)
class FrameSpec:
    """A frame of the description plus an optional fixed transform.

    Attributes:
        frame: name of a frame of the description (URDF link, MJCF body or site).
        translation: ``(3,)`` offset in that frame, m.
        rotation: ``(3, 3)`` rotation of the new frame in that frame.
    """

    frame: str
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))

    @property
    def is_plain(self) -> bool:
        """Whether this is the named frame itself (no offset, no rotation)."""
        return not any(self.translation) and np.allclose(self.rotation, np.eye(3))


@dataclass(frozen=True)
class PalmSpec:
    """Palm contact box added to a hand that has no palm geometry.

    Attributes:
        half_size: ``(3,)`` half extents along the hand frame's x (fingers), y (palm normal) and
            z (thumb) axes, m. The box's contact face is the hand frame's y = 0 plane on the
            palm side; the box lies behind it.
        centre: ``(2,)`` x and z of the box centre in the hand frame, m.
        friction: sliding friction coefficient.
    """

    half_size: tuple[float, float, float] = (0.07, 0.01, 0.045)
    centre: tuple[float, float] = (0.02, 0.0)
    friction: float = 1.0


@dataclass(frozen=True)
class HandSpec:
    """One hand.

    Attributes:
        frame: the hand frame (x along the fingers, z towards the thumb, y = z × x; origin on
            the palm's contact surface between thumb and pinky).
        wrist_ft: the wrist force/torque sensor frame (default the hand frame).
        palm_side: the palm faces the hand frame's ``+y`` (+1) or ``-y`` (-1); default -1 for
            the left hand and +1 for the right (both palms face the object at the grasp).
        palm_geom: name of an existing palm geom of the description, or ``""``.
        palm: the palm box to add when ``palm_geom`` is empty.
        wrist_offset: ``(3,)`` wrist centre in the hand frame, m; ``None``: measured (the
            ``{side}_wrist`` point, else the wrist F/T frame).
    """

    frame: FrameSpec
    wrist_ft: FrameSpec
    palm_side: int
    palm_geom: str = ""
    palm: PalmSpec = field(default_factory=PalmSpec)
    wrist_offset: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class SceneSpec:
    """Where the task scene goes, relative to the robot's reach at its rest pose.

    The ball's centre is ``forward`` reaches ahead of the shoulders' mid-point (x) and ``below``
    reaches below it (z), where one reach is upper arm + forearm; ``ball_position`` (robot
    frame, m) overrides that. The floor is ``floor_below`` reaches below the shoulders unless
    ``floor_height`` (m) is given.
    """

    forward: float = 0.83
    below: float = 0.42
    floor_below: float = 2.8
    ball_position: tuple[float, float, float] | None = None
    floor_height: float | None = None
    ball_radius: float | None = None


@dataclass(frozen=True)
class RobotConfig:
    """A parsed robot config (see the module docstring and the README).

    Attributes:
        path: the config file ('' for a config built in code).
        name: a human-readable name.
        description: the URDF / MJCF file (resolved), or ``None`` when ``description_text`` is
            given.
        description_text: MJCF text of a robot built in code.
        waist, left_arm, right_arm: active joints.
        locked: joint name or pattern -> locked value, rad (or m); unmatched joints lock at 0
            clipped to their limits.
        rest: active joint name or pattern -> rest angle, rad.
        armature, vdm_damping, effort: joint name or pattern -> value.
        servo: joint name or pattern -> ``(k_p, k_d)``.
        points: point name -> frame.
        hands: side -> hand.
        link_lengths: given link lengths, m (the rest are measured).
        scene: scene placement.
        packages: ROS package name -> folder, for ``package://`` references.
    """

    path: str
    name: str
    description: Path | None
    description_text: str
    waist: tuple[str, ...]
    left_arm: tuple[str, ...]
    right_arm: tuple[str, ...]
    locked: Mapping[str, float]
    rest: Mapping[str, float]
    armature: Mapping[str, float]
    vdm_damping: Mapping[str, float]
    effort: Mapping[str, float]
    servo: Mapping[str, tuple[float, float]]
    points: Mapping[str, FrameSpec]
    hands: Mapping[str, HandSpec]
    link_lengths: Mapping[str, float]
    scene: SceneSpec
    packages: Mapping[str, Path] = field(default_factory=dict)

    @property
    def active_joints(self) -> tuple[str, ...]:
        """Waist, then left arm, then right arm joints."""
        return self.waist + self.left_arm + self.right_arm

    def where(self, key: str) -> str:
        """``file: key`` prefix for error messages."""
        return f"{self.path or 'robot config'}: {key}"


def lookup(table: Mapping[str, Any], name: str) -> Any | None:
    """The value for ``name`` in a name-or-glob-pattern table: the exact name wins, then the
    first pattern (in file order) that matches; ``None`` when nothing matches."""
    if name in table:
        return table[name]
    for pattern, value in table.items():
        if fnmatch.fnmatchcase(name, pattern):
            return value
    return None


# -- reading -------------------------------------------------------------------------------------
_TOP_KEYS = {
    "name",
    "description",
    "joints",
    "points",
    "hands",
    "link_lengths",
    "scene",
    "packages",
}
_JOINT_KEYS = {"waist", "left_arm", "right_arm", "locked", "rest"} | {
    "armature",
    "vdm_damping",
    "effort",
    "servo",
}
_HAND_KEYS = {"frame", "wrist_ft", "palm_side", "palm_geom", "palm", "wrist_offset"}
_SCENE_KEYS = {"forward", "below", "floor_below", "ball_position", "floor_height", "ball_radius"}


def read_config(path: str | Path) -> RobotConfig:
    """Parse a robot config TOML file (the description is resolved relative to it)."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except OSError as exc:
        raise InputError(f"{path}: cannot read robot config ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    return parse_config(raw, str(path), path.parent)


def parse_config(raw: Mapping[str, Any], path: str = "", base: Path | None = None) -> RobotConfig:
    """A :class:`RobotConfig` from a parsed TOML table (``base``: folder for relative paths).

    A config built in code may give ``description_text`` (MJCF text) instead of a file.
    """
    where = path or "robot config"
    text = raw.get("description_text", "")
    _unknown(raw, _TOP_KEYS | {"description_text"}, where, "")
    packages = {
        str(k): _resolve_path(str(v), base, where, f"packages.{k}")
        for k, v in _table(raw, "packages", where).items()
    }
    description = None
    if not text:
        ref = _string(raw, "description", where)
        description = resolve_resource(ref, base, packages, f"{where}: description")
    joints = _table(raw, "joints", where, required=True)
    _unknown(joints, _JOINT_KEYS, where, "joints.")
    arms = {k: _names(joints, k, where) for k in ("waist", "left_arm", "right_arm")}
    if not arms["left_arm"] and not arms["right_arm"]:
        raise InputError(f"{where}: joints.left_arm: list the arms' joints (shoulder to wrist)")
    servo = {}
    for key, value in _table(joints, "servo", where, prefix="joints.").items():
        if not isinstance(value, Mapping) or set(value) - {"k_p", "k_d"} or "k_p" not in value:
            raise InputError(f"{where}: joints.servo.{key}: expected {{k_p = ..., k_d = ...}}")
        servo[key] = (
            _positive(value["k_p"], where, f"joints.servo.{key}.k_p"),
            _positive(value.get("k_d", 0.0), where, f"joints.servo.{key}.k_d", strict=False),
        )
    points = {
        name: _frame_spec(spec, where, f"points.{name}")
        for name, spec in _table(raw, "points", where, required=True).items()
    }
    hands = {}
    for side, spec in _table(raw, "hands", where).items():
        if side not in SIDES or not isinstance(spec, Mapping):
            raise InputError(f"{where}: hands.{side}: hand tables are [hands.l] and [hands.r]")
        hands[side] = _hand_spec(side, spec, where)
    lengths = {
        k: _positive(v, where, f"link_lengths.{k}")
        for k, v in _table(raw, "link_lengths", where).items()
    }
    return RobotConfig(
        path=path,
        name=str(raw.get("name", Path(path).stem if path else "robot")),
        description=description,
        description_text=text,
        waist=arms["waist"],
        left_arm=arms["left_arm"],
        right_arm=arms["right_arm"],
        locked=_numbers(joints, "locked", where),
        rest=_numbers(joints, "rest", where),
        armature=_numbers(joints, "armature", where, minimum=0.0),
        vdm_damping=_numbers(joints, "vdm_damping", where, minimum=0.0),
        effort=_numbers(joints, "effort", where, minimum=0.0),
        servo=servo,
        points=points,
        hands=hands,
        link_lengths=lengths,
        scene=_scene_spec(_table(raw, "scene", where), where),
        packages=packages,
    )


def resolve_resource(
    ref: str, base: Path | None, packages: Mapping[str, Path] | None = None, where: str = ""
) -> Path:
    """A file named in a config: a path (relative to ``base``) or ``package://NAME/path``.

    ``package://`` names are looked up in the config's ``[packages]`` table, ``ROS_PACKAGE_PATH``,
    ``AMENT_PREFIX_PATH``/share and the ``cmeel.prefix/share`` folder of installed Python
    packages (where pip installs ``example-robot-data``).
    """
    if ref.startswith(PACKAGE_PREFIX):
        name, _, rest = ref[len(PACKAGE_PREFIX) :].partition("/")
        root = find_package(name, packages or {})
        if root is None:
            hint = " (pip install 'eigenmotion[robots]')" if name == "example-robot-data" else ""
            raise InputError(f"{where}: package {name!r} is not installed{hint}")
        path = root / rest
    else:
        path = _resolve_path(ref, base, where, "")
    if not path.is_file():
        raise InputError(f"{where}: file {path} does not exist")
    return path


def find_package(name: str, packages: Mapping[str, Path]) -> Path | None:
    """Folder of the ROS-style package ``name`` (see :func:`resolve_resource`), or ``None``."""
    if name in packages:
        return Path(packages[name])
    candidates = [Path(p) / name for p in os.environ.get("ROS_PACKAGE_PATH", "").split(":") if p]
    candidates += [
        Path(p) / "share" / name for p in os.environ.get("AMENT_PREFIX_PATH", "").split(":") if p
    ]
    candidates += [Path(p) / "cmeel.prefix" / "share" / name for p in sys.path if p]
    candidates.append(Path(sys.prefix) / "share" / name)
    return next((c for c in candidates if c.is_dir()), None)


def _resolve_path(ref: str, base: Path | None, where: str, key: str) -> Path:
    path = Path(ref).expanduser()
    if not path.is_absolute() and base is not None:
        path = base / path
    return path


def _unknown(table: Mapping[str, Any], allowed: set[str], where: str, prefix: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise InputError(f"{where}: {prefix}{extra[0]}: unknown key; expected {sorted(allowed)}")


def _table(
    raw: Mapping[str, Any], key: str, where: str, required: bool = False, prefix: str = ""
) -> Mapping[str, Any]:
    value = raw.get(key)
    if value is None:
        if required:
            raise InputError(f"{where}: {prefix}{key}: missing table [{prefix}{key}]")
        return {}
    if not isinstance(value, Mapping):
        raise InputError(f"{where}: {prefix}{key}: expected a table")
    return value


def _string(raw: Mapping[str, Any], key: str, where: str) -> str:
    value = raw.get(key)
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}: {key}: expected a file name (string)")
    return value


def _names(raw: Mapping[str, Any], key: str, where: str) -> tuple[str, ...]:
    value = raw.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(f"{where}: joints.{key}: expected a list of joint names")
    if len(set(value)) != len(value):
        raise InputError(f"{where}: joints.{key}: a joint is listed twice")
    return tuple(value)


def _number(value: Any, where: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise InputError(f"{where}: {key}: expected a number, got {value!r}")
    return float(value)


def _positive(value: Any, where: str, key: str, strict: bool = True) -> float:
    x = _number(value, where, key)
    if x < 0 or (strict and x == 0):
        raise InputError(f"{where}: {key}: must be {'>' if strict else '>='} 0, got {x:g}")
    return x


def _numbers(
    raw: Mapping[str, Any], key: str, where: str, minimum: float | None = None
) -> dict[str, float]:
    out = {}
    for name, value in _table(raw, key, where, prefix="joints.").items():
        x = _number(value, where, f"joints.{key}.{name}")
        if minimum is not None and x < minimum:
            raise InputError(f"{where}: joints.{key}.{name}: must be >= {minimum:g}, got {x:g}")
        out[str(name)] = x
    return out


def _vector(value: Any, n: int, where: str, key: str) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise InputError(f"{where}: {key}: expected {n} numbers, got {value!r}")
    return tuple(_number(v, where, key) for v in value)


def _rotation(spec: Mapping[str, Any], where: str, key: str) -> np.ndarray:
    given = [k for k in ("rpy", "quat", "matrix") if k in spec]
    if len(given) > 1:
        raise InputError(f"{where}: {key}: give one of rpy, quat or matrix, not {given}")
    if not given:
        return np.eye(3)
    if given[0] == "rpy":
        r, p, y = _vector(spec["rpy"], 3, where, f"{key}.rpy")
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        return rz @ ry @ rx  # URDF convention: fixed-axis roll, pitch, yaw
    if given[0] == "quat":
        w, x, y, z = _vector(spec["quat"], 4, where, f"{key}.quat")
        norm = np.sqrt(w * w + x * x + y * y + z * z)
        if norm < 1e-9:
            raise InputError(f"{where}: {key}.quat: the quaternion is zero")
        w, x, y, z = w / norm, x / norm, y / norm, z / norm
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
    rows = spec["matrix"]
    if not isinstance(rows, list) or len(rows) != 3:
        raise InputError(f"{where}: {key}.matrix: expected 3 rows of 3 numbers")
    mat = np.array([_vector(r, 3, where, f"{key}.matrix") for r in rows])
    if not np.allclose(mat @ mat.T, np.eye(3), atol=1e-6) or np.linalg.det(mat) < 0:
        raise InputError(f"{where}: {key}.matrix: not a rotation matrix")
    return mat


def _frame_spec(spec: Any, where: str, key: str) -> FrameSpec:
    """``"frame"`` or ``{frame = ..., translation = [x, y, z], rpy|quat|matrix = ...}``."""
    if isinstance(spec, str) and spec:
        return FrameSpec(spec)
    if not isinstance(spec, Mapping) or not isinstance(spec.get("frame"), str):
        raise InputError(
            f"{where}: {key}: expected a frame name or {{frame = ..., translation = [x, y, z]}}"
        )
    _unknown(spec, {"frame", "translation", "rpy", "quat", "matrix"}, where, f"{key}.")
    translation = _vector(spec.get("translation", [0.0, 0.0, 0.0]), 3, where, f"{key}.translation")
    rotation = _rotation(spec, where, key)
    return FrameSpec(spec["frame"], translation, tuple(map(tuple, rotation)))


def _hand_spec(side: str, spec: Mapping[str, Any], where: str) -> HandSpec:
    key = f"hands.{side}"
    _unknown(spec, _HAND_KEYS, where, f"{key}.")
    if "frame" not in spec:
        raise InputError(f"{where}: {key}.frame: missing (the hand frame)")
    frame = _frame_spec(spec["frame"], where, f"{key}.frame")
    wrist = _frame_spec(spec["wrist_ft"], where, f"{key}.wrist_ft") if "wrist_ft" in spec else frame
    side_default = -1 if side == "l" else 1
    palm_side = spec.get("palm_side", side_default)
    if palm_side not in (-1, 1):
        raise InputError(f"{where}: {key}.palm_side: must be 1 or -1, got {palm_side!r}")
    palm_geom = spec.get("palm_geom", "")
    if not isinstance(palm_geom, str):
        raise InputError(f"{where}: {key}.palm_geom: expected a geom name")
    palm = PalmSpec()
    if "palm" in spec:
        raw = spec["palm"]
        if not isinstance(raw, Mapping):
            raise InputError(f"{where}: {key}.palm: expected a table")
        _unknown(raw, {"half_size", "centre", "friction"}, where, f"{key}.palm.")
        half = _vector(raw.get("half_size", list(palm.half_size)), 3, where, f"{key}.palm")
        if min(half) <= 0:
            raise InputError(f"{where}: {key}.palm.half_size: must be > 0")
        palm = PalmSpec(
            half,
            _vector(raw.get("centre", list(palm.centre)), 2, where, f"{key}.palm.centre"),
            _positive(raw.get("friction", palm.friction), where, f"{key}.palm.friction"),
        )
    offset = spec.get("wrist_offset")
    return HandSpec(
        frame=frame,
        wrist_ft=wrist,
        palm_side=int(palm_side),
        palm_geom=palm_geom,
        palm=palm,
        wrist_offset=None if offset is None else _vector(offset, 3, where, f"{key}.wrist_offset"),
    )


def _scene_spec(raw: Mapping[str, Any], where: str) -> SceneSpec:
    _unknown(raw, _SCENE_KEYS, where, "scene.")
    d = SceneSpec()
    ball = raw.get("ball_position")
    floor = raw.get("floor_height")
    radius = raw.get("ball_radius")
    return SceneSpec(
        forward=_positive(raw.get("forward", d.forward), where, "scene.forward"),
        below=_number(raw.get("below", d.below), where, "scene.below"),
        floor_below=_positive(raw.get("floor_below", d.floor_below), where, "scene.floor_below"),
        ball_position=None if ball is None else _vector(ball, 3, where, "scene.ball_position"),
        floor_height=None if floor is None else _number(floor, where, "scene.floor_height"),
        ball_radius=None if radius is None else _positive(radius, where, "scene.ball_radius"),
    )
