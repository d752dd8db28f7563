"""ROAG reader: the real data set (skipped when absent) and malformed files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError
from eigenmotion.io import read_recording
from eigenmotion.io.roag import load_roag_trials, read_roag
from eigenmotion.prepare import measure_arms

HEADER = "h_Elbow_x,h_Elbow_y,h_Elbow_z,h_Sh_x,h_Sh_y,h_Sh_z,h_Wrist_x,h_Wrist_y,h_Wrist_z,interval_label"


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "p99_h_complete_data.csv"
    p.write_text(text)
    return p


def _rows(n: int = 20, label: int = 1) -> str:
    rng = np.random.default_rng(0)
    lines = []
    for i in range(n):
        sh = np.array([200.0, -600.0, 600.0])
        el = sh + np.array([0.0, -50.0, -260.0])
        wr = el + np.array([10.0 * i, 100 + 5 * i, -200 + 10 * i]) + rng.normal(0, 1, 3)
        lines.append(",".join(f"{v:.3f}" for v in (*el, *sh, *wr)) + f",{label}")
    return "\n".join(lines)


def test_all_participants_load(roag_files: list[Path]) -> None:
    assert len(roag_files) == 5
    for f in roag_files:
        trials = load_roag_trials(f)
        assert len(trials) == 49
        assert trials.labels == tuple(str(k) for k in range(1, 50))
        sh, wr = trials.point("r_shoulder"), trials.point("r_wrist")
        # metres and z up: at rest the wrist hangs about half a metre below the shoulder
        drop = np.median(sh[:, 0, 2] - wr[:, 0, 2])
        assert 0.35 < drop < 0.65
        # the targets lie in front of the shoulder (x forward)
        assert np.median(trials.targets[:, 0] - sh[:, 0, 0]) > 0.25
        arms = measure_arms(trials)
        assert 0.2 < arms.upper_arm < 0.35 and 0.2 < arms.forearm < 0.35
        assert np.all((trials.durations > 0.3) & (trials.durations < 3.0))


def test_p01_goals_match_last_wrist_sample(roag_files: list[Path]) -> None:
    rec = read_roag(roag_files[0])
    wrist = rec.point("r_wrist")
    for label, goal in rec.targets.items():
        last = wrist[np.nonzero(rec.labels == label)[0][-1]]
        assert np.linalg.norm(goal - last) < 0.01


def test_axes_are_right_handed_rotation() -> None:
    from eigenmotion.io.roag import LAB_TO_OURS

    assert np.allclose(LAB_TO_OURS @ LAB_TO_OURS.T, np.eye(3))
    assert np.isclose(np.linalg.det(LAB_TO_OURS), 1.0)


def test_synthetic_file_units_and_targets(tmp_path: Path) -> None:
    p = _write(tmp_path, HEADER + "\n" + _rows(20, 1) + "\n" + _rows(15, 2))
    rec = read_recording(p, "roag")
    assert rec.point_names == ("r_shoulder", "r_elbow", "r_wrist")
    assert np.allclose(
        rec.point("r_shoulder")[0], [-0.6, -0.2, 0.6]
    )  # (lab y, -lab x, lab z) / 1000
    assert set(rec.targets) == {1, 2}
    assert np.allclose(rec.targets[2], rec.point("r_wrist")[-1])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty file"),
        (HEADER + "\n", "header only"),
        ("a,b,c\n1,2,3\n", "missing column"),
        (HEADER + "\n" + "1," * 9 + "x", "'x' is not a number"),
        (HEADER + "\n" + "1," * 9 + "nan", "interval_label nan is not a target number"),
        (HEADER + "\n" + "1," * 9 + "inf", "'inf' is not finite"),
        (HEADER + "\n" + "1," * 8 + "1", "fields"),
        (HEADER + "\n" + "1," * 9 + "1.5", "is not a target number 1..49"),
        (HEADER + "\n" + "1," * 9 + "1e300", "1e.300 is not a target number"),
        (HEADER + "\n" + "1," * 9 + "0", "0 is not a target number"),
        (HEADER + "\n" + "1e38," * 9 + "1", "beyond 100 m"),
        (HEADER + "\n" + "nan," * 9 + "1", "no finite samples"),
    ],
)
def test_malformed_files(tmp_path: Path, text: str, message: str) -> None:
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(DataFormatError, match=message) as err:
        read_roag(p)
    assert "bad.csv" in str(err.value)


def test_truncated_file(tmp_path: Path) -> None:
    text = HEADER + "\n" + _rows(20)
    p = _write(tmp_path, text[: len(text) - 25])
    with pytest.raises(DataFormatError, match="fields"):
        read_roag(p)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(DataFormatError, match="no such file"):
        read_roag(tmp_path / "nope.csv")
