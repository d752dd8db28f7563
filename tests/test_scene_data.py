"""The result folders' motion files: ``scene.npz`` (demo) and ``paths.npz`` (benchmark)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from eigenmotion.benchmark.data import ArmTrials
from eigenmotion.benchmark.measure import SplitCurves, SplitResult
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.runner import run_tests
from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.mjcf import ArmParams
from eigenmotion.robot.model import point_positions
from eigenmotion.types import TrialSet, normalised_time
from eigenmotion.viewer.content import load_content
from eigenmotion.viz.scene_data import (
    ARM_POINTS,
    PATHS_FILE,
    SCENE_FILE,
    load_benchmark_paths,
    save_benchmark_paths,
    save_demo_scene,
)

F = 41


def _curves(rng: np.random.Generator, methods: tuple[str, ...]) -> SplitCurves:
    def arm() -> dict[str, np.ndarray]:
        return {p: rng.normal(size=(F, 3)) for p in ARM_POINTS}

    return SplitCurves(arm(), {m: arm() for m in methods}, float(rng.uniform(0.5, 2.0)))


def _result(participant: str, label: str, curves: SplitCurves | None) -> SplitResult:
    return SplitResult(
        f"{participant}/r", participant, "loto", label, 0, 5, {}, 1.0, 0.01,
        duration_s=curves.duration if curves else 1.0, curves=curves,
    )  # fmt: skip


def test_benchmark_paths_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    a = _curves(rng, ("EM", "MJ"))
    b = _curves(rng, ("EM",))  # MJ failed on this test
    results = [_result("p01", "7", a), _result("p02", "9", b), _result("p03", "1", None)]
    path = save_benchmark_paths(tmp_path / PATHS_FILE, results, shown=("EM",))
    sets = load_benchmark_paths(path)
    assert list(sets) == ["p01/r", "p02/r"]  # results without curves are not stored
    ps = sets["p01/r"]["loto 7"]
    assert ps.points == ARM_POINTS and ps.reference == "human"
    assert list(ps.paths) == ["human", "EM", "MJ"] and ps.shown == ("human", "EM")
    assert ps.duration == pytest.approx(a.duration)
    for j, p in enumerate(ARM_POINTS):
        np.testing.assert_allclose(ps.paths["human"][j], a.truth[p], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(ps.paths["MJ"][j], a.methods["MJ"][p], rtol=1e-6, atol=1e-6)
    assert np.isnan(sets["p02/r"]["loto 9"].paths["MJ"]).all()
    assert save_benchmark_paths(tmp_path / "none.npz", results[2:]) is None


def test_benchmark_paths_reject_bad_files(tmp_path: Path) -> None:
    bad = tmp_path / "paths.npz"
    bad.write_text("not a zip")
    with pytest.raises(DataFormatError, match=r"paths\.npz"):
        load_benchmark_paths(bad)
    np.savez(bad, arm=np.array(["a"]))
    with pytest.raises(DataFormatError, match="missing array"):
        load_benchmark_paths(bad)
    np.savez(bad, arm=np.array([{"x": 1}], dtype=object))  # a pickle inside: refused
    with pytest.raises(DataFormatError):
        load_benchmark_paths(bad)


def _rigid_arm_trials(n: int = 10) -> ArmTrials:
    """Reaches of an exact 4-DOF arm (joint-space minimum jerk to random postures)."""
    arm = build_arm_model(ArmParams(0.30, 0.26, "r", n_dof=4))
    rng, data = np.random.default_rng(3), arm.create_data()
    q0 = np.array([0.1, 0.2, 0.0, 0.4])
    m = minimum_jerk_profile(normalised_time(F))
    pos = np.zeros((n, F, 3, 3))
    for i in range(n):
        q1 = rng.uniform([-1.6, 0.1, -0.5, 0.6], [-0.4, 0.6, 0.5, 1.6])
        for k, mk in enumerate(m):
            pos[i, k, 1:] = point_positions(
                arm, data, (1 - mk) * q0 + mk * q1, ["r_elbow", "r_wrist"]
            )
    trials = TrialSet(
        pos, ("r_shoulder", "r_elbow", "r_wrist"), rng.uniform(0.8, 1.2, n), pos[:, -1, 2],
        tuple(f"s{i}" for i in range(n)), dataset="rigid-arm (synthetic)", synthetic=True,
    )  # fmt: skip
    return ArmTrials("rig", "r", trials, None, ("made in the test",))


def test_benchmark_runs_keep_the_curves_paths_npz_stores(tmp_path: Path) -> None:
    arm = _rigid_arm_trials()
    results = run_tests([arm], BenchmarkOptions(methods=("EM", "MJ"), protocols=("nearest-8",)))
    sets = load_benchmark_paths(save_benchmark_paths(tmp_path / PATHS_FILE, results))
    assert len(sets["rig/r"]) == len(results) == 10
    for r in results:
        ps = sets["rig/r"][f"nearest-8 {r.label}"]
        human = ps.paths["human"]
        np.testing.assert_allclose(
            human, arm.trials.positions[r.test].transpose(1, 0, 2), atol=1e-6
        )
        # every method starts where the human starts and its error is the benchmark's own
        wrist = ARM_POINTS.index("wrist")
        for m in ("EM", "MJ"):
            np.testing.assert_allclose(ps.paths[m][wrist, 0], human[wrist, 0], atol=1e-5)
            rms = np.sqrt(np.mean(np.sum((ps.paths[m][wrist] - human[wrist]) ** 2, axis=1)))
            assert rms == pytest.approx(r.measures[m]["wrist_position_rms_m"], rel=1e-3, abs=1e-6)


def _fake_demo(robot, n: int = 30) -> tuple[SimpleNamespace, SimpleNamespace]:
    rng = np.random.default_rng(1)
    names = ("l_middle", "r_middle")
    q = robot.q_rest + 0.1 * rng.normal(size=(n, robot.nq))
    log = SimpleNamespace(
        times=np.linspace(0.0, 1.5, n), q=q, point_names=names,
        targets=rng.normal(size=(n, 2, 3)), points=rng.normal(size=(n, 2, 3)),
        ball_position=rng.normal(size=(n, 3)), ball_quat=np.tile([1.0, 0, 0, 0], (n, 1)),
        phase=np.zeros(n, int),
    )  # fmt: skip
    hands = {m: (rng.normal(size=(F, 3)), 1.2) for m in ("HM", "EM", "EM (variant)")}
    elbows = {m: (rng.normal(size=(F, 3)), 1.2) for m in ("HM", "EEA")}
    reaching = SimpleNamespace(
        hands=SimpleNamespace(curves=hands), elbows=SimpleNamespace(curves=elbows)
    )
    return SimpleNamespace(log=log), reaching


def test_demo_scene_round_trip(robot, tmp_path: Path) -> None:
    task, reaching = _fake_demo(robot)
    save_demo_scene(tmp_path / SCENE_FILE, robot, task, reaching, ball_radius=0.12)
    content = load_content(tmp_path, robot)
    assert content.kind == "demo"
    m = content.motion
    np.testing.assert_array_equal(m.q, task.log.q)
    np.testing.assert_array_equal(m.targets, task.log.targets)
    np.testing.assert_array_equal(m.ball_position, task.log.ball_position)
    assert m.ball_radius == 0.12 and m.target_names == task.log.point_names
    (ps,) = content.path_sets["reaching"].values()
    assert list(ps.paths) == ["HM", "EM", "EM (variant)", "EEA"] and ps.reference == "HM"
    assert ps.shown == ("HM", "EM", "EEA")  # variants start hidden
    np.testing.assert_array_equal(ps.paths["EM"][0], reaching.hands.curves["EM"][0])
    assert np.isnan(ps.paths["EM"][1]).all()  # EM has no elbow curve, EEA no hand curve
    assert np.isnan(ps.paths["EEA"][0]).all()
    np.testing.assert_array_equal(ps.paths["HM"][1], reaching.elbows.curves["HM"][0])


def test_result_folders_without_motion_data_are_named(robot, tmp_path: Path) -> None:
    (tmp_path / "metrics.json").write_text("{}")
    with pytest.raises(InputError, match=r"without scene\.npz"):
        load_content(tmp_path, robot)
