"""Build a :class:`~eigenmotion.robot.model.RobotModel` from a robot config.

Steps: parse the description with Pinocchio (URDF or MJCF); check the active joints (known,
revolute, a usable range); lock every other joint at its configured value
(``pinocchio.buildReducedModel``); add the configured point, hand and wrist frames and check that
each lies on the right arm; apply the per-joint settings (armature, VDM damping, servo gains,
effort limits, rest pose); measure what the config does not give (hand point and wrist offsets of
each hand, link lengths) and place the task scene from the robot's reach. Every problem is an
:class:`~eigenmotion.errors.InputError` naming the config key.
"""

from __future__ import annotations

import fnmatch
import tempfile
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.robot.config import (
    FrameSpec,
    RobotConfig,
    lookup,
    parse_config,
    read_config,
)
from eigenmotion.robot.model import DEFAULT_CONFIG, HandInfo, RobotModel, TaskPlacement

REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
HAND_PARTS = ("thumb", "middle", "pinky")
#: Servo gains and VDM joint damping for joints the config does not name.
DEFAULT_SERVO = (400.0, 15.0)
DEFAULT_VDM_DAMPING = 0.05
#: Minimum usable range of an active joint, rad (twice the VDM's default 5° limit margin).
MIN_RANGE = float(np.deg2rad(10.0))


def load_robot(config: str | Path | RobotConfig) -> RobotModel:
    """Load a robot from its config (a TOML path or a parsed :class:`RobotConfig`).

    Raises:
        InputError: a bad config (one line naming the file and key) or description.
    """
    cfg = config if isinstance(config, RobotConfig) else read_config(config)
    full = _full_model(cfg)
    return _build(cfg, full)


def default_robot() -> RobotModel:
    """The project's 15-DOF upper body (``assets/upper_body.toml``)."""
    return load_robot(DEFAULT_CONFIG)


def robot_from_mjcf_text(mjcf: str, table: Mapping[str, Any], name: str = "robot") -> RobotModel:
    """A robot built in code: MJCF text plus a config table (the TOML layout, no
    ``description``)."""
    cfg = parse_config({**table, "description_text": mjcf, "name": name}, f"<{name}>")
    return load_robot(cfg)


def _full_model(cfg: RobotConfig) -> pin.Model:
    where = cfg.where("description")
    if cfg.description is None:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "robot.xml"
            path.write_text(cfg.description_text)
            return _parse(path, where)
    return _parse(cfg.description, where)


def _parse(path: Path, where: str) -> pin.Model:
    suffix = path.suffix.lower()
    try:
        if suffix == ".urdf":
            return pin.buildModelFromUrdf(str(path))
        if suffix in (".xml", ".mjcf"):
            return pin.buildModelFromMJCF(str(path))
    except (ValueError, RuntimeError) as exc:
        raise DataFormatError(path, f"Pinocchio cannot parse it: {exc}") from None
    raise InputError(f"{where}: {path.name}: expected a .urdf, .xml or .mjcf file")


def _joint_limits(model: pin.Model, jid: int) -> tuple[float, float]:
    i = model.idx_qs[jid]
    return float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])


def _check_active(cfg: RobotConfig, full: pin.Model) -> None:
    names = list(full.names)
    seen: dict[str, str] = {}
    for key in ("waist", "left_arm", "right_arm"):
        for joint in getattr(cfg, key):
            where = cfg.where(f"joints.{key}")
            if joint in seen:
                raise InputError(f"{where}: joint {joint!r} is also in joints.{seen[joint]}")
            seen[joint] = key
            if joint not in names[1:]:
                raise InputError(f"{where}: unknown joint {joint!r} (not in the description)")
            jid = full.getJointId(joint)
            kind = full.joints[jid].shortname()
            if kind in PRISMATIC:
                raise InputError(
                    f"{where}: joint {joint!r} is prismatic; only revolute joints can be "
                    "active (lock it in [joints.locked])"
                )
            if kind not in REVOLUTE:
                raise InputError(
                    f"{where}: joint {joint!r} is {kind.removeprefix('JointModel')}; only "
                    "revolute joints with limits can be active"
                )
            lo, hi = _joint_limits(full, jid)
            if not hi - lo >= MIN_RANGE:
                raise InputError(
                    f"{where}: joint {joint!r} has a range of {np.rad2deg(hi - lo):.1f} deg "
                    f"([{lo:.4g}, {hi:.4g}] rad): it is locked at its limit; lock it in "
                    "[joints.locked] instead"
                )


def _check_keys(cfg: RobotConfig, table: str, candidates: list[str]) -> None:
    for key in getattr(cfg, table):
        if not any(fnmatch.fnmatchcase(n, key) for n in candidates):
            raise InputError(f"{cfg.where(f'joints.{table}.{key}')}: matches no joint")


def _lock(cfg: RobotConfig, full: pin.Model) -> tuple[pin.Model, dict[str, float]]:
    active = set(cfg.active_joints)
    inactive = [n for n in list(full.names)[1:] if n not in active]
    for key in cfg.locked:
        if key in active:
            raise InputError(f"{cfg.where(f'joints.locked.{key}')}: the joint is active")
    _check_keys(cfg, "locked", inactive)
    q_ref = pin.neutral(full)
    locked: dict[str, float] = {}
    ids = []
    for name in inactive:
        jid = full.getJointId(name)
        ids.append(jid)
        joint = full.joints[jid]
        if joint.nq != 1:
            continue  # free / spherical / continuous joints lock at their neutral value
        lo, hi = _joint_limits(full, jid)
        value = lookup(cfg.locked, name)
        if value is None:
            value = float(np.clip(0.0, lo, hi)) if lo <= hi else 0.0
        elif not lo - 1e-9 <= value <= hi + 1e-9:
            key = (
                name
                if name in cfg.locked
                else next(k for k in cfg.locked if fnmatch.fnmatchcase(name, k))
            )
            raise InputError(
                f"{cfg.where(f'joints.locked.{key}')}: joint {name!r} locked at {value:g}, "
                f"outside its limits [{lo:.4g}, {hi:.4g}]"
            )
        q_ref[joint.idx_q] = value
        locked[name] = float(value)
    reduced = pin.buildReducedModel(full, ids, q_ref) if ids else pin.Model(full)
    return reduced, locked


def _frame(model: pin.Model, spec: FrameSpec, key: str, cfg: RobotConfig) -> int:
    if not model.existFrame(spec.frame):
        raise InputError(f"{cfg.where(key)}: frame {spec.frame!r} is not in the description")
    base_id = model.getFrameId(spec.frame)
    if spec.is_plain:
        return base_id
    base = model.frames[base_id]
    placement = base.placement * pin.SE3(np.array(spec.rotation), np.array(spec.translation))
    name = f"eigenmotion/{key}"
    return model.addFrame(
        pin.Frame(name, base.parentJoint, base_id, placement, pin.FrameType.OP_FRAME)
    )


def _check_side(model: pin.Model, frame_id: int, key: str, side: str, cfg: RobotConfig) -> None:
    """A left-side frame must move with the left arm (shoulders: with neither arm's joints
    except their own) and never with the right arm, and vice versa."""
    own = set(cfg.left_arm if side == "l" else cfg.right_arm)
    other = set(cfg.right_arm if side == "l" else cfg.left_arm)
    joint = model.frames[frame_id].parentJoint
    support = {model.names[j] for j in model.supports[joint]}
    name = model.frames[frame_id].name
    words = {"l": "left", "r": "right"}
    if support & other:
        raise InputError(
            f"{cfg.where(key)}: frame {name!r} is on the {words['r' if side == 'l' else 'l']} arm"
        )
    if not key.endswith("_shoulder") and own and not support & own:
        raise InputError(
            f"{cfg.where(key)}: frame {name!r} is not on the {words[side]} arm "
            f"(it moves with none of joints.{words[side]}_arm)"
        )


def _per_joint(cfg: RobotConfig, names: tuple[str, ...], table: str, default: Any) -> list[Any]:
    values = [lookup(getattr(cfg, table), n) for n in names]
    return [default if v is None else v for v in values]


def _rest(cfg: RobotConfig, model: pin.Model, names: tuple[str, ...]) -> np.ndarray:
    _check_keys(cfg, "rest", list(names))
    q = np.zeros(model.nq)
    for i, name in enumerate(names):
        value = lookup(cfg.rest, name)
        lo, hi = float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])
        if value is None:
            q[i] = np.clip(0.0, lo, hi)
        elif not lo <= value <= hi:
            raise InputError(
                f"{cfg.where('joints.rest')}: {name} = {value:g} is outside its limits "
                f"[{lo:.4g}, {hi:.4g}]"
            )
        else:
            q[i] = value
    return q


def _build(cfg: RobotConfig, full: pin.Model) -> RobotModel:
    _check_active(cfg, full)
    all_joints = list(full.names)[1:]
    for table in ("armature", "vdm_damping", "effort", "servo"):
        _check_keys(cfg, table, all_joints)
    model, locked = _lock(cfg, full)
    names = tuple(model.names[1:])
    if set(names) != set(cfg.active_joints) or model.nq != model.nv:
        raise InputError(f"{cfg.where('joints')}: the reduced model has joints {list(names)}")
    armature = np.array(model.armature, dtype=float)
    for i, value in enumerate(_per_joint(cfg, names, "armature", None)):
        if value is not None:
            armature[i] = value
    model.armature = armature
    effort = np.array(model.effortLimit, dtype=float)
    for i, value in enumerate(_per_joint(cfg, names, "effort", None)):
        if value is not None:
            effort[i] = value
    effort[~(effort > 0) | ~np.isfinite(effort)] = np.inf
    servo = np.array(_per_joint(cfg, names, "servo", DEFAULT_SERVO), dtype=float).reshape(-1, 2)
    damping = np.array(_per_joint(cfg, names, "vdm_damping", DEFAULT_VDM_DAMPING), dtype=float)

    point_frames = {n: _frame(model, s, f"points.{n}", cfg) for n, s in cfg.points.items()}
    hands: dict[str, HandInfo] = {}
    for side, spec in cfg.hands.items():
        key = f"hands.{side}"
        frame = _frame(model, spec.frame, f"{key}.frame", cfg)
        wrist = _frame(model, spec.wrist_ft, f"{key}.wrist_ft", cfg)
        for fid, sub in ((frame, "frame"), (wrist, "wrist_ft")):
            _check_side(model, fid, f"{key}.{sub}", side, cfg)
        hands[side] = HandInfo(
            frame_id=frame,
            wrist_frame_id=wrist,
            frame=model.frames[frame].name,
            wrist_ft=model.frames[wrist].name,
            palm_geom=spec.palm_geom,
            palm_side=spec.palm_side,
            palm=None if spec.palm_geom else spec.palm,
            force_sensor=f"eigenmotion_{side}_wrist_force",
            torque_sensor=f"eigenmotion_{side}_wrist_torque",
        )
        point_frames.setdefault(f"{side}_wrist", wrist)  # the wrist point defaults to the F/T
    for point, fid in point_frames.items():
        side = point.split("_", 1)[0]
        if side in ("l", "r") and point in cfg.points:
            _check_side(model, fid, f"points.{point}", side, cfg)
    q_min = np.array(model.lowerPositionLimit, dtype=float)
    q_max = np.array(model.upperPositionLimit, dtype=float)
    q_rest = _rest(cfg, model, names)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_rest)
    at_rest = {n: np.array(data.oMf[f].translation) for n, f in point_frames.items()}
    for side, hand in list(hands.items()):
        hands[side] = _triangle_frame(model, data, hand, side, point_frames, cfg)
    _anchor_shoulders(model, data, point_frames, cfg)
    data = model.createData()  # frames were added
    pin.framesForwardKinematics(model, data, q_rest)
    at_rest = {n: np.array(data.oMf[f].translation) for n, f in point_frames.items()}
    hand_offsets, wrist_offsets = {}, {}
    for side, hand in hands.items():
        pose = data.oMf[hand.frame_id]
        rot, origin = np.array(pose.rotation), np.array(pose.translation)
        hand_offsets[side] = {
            p: np.round(rot.T @ (at_rest[f"{side}_{p}"] - origin), 12)
            for p in HAND_PARTS
            if f"{side}_{p}" in at_rest
        }
        given = cfg.hands[side].wrist_offset
        measured = np.round(rot.T @ (at_rest[f"{side}_wrist"] - origin), 12)
        wrist_offsets[side] = np.array(given) if given is not None else measured
    lengths = _link_lengths(cfg, at_rest)
    for arr in (q_min, q_max, q_rest, armature, damping, effort, servo):
        arr.setflags(write=False)
    return RobotModel(
        pin_model=model,
        point_names=tuple(point_frames),
        point_frame_ids=tuple(point_frames.values()),
        joint_names=names,
        q_min=q_min,
        q_max=q_max,
        q_rest=q_rest,
        hands=hands,
        hand_offsets=hand_offsets,
        wrist_offsets=wrist_offsets,
        link_lengths=lengths,
        arms={"waist": cfg.waist, "l": cfg.left_arm, "r": cfg.right_arm},
        locked=locked,
        armature=armature,
        vdm_damping=damping,
        servo_kp=servo[:, 0].copy(),
        servo_kd=servo[:, 1].copy(),
        effort_limit=effort,
        placement=_placement(cfg, at_rest, lengths),
        description=str(cfg.description) if cfg.description else f"<{cfg.name}>",
        config=cfg,
        mjcf_text=cfg.description_text,
    )


def _triangle_frame(
    model: pin.Model,
    data: pin.Data,
    hand: HandInfo,
    side: str,
    point_frames: dict[str, int],
    cfg: RobotConfig,
) -> HandInfo:
    """The hand frame from the hand triangle (the convention of ``generate.hand.hand_frame``:
    origin (T + Pk) / 2, z from pinky to thumb, x towards the middle finger), fixed to the hand,
    when the config maps the three hand points; else the configured frame as it is."""
    names = [f"{side}_{p}" for p in HAND_PARTS]
    if not all(n in point_frames for n in names):
        return hand
    joint = model.frames[hand.frame_id].parentJoint
    for n in names:
        if model.frames[point_frames[n]].parentJoint != joint:
            raise InputError(
                f"{cfg.where(f'points.{n}')}: not on the same body as hands.{side}.frame "
                f"({model.frames[hand.frame_id].name!r})"
            )
    thumb, middle, pinky = (np.array(data.oMf[point_frames[n]].translation) for n in names)
    if np.linalg.norm(thumb - pinky) < 1e-4:
        raise InputError(f"{cfg.where(f'points.{side}_thumb')}: thumb and pinky coincide")
    centre = 0.5 * (thumb + pinky)
    z = (thumb - pinky) / np.linalg.norm(thumb - pinky)
    x = middle - centre - ((middle - centre) @ z) * z
    if np.linalg.norm(x) < 1e-4:
        raise InputError(f"{cfg.where(f'points.{side}_middle')}: on the thumb-pinky line")
    x /= np.linalg.norm(x)
    rot = np.column_stack([x, np.cross(z, x), z])
    placement = data.oMi[joint].inverse() * pin.SE3(rot, centre)
    fid = model.addFrame(
        pin.Frame(
            f"eigenmotion/{side}_hand", joint, hand.frame_id, placement, pin.FrameType.OP_FRAME
        )
    )
    return replace(hand, frame_id=fid, frame=f"eigenmotion/{side}_hand")


def _anchor_shoulders(
    model: pin.Model, data: pin.Data, point_frames: dict[str, int], cfg: RobotConfig
) -> None:
    """A shoulder point that moves with its arm's joints (off the first joint's axis) is re-fixed
    to the body the arm hangs from, where it is at the rest pose: the task and the eigenmotion
    treat the shoulders as points of the trunk."""
    for side, arm in (("l", cfg.left_arm), ("r", cfg.right_arm)):
        name = f"{side}_shoulder"
        if name not in point_frames or not arm:
            continue
        fid = point_frames[name]
        joint = model.frames[fid].parentJoint
        if not {model.names[j] for j in model.supports[joint]} & set(arm):
            continue
        first = model.getJointId(arm[0])
        parent = model.parents[first]
        placement = data.oMi[parent].inverse() * data.oMf[fid]
        point_frames[name] = model.addFrame(
            pin.Frame(f"eigenmotion/{name}", parent, 0, placement, pin.FrameType.OP_FRAME)
        )


def _link_lengths(cfg: RobotConfig, at_rest: dict[str, np.ndarray]) -> dict[str, float]:
    """Given link lengths, the rest measured at the rest pose (mean of the two sides)."""
    upper, fore = [], []
    for side in ("l", "r"):
        s, e, w = (at_rest.get(f"{side}_{p}") for p in ("shoulder", "elbow", "wrist"))
        if s is not None and e is not None:
            upper.append(float(np.linalg.norm(s - e)))
        if e is not None and w is not None:
            fore.append(float(np.linalg.norm(e - w)))
    out: dict[str, float] = {}
    if upper:
        out["upper_arm"] = float(np.mean(upper))
    if fore:
        out["forearm"] = float(np.mean(fore))
    if "l_shoulder" in at_rest and "r_shoulder" in at_rest:
        out["shoulder_width"] = float(np.linalg.norm(at_rest["l_shoulder"] - at_rest["r_shoulder"]))
    out.update(cfg.link_lengths)
    return out


def _placement(
    cfg: RobotConfig, at_rest: dict[str, np.ndarray], lengths: dict[str, float]
) -> TaskPlacement:
    scene = cfg.scene
    shoulders = [at_rest[n] for n in ("l_shoulder", "r_shoulder") if n in at_rest]
    mid = np.mean(shoulders, axis=0) if shoulders else np.zeros(3)
    reach = lengths.get("upper_arm", 0.0) + lengths.get("forearm", 0.0)
    if scene.ball_position is not None:
        ball = np.array(scene.ball_position)
    else:
        ball = mid + np.array([scene.forward * reach, 0.0, -scene.below * reach])
    floor = (
        scene.floor_height if scene.floor_height is not None else mid[2] - scene.floor_below * reach
    )
    return TaskPlacement(tuple(float(v) for v in ball), float(floor), scene.ball_radius)
