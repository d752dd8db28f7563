"""C3D reader: files written with ezc3d, read back and compared; gaps, units, axes, errors."""

from __future__ import annotations

import re
from pathlib import Path

import ezc3d
import numpy as np
import pytest

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.io import read_recording
from eigenmotion.io.c3d import DEFAULT_POINT_MAP, read_c3d

PIG = ["LSHO", "LELB", "LWRA", "LWRB", "LFIN", "RSHO", "RELB", "RWRA", "RWRB", "RFIN", "C7"]


def write_c3d(
    path: Path,
    labels: list[str],
    xyz: np.ndarray,
    rate: float = 120.0,
    units: str = "mm",
    residuals: np.ndarray | None = None,
) -> Path:
    """Write markers ``xyz`` (T, M, 3) in ``units``; ``residuals`` (T, M) optional."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    n_frames, n_markers = xyz.shape[:2]
    points = np.ones((4, n_markers, n_frames))
    points[:3] = xyz.transpose(2, 1, 0)
    c["data"]["points"] = points
    if residuals is not None:
        c["data"]["meta_points"] = {
            "residuals": residuals.T[None].astype(float),
            "camera_masks": np.zeros((7, n_markers, n_frames), dtype=bool),
        }
    c.write(str(path))
    return path


def markers(n_frames: int, n_markers: int, seed: int) -> np.ndarray:
    """Marker positions in mm, exactly representable in float32 (multiples of 1/8 mm)."""
    rng = np.random.default_rng(seed)
    return rng.integers(-12000, 12000, (n_frames, n_markers, 3)) / 8.0 + 0.125


def test_plug_in_gait_default_map_with_subject_prefix(tmp_path):
    xyz = markers(9, len(PIG), 0)
    labels = [f"Anna:{m}" for m in PIG]
    path = write_c3d(tmp_path / "reach01.c3d", labels, xyz, rate=100.0)
    rec = read_c3d(path)
    m = {name: xyz[:, i] / 1000.0 for i, name in enumerate(PIG)}
    assert rec.point_names == (
        "l_middle",
        "l_elbow",
        "l_shoulder",
        "r_middle",
        "r_elbow",
        "r_shoulder",
        "l_wrist",
        "r_wrist",
    )
    np.testing.assert_allclose(rec.point("l_shoulder"), m["LSHO"], atol=1e-12, rtol=0)
    np.testing.assert_allclose(rec.point("r_elbow"), m["RELB"], atol=1e-12, rtol=0)
    np.testing.assert_allclose(rec.point("l_middle"), m["LFIN"], atol=1e-12, rtol=0)
    np.testing.assert_allclose(
        rec.point("l_wrist"), (m["LWRA"] + m["LWRB"]) / 2, atol=1e-12, rtol=0
    )
    np.testing.assert_allclose(
        rec.point("r_wrist"), (m["RWRA"] + m["RWRB"]) / 2, atol=1e-12, rtol=0
    )
    assert rec.frame_rate == 100.0
    assert rec.n_samples == 9
    assert rec.source == str(path)
    assert rec.dataset == "c3d:reach01"


def test_read_recording_dispatches_to_c3d(tmp_path):
    xyz = markers(3, len(PIG), 1)
    path = write_c3d(tmp_path / "d.c3d", PIG, xyz)
    np.testing.assert_array_equal(read_recording(path, "c3d").positions, read_c3d(path).positions)


@pytest.mark.parametrize(("units", "scale"), [("mm", 1e-3), ("cm", 1e-2), ("m", 1.0)])
def test_units_to_metres(tmp_path, units, scale):
    xyz = markers(4, len(PIG), 2) / (64.0 if units == "m" else 1.0)  # within 100 m, exact
    path = write_c3d(tmp_path / "u.c3d", PIG, xyz, units=units)
    rec = read_c3d(path)
    np.testing.assert_allclose(rec.point("l_elbow"), xyz[:, 1] * scale, rtol=1e-15, atol=0)


def test_units_override_and_unknown_units(tmp_path):
    xyz = markers(2, len(PIG), 3)
    path = write_c3d(tmp_path / "weird.c3d", PIG, xyz, units="furlong")
    with pytest.raises(DataFormatError, match=r"weird\.c3d: POINT:UNITS is 'furlong'"):
        read_c3d(path)
    rec = read_c3d(path, units="cm")
    np.testing.assert_allclose(rec.point("l_elbow"), xyz[:, 1] / 100.0, rtol=1e-15)
    with pytest.raises(InputError, match="units"):
        read_c3d(path, units="inch")


def test_axes_conversion(tmp_path):
    xyz = markers(3, len(PIG), 4)
    path = write_c3d(tmp_path / "ax.c3d", PIG, xyz)
    rec = read_c3d(path, up_axis="y", forward_axis="-z")
    p = xyz[:, 0] / 1000.0
    # ours: x = -z_lab, z = y_lab, y = z × x = (0,1,0) × (0,0,-1) = -x_lab.
    expected = np.stack([-p[:, 2], -p[:, 0], p[:, 1]], axis=-1)
    np.testing.assert_allclose(rec.point("l_shoulder"), expected, atol=1e-12, rtol=0)
    with pytest.raises(InputError, match="parallel"):
        read_c3d(path, up_axis="x", forward_axis="-x")


def test_nan_gaps_and_negative_residuals_stay_missing(tmp_path):
    xyz = markers(8, len(PIG), 5)
    xyz[2, 0, 1] = np.nan  # LSHO frame 2: one coordinate NaN -> the whole sample is missing
    xyz[5, 4] = 0.0  # LFIN frame 5: exact zeros, a gap in several writers
    residuals = np.zeros((8, len(PIG)))
    residuals[3:5, 1] = -1.0  # LELB frames 3-4 flagged invalid
    residuals[6, 3] = -1.0  # LWRB frame 6 -> the wrist midpoint is missing there
    path = write_c3d(tmp_path / "gaps.c3d", PIG, xyz, residuals=residuals)
    rec = read_c3d(path)
    missing = {"l_shoulder": [2], "l_elbow": [3, 4], "l_middle": [5], "l_wrist": [6]}
    for point, frames in missing.items():
        track = rec.point(point)
        gap = np.zeros(8, dtype=bool)
        gap[frames] = True
        assert np.isnan(track[gap]).all(), point
        assert np.isfinite(track[~gap]).all(), point
    np.testing.assert_allclose(rec.point("l_elbow")[[0, 5]], xyz[[0, 5], 1] / 1000.0, rtol=1e-15)


def test_explicit_map_with_mean_of_markers_and_prefix(tmp_path):
    labels = ["S:SHO", "S:ELB", "S:W1", "S:W2", "S:W3", "Other"]
    xyz = markers(5, len(labels), 6)
    path = write_c3d(tmp_path / "custom.c3d", labels, xyz)
    rec = read_c3d(
        path, point_map={"r_shoulder": "SHO", "r_elbow": "S:ELB", "r_wrist": ["W1", "W2", "W3"]}
    )
    assert rec.point_names == ("r_shoulder", "r_elbow", "r_wrist")
    np.testing.assert_allclose(rec.point("r_elbow"), xyz[:, 1] / 1000.0, rtol=1e-15)
    np.testing.assert_allclose(
        rec.point("r_wrist"), xyz[:, 2:5].mean(axis=1) / 1000.0, atol=1e-15, rtol=0
    )


def test_explicit_map_missing_markers_are_named(tmp_path):
    path = write_c3d(tmp_path / "miss.c3d", PIG, markers(2, len(PIG), 7))
    with pytest.raises(DataFormatError, match=r"miss\.c3d: marker\(s\) \['LWRX', 'RTHM'\]"):
        read_c3d(
            path, point_map={"l_shoulder": "LSHO", "l_wrist": ["LWRA", "LWRX"], "r_thumb": "RTHM"}
        )
    with pytest.raises(InputError, match="marker name"):
        read_c3d(path, point_map={"l_shoulder": 3})
    with pytest.raises(InputError, match="marker name"):
        read_c3d(path, point_map={"l_shoulder": []})
    with pytest.raises(InputError, match="empty"):
        read_c3d(path, point_map={})


def test_all_nan_marker(tmp_path):
    xyz = markers(4, len(PIG), 8)
    xyz[:, 3] = np.nan  # LWRB never tracked
    path = write_c3d(tmp_path / "lost.c3d", PIG, xyz)
    with pytest.raises(DataFormatError, match=r"lost\.c3d: no valid sample.*l_wrist \(LWRB\)"):
        read_c3d(path, point_map={"l_shoulder": "LSHO", "l_wrist": "LWRB"})
    # The default map falls back from the midpoint to the one valid wrist marker.
    rec = read_c3d(path)
    np.testing.assert_allclose(rec.point("l_wrist"), xyz[:, 2] / 1000.0, rtol=1e-15)


def test_default_map_without_arm_and_ambiguous_labels(tmp_path):
    path = write_c3d(tmp_path / "legs.c3d", ["LKNE", "LANK", "LSHO"], markers(2, 3, 9))
    with pytest.raises(DataFormatError, match=r"legs\.c3d: no arm found.*LKNE"):
        read_c3d(path)
    labels = ["A:LSHO", "B:LSHO", "A:LELB", "A:LWRA"]
    path = write_c3d(tmp_path / "two.c3d", labels, markers(2, 4, 10))
    with pytest.raises(DataFormatError, match=r"two\.c3d: marker 'LSHO' is ambiguous"):
        read_c3d(path)


def test_default_map_names_match_hdm05_plug_in_gait():
    assert DEFAULT_POINT_MAP["l_shoulder"] == ("LSHO",)
    assert DEFAULT_POINT_MAP["r_wrist"][0] == ("RWRA", "RWRB")
    assert DEFAULT_POINT_MAP["l_middle"] == ("LFIN",)


# ----------------------------------------------------------------------------------------------
# Malformed files


def test_random_bytes(tmp_path):
    rng = np.random.default_rng(11)
    data = bytearray(rng.bytes(4096))
    path = tmp_path / "noise.c3d"
    path.write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match=r"noise\.c3d: not a readable C3D file"):
        read_c3d(path)
    data[1] = 0x50  # the C3D key byte, so ezc3d goes further before failing
    path.write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match=r"noise\.c3d: not a readable C3D file"):
        read_c3d(path)
    text = tmp_path / "text.c3d"
    text.write_text("HIERARCHY\nROOT Hips\n" * 50)
    with pytest.raises(DataFormatError, match=r"text\.c3d: not a readable C3D file"):
        read_c3d(text)


def test_truncated_files(tmp_path):
    good = write_c3d(tmp_path / "good.c3d", PIG, markers(50, len(PIG), 12))
    data = good.read_bytes()
    assert read_c3d(good).n_samples == 50
    # Cut inside the data: ezc3d reads fewer frames silently; the raw header says 50.
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: len(data) - 3000])
    with pytest.raises(DataFormatError, match=r"cut\.c3d: truncated: the header declares 50"):
        read_c3d(cut)
    # Cut right after the parameters: no data at all; and inside the header.
    for n, name in [(1536, "nodata.c3d"), (300, "half_header.c3d"), (20, "stub.c3d")]:
        path = tmp_path / name
        path.write_bytes(data[:n])
        with pytest.raises(DataFormatError, match=re.escape(f"{name}: ")):
            read_c3d(path)


def test_empty_file_and_no_markers(tmp_path):
    empty = tmp_path / "empty.c3d"
    empty.write_bytes(b"")
    with pytest.raises(DataFormatError, match=r"empty\.c3d: empty file"):
        read_c3d(empty)
    path = write_c3d(tmp_path / "nomarkers.c3d", [], np.zeros((5, 0, 3)))
    with pytest.raises(DataFormatError, match=r"nomarkers\.c3d: no markers"):
        read_c3d(path)
    with pytest.raises(DataFormatError, match="no such file"):
        read_c3d(tmp_path / "absent.c3d")
