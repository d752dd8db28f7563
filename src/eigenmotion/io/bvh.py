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

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io._common import axes_matrix, check_file, find_name, require_arm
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
CHANNELS = tuple(f"{a}{kind}" for kind in ("position", "rotation") for a in "XYZ")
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
    # Mixamo; CMU (index finger End Site / joint); Xsens/AnyBody (End Site of the hand).
    "middle": (
        "{S}HandMiddle1",
        "{S}HandIndex1_End",
        "{S}HandIndex1",
        "{S}Hand_End",
        "{S}Wrist_End",
    ),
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
# Model: the skeleton; data: the channel values.


@dataclass(frozen=True)
class BvhJoint:
    """One joint or End Site of a BVH hierarchy.

    Attributes:
        name: joint name; End Sites are ``<Parent>_End``.
        parent: index of the parent joint, -1 for a root.
        offset: ``(3,)`` offset from the parent, file units and axes.
        channels: channel names in file order (``()`` for End Sites and fixed joints).
        first_channel: column of the first channel in a frame row.
        end_site: whether this is an End Site.
    """

    name: str
    parent: int
    offset: np.ndarray
    channels: tuple[str, ...]
    first_channel: int
    end_site: bool = False


@dataclass(frozen=True)
class BvhSkeleton:
    """A BVH hierarchy: joints in file order (every parent before its children)."""

    joints: tuple[BvhJoint, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def n_channels(self) -> int:
        return sum(len(j.channels) for j in self.joints)


@dataclass(frozen=True)
class BvhMotion:
    """The MOTION section.

    Attributes:
        values: ``(T, C)`` channel values per frame: file units and degrees.
        frame_time: seconds per frame.
    """

    values: np.ndarray
    frame_time: float


# ----------------------------------------------------------------------------------------------
# Parsing


class _Tokens:
    """Whitespace tokens of the HIERARCHY section with their 1-based line numbers."""

    def __init__(self, path: Path, lines: Iterable[tuple[int, str]]) -> None:
        self.path = path
        self._items = [(tok, n) for n, line in lines for tok in line.split()]
        self._i = 0
        self.last_line = self._items[-1][1] if self._items else 1

    def peek(self) -> str | None:
        return self._items[self._i][0] if self._i < len(self._items) else None

    def next(self, what: str) -> tuple[str, int]:
        if self._i >= len(self._items):
            raise DataFormatError(self.path, f"unexpected end of HIERARCHY, expected {what}")
        item = self._items[self._i]
        self._i += 1
        return item

    def expect(self, word: str) -> int:
        tok, line = self.next(repr(word))
        if tok != word:
            raise DataFormatError(self.path, f"line {line}: expected {word!r}, got {tok!r}")
        return line

    def number(self, what: str) -> float:
        tok, line = self.next(what)
        try:
            value = float(tok)
        except ValueError:
            raise DataFormatError(
                self.path, f"line {line}: {what} {tok!r} is not a number"
            ) from None
        if not math.isfinite(value):
            raise DataFormatError(self.path, f"line {line}: {what} {tok!r} is not finite")
        return value


class _HierarchyParser:
    def __init__(self, tokens: _Tokens) -> None:
        self.t = tokens
        self.path = tokens.path
        self.joints: list[BvhJoint] = []
        self.n_channels = 0

    def parse(self) -> BvhSkeleton:
        tok, line = self.t.next("'HIERARCHY'")
        if tok != "HIERARCHY":
            raise DataFormatError(self.path, f"line {line}: no HIERARCHY section (found {tok!r})")
        if self.t.peek() != "ROOT":
            tok, line = self.t.next("'ROOT'")
            raise DataFormatError(self.path, f"line {line}: expected 'ROOT', got {tok!r}")
        while self.t.peek() == "ROOT":
            self.t.next("'ROOT'")
            self._joint(parent=-1)
        if self.t.peek() is not None:
            tok, line = self.t.next("")
            hint = " (unbalanced braces)" if tok in "{}" else ""
            raise DataFormatError(self.path, f"line {line}: unexpected {tok!r}{hint}")
        names = [j.name for j in self.joints]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise DataFormatError(self.path, f"duplicate joint name(s) {dup}")
        return BvhSkeleton(tuple(self.joints))

    def _joint(self, parent: int) -> None:
        name, line = self.t.next("a joint name")
        if name in ("{", "}"):
            raise DataFormatError(self.path, f"line {line}: joint without a name")
        open_line = self.t.expect("{")
        index = len(self.joints)
        self.joints.append(BvhJoint(name, parent, np.zeros(3), (), self.n_channels))
        offset: np.ndarray | None = None
        channels: tuple[str, ...] | None = None
        n_ends = 0
        while True:
            if self.t.peek() is None:
                raise DataFormatError(
                    self.path,
                    f"unbalanced braces: joint {name!r} opened at line {open_line} is never closed",
                )
            tok, line = self.t.next("")
            if tok == "}":
                break
            if tok == "OFFSET":
                if offset is not None:
                    raise DataFormatError(self.path, f"line {line}: second OFFSET in {name!r}")
                offset = self._offset()
            elif tok == "CHANNELS":
                if channels is not None:
                    raise DataFormatError(self.path, f"line {line}: second CHANNELS in {name!r}")
                if len(self.joints) != index + 1:
                    raise DataFormatError(
                        self.path, f"line {line}: CHANNELS of {name!r} after its child joints"
                    )
                channels = self._channels(line)
            elif tok == "JOINT":
                self._joint(parent=index)
            elif tok == "End":
                n_ends += 1
                self._end_site(index, name, n_ends)
            else:
                raise DataFormatError(self.path, f"line {line}: unexpected {tok!r} in {name!r}")
        if offset is None:
            raise DataFormatError(self.path, f"joint {name!r} (line {open_line}) has no OFFSET")
        self.joints[index] = BvhJoint(
            name, parent, offset, channels or (), self.joints[index].first_channel
        )

    def _offset(self) -> np.ndarray:
        return np.array([self.t.number("OFFSET value") for _ in range(3)])

    def _channels(self, line: int) -> tuple[str, ...]:
        tok, _ = self.t.next("the channel count")
        try:
            count = int(tok)
        except ValueError:
            count = -1
        if count < 0 or count > 6:
            raise DataFormatError(
                self.path, f"line {line}: bad CHANNELS count {tok!r} (expected 0 to 6)"
            )
        names = []
        for _ in range(count):
            if self.t.peek() in (None, "{", "}", "JOINT", "End", "OFFSET", "CHANNELS"):
                raise DataFormatError(
                    self.path, f"line {line}: CHANNELS count {count} but {len(names)} channel names"
                )
            name, n = self.t.next("a channel name")
            if name not in CHANNELS:
                raise DataFormatError(
                    self.path, f"line {n}: unknown channel {name!r} (expected one of {CHANNELS})"
                )
            if name in names:
                raise DataFormatError(self.path, f"line {n}: channel {name!r} repeated")
            names.append(name)
        if self.t.peek() in CHANNELS:
            raise DataFormatError(
                self.path, f"line {line}: CHANNELS count {count} but more channel names follow"
            )
        self.n_channels += count
        return tuple(names)

    def _end_site(self, parent: int, parent_name: str, n: int) -> None:
        self.t.expect("Site")
        open_line = self.t.expect("{")
        offset: np.ndarray | None = None
        while True:
            if self.t.peek() is None:
                raise DataFormatError(
                    self.path,
                    f"unbalanced braces: End Site of {parent_name!r} opened at line "
                    f"{open_line} is never closed",
                )
            tok, line = self.t.next("")
            if tok == "}":
                break
            if tok == "OFFSET" and offset is None:
                offset = self._offset()
            else:
                raise DataFormatError(
                    self.path, f"line {line}: unexpected {tok!r} in End Site of {parent_name!r}"
                )
        if offset is None:
            raise DataFormatError(self.path, f"line {open_line}: End Site without OFFSET")
        name = f"{parent_name}_End" if n == 1 else f"{parent_name}_End{n}"
        self.joints.append(BvhJoint(name, parent, offset, (), self.n_channels, end_site=True))


def _motion_header(path: Path, lines: Iterator[tuple[int, str]], key: str) -> tuple[str, int]:
    for n, line in lines:
        text = line.strip()
        if not text:
            continue
        if not text.startswith(key):
            raise DataFormatError(path, f"line {n}: expected {key!r}, got {text[:40]!r}")
        return text[len(key) :].strip(), n
    raise DataFormatError(path, f"MOTION section has no {key!r} line")


def _parse_motion(path: Path, lines: list[tuple[int, str]], n_channels: int) -> BvhMotion:
    it = iter(lines)
    text, n = _motion_header(path, it, "Frames:")
    try:
        n_frames = int(text)
    except ValueError:
        raise DataFormatError(path, f"line {n}: 'Frames:' {text!r} is not an integer") from None
    if n_frames <= 0:
        raise DataFormatError(path, f"line {n}: no frames (Frames: {text})")
    text, n = _motion_header(path, it, "Frame Time:")
    try:
        frame_time = float(text)
    except ValueError:
        raise DataFormatError(path, f"line {n}: 'Frame Time:' {text!r} is not a number") from None
    if not (math.isfinite(frame_time) and frame_time > 0):
        raise DataFormatError(path, f"line {n}: 'Frame Time:' must be > 0 s, got {text!r}")
    rows = [(n, line.split()) for n, line in it if line.strip()]
    if len(rows) < n_frames:
        raise DataFormatError(
            path, f"truncated: 'Frames:' says {n_frames} frames, the file has {len(rows)}"
        )
    if len(rows) > n_frames:
        raise DataFormatError(
            path, f"line {rows[n_frames][0]}: {len(rows)} frame rows but 'Frames:' says {n_frames}"
        )
    for n, values in rows:
        if len(values) != n_channels:
            raise DataFormatError(
                path, f"line {n}: expected {n_channels} channel values, got {len(values)}"
            )
    try:
        values = np.array([v for _, row in rows for v in row], dtype=float)
    except ValueError:
        values = None
    if values is None or not np.isfinite(values).all():
        _raise_bad_value(path, rows)
    return BvhMotion(values.reshape(n_frames, n_channels), frame_time)


def _raise_bad_value(path: Path, rows: list[tuple[int, list[str]]]) -> None:
    for n, row in rows:
        for k, text in enumerate(row, start=1):
            try:
                value = float(text)
            except ValueError:
                raise DataFormatError(
                    path, f"line {n}: value {k} {text!r} is not a number"
                ) from None
            if not math.isfinite(value):
                raise DataFormatError(path, f"line {n}: value {k} {text!r} is not finite")
    raise AssertionError("unreachable: a bad value was detected but not found")


def parse_bvh(path: str | Path) -> tuple[BvhSkeleton, BvhMotion]:
    """Parse a BVH file into its skeleton (model) and channel values (data).

    Raises:
        DataFormatError: the file is empty or malformed; the message names the file and, where it
            helps, the line.
    """
    p = check_file(path)
    text = p.read_bytes().decode("utf-8", errors="replace")
    lines = list(enumerate(text.splitlines(), start=1))
    if not any(line.strip() for _, line in lines):
        raise DataFormatError(p, "empty file (only white space)")
    motion_at = next((i for i, (_, line) in enumerate(lines) if line.strip() == "MOTION"), None)
    hierarchy = lines if motion_at is None else lines[:motion_at]
    skeleton = _HierarchyParser(_Tokens(p, hierarchy)).parse()
    if motion_at is None:
        raise DataFormatError(p, "no MOTION section")
    if skeleton.n_channels == 0:
        raise DataFormatError(p, "the hierarchy has no channels")
    return skeleton, _parse_motion(p, lines[motion_at + 1 :], skeleton.n_channels)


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


def forward_kinematics(skeleton: BvhSkeleton, motion: BvhMotion) -> np.ndarray:
    """Positions of every joint and End Site, ``(T, J, 3)``, in file units and file axes."""
    n = motion.values.shape[0]
    positions = np.empty((n, len(skeleton.joints), 3))
    rotations: list[np.ndarray | None] = []  # global rotation per joint, None = identity
    for j, joint in enumerate(skeleton.joints):
        translation, rotation = local_transforms(joint, motion.values)
        if joint.parent < 0:
            positions[:, j] = translation
            rotations.append(rotation)
            continue
        parent_rotation = rotations[joint.parent]
        if parent_rotation is None:
            positions[:, j] = positions[:, joint.parent] + translation
        else:
            positions[:, j] = positions[:, joint.parent] + np.einsum(
                "tij,tj->ti", parent_rotation, translation
            )
        if parent_rotation is None or rotation is None:
            rotations.append(rotation if parent_rotation is None else parent_rotation)
        else:
            rotations.append(parent_rotation @ rotation)
    return positions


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
    skeleton, motion = parse_bvh(path)
    p = Path(path)
    indices = _resolve(p, skeleton.names, point_map)
    positions = forward_kinematics(skeleton, motion)
    guessed = units == "auto"
    if guessed:
        pairs = [
            (indices[f"{s}_shoulder"], indices[f"{s}_elbow"])
            for s in ("l", "r")
            if f"{s}_shoulder" in indices and f"{s}_elbow" in indices
        ]
        try:
            units = guess_units(positions, pairs)
        except InputError as err:
            raise DataFormatError(p, str(err)) from None
    selected = positions[:, list(indices.values())] * UNIT_SCALE[units]
    return Recording(
        positions=selected @ rotation.T,
        point_names=tuple(indices),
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
