"""OpenPose assembly reader: the real data set (skipped when absent) and malformed files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError
from eigenmotion.io.openpose import CAMERA_TO_OURS, read_openpose
from eigenmotion.prepare import SpeedSegmentation, speed_segments


def test_real_files_in_our_frame(openpose_files: list[Path]) -> None:
    assert len(openpose_files) == 10
    for f in openpose_files:
        rec = read_openpose(f)
        ls, rs = rec.point("l_shoulder"), rec.point("r_shoulder")
        # the left shoulder is on +y, both wrists hang below and in front of the shoulders
        assert np.all(ls[:, 1] - rs[:, 1] > 0.25)
        for side in "lr":
            sh, el, wr = (rec.point(f"{side}_{p}") for p in ("shoulder", "elbow", "wrist"))
            assert np.median(wr[:, 2] - sh[:, 2]) < -0.1
            assert np.median(wr[:, 0] - sh[:, 0]) > 0.05
            assert 0.2 < np.median(np.linalg.norm(el - sh, axis=1)) < 0.35
        assert len(speed_segments(rec, SpeedSegmentation(point="l_wrist", threshold=0.15))) >= 3


def test_camera_rotation_is_proper() -> None:
    assert np.allclose(CAMERA_TO_OURS @ CAMERA_TO_OURS.T, np.eye(3))
    assert np.isclose(np.linalg.det(CAMERA_TO_OURS), 1.0)


def test_axes_of_a_known_frame(tmp_path: Path) -> None:
    # camera: x = subject's left, y down, z away from the camera (the subject faces the camera)
    row = np.zeros((6, 3))
    row[4] = [0.2, -0.3, 1.0]  # left shoulder: left, up, far
    row[0] = [0.25, 0.0, 0.7]  # left wrist: lower and nearer the camera = in front
    p = tmp_path / "t.txt"
    np.savetxt(p, np.tile(row.reshape(1, -1), (3, 1)))
    rec = read_openpose(p)
    sh, wr = rec.point("l_shoulder")[0], rec.point("l_wrist")[0]
    assert sh[1] > 0 and wr[0] > sh[0] and wr[2] < sh[2]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty file"),
        ("\n\n", "no data rows"),
        ("1 2 3\n", "expected 18 numbers, got 3"),
        (" ".join(["1"] * 17 + ["x"]) + "\n", "value 18 'x' is not a number"),
        (" ".join(["1"] * 17 + ["inf"]) + "\n", "value 18 'inf' is not finite"),
        (
            " ".join(["1"] * 17 + ["nan"]) + "\n",
            r"no finite samples for point\(s\) \['r_shoulder'\]",
        ),
        (" ".join(["1"] * 17 + ["1e35"]) + "\n", "beyond 100 m"),
    ],
)
def test_malformed(tmp_path: Path, text: str, message: str) -> None:
    p = tmp_path / "trial.txt"
    p.write_text(text)
    with pytest.raises(DataFormatError, match=message) as err:
        read_openpose(p)
    assert "trial.txt" in str(err.value)
