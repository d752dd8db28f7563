"""Recordings -> per-arm trial sets: OpenPose-like text segmented by speed."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eigenmotion.benchmark.data import load_arm_trials
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.runner import splits_for


def test_openpose_like_text_is_segmented_per_arm(tmp_path: Path) -> None:
    """Both arms reaching back and forth at 30 Hz in the OpenPose camera layout."""
    t = np.arange(0, 40, 1 / 30)
    rows = np.zeros((t.size, 6, 3))
    for j, (side_x, phase) in enumerate(((0.2, 0.0), (-0.2, 1.3))):  # camera x = subject's left
        swing = 0.5 - 0.5 * np.cos(2 * np.pi * (t + phase) / 2.5)  # 2.5 s reach + return
        wrist = np.stack([side_x + 0.1 * swing, 0.3 - 0.1 * swing, 0.8 - 0.25 * swing], axis=1)
        shoulder = np.array([side_x, -0.25, 1.0])
        elbow = 0.5 * (shoulder + wrist) + np.array([0.0, 0.12, 0.0])
        rows[:, j], rows[:, 2 + j], rows[:, 4 + j] = wrist, elbow, shoulder
    folder = tmp_path / "Task1" / "HumanX"
    folder.mkdir(parents=True)
    np.savetxt(folder / "trial1.txt", rows.reshape(t.size, -1))
    arms = load_arm_trials([tmp_path], "openpose")
    assert [a.name for a in arms] == ["HumanX/l", "HumanX/r"]
    for a in arms:
        assert a.grid is None and a.segmentation == "speed"
        assert len(a.trials) >= 20  # 16 reaches and 16 returns, minus the edges
        assert any("shoulder constant" in n for n in a.notes)
        assert any("30 Hz assumed" in n for n in a.notes)
        assert set(splits_for(a, BenchmarkOptions())) == {"leave-one-segment-out", "nearest-8"}
