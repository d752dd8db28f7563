"""Reader limits shared by every format: gaps, plausibility, size, structure, the real CMU BVH."""

from __future__ import annotations

import os
import signal
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError, GapWarning, InputError
from eigenmotion.io import c3d_guard, read_recording
from eigenmotion.io.bvh import read_bvh
from eigenmotion.io.bvh_file import MAX_JOINTS
from eigenmotion.io.openpose import read_openpose
from eigenmotion.prepare import PrepareOptions, trials_from_segments
from eigenmotion.summary import summarise
from eigenmotion.types import Recording
from test_io_c3d import PIG, markers, write_c3d

ROW = "0.1 0.0 1.0 -0.1 0.0 1.0 0.2 0.1 1.1 -0.2 0.1 1.1 0.2 -0.2 1.2 -0.2 -0.2 1.2"


def openpose_reach(n: int = 240) -> np.ndarray:
    """(n, 18) camera-frame rows: both wrists reach forward twice (towards the camera, -z)."""
    t = np.linspace(0.0, 1.0, n)
    rows = np.tile(np.array(ROW.split(), dtype=float), (n, 1))
    bump = 0.3 * np.sin(2 * np.pi * t) ** 2
    rows[:, 2] -= bump
    rows[:, 5] -= bump
    return rows


def write_rows(path: Path, rows: np.ndarray) -> Path:
    path.write_text("\n".join(" ".join(f"{v:.6f}" for v in r) for r in rows) + "\n")
    return path


# ---------------------------------------------------------------------------------------------
# Missing samples


def test_openpose_nan_is_a_gap_and_preparation_fills_it(tmp_path):
    rows = openpose_reach()
    truth = read_openpose(write_rows(tmp_path / "full.txt", rows))
    rows[100:104, 0:3] = np.nan  # left wrist not detected for 4 frames
    path = write_rows(tmp_path / "holes.txt", rows)
    rec = read_openpose(path)
    assert np.isnan(rec.point("l_wrist")[100:104]).all()
    assert np.isfinite(rec.point("l_wrist")[:100]).all()
    trials = trials_from_segments(rec, [(60, 180)], PrepareOptions(smooth=False))
    full = trials_from_segments(truth, [(60, 180)], PrepareOptions(smooth=False))
    assert np.isfinite(trials.positions).all()
    np.testing.assert_allclose(trials.positions, full.positions, atol=2e-3)


def test_trial_with_a_long_gap_is_skipped_with_a_warning(tmp_path):
    rows = openpose_reach()
    rows[30:60, 3:6] = np.nan  # right wrist missing for 30 frames inside the first trial
    path = write_rows(tmp_path / "long.txt", rows)
    rec = read_openpose(path)
    with pytest.warns(GapWarning) as record:
        trials = trials_from_segments(rec, [(10, 110), (130, 230)], labels=["a", "b"])
    assert trials.labels == ("b",)
    message = str(record[0].message)
    assert "long.txt" in message and "trial a" in message and "r_wrist" in message
    assert "frames 30-59" in message


def test_every_trial_skipped_is_an_input_error(tmp_path):
    rows = openpose_reach()
    rows[30:60, 3:6] = np.nan
    rec = read_openpose(write_rows(tmp_path / "all.txt", rows))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GapWarning)
        with pytest.raises(InputError, match="every trial has gaps too long"):
            trials_from_segments(rec, [(10, 110)])


@pytest.mark.parametrize("where", ["start", "end"])
def test_speed_segmentation_with_gaps_at_the_edges(tmp_path, where):
    rows = openpose_reach()
    edge = slice(0, 9) if where == "start" else slice(-9, None)
    rows[edge, 0:3] = np.nan
    rec = read_openpose(write_rows(tmp_path / "edge.txt", rows))
    summary = summarise(rec, "speed")
    assert summary.segmentation == "speed" and len(summary.segments) >= 1


def test_segmentation_point_never_valid_is_an_input_error():
    positions = np.zeros((50, 2, 3))
    positions[:, 1] = np.nan
    rec = Recording(positions, ("r_elbow", "r_wrist"), 30.0, source="never.txt")
    with pytest.raises(InputError, match=r"never\.txt: segmentation point r_wrist has no valid"):
        summarise(rec, "speed")


def test_infinity_and_text_stay_errors(tmp_path):
    rows = [ROW] * 3
    for bad, message in (
        ("inf", "not finite"),
        ("-Infinity", "not finite"),
        ("x1", "not a number"),
    ):
        lines = [*rows, ROW.replace("0.1", bad, 1)]
        path = tmp_path / "bad.txt"
        path.write_text("\n".join(lines) + "\n")
        with pytest.raises(DataFormatError, match=f"line 4: value 1 .* {message}"):
            read_openpose(path)


# ---------------------------------------------------------------------------------------------
# Plausibility: 100 m, (0, 10 kHz], labels


@pytest.mark.parametrize("value", ["1e35", "-1e308", "150"])
def test_coordinates_beyond_100_m_are_rejected(tmp_path, value):
    path = tmp_path / "far.txt"
    path.write_text("\n".join([ROW, ROW.replace("1.0", value, 1), ROW]) + "\n")
    with pytest.raises(DataFormatError, match="beyond 100 m"):
        read_openpose(path)


@pytest.mark.parametrize("rate", [0.0, -1.0, float("inf"), float("nan"), 10_001.0, 1e300])
def test_frame_rates_outside_range_are_rejected(tmp_path, rate):
    path = write_rows(tmp_path / "r.txt", openpose_reach(10))
    with pytest.raises(InputError, match="frame"):
        read_openpose(path, frame_rate=rate)
    with pytest.raises(InputError, match="frame_rate"):
        read_recording(path, "csv", columns={"r_wrist": ("a", "b", "c")}, frame_rate=rate)


def test_tiny_frame_rate_gives_an_implausible_duration(tmp_path):
    path = write_rows(tmp_path / "r.txt", openpose_reach(10))
    with pytest.raises(InputError, match="check the frame rate"):
        read_openpose(path, frame_rate=1e-300)
    assert read_openpose(path, frame_rate=10_000.0).frame_rate == 10_000.0


def test_bvh_absurd_rotation_is_refused(tmp_path):
    text = (
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n"
        " End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n0\n1e308\n"
    )
    path = tmp_path / "spin.bvh"
    path.write_text(text)
    with pytest.raises(DataFormatError, match=r"frame 1: rotation channel value 1e[+]308 degrees"):
        read_bvh(path, point_map={"l_shoulder": "Hips"}, units="m")


def test_bvh_frame_time_beyond_10_khz(tmp_path):
    text = (
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " End Site\n {\n OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.00001\n0 0 0\n0 0 0\n"
    )
    path = tmp_path / "fast.bvh"
    path.write_text(text)
    with pytest.raises(DataFormatError, match="above 10000 Hz"):
        read_bvh(path, point_map={"l_shoulder": "Hips"}, units="m")


def test_c3d_rate_beyond_10_khz(tmp_path):
    path = write_c3d(tmp_path / "fast.c3d", PIG, markers(3, len(PIG), 0), rate=20_000.0)
    with pytest.raises(DataFormatError, match=r"fast\.c3d: POINT:RATE"):
        read_recording(path, "c3d")


# ---------------------------------------------------------------------------------------------
# Size limit


def test_size_limit_is_configurable(tmp_path, monkeypatch):
    path = write_rows(tmp_path / "big.txt", openpose_reach(100))
    monkeypatch.setenv("EIGENMOTION_MAX_FILE_MB", "0.001")
    with pytest.raises(DataFormatError, match=r"big\.txt: file is .* MB, above the 0.001 MB limit"):
        read_openpose(path)
    monkeypatch.setenv("EIGENMOTION_MAX_FILE_MB", "lots")
    with pytest.raises(InputError, match="EIGENMOTION_MAX_FILE_MB"):
        read_openpose(path)
    monkeypatch.setenv("EIGENMOTION_MAX_FILE_MB", "1")
    assert read_openpose(path).n_samples == 100


def test_chunked_reading_matches_and_reports_the_right_line(tmp_path, monkeypatch):
    from eigenmotion.io import _table

    monkeypatch.setattr(_table, "CHUNK_LINES", 7)
    rows = openpose_reach(50)
    path = write_rows(tmp_path / "chunks.txt", rows)
    rec = read_openpose(path)
    assert rec.n_samples == 50
    lines = path.read_text().splitlines()
    cells = lines[33].split()
    cells[4] = "inf"
    lines[33] = " ".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataFormatError, match="line 34: value 5"):
        read_openpose(path)


# ---------------------------------------------------------------------------------------------
# BVH hierarchies: deep, wide, duplicate names


def chain_bvh(depth: int) -> str:
    parts = [
        "HIERARCHY",
        "ROOT J0",
        "{",
        "OFFSET 0 0 0",
        "CHANNELS 3 Xposition Yposition Zposition",
    ]
    for k in range(1, depth):
        parts += [f"JOINT J{k}", "{", "OFFSET 0 0.001 0", "CHANNELS 1 Zrotation"]
    parts += ["}"] * depth
    n_channels = 3 + (depth - 1)
    parts += ["MOTION", "Frames: 2", "Frame Time: 0.01"] + [" ".join(["0"] * n_channels)] * 2
    return "\n".join(parts) + "\n"


def test_deep_bvh_is_read_without_recursion(tmp_path):
    depth = 3000
    path = tmp_path / "deep.bvh"
    path.write_text(chain_bvh(depth))
    rec = read_bvh(
        path,
        point_map={"r_shoulder": "J0", "r_elbow": f"J{depth // 2}", "r_wrist": f"J{depth - 1}"},
        units="m",
    )
    np.testing.assert_allclose(rec.point("r_wrist")[:, 2], (depth - 1) * 0.001, atol=1e-9)


def wide_bvh(n: int, duplicate: bool = False) -> str:
    parts = [
        "HIERARCHY",
        "ROOT Hips",
        "{",
        "OFFSET 0 0 0",
        "CHANNELS 3 Xposition Yposition Zposition",
    ]
    for k in range(n):
        name = "Same" if duplicate else f"S{k}"
        parts += [f"JOINT {name}", "{", "OFFSET 0 1 0", "End Site", "{", "OFFSET 0 1 0", "}", "}"]
    parts += ["}", "MOTION", "Frames: 1", "Frame Time: 0.01", "0 0 0"]
    return "\n".join(parts) + "\n"


def test_wide_bvh_beyond_the_joint_limit_is_rejected(tmp_path):
    path = tmp_path / "wide.bvh"
    path.write_text(wide_bvh(MAX_JOINTS))
    with pytest.raises(DataFormatError, match=f"wide.bvh: line .*more than {MAX_JOINTS} joints"):
        read_bvh(path, units="m", point_map={"l_shoulder": "Hips"})


def test_many_duplicate_names_are_reported_once(tmp_path):
    path = tmp_path / "dups.bvh"
    path.write_text(wide_bvh(2000, duplicate=True))
    with pytest.raises(DataFormatError, match=r"duplicate joint name\(s\) \['Same'"):
        read_bvh(path, units="m", point_map={"l_shoulder": "Hips"})


# ---------------------------------------------------------------------------------------------
# C3D: structure checked, ezc3d in a child


def c3d_bytes(tmp_path: Path) -> bytes:
    return write_c3d(tmp_path / "base.c3d", PIG, markers(5, len(PIG), 1)).read_bytes()


def parameter_offsets(data: bytes) -> list[int]:
    """Byte offsets of every group / parameter record in the parameter section."""
    start = (data[0] - 1) * 512
    pos, out = start + 4, []
    while True:
        name_len = abs(int(np.frombuffer(data[pos : pos + 1], np.int8)[0]))
        if name_len == 0:
            return out
        out.append(pos)
        offset = int(np.frombuffer(data[pos + 2 + name_len : pos + 4 + name_len], "<i2")[0])
        if offset == 0:
            return out
        pos = pos + 2 + name_len + offset


def test_every_group_id_byte_flip_is_one_error(tmp_path):
    data = c3d_bytes(tmp_path)
    offsets = parameter_offsets(data)
    assert len(offsets) > 10
    for k, pos in enumerate(offsets):
        for value in (0x7F, 0x80 | 0x33, 0x05, 0x00):
            bad = bytearray(data)
            bad[pos + 1] = value
            path = tmp_path / f"flip{k}_{value}.c3d"
            path.write_bytes(bytes(bad))
            try:
                read_recording(path, "c3d")
            except DataFormatError as err:
                assert f"flip{k}_{value}.c3d" in str(err) and "\n" not in str(err)


def test_a_crash_in_the_c3d_library_is_a_data_format_error(tmp_path, monkeypatch):
    path = tmp_path / "crash.c3d"
    path.write_bytes(c3d_bytes(tmp_path))

    def crash(_path):
        os.kill(os.getpid(), signal.SIGSEGV)

    monkeypatch.setattr(c3d_guard, "_extract", crash)
    with pytest.raises(DataFormatError, match=r"crash\.c3d: .*crashed on it \(SIGSEGV\)"):
        read_recording(path, "c3d")


def test_a_hang_in_the_c3d_library_is_a_data_format_error(tmp_path, monkeypatch):
    path = tmp_path / "hang.c3d"
    path.write_bytes(c3d_bytes(tmp_path))
    monkeypatch.setattr(c3d_guard, "_extract", lambda _path: time.sleep(60) or b"")
    monkeypatch.setattr(c3d_guard, "CHILD_TIMEOUT", 0.5)
    monkeypatch.setattr(c3d_guard, "CHILD_TIMEOUT_PER_MB", 0.0)
    t0 = time.monotonic()
    with pytest.raises(DataFormatError, match=r"hang\.c3d: .*took longer than 0.5 s"):
        read_recording(path, "c3d")
    assert time.monotonic() - t0 < 30


# ---------------------------------------------------------------------------------------------
# The real CMU recording


def test_cmu_bvh_both_arms_constant_segments(mocap_dir):
    path = mocap_dir / "cmu-mocap" / "115_01.bvh"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    rec = read_bvh(path)
    assert set(rec.point_names) == {
        f"{s}_{p}" for s in "lr" for p in ("shoulder", "elbow", "wrist")
    }  # finger joints of CMU files are not measured: not read
    assert "units cmu, guessed" in rec.dataset
    assert rec.frame_rate == pytest.approx(120.0, rel=1e-4)
    for side in "lr":
        sh, el, wr = (rec.point(f"{side}_{p}") for p in ("shoulder", "elbow", "wrist"))
        upper = np.linalg.norm(el - sh, axis=-1)
        fore = np.linalg.norm(wr - el, axis=-1)
        assert np.ptp(upper) < 1e-3 and np.ptp(fore) < 1e-3  # rigid segments, to 1 mm
        assert 0.22 < upper.mean() < 0.40 and 0.18 < fore.mean() < 0.35  # adult arm, m
        assert 1.1 < sh[:, 2].mean() < 1.6  # standing shoulder height, m
        assert ((wr[:, 2] > 0.2) & (wr[:, 2] < 2.0)).all()
    width = np.linalg.norm(rec.point("l_shoulder") - rec.point("r_shoulder"), axis=-1)
    assert 0.25 < width.mean() < 0.5
    assert np.ptp(width) < 1e-3


def test_cmu_bvh_trials_from_speed(mocap_dir):
    path = mocap_dir / "cmu-mocap" / "115_01.bvh"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    summary = summarise(read_bvh(path), "speed")
    assert len(summary.segments) >= 1  # the subject moves: at least one reach is found
    assert all(0.3 <= d < 4.0 for d in summary.durations)


@pytest.mark.parametrize("fmt", ["openpose", "roag", "bvh", "csv"])
def test_a_file_without_line_breaks_is_refused_early(tmp_path, fmt):
    path = tmp_path / "one_line.txt"
    path.write_text(" ".join(["0.1"] * 600_000))
    options = {"columns": {"r_wrist": ("a", "b", "c")}, "frame_rate": 10.0} if fmt == "csv" else {}
    with pytest.raises(DataFormatError, match=r"one_line\.txt: line 1: \d+ characters, more than"):
        read_recording(path, fmt, **options)


def test_benchmark_data_goes_on_over_a_recording_with_undetected_joints(openpose_files, tmp_path):
    """Real OpenPose files, one with three joints missing over a few frames (``nan``)."""
    from eigenmotion.benchmark.data import load_arm_trials

    files = openpose_files[:4]
    lines = files[0].read_text().splitlines()
    for k in range(200, 206):
        cells = lines[k].split()
        cells[0:9] = ["nan"] * 9  # left wrist, right wrist, left elbow not detected
        lines[k] = " ".join(cells)
    holed = tmp_path / "Task1" / "Human9" / files[0].name
    holed.parent.mkdir(parents=True)
    holed.write_text("\n".join(lines) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GapWarning)
        arms = load_arm_trials([holed, *files[1:]], "openpose")
    assert arms and all(np.isfinite(a.trials.positions).all() for a in arms)
    assert any(str(holed) in a.sources for a in arms)


def test_special_paths_are_one_line(tmp_path):
    fifo = tmp_path / "pipe.txt"
    os.mkfifo(fifo)
    loop = tmp_path / "loop.txt"
    loop.symlink_to(tmp_path / "loop2.txt")
    (tmp_path / "loop2.txt").symlink_to(loop)
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "nowhere.txt")
    cases = {
        fifo: "not a regular file",
        Path("/dev/null"): "not a regular file",
        loop: "symbolic link loop",
        dangling: "no such file",
        tmp_path: "is a directory",
        tmp_path / ("x" * 300): "cannot read",
    }
    for path, message in cases.items():
        with pytest.raises(DataFormatError, match=message) as err:
            read_openpose(path)
        assert "\n" not in str(err.value)
