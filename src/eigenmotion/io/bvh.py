"""BVH (Biovision Hierarchy) reader: own parser and forward kinematics, vectorised over frames.

Why not a BVH library (``bvhio``, ``bvhtoolbox``...): the reader must be exact and under our control
for every detail that varies between exporters: the order *and* subset of channels per joint
(CMU root ``Xposition Yposition Zposition Zrotation Yrotation Xrotation``, AnyBody / Xsens
``Yrotation Xrotation Zrotation``, position channels on non-root joints), the rotation composition
order, End Sites as points, unit and axis conversion, and errors that name the file and line.
The reader is plain numpy and its forward kinematics is tested against
:mod:`scipy.spatial.transform` to 1e-9 m.

Conventions implemented (standard BVH):

* A joint's pose in its parent frame is ``Trans(t) · R``. ``t`` is the joint's ``OFFSET``; a
  position channel (``Xposition`` ...) on the joint replaces that component of the offset (the
  root's position channels give its position).
* ``R = R_c1 · R_c2 · R_c3`` for rotation channels listed in the order c1, c2, c3: intrinsic
  rotations, the channel listed first is outermost (``Zrotation Yrotation Xrotation`` is
  ``Rotation.from_euler("ZYX", [z, y, x], degrees=True)``). Angles are in degrees.
* An ``End Site`` is a point named ``<ParentJoint>_End`` (``<ParentJoint>_End2`` ... if a joint
  has several).

Units (``units``): ``"m"``, ``"cm"``, ``"mm"``, ``"inch"`` or ``"cmu"`` (the CMU mocap BVH scale:
1 unit = 1/0.45 inch = 0.05644 m). ``"auto"`` guesses from the upper-arm length ``L``: the median
shoulder -> elbow distance over the frames, on the first side that has both points. Without such a
pair, ``L`` = (largest side of the bounding box of all joints in the first frame) / 5.7, i.e. a
body height or arm span divided by its ratio to an upper arm. Then ``0.12 <= L < 1.2`` -> m,
``1.2 <= L < 12`` -> cmu (a CMU upper arm is about 5.3), ``12 <= L < 100`` -> cm,
``100 <= L < 1000`` -> mm; anything else is an error asking for ``units``. ``"auto"`` never picks
inches (an 11.8-inch upper arm would be read as cmu). The chosen unit is part of the recording's
``dataset`` name, e.g. ``"bvh:walk01 (units cmu, guessed)"``.

Axes: ``up_axis`` and ``forward_axis`` name the BVH axes (``"x"``, ``"-y"`` ...) that become our
+z and +x; our y (left) is z × x. The default (y up, z forward: the character faces +z) maps BVH
(x, y, z) to our (z, x, y).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io._common import (
    axes_matrix,
    check_point_names,
    check_positions,
    find_name,
    require_arm,
    to_frame,
)
from eigenmotion.io.bvh_file import CHANNELS, BvhJoint, BvhMotion, BvhSkeleton, parse_bvh
from eigenmotion.types import Recording

#: Length of one unit in metres.
UNIT_SCALE: dict[str, float] = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "inch": 0.0254,
    "cmu": 0.0254 / 0.45,
}
UNITS = ("auto", *UNIT_SCALE)
_AXIS = {"X": 0, "Y": 1, "Z": 2}
#: Upper-arm length divided into a body height (or arm span), for the unit guess without arms.
_BODY_TO_UPPER_ARM = 5.7
#: (lower bound of the upper-arm length in file units, unit), checked from the top.
_AUTO_UNITS = ((100.0, "mm"), (12.0, "cm"), (1.2, "cmu"), (0.12, "m"))
_AUTO_MAX = 1000.0


def _sided(side: str, candidates: dict[str, tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
    word = {"l": "Left", "r": "Right"}[side]
    return {f"{side}_{p}": tuple(c.format(S=word) for c in cs) for p, cs in candidates.items()}


_CANDIDATES = {
    # Mixamo-like hands; CMU and Xsens/AnyBody have no thumb or pinky joint.
    "thumb": ("{S}HandThumb1",),
    # Mixamo; Xsens/AnyBody (End Site of the hand). CMU's finger joints (LeftHandIndex1, LThumb)
    # are not measured (added for editing), so CMU files give shoulder, elbow and wrist only.
    "middle": ("{S}HandMiddle1", "{S}Hand_End", "{S}Wrist_End"),
    "pinky": ("{S}HandPinky1",),
    "elbow": ("{S}ForeArm", "{S}Elbow", "{S}LowerArm"),
    # CMU/Mixamo LeftArm, Xsens MVN LeftUpperArm; AnyBody LeftShoulder (a clavicle joint in CMU,
    # Mixamo and Xsens, which all have one of the names before it).
    "shoulder": ("{S}Arm", "{S}UpperArm", "{S}Shoulder"),
}
#: Default point map: our point name -> candidate joint names, the first present in the file wins.
#: Names also match after a namespace prefix (``mixamorig:LeftArm`` matches ``LeftArm``).
DEFAULT_POINT_MAP: dict[str, tuple[str, ...]] = {
    **_sided("l", _CANDIDATES),
    **_sided("r", _CANDIDATES),
    "l_wrist": ("LeftHand", "LeftWrist"),
    "r_wrist": ("RightHand", "RightWrist"),
}


# ----------------------------------------------------------------------------------------------
# Forward kinematics


def _elementary(axis: int, degrees: np.ndarray) -> np.ndarray:
    """Rotations about one coordinate axis, ``(T, 3, 3)``, for ``(T,)`` angles in degrees."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r = np.zeros((a.shape[0], 3, 3))
    r[:, axis, axis] = 1.0
    r[:, i, i] = c
    r[:, j, j] = c
    r[:, i, j] = -s
    r[:, j, i] = s
    return r


def local_transforms(joint: BvhJoint, values: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Translation ``(T, 3)`` and rotation ``(T, 3, 3)`` (None = identity) of a joint in its parent.

    Args:
        joint: the joint.
        values: ``(T, C)`` channel values of the whole file.
    """
    n = values.shape[0]
    translation = np.repeat(joint.offset[None, :], n, axis=0)
    rotation = None
    for k, channel in enumerate(joint.channels):
        column = values[:, joint.first_channel + k]
        axis = _AXIS[channel[0]]
        if channel.endswith("position"):
            translation[:, axis] = column
        else:
            r = _elementary(axis, column)
            rotation = r if rotation is None else rotation @ r
    return translation, rotation


def _needed(skeleton: BvhSkeleton, joints: Sequence[int]) -> list[int]:
    """``joints`` and all their ancestors, in file order (parents first)."""
    needed: set[int] = set()
    for j in joints:
        while j >= 0 and j not in needed:
            needed.add(j)
            j = skeleton.joints[j].parent
    return sorted(needed)


#: Joint-frames per forward-kinematics chunk (bounds the memory of the rotations).
_FK_CHUNK = 1 << 18


def forward_kinematics(
    skeleton: BvhSkeleton, motion: BvhMotion, joints: Sequence[int] | None = None
) -> np.ndarray:
    """Positions of joints and End Sites, ``(T, J, 3)``, in file units and file axes.

    Args:
        skeleton: the hierarchy.
        motion: the channel values.
        joints: indices of the joints wanted (default all), in the order of the result's axis 1.
            Only these and their ancestors are computed, in chunks of frames.
    """
    wanted = list(range(len(skeleton.joints))) if joints is None else list(joints)
    order = _needed(skeleton, wanted)
    n = motion.values.shape[0]
    out = np.empty((n, len(wanted), 3))
    step = max(1, _FK_CHUNK // max(1, len(order)))
    with np.errstate(over="ignore", invalid="ignore"):
        for a in range(0, n, step):
            values = motion.values[a : a + step]
            positions: dict[int, np.ndarray] = {}
            rotations: dict[int, np.ndarray | None] = {}  # global rotation, None = identity
            for j in order:
                joint = skeleton.joints[j]
                translation, rotation = local_transforms(joint, values)
                if joint.parent < 0:
                    positions[j], rotations[j] = translation, rotation
                    continue
                parent_rotation = rotations[joint.parent]
                if parent_rotation is None:
                    positions[j] = positions[joint.parent] + translation
                    rotations[j] = rotation
                else:
                    positions[j] = positions[joint.parent] + np.einsum(
                        "tij,tj->ti", parent_rotation, translation
                    )
                    rotations[j] = (
                        parent_rotation if rotation is None else parent_rotation @ rotation
                    )
            for k, j in enumerate(wanted):
                out[a : a + step, k] = positions[j]
    return out


# ----------------------------------------------------------------------------------------------
# Units and point maps (axis and name helpers live in io/_common.py, shared with the C3D reader)


def _resolve(path: Path, names: Sequence[str], point_map: Mapping[str, str] | None) -> dict:
    """Our point name -> joint index."""
    if point_map is None:
        found: dict[str, int] = {}
        for point, candidates in DEFAULT_POINT_MAP.items():
            for candidate in candidates:
                i = find_name(path, names, candidate)
                if i is not None:
                    found[point] = i
                    break
        require_arm(path, found, names, "joint")
        return found
    if not point_map:
        raise InputError("point_map is empty")
    for point, joint in point_map.items():
        if not isinstance(joint, str):
            raise InputError(f"point_map[{point!r}] must be one joint name, got {joint!r}")
    indices = {point: find_name(path, names, joint) for point, joint in point_map.items()}
    missing = [point_map[p] for p, i in indices.items() if i is None]
    if missing:
        raise DataFormatError(path, f"joint(s) {missing} of point_map not in the file")
    return indices


#: Largest rotation channel value accepted, degrees (unwrapped angles of a long take stay far
#: below; larger values only come from corrupt files).
MAX_ANGLE = 1e6


def _check_angles(path: Path, skeleton: BvhSkeleton, motion: BvhMotion) -> None:
    columns = [
        j.first_channel + k
        for j in skeleton.joints
        for k, c in enumerate(j.channels)
        if c.endswith("rotation")
    ]
    if not columns:
        return
    angles = motion.values[:, columns]
    if np.abs(angles).max() > MAX_ANGLE:
        t, c = (int(v) for v in np.argwhere(np.abs(angles) > MAX_ANGLE)[0])
        raise DataFormatError(
            path,
            f"frame {t}: rotation channel value {angles[t, c]:.3g} degrees (beyond {MAX_ANGLE:g})",
        )


def guess_units(positions: np.ndarray, shoulder_elbow: Sequence[tuple[int, int]]) -> str:
    """Guess the length unit from FK positions ``(T, J, 3)`` (file units); see the module doc.

    Args:
        positions: joint positions in file units.
        shoulder_elbow: (shoulder, elbow) joint index pairs, tried in order.
    Raises:
        InputError: the skeleton's size fits no unit.
    """
    if shoulder_elbow:
        s, e = shoulder_elbow[0]
        length = float(np.median(np.linalg.norm(positions[:, e] - positions[:, s], axis=-1)))
        what = "upper-arm length"
    else:
        frame = positions[0]
        length = float(np.max(frame.max(axis=0) - frame.min(axis=0))) / _BODY_TO_UPPER_ARM
        what = f"skeleton size / {_BODY_TO_UPPER_ARM}"
    if length < _AUTO_MAX:
        for lower, unit in _AUTO_UNITS:
            if length >= lower:
                return unit
    raise InputError(f"cannot guess the units ({what} {length:.4g} file units); pass units=")


def read_bvh(
    path: str | Path,
    point_map: Mapping[str, str] | None = None,
    units: str = "auto",
    up_axis: str = "y",
    forward_axis: str = "z",
) -> Recording:
    """Read a BVH file: forward kinematics of the mapped joints, in metres in our frame.

    Args:
        path: the ``.bvh`` file.
        point_map: our point name -> joint name (End Sites: ``<Parent>_End``). ``None`` uses
            :data:`DEFAULT_POINT_MAP` (first candidate present per point; points whose candidates
            are all absent are left out, but one arm must be found). An explicit map must be
            complete: missing joints raise.
        units: ``"auto"``, ``"m"``, ``"cm"``, ``"mm"``, ``"inch"`` or ``"cmu"`` (see module doc).
        up_axis: BVH axis that is our +z, e.g. ``"y"``, ``"-z"``.
        forward_axis: BVH axis that is our +x.
    Returns:
        Recording with positions ``(T, P, 3)`` in m, frame rate 1 / Frame Time in Hz, dataset
        ``"bvh:<stem> (units <unit>[, guessed])"``.
    Raises:
        DataFormatError: malformed file, joints of an explicit map missing, no arm found with the
            default map, or units that cannot be guessed.
        InputError: bad ``units``, axes or ``point_map``.
    """
    if units not in UNITS:
        raise InputError(f"units must be one of {', '.join(UNITS)}, got {units!r}")
    rotation = axes_matrix(up_axis, forward_axis)
    if point_map is not None:
        check_point_names(point_map)
    skeleton, motion = parse_bvh(path)
    p = Path(path)
    _check_angles(p, skeleton, motion)
    indices = _resolve(p, skeleton.names, point_map)
    points = tuple(indices)
    positions = forward_kinematics(skeleton, motion, list(indices.values()))
    if not np.isfinite(positions).all():
        raise DataFormatError(p, "joint positions overflow: offsets or position channels too large")
    guessed = units == "auto"
    if guessed:
        pairs = [
            (points.index(f"{s}_shoulder"), points.index(f"{s}_elbow"))
            for s in ("l", "r")
            if f"{s}_shoulder" in indices and f"{s}_elbow" in indices
        ]
        first = (
            positions if pairs else forward_kinematics(skeleton, BvhMotion(motion.values[:1], 1.0))
        )
        try:
            units = guess_units(first, pairs)
        except InputError as err:
            raise DataFormatError(p, str(err)) from None
    selected = to_frame(positions, rotation * UNIT_SCALE[units])
    del positions
    check_positions(p, selected, points)
    return Recording(
        positions=selected,
        point_names=points,
        frame_rate=1.0 / motion.frame_time,
        source=str(path),
        dataset=f"bvh:{p.stem} (units {units}{', guessed' if guessed else ''})",
    )


__all__ = [
    "CHANNELS",
    "DEFAULT_POINT_MAP",
    "UNITS",
    "UNIT_SCALE",
    "BvhJoint",
    "BvhMotion",
    "BvhSkeleton",
    "forward_kinematics",
    "guess_units",
    "local_transforms",
    "parse_bvh",
    "read_bvh",
]
