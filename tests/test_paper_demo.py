"""`eigenmotion demo` end to end (without the video), checked against the issue's criteria."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np
import pytest

import eigenmotion.paper.demo as demo_module
from eigenmotion.errors import InputError
from eigenmotion.evaluate.report import ResultDir
from eigenmotion.paper.demo import DemoOptions, run_demo
from eigenmotion.paper.experiments import ExperimentConfig
from eigenmotion.robot.scene import BallParams
from eigenmotion.sim.task import TaskParams
from eigenmotion.sim.world import TaskWorld

CONTRACT = {
    "reach": {
        "rms_hand_position_m": ("EM", "EM-VDM", "VSDH", "MJ"),
        "rms_hand_velocity_mps": ("EM", "EM-VDM", "VSDH", "MJ"),
        "rms_elbow_position_m": ("EEA", "EEA-VDM", "VSDH"),
        "rms_elbow_velocity_mps": ("EEA", "EEA-VDM", "VSDH"),
    },
    "move": {"rms_elbow_position_m": ("EEA", "EEA-VDM", "VSDH")},
}
TASK_KEYS = (
    "success",
    "ball_dropped",
    "grip_force_mean_N",
    "grip_force_min_N",
    "hand_tracking_rms_m",
    "ball_path_rms_m",
    "sim_time_s",
    "wall_time_s",
)


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("demo") / "result"
    lines: list[str] = []
    metrics = run_demo(out, DemoOptions(video=False), progress=lines.append)
    assert lines, "the demo reports progress"
    return out, metrics


@pytest.mark.slow
def test_contract_keys_present_and_finite(demo: tuple[Path, dict]) -> None:
    out, metrics = demo
    on_disk = json.loads((out / "metrics.json").read_text())
    assert on_disk["dataset"] == metrics["dataset"] and "synthetic" in on_disk["dataset"]
    ev = on_disk["explained_variance"]
    assert ev["npc"] == ExperimentConfig().npc and 0.9 < ev["min"] <= ev["mean"] <= 1.0
    for block, keys in CONTRACT.items():
        for key, methods in keys.items():
            values = on_disk[block][key]
            for m in methods:
                assert math.isfinite(values[m]) and values[m] >= 0, (block, key, m)
    for key in TASK_KEYS:
        assert key in on_disk["task"]
        assert isinstance(on_disk["task"][key], bool) or math.isfinite(on_disk["task"][key])


@pytest.mark.slow
def test_paper_claims_hold(demo: tuple[Path, dict]) -> None:
    reach, move = demo[1]["reach"], demo[1]["move"]
    hands = reach["rms_hand_position_m"]
    assert hands["EM"] < hands["VSDH"] and hands["EM"] < hands["MJ"]
    elbows = move["rms_elbow_position_m"]
    assert elbows["EEA"] < elbows["VSDH"]


@pytest.mark.slow
def test_task_succeeded(demo: tuple[Path, dict]) -> None:
    task = demo[1]["task"]
    assert task["success"], task
    assert not task["ball_dropped"] and 5.0 <= task["grip_force_mean_N"] <= 9.0


@pytest.mark.slow
def test_figures_are_real_and_referenced(demo: tuple[Path, dict]) -> None:
    out = demo[0]
    figures = sorted((out / "figures").glob("*.png"))
    assert len(figures) >= 6
    report = (out / "report.md").read_text()
    for fig in figures:
        image = imageio.imread(fig)
        assert image.ndim == 3 and min(image.shape[:2]) > 200
        grey = image[..., :3].mean(axis=-1)
        assert grey.std() > 5 and (grey < 128).mean() > 0.001, f"{fig.name} looks blank"
        assert f"figures/{fig.name}" in report, f"{fig.name} is not in report.md"
    assert "SYNTHETIC" in report and re.search(r"\| total \| [0-9.]+ \|", report)
    assert not (out / "task.mp4").exists()


@pytest.mark.slow
def test_configured_npc_and_ball_are_used_and_reported(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A non-default npc is the one reported; the targets are built around the task's own ball
    (moved 3 cm forward, heavier), the ball the plant simulates and the progress line names."""
    ball = BallParams(mass=0.35, position=(0.43, 0.0, 0.20))
    params = TaskParams(world=TaskWorld(ball=ball))
    seen = []
    real_run_task = demo_module.run_task

    def run_task(robot, targets, task_params):
        seen.append((targets, task_params))
        return real_run_task(robot, targets, task_params)

    monkeypatch.setattr(demo_module, "run_task", run_task)
    lines: list[str] = []
    options = DemoOptions(video=False, experiments=ExperimentConfig(npc=3))
    metrics = run_demo(tmp_path / "r", options, task_params=params, progress=lines.append)
    assert metrics["explained_variance"]["npc"] == 3
    assert "by 3 principal components" in (tmp_path / "r" / "report.md").read_text()
    assert any("ball 0.30 m, 0.35 kg" in line for line in lines)
    ((targets, used),) = seen
    assert used.world.ball == ball
    for traj, frame in ((targets.reach, -1), (targets.move, 0)):
        names = list(traj.point_names)
        pos = traj.positions[frame]
        centres = [
            0.5 * (pos[names.index(f"{s}_thumb")] + pos[names.index(f"{s}_pinky")]) for s in "lr"
        ]
        np.testing.assert_allclose(np.mean(centres, axis=0), ball.position, atol=1e-6)


def test_existing_output_needs_force(tmp_path: Path) -> None:
    (tmp_path / "old").mkdir()
    with pytest.raises(InputError, match="already exists"):
        ResultDir(tmp_path / "old")
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "eigenmotion.cli",
            "demo",
            "--no-video",
            "--out",
            str(tmp_path / "old"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "--force" in out.stderr


def test_result_folder_is_atomic(tmp_path: Path) -> None:
    final = tmp_path / "result"
    with pytest.raises(RuntimeError), ResultDir(final) as result:
        (result.path / "metrics.json").write_text("{}")
        raise RuntimeError("interrupted")
    assert not final.exists() and list(tmp_path.iterdir()) == []
    with ResultDir(final) as result:
        (result.path / "a.txt").write_text("done")
    assert (final / "a.txt").read_text() == "done"
    assert [p.name for p in tmp_path.iterdir()] == ["result"]


def test_video_renders_a_short_log(tmp_path: Path) -> None:
    from eigenmotion.robot.model import default_robot, rest_pose
    from eigenmotion.robot.scene import BallParams, build_scene
    from eigenmotion.viz.video import RenderingUnavailable, render_task

    robot = default_robot()
    times = np.linspace(0.0, 0.3, 10)
    q = np.tile(rest_pose(robot), (10, 1))
    q[:, 1] -= np.linspace(0, 1.2, 10)  # raise the left arm so the frames differ
    ball = np.tile(BallParams().position, (10, 1))
    quat = np.tile([1.0, 0, 0, 0], (10, 1))
    try:
        path = render_task(
            build_scene(robot),
            robot.joint_names,
            times,
            q,
            ball,
            quat,
            tmp_path / "t.mp4",
            fps=20,
            size=(320, 240),
        )
    except RenderingUnavailable as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(240, 320, 3) for f in reader]
    assert meta["size"] == (320, 240) and len(frames) == 7
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 0.1
