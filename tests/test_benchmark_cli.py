"""The ``eigenmotion benchmark`` verb: a generic CSV recording, ``--quick``, and one real ROAG
participant end to end (skipped without the data)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from eigenmotion.benchmark.cli import add_benchmark_verb
from eigenmotion.benchmark.methods import (
    BASELINES,
    METHODS,
)
from eigenmotion.cli_args import error_message
from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.robot.model import point_positions
from eigenmotion.types import normalised_time

#: Every test here runs the whole benchmark job.
pytestmark = pytest.mark.slow


def _write_csv_reaches(arm, tmp_path: Path) -> Path:
    """An unlabelled CSV of a rigid arm reaching out and back 8 times at 100 Hz: its folder."""
    rng = np.random.default_rng(7)
    data = arm.create_data()
    rest = np.array([0.1, 0.2, 0.0, 0.4])
    m = minimum_jerk_profile(normalised_time(120))  # 1.2 s reaches at 100 Hz
    frames = []
    for _ in range(8):
        goal = np.array(
            [
                rng.uniform(-1.4, -0.6),
                rng.uniform(0.1, 0.5),
                rng.uniform(-0.4, 0.4),
                rng.uniform(0.8, 1.4),
            ]
        )
        for path in (m, m[::-1]):  # out, back
            frames += [(1 - mk) * rest + mk * goal for mk in path]
            frames += [rest if path is not m else goal] * 40  # 0.4 s pause
    pts = np.array([point_positions(arm, data, q, ["r_elbow", "r_wrist"]) for q in frames])
    header = "sx,sy,sz,ex,ey,ez,wx,wy,wz"
    table = np.concatenate([np.zeros((len(pts), 3)), pts.reshape(len(pts), 6)], axis=1)
    folder = tmp_path / "subject"
    folder.mkdir()
    np.savetxt(folder / "reaches.csv", table, delimiter=",", header=header, comments="")
    return folder


def _csv_verb(folder: Path, out: Path, *extra: str) -> argparse.Namespace:
    return _parser().parse_args(
        [
            "benchmark",
            "--format",
            "csv",
            "--data",
            str(folder),
            "--frame-rate",
            "100",
            "--columns",
            "r_shoulder=sx,sy,sz;r_elbow=ex,ey,ez;r_wrist=wx,wy,wz",
            "--out",
            str(out),
            "--no-figures",
            "--quiet",
            *extra,
        ]
    )


def test_csv_recording_through_the_verb(arm, tmp_path: Path) -> None:
    """The generic path: an unlabelled CSV of a rigid arm reaching out and back, cut by speed."""
    folder = _write_csv_reaches(arm, tmp_path)
    out = tmp_path / "out"
    args = _csv_verb(folder, out, "--methods", "EM,MJ,ProMP")
    assert args.func(args) == 0
    doc = json.loads((out / "benchmark.json").read_text())
    assert doc["format"] == "csv" and list(doc["arms"]) == ["subject/r"]
    assert doc["arms"]["subject/r"]["n_trials"] == 16  # 8 reaches and 8 returns
    assert set(doc["protocols"]) == {"leave-one-segment-out", "nearest-8"}
    assert doc["protocols"]["leave-one-segment-out"]["n_tests"] == 16
    assert "figures" not in doc


def test_quick_without_a_grid_reads_each_file_once(
    arm, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``--quick`` on data without a grid tests every 5th segment, from one load of the data."""
    import eigenmotion.benchmark.data as data_module

    folder = _write_csv_reaches(arm, tmp_path)
    reads: list[str] = []
    real_read = data_module.read_recording
    monkeypatch.setattr(
        data_module,
        "read_recording",
        lambda path, *a, **k: reads.append(str(path)) or real_read(path, *a, **k),
    )
    out = tmp_path / "out"
    args = _csv_verb(folder, out, "--methods", "MJ", "--quick")
    assert args.func(args) == 0
    assert reads == [str(folder / "reaches.csv")]
    doc = json.loads((out / "benchmark.json").read_text())
    assert doc["protocols"]["leave-one-segment-out"]["n_tests"] == 4  # segments 0, 5, 10, 15 of 16
    assert doc["options"]["targets"] == [f"reaches.csv#{k}" for k in (0, 5, 10, 15)]


# --- end to end on real data -------------------------------------------------------------------

TARGETS = ("18", "25", "32", "26")  # all 3x3 centres; 18, 25, 26 in front of the chest (row <= 3)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="eigenmotion")
    sub = parser.add_subparsers(dest="verb")
    add_benchmark_verb(sub)
    return parser


@pytest.fixture(scope="module")
def real_run(roag_files: list[Path], tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("bench") / "result"
    args = _parser().parse_args(
        [
            "benchmark",
            "--format",
            "roag",
            "--data",
            str(roag_files[0]),
            "--targets",
            ",".join(TARGETS),
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert args.func(args) == 0
    return out, json.loads((out / "benchmark.json").read_text())


def test_real_benchmark_follows_the_contract(real_run) -> None:
    out, doc = real_run
    assert doc["real_human_data"] is True
    assert doc["format"] == "roag" and doc["datasets"] == ["roag:p01/r"]
    expected = {"leave-one-target-out": 4, "leave-one-target-out-front": 3, "paper-3x3": 4}
    assert {p: b["n_tests"] for p, b in doc["protocols"].items()} == expected
    for block in doc["protocols"].values():
        for method in ("EM", "MJ", "VSDH", "DMP", "ProMP"):
            m = block["methods"][method]
            for key in ("wrist_position_rms_m", "wrist_velocity_rms_mps", "elbow_position_rms_m"):
                assert set(m[key]) >= {"median", "mean"}
                assert 0.0 <= m[key]["median"] < 1.0
        assert set(block["eea_angle_error_deg"]) >= {"median", "mean"}
        assert 0.0 < block["eea_angle_error_deg"]["median"] < 45.0
        assert set(block["em_vs_baselines"]["wrist_position_rms_m"]) == set(BASELINES)
    assert set(doc["participants"]) == {"p01/r"}
    rows = doc["by_grid"]["leave-one-target-out"]["rows"]["EM"]  # targets on rows 2, 3, 3, 4
    assert [v is not None for v in rows] == [False, False, True, True, True]
    cols = doc["by_grid"]["leave-one-target-out"]["cols"]["MJ"]  # columns 3, 3, 3, 4
    assert [v is not None for v in cols] == [False, False, False, True, True]
    text = (out / "benchmark.md").read_text()
    assert "real human motion" in text
    rows = (out / "tests.csv").read_text().splitlines()
    assert rows[0].startswith("arm,protocol,label,n_train,method,wrist_position_rms_m")
    assert len(rows) == 1 + sum(expected.values()) * len(METHODS)
    for protocol, figs in doc["figures"].items():
        assert protocol in text
        for entry in (figs["summary"], figs["median"]["curves"], figs["worst"]["paths"]):
            assert (out / entry).is_file() and f"]({entry})" in text


def test_real_em_beats_minimum_jerk(real_run) -> None:
    _, doc = real_run
    for protocol, block in doc["protocols"].items():
        em = block["methods"]["EM"]["wrist_position_rms_m"]["median"]
        mj = block["methods"]["MJ"]["wrist_position_rms_m"]["median"]
        assert em < mj, protocol


def test_cli_errors(roag_files: list[Path], real_run, tmp_path: Path) -> None:
    out, _ = real_run
    base = ["benchmark", "--format", "roag", "--data", str(roag_files[0]), "--quiet"]
    cases = [
        (["--out", str(out)], "already exists"),
        (["--out", str(tmp_path / "a"), "--methods", "EM,XX"], "unknown method"),
        (["--out", str(tmp_path / "b"), "--quick", "--targets", "1"], "--quick and --targets"),
        (["--out", str(tmp_path / "c"), "--targets", "99"], "--targets"),
        (["--out", str(tmp_path / "d"), "--participants", "p09"], "p09 not in the data"),
        (["--out", str(tmp_path / "e"), "--protocols", "paper-4x4"], "unknown paper-4x4"),
    ]
    for extra, message in cases:
        args = _parser().parse_args(base + extra)
        with pytest.raises(InputError) as caught:
            args.func(args)
        assert message in error_message(caught.value)
    assert not (tmp_path / "c").exists()  # nothing half written
