"""BVH reader: parser, FK against scipy, units, axes, point maps, malformed files."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io import read_recording
from eigenmotion.io._common import axes_matrix
from eigenmotion.io.bvh import DEFAULT_POINT_MAP, UNIT_SCALE, parse_bvh, read_bvh

ROT = ("Xrotation", "Yrotation", "Zrotation")
POS = ("Xposition", "Yposition", "Zposition")
CMU_ROOT = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")
ZYX = ("Zrotation", "Yrotation", "Xrotation")


# ----------------------------------------------------------------------------------------------
# A tiny BVH writer and an independent reference FK (scipy Rotation)


@dataclass
class Joint:
    name: str
    offset: tuple[float, float, float]
    channels: tuple[str, ...] = ()
    children: list[Joint] = field(default_factory=list)
    end: tuple[float, float, float] | None = None


def dfs(root: Joint) -> list[Joint]:
    out = [root]
    for child in root.children:
        out.extend(dfs(child))
    return out


def hierarchy(root: Joint) -> list[str]:
    lines = ["HIERARCHY"]

    def write(j: Joint, depth: int, keyword: str) -> None:
        pad = "\t" * depth
        lines.append(f"{pad}{keyword} {j.name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}\tOFFSET {' '.join(repr(float(v)) for v in j.offset)}")
        if j.channels:
            lines.append(f"{pad}\tCHANNELS {len(j.channels)} {' '.join(j.channels)}")
        for child in j.children:
            write(child, depth + 1, "JOINT")
        if j.end is not None:
            lines.extend(
                [
                    f"{pad}\tEnd Site",
                    f"{pad}\t{{",
                    f"{pad}\t\tOFFSET {' '.join(repr(float(v)) for v in j.end)}",
                    f"{pad}\t}}",
                ]
            )
        lines.append(f"{pad}}}")

    write(root, 0, "ROOT")
    return lines


def bvh_text(root: Joint, values: np.ndarray, frame_time: float = 1 / 120) -> str:
    rows = [" ".join(repr(float(v)) for v in row) for row in values]
    motion = ["MOTION", f"Frames: {len(values)}", f"Frame Time: {frame_time!r}"]
    return "\n".join([*hierarchy(root), *motion, *rows]) + "\n"


def write_bvh(path: Path, root: Joint, values: np.ndarray, frame_time: float = 1 / 120) -> Path:
    path.write_text(bvh_text(root, values, frame_time))
    return path


def random_values(root: Joint, n_frames: int, rng: np.random.Generator) -> np.ndarray:
    columns = []
    for j in dfs(root):
        for ch in j.channels:
            low, high = (-80.0, 80.0) if ch.endswith("rotation") else (-50.0, 50.0)
            columns.append(rng.uniform(low, high, n_frames))
    return np.stack(columns, axis=1)


def reference_fk(root: Joint, values: np.ndarray, extrinsic: bool = False) -> dict[str, np.ndarray]:
    """Joint positions (T, 3) in file units and axes, composed by scipy.

    ``extrinsic=True`` gives the wrong composition (channels applied in the reverse order).
    """
    n = values.shape[0]
    out: dict[str, np.ndarray] = {}
    col = [0]

    def visit(j: Joint, parent_pos: np.ndarray | None, parent_rot: Rotation | None) -> None:
        t = np.tile(np.asarray(j.offset, float), (n, 1))
        letters, angles = "", []
        for ch in j.channels:
            v = values[:, col[0]]
            col[0] += 1
            if ch.endswith("position"):
                t[:, "XYZ".index(ch[0])] = v
            else:
                letters += ch[0]
                angles.append(v)
        if letters:
            seq = letters.lower() if extrinsic else letters
            local = Rotation.from_euler(seq, np.stack(angles, axis=1), degrees=True)
        else:
            local = Rotation.identity(n)
        if parent_pos is None:
            pos, rot = t, local
        else:
            pos, rot = parent_pos + parent_rot.apply(t), parent_rot * local
        out[j.name] = pos
        if j.end is not None:
            out[f"{j.name}_End"] = pos + rot.apply(np.asarray(j.end, float))
        for child in j.children:
            visit(child, pos, rot)

    visit(root, None, None)
    return out


def to_ours(p: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """BVH y-up, z-forward to ours (x forward, y left, z up), written out by hand."""
    return scale * np.stack([p[..., 2], p[..., 0], p[..., 1]], axis=-1)


def arm(side: str, sign: float, orders: tuple[tuple[str, ...], ...]) -> Joint:
    s = "Left" if side == "l" else "Right"
    index = Joint(f"{s}HandIndex1", (sign * 4.0, 0.0, 1.0), orders[3], end=(sign * 3.0, 0.0, 0.5))
    hand = Joint(f"{s}Hand", (sign * 25.0, 0.5, 0.0), orders[2], [index])
    forearm = Joint(f"{s}ForeArm", (sign * 28.0, 0.0, -1.0), orders[1], [hand])
    upper = Joint(f"{s}Arm", (sign * 14.0, 0.0, 0.0), orders[0], [forearm])
    return Joint(f"{s}Shoulder", (sign * 3.0, 25.0, 0.0), ZYX, [upper])


def cmu_like(scale: float = 1.0) -> Joint:
    """A CMU-like upper body in cm (times ``scale``), with mixed channel orders."""
    left = arm("l", 1.0, (ZYX, ("Zrotation", "Xrotation", "Yrotation"), ZYX, ("Yrotation",)))
    right = arm("r", -1.0, (("Yrotation", "Xrotation", "Zrotation"), ZYX, ("Xrotation",), ZYX))
    head = Joint("Head", (0.0, 20.0, 2.0), ZYX, end=(0.0, 10.0, 0.0))
    spine = Joint("Spine", (0.0, 12.0, 0.0), ZYX, [left, right, head])
    root = Joint("Hips", (0.0, 0.0, 0.0), CMU_ROOT, [spine])

    def scaled(j: Joint) -> Joint:
        return Joint(
            j.name,
            tuple(scale * v for v in j.offset),
            j.channels,
            [scaled(c) for c in j.children],
            None if j.end is None else tuple(scale * v for v in j.end),
        )

    return scaled(root)


N_CH = sum(len(j.channels) for j in dfs(cmu_like()))

# ----------------------------------------------------------------------------------------------
# Forward kinematics


def test_default_map_fk_matches_scipy(tmp_path):
    rng = np.random.default_rng(0)
    root = cmu_like()
    values = random_values(root, 7, rng)
    path = write_bvh(tmp_path / "walk01.bvh", root, values, frame_time=0.008333)
    rec = read_bvh(path)
    ref = reference_fk(root, values)
    expected = {
        "l_elbow": "LeftForeArm",
        "l_shoulder": "LeftArm",
        "r_elbow": "RightForeArm",
        "r_shoulder": "RightArm",
        "l_wrist": "LeftHand",
        "r_wrist": "RightHand",
    }
    assert rec.point_names == tuple(expected)  # CMU's fingers are not measured
    for point, joint in expected.items():
        np.testing.assert_allclose(rec.point(point), to_ours(ref[joint], 0.01), atol=1e-9, rtol=0)
    assert rec.positions.shape == (7, 6, 3)
    assert rec.frame_rate == pytest.approx(1 / 0.008333)
    assert rec.source == str(path)
    assert rec.dataset == "bvh:walk01 (units cm, guessed)"


def test_read_recording_dispatches_to_bvh(tmp_path):
    root = cmu_like()
    values = random_values(root, 2, np.random.default_rng(1))
    path = write_bvh(tmp_path / "a.bvh", root, values)
    rec = read_recording(path, "bvh", units="cm")
    np.testing.assert_allclose(rec.positions, read_bvh(path, units="cm").positions, atol=0)


def chain(orders: tuple[tuple[str, ...], ...], offsets: np.ndarray) -> Joint:
    """Root A -> B -> C -> End Site, with the given channel lists and offsets (4, 3)."""
    c = Joint("C", tuple(offsets[2]), orders[2], end=tuple(offsets[3]))
    b = Joint("B", tuple(offsets[1]), orders[1], [c])
    return Joint("A", tuple(offsets[0]), orders[0], [b])


CHAIN_MAP = {"l_shoulder": "A", "l_elbow": "B", "l_wrist": "C", "l_middle": "C_End"}


def test_rotation_order_is_intrinsic_first_listed_outermost(tmp_path):
    """ZXY on one joint and YXZ on another; the reverse composition would be > 1 cm off."""
    orders = (("Xposition", "Yposition", "Zposition", *ZYX),)
    orders += (("Zrotation", "Xrotation", "Yrotation"), ("Yrotation", "Xrotation", "Zrotation"))
    offsets = np.array([[0.0, 0.0, 0.0], [0.0, 0.3, 0.0], [0.25, 0.05, 0.0], [0.1, 0.0, 0.2]])
    root = chain(orders, offsets)
    values = random_values(root, 6, np.random.default_rng(2))
    values[:, :3] /= 100.0  # root positions in m
    path = write_bvh(tmp_path / "order.bvh", root, values)
    rec = read_bvh(path, point_map=CHAIN_MAP, units="m")
    right, wrong = reference_fk(root, values), reference_fk(root, values, extrinsic=True)
    for point, joint in CHAIN_MAP.items():
        np.testing.assert_allclose(rec.point(point), to_ours(right[joint]), atol=1e-9, rtol=0)
    gap = np.linalg.norm(to_ours(wrong["C_End"]) - rec.point("l_middle"), axis=-1)
    assert gap.max() > 0.01


@st.composite
def chains(draw):
    orders = []
    for k in range(3):
        rot = draw(st.permutations(ROT))[: draw(st.integers(0 if k else 1, 3))]
        pos = [] if k else list(POS)
        if k and draw(st.booleans()):
            pos = draw(st.permutations(POS))[: draw(st.integers(1, 3))]
        mixed = list(rot)
        for ch in pos:  # position channels anywhere among the rotations
            mixed.insert(draw(st.integers(0, len(mixed))), ch)
        orders.append(tuple(mixed))
    offsets = np.array(
        draw(st.lists(st.floats(-0.5, 0.5), min_size=12, max_size=12)), dtype=float
    ).reshape(4, 3)
    return tuple(orders), offsets, draw(st.integers(0, 2**32 - 1)), draw(st.integers(1, 5))


@settings(max_examples=60, deadline=None)
@given(chains())
def test_fk_property_against_scipy(case):
    orders, offsets, seed, n_frames = case
    root = chain(orders, offsets)
    values = random_values(root, n_frames, np.random.default_rng(seed)) / np.where(
        np.array([c.endswith("position") for j in dfs(root) for c in j.channels]), 100.0, 1.0
    )
    with tempfile.TemporaryDirectory() as d:
        path = write_bvh(Path(d) / "prop.bvh", root, values)
        rec = read_bvh(path, point_map=CHAIN_MAP, units="m")
    ref = reference_fk(root, values)
    for point, joint in CHAIN_MAP.items():
        np.testing.assert_allclose(rec.point(point), to_ours(ref[joint]), atol=1e-9, rtol=0)


def test_root_position_channels_replace_offset(tmp_path):
    b = Joint("B", (0.0, 0.2, 0.0), ("Yposition", "Zrotation"), end=(0.3, 0.0, 0.0))
    root = Joint("A", (5.0, 6.0, 7.0), CMU_ROOT, [b])
    values = np.array([[1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.5, 90.0]])
    path = write_bvh(tmp_path / "root.bvh", root, values)
    rec = read_bvh(
        path, point_map={"l_shoulder": "A", "l_elbow": "B", "l_wrist": "B_End"}, units="m"
    )
    np.testing.assert_allclose(rec.point("l_shoulder")[0], to_ours(np.array([1.0, 2.0, 3.0])))
    # B's Yposition replaces its offset's y (0.2 -> 0.5); its x, z stay.
    np.testing.assert_allclose(rec.point("l_elbow")[0], to_ours(np.array([1.0, 2.5, 3.0])))
    # Zrotation 90 deg turns the End Site offset +x into +y.
    np.testing.assert_allclose(
        rec.point("l_wrist")[0], to_ours(np.array([1.0, 2.8, 3.0])), atol=1e-12
    )


def test_end_sites_are_named_after_their_parent(tmp_path):
    root = cmu_like()
    path = write_bvh(tmp_path / "e.bvh", root, random_values(root, 1, np.random.default_rng(3)))
    skeleton, motion = parse_bvh(path)
    names = skeleton.names
    assert {"LeftHandIndex1_End", "RightHandIndex1_End", "Head_End"} <= set(names)
    ends = [j for j in skeleton.joints if j.end_site]
    assert [j.name for j in ends] == ["LeftHandIndex1_End", "RightHandIndex1_End", "Head_End"]
    assert all(j.channels == () for j in ends)
    assert names[ends[0].parent] == "LeftHandIndex1"
    assert motion.values.shape == (1, skeleton.n_channels)


def test_two_end_sites_of_one_joint(tmp_path):
    text = bvh_text(
        Joint("A", (0, 0, 0), CMU_ROOT, end=(1.0, 0, 0)), np.zeros((1, 6)), 0.01
    ).replace("End Site", "End Site\n{\nOFFSET 0 2 0\n}\nEnd Site", 1)
    path = tmp_path / "two.bvh"
    path.write_text(text)
    skeleton, _ = parse_bvh(path)
    assert skeleton.names == ("A", "A_End", "A_End2")
    np.testing.assert_array_equal(skeleton.joints[1].offset, [0, 2, 0])


# ----------------------------------------------------------------------------------------------
# Units and axes


@pytest.mark.parametrize("unit", ["m", "cm", "mm", "inch", "cmu"])
def test_explicit_units_scale_positions(tmp_path, unit):
    root = cmu_like(0.01 if unit == "m" else 1.0)
    values = random_values(root, 3, np.random.default_rng(4))
    path = write_bvh(tmp_path / "u.bvh", root, values)
    rec = read_bvh(path, units=unit)
    ref = reference_fk(root, values)
    np.testing.assert_allclose(
        rec.point("l_elbow"), to_ours(ref["LeftForeArm"], UNIT_SCALE[unit]), atol=1e-9, rtol=0
    )
    assert rec.dataset == f"bvh:u (units {unit})"


def test_cmu_scale_is_one_over_045_inch():
    assert UNIT_SCALE["cmu"] == pytest.approx(0.05644, abs=1e-5)
    assert UNIT_SCALE["cmu"] == pytest.approx(0.0254 / 0.45, rel=1e-15)


@pytest.mark.parametrize(
    ("scale", "unit"), [(0.01, "m"), (1.0, "cm"), (10.0, "mm"), (0.01 / UNIT_SCALE["cmu"], "cmu")]
)
def test_auto_units_from_upper_arm(tmp_path, scale, unit):
    """The skeleton is the same body (upper arm 28 cm) written in different units."""
    root = cmu_like(scale)
    values = random_values(root, 4, np.random.default_rng(5))
    pos = np.array([c.endswith("position") for j in dfs(root) for c in j.channels])
    values[:, pos] *= scale
    path = write_bvh(tmp_path / "auto.bvh", root, values)
    rec = read_bvh(path)
    assert rec.dataset == f"bvh:auto (units {unit}, guessed)"
    upper = np.linalg.norm(rec.point("l_elbow") - rec.point("l_shoulder"), axis=-1)
    np.testing.assert_allclose(upper, np.hypot(28.0, 1.0) / 100, rtol=1e-9)  # LeftForeArm offset


def test_auto_units_without_arm_uses_skeleton_size(tmp_path):
    # Only a spine of 1.7 m in mm: 1700 / 5.7 = 298 -> mm.
    root = Joint("Hips", (0, 0, 0), CMU_ROOT, [Joint("Head", (0, 1700.0, 0), ZYX)])
    path = write_bvh(tmp_path / "spine.bvh", root, np.zeros((2, 9)))
    rec = read_bvh(path, point_map={"l_shoulder": "Head"})
    assert rec.dataset.endswith("(units mm, guessed)")
    np.testing.assert_allclose(rec.point("l_shoulder"), [[0, 0, 1.7]] * 2)


def test_auto_units_fail_for_implausible_size(tmp_path):
    path = write_bvh(tmp_path / "huge.bvh", cmu_like(1000.0), np.zeros((1, N_CH)))
    with pytest.raises(DataFormatError, match=r"huge\.bvh.*cannot guess the units"):
        read_bvh(path)


def test_point_above_root_is_up_in_our_frame(tmp_path):
    root = cmu_like()
    path = write_bvh(tmp_path / "up.bvh", root, np.zeros((1, N_CH)))
    rec = read_bvh(path, units="cm")
    # BVH y (up) -> our z; BVH +x (the character's left, facing +z) -> our +y.
    assert rec.point("l_shoulder")[0, 2] > 0.3
    assert rec.point("l_shoulder")[0, 1] > 0.1
    assert rec.point("r_shoulder")[0, 1] < -0.1
    np.testing.assert_allclose(rec.point("l_shoulder")[0], [0.0, 0.17, 0.37], atol=1e-12)


def test_custom_axes(tmp_path):
    root = cmu_like()
    values = random_values(root, 3, np.random.default_rng(6))
    path = write_bvh(tmp_path / "ax.bvh", root, values)
    rec = read_bvh(path, units="cm", up_axis="z", forward_axis="-y")
    p = 0.01 * reference_fk(root, values)["LeftHand"]
    # ours x = -y_file, ours z = z_file, ours y = z × x = (0,0,1) × (0,-1,0) = +x_file.
    expected = np.stack([-p[:, 1], p[:, 0], p[:, 2]], axis=-1)
    np.testing.assert_allclose(rec.point("l_wrist"), expected, atol=1e-9, rtol=0)


def test_axes_matrix_is_a_rotation_and_rejects_bad_axes():
    for up in ("x", "-x", "y", "-y", "z", "+z"):
        for fwd in ("x", "y", "-z", "z"):
            if up.lstrip("+-") == fwd.lstrip("+-"):
                with pytest.raises(InputError, match="parallel"):
                    axes_matrix(up, fwd)
                continue
            m = axes_matrix(up, fwd)
            np.testing.assert_allclose(m @ m.T, np.eye(3), atol=0)
            assert np.linalg.det(m) == pytest.approx(1.0)
    np.testing.assert_array_equal(axes_matrix("y", "z"), [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    for bad in ("w", "xy", "--y", ""):
        with pytest.raises(InputError, match="up_axis"):
            axes_matrix(bad, "x")


def test_bad_units_argument(tmp_path):
    with pytest.raises(InputError, match="units"):
        read_bvh(tmp_path / "x.bvh", units="furlong")


# ----------------------------------------------------------------------------------------------
# Point maps


def mixamo_like() -> Joint:
    def hand(s: str, sign: float) -> Joint:
        fingers = [
            Joint(f"mixamorig:{s}Hand{f}1", (sign * 8.0, 0.0, dz), ZYX, end=(sign * 3.0, 0, 0))
            for f, dz in (("Thumb", 3.0), ("Middle", 0.0), ("Pinky", -3.0))
        ]
        forearm = Joint(
            f"mixamorig:{s}ForeArm",
            (sign * 28.0, 0, 0),
            ZYX,
            [Joint(f"mixamorig:{s}Hand", (sign * 25.0, 0, 0), ZYX, fingers)],
        )
        upper = Joint(f"mixamorig:{s}Arm", (sign * 12.0, 0, 0), ZYX, [forearm])
        return Joint(f"mixamorig:{s}Shoulder", (sign * 5.0, 30.0, 0), ZYX, [upper])

    return Joint("mixamorig:Hips", (0, 0, 0), CMU_ROOT, [hand("Left", 1.0), hand("Right", -1.0)])


def test_default_map_mixamo_with_namespace_prefix(tmp_path):
    root = mixamo_like()
    values = random_values(root, 3, np.random.default_rng(7))
    rec = read_bvh(write_bvh(tmp_path / "mix.bvh", root, values))
    assert rec.point_names == tuple(DEFAULT_POINT_MAP)  # all twelve points
    ref = reference_fk(root, values)
    for point, joint in [
        ("l_thumb", "LeftHandThumb1"),
        ("r_pinky", "RightHandPinky1"),
        ("l_middle", "LeftHandMiddle1"),
        ("l_shoulder", "LeftArm"),
        ("r_elbow", "RightForeArm"),
        ("r_wrist", "RightHand"),
    ]:
        np.testing.assert_allclose(
            rec.point(point), to_ours(ref[f"mixamorig:{joint}"], 0.01), atol=1e-9, rtol=0
        )


def test_default_map_xsens_anybody_names(tmp_path):
    wrist = Joint("LeftWrist", (25.0, 0, 0), ("Yrotation", "Xrotation", "Zrotation"), end=(9, 0, 0))
    elbow = Joint("LeftElbow", (28.0, 0, 0), ("Yrotation", "Xrotation", "Zrotation"), [wrist])
    shoulder = Joint(
        "LeftShoulder", (15.0, 30.0, 0), ("Yrotation", "Xrotation", "Zrotation"), [elbow]
    )
    root = Joint("Hips", (0, 0, 0), CMU_ROOT, [shoulder])
    values = random_values(root, 2, np.random.default_rng(8))
    rec = read_bvh(write_bvh(tmp_path / "xs.bvh", root, values))
    assert rec.point_names == ("l_middle", "l_elbow", "l_shoulder", "l_wrist")
    ref = reference_fk(root, values)
    np.testing.assert_allclose(
        rec.point("l_middle"), to_ours(ref["LeftWrist_End"], 0.01), atol=1e-9
    )
    np.testing.assert_allclose(
        rec.point("l_shoulder"), to_ours(ref["LeftShoulder"], 0.01), atol=1e-9
    )


def test_default_map_without_arm_raises(tmp_path):
    # A shoulder and a hand but no elbow.
    hand = Joint("LeftHand", (50.0, 0, 0), ZYX)
    root = Joint("Hips", (0, 0, 0), CMU_ROOT, [Joint("LeftArm", (15.0, 30.0, 0), ZYX, [hand])])
    path = write_bvh(tmp_path / "noarm.bvh", root, np.zeros((1, 12)))
    with pytest.raises(DataFormatError, match=r"noarm\.bvh: no arm found.*point_map"):
        read_bvh(path, units="cm")
    other = write_bvh(
        tmp_path / "nothing.bvh", Joint("Root", (0, 0, 0), CMU_ROOT), np.zeros((1, 6))
    )
    with pytest.raises(DataFormatError, match=r"nothing\.bvh: no arm found"):
        read_bvh(other)


def test_explicit_map_missing_joints_are_named(tmp_path):
    root = cmu_like()
    path = write_bvh(tmp_path / "walk.bvh", root, np.zeros((1, N_CH)))
    bad = {"l_shoulder": "LeftArm", "l_elbow": "LeftElbw", "l_thumb": "LThumb"}
    with pytest.raises(DataFormatError, match=r"walk\.bvh.*'LeftElbw', 'LThumb'"):
        read_bvh(path, point_map=bad)
    with pytest.raises(InputError, match="one joint name"):
        read_bvh(path, point_map={"l_shoulder": ["LeftArm"]})
    with pytest.raises(InputError, match="empty"):
        read_bvh(path, point_map={})


def test_explicit_map_keeps_order_and_overrides_default(tmp_path):
    root = cmu_like()
    values = random_values(root, 2, np.random.default_rng(9))
    path = write_bvh(tmp_path / "o.bvh", root, values)
    rec = read_bvh(
        path, point_map={"r_wrist": "RightHand", "l_shoulder": "LeftShoulder"}, units="m"
    )
    assert rec.point_names == ("r_wrist", "l_shoulder")
    ref = reference_fk(root, values)
    np.testing.assert_allclose(rec.point("l_shoulder"), to_ours(ref["LeftShoulder"]), atol=1e-9)


def test_ambiguous_prefixed_names_raise(tmp_path):
    a = Joint("a:LeftArm", (1, 0, 0), ZYX)
    b = Joint("b:LeftArm", (2, 0, 0), ZYX)
    path = write_bvh(
        tmp_path / "two.bvh", Joint("R", (0, 0, 0), CMU_ROOT, [a, b]), np.zeros((1, 12))
    )
    with pytest.raises(DataFormatError, match="ambiguous"):
        read_bvh(path, point_map={"l_shoulder": "LeftArm"}, units="m")
    rec = read_bvh(path, point_map={"l_shoulder": "b:LeftArm"}, units="m")
    np.testing.assert_allclose(rec.point("l_shoulder")[0], [0.0, 2.0, 0.0])  # file x -> our y


# ----------------------------------------------------------------------------------------------
# Malformed files


def good_text() -> str:
    root = cmu_like()
    return bvh_text(root, random_values(root, 3, np.random.default_rng(10)), 0.01)


def replace_line(text: str, index: int, new: str) -> str:
    lines = text.splitlines()
    lines[index] = new
    return "\n".join(lines) + "\n"


def motion_row(text: str, k: int) -> int:
    return text.splitlines().index("MOTION") + 3 + k


def _malformed() -> dict[str, tuple[str, str]]:
    g = good_text()
    lines = g.splitlines()
    row = motion_row(g, 1)
    n_hier = lines.index("MOTION")
    cases = {
        "whitespace": ("  \n\n\t\n", "empty"),
        "no_hierarchy": (g.replace("HIERARCHY", "HIERARCHIES", 1), "no HIERARCHY"),
        "binary": ("\x00\x01\xff garbage", "no HIERARCHY"),
        "count_too_big": (g.replace("CHANNELS 3 Zrotation", "CHANNELS 5 Zrotation", 1), "count 5"),
        "count_too_small": (g.replace("CHANNELS 6", "CHANNELS 4", 1), "more channel names"),
        "count_not_int": (g.replace("CHANNELS 6", "CHANNELS six", 1), "bad CHANNELS count"),
        "count_over_6": (g.replace("CHANNELS 6", "CHANNELS 9", 1), "bad CHANNELS count"),
        "missing_brace": ("\n".join(lines[: n_hier - 1] + lines[n_hier:]) + "\n", "unbalanced"),
        "extra_brace": ("\n".join([*lines[:n_hier], "}", *lines[n_hier:]]) + "\n", "unbalanced"),
        "row_too_short": (replace_line(g, row, " ".join(["0"] * (N_CH - 1))), f"expected {N_CH}"),
        "row_too_long": (replace_line(g, row, " ".join(["0"] * (N_CH + 1))), f"got {N_CH + 1}"),
        "non_numeric": (
            replace_line(g, row, " ".join(["0"] * 20 + ["abc"] + ["0"] * (N_CH - 21))),
            "'abc'",
        ),
        "nan": (replace_line(g, row, " ".join(["0"] * (N_CH - 1) + ["nan"])), "not finite"),
        "inf": (replace_line(g, row, " ".join(["-inf"] + ["0"] * (N_CH - 1))), "not finite"),
        "truncated": ("\n".join(lines[:-1]) + "\n", "truncated"),
        "extra_rows": (g + lines[-1] + "\n", "4 frame rows"),
        "no_motion": ("\n".join(lines[:n_hier]) + "\n", "no MOTION"),
        "unknown_channel": (g.replace("Zrotation", "Zrot", 1), "unknown channel 'Zrot'"),
        "frames_zero": (g.replace("Frames: 3", "Frames: 0"), "no frames"),
        "frames_text": (g.replace("Frames: 3", "Frames: three"), "not an integer"),
        "no_frames_line": (g.replace("Frames: 3", "Frame count 3"), "'Frames:'"),
        "frame_time_zero": (g.replace("Frame Time: 0.01", "Frame Time: 0"), "> 0 s"),
        "bad_offset": (g.replace("OFFSET 0.0 12.0 0.0", "OFFSET 0.0 twelve 0.0"), "not a number"),
        "no_offset": (g.replace("OFFSET 0.0 12.0 0.0", ""), "no OFFSET"),
        "no_root": (g.replace("ROOT Hips", "JOINT Hips"), "expected 'ROOT'"),
        "duplicate": (g.replace("JOINT Head", "JOINT Spine"), "duplicate joint"),
    }
    return cases


MALFORMED = _malformed()


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_files_raise_with_file_name(tmp_path, case):
    text, message = MALFORMED[case]
    path = tmp_path / f"broken_{case}.bvh"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(DataFormatError) as info:
        read_bvh(path, units="cm")
    assert f"broken_{case}.bvh" in str(info.value)
    assert message in str(info.value)
    assert info.value.path == str(path)


def test_error_messages_give_line_numbers(tmp_path):
    g = good_text()
    row = motion_row(g, 1)
    path = tmp_path / "lines.bvh"
    path.write_text(replace_line(g, row, " ".join(["0"] * (N_CH - 1))))
    with pytest.raises(DataFormatError, match=f"line {row + 1}: expected {N_CH}"):
        read_bvh(path)
    path.write_text(g.replace("Zrotation", "Zrot", 1))
    line = next(i for i, t in enumerate(g.splitlines(), 1) if "Zrotation" in t)
    with pytest.raises(DataFormatError, match=f"line {line}: unknown channel"):
        read_bvh(path)


def test_empty_and_missing_files(tmp_path):
    empty = tmp_path / "empty.bvh"
    empty.write_bytes(b"")
    with pytest.raises(DataFormatError, match=r"empty\.bvh: empty file"):
        read_bvh(empty)
    with pytest.raises(DataFormatError, match="no such file"):
        read_bvh(tmp_path / "absent.bvh")


def test_good_text_reads(tmp_path):
    """The base of the malformed cases is itself valid (so each case tests one defect)."""
    path = tmp_path / "good.bvh"
    path.write_text(good_text())
    assert read_bvh(path).n_samples == 3
