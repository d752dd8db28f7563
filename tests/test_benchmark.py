"""The human-likeness benchmark: methods, measures, aggregation, files, the command-line verb.

Unit tests run on reaches of an exact rigid arm (made here with the arm model's forward
kinematics); the end-to-end test runs on one real ROAG participant (skipped without the data).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.evaluate.benchmark import (
    MEASURES,
    BenchmarkOptions,
    SplitResult,
    compare,
    run_split,
    run_tests,
    splits_for,
    summarise,
)
from eigenmotion.evaluate.benchmark_cli import add_benchmark_verb
from eigenmotion.evaluate.benchmark_data import ArmTrials, arm_lengths, load_arm_trials
from eigenmotion.evaluate.methods import (
    BASELINES,
    METHODS,
    Prediction,
    ReachTask,
    VSDHMethod,
    arm_inverse_kinematics,
    make_methods,
)
from eigenmotion.evaluate.protocols import Split
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.model import point_positions
from eigenmotion.types import TrialSet, normalised_time

LENGTHS = (0.30, 0.26)
POINTS = ("r_shoulder", "r_elbow", "r_wrist")
F = 51


@pytest.fixture(scope="module")
def arm():
    return build_arm_model(*LENGTHS, "r", n_dof=4)


def _rigid_reaches(arm, n: int = 10, seed: int = 0) -> TrialSet:
    """Reaches of an exact 4-DOF arm: joint-space minimum jerk from a common rest posture to
    random postures (so the wrist paths are curved), shoulder fixed at the origin."""
    rng = np.random.default_rng(seed)
    data = arm.create_data()
    q0 = np.array([0.1, 0.2, 0.0, 0.4])
    m = minimum_jerk_profile(normalised_time(F))
    pos = np.empty((n, F, 3, 3))
    for i in range(n):
        q1 = np.array(
            [
                rng.uniform(-1.6, -0.4),
                rng.uniform(0.1, 0.6),
                rng.uniform(-0.5, 0.5),
                rng.uniform(0.6, 1.6),
            ]
        )
        for k, mk in enumerate(m):
            q = (1 - mk) * q0 + mk * q1
            pos[i, k, 0] = 0.0
            pos[i, k, 1:] = point_positions(arm, data, q, ["r_elbow", "r_wrist"])
    durations = rng.uniform(0.8, 1.2, n)
    return TrialSet(
        pos,
        POINTS,
        durations,
        pos[:, -1, 2],
        tuple(f"s{i}" for i in range(n)),
        dataset="rigid-arm (synthetic)",
        synthetic=True,
    )


@pytest.fixture(scope="module")
def rigid(arm) -> ArmTrials:
    return ArmTrials("rig", "r", _rigid_reaches(arm), None, ("made in the test",))


@dataclass
class Oracle:
    """A method that returns the held-out trial itself (to check the measures)."""

    truth: np.ndarray
    name: str = "oracle"

    def predict(self, task: ReachTask) -> Prediction:
        return Prediction(self.truth[:, 0].copy(), self.truth[:, 2].copy())


def test_arm_inverse_kinematics_round_trip(arm) -> None:
    rng = np.random.default_rng(3)
    data = arm.create_data()
    for _ in range(5):
        q = np.array(
            [
                rng.uniform(-1.5, 0.5),
                rng.uniform(0.0, 1.0),
                rng.uniform(-0.8, 0.8),
                rng.uniform(0.3, 2.0),
            ]
        )
        pts = point_positions(arm, data, q, ["r_elbow", "r_wrist"])
        q_fit, residual = arm_inverse_kinematics(arm, {"r_elbow": pts[0], "r_wrist": pts[1]})
        assert residual < 1e-8
        np.testing.assert_allclose(
            point_positions(arm, data, q_fit, ["r_elbow", "r_wrist"]), pts, atol=1e-8
        )


def test_measures_of_a_perfect_and_of_a_known_method(rigid: ArmTrials) -> None:
    split = Split("leave-one-segment-out", np.arange(1, 10), 0)
    truth = rigid.trials.positions[0]
    result, curves = run_split(
        rigid, split, [Oracle(truth), *make_methods(["MJ"])], keep_curves=True
    )
    perfect = result.measures["oracle"]
    assert perfect["wrist_position_rms_m"] == 0.0
    assert perfect["wrist_velocity_rms_mps"] == 0.0
    assert perfect["shoulder_position_rms_m"] == 0.0
    # with the true wrist and shoulder the elbow error is the elbow model's own error
    assert perfect["elbow_position_rms_m"] == pytest.approx(result.eea_elbow_position_rms_m)
    # minimum jerk: recompute its wrist errors here, independently of the benchmark code
    m = minimum_jerk_profile(normalised_time(F))[:, None]
    mj = truth[0, 2] + (truth[-1, 2] - truth[0, 2]) * m
    err = mj - truth[:, 2]
    expected = np.sqrt(np.mean(np.sum(err**2, axis=1)))
    assert result.measures["MJ"]["wrist_position_rms_m"] == pytest.approx(expected, rel=1e-12)
    dur = rigid.trials.durations[0]
    dv = np.gradient(err, 1.0 / (F - 1), axis=0, edge_order=2) / dur
    assert result.measures["MJ"]["wrist_velocity_rms_mps"] == pytest.approx(
        np.sqrt(np.mean(np.sum(dv**2, axis=1))), rel=1e-9
    )
    assert result.measures["MJ"]["wrist_end_error_m"] == pytest.approx(0.0, abs=1e-12)
    assert set(result.measures["MJ"]) == set(MEASURES)
    assert curves is not None and curves.methods["MJ"]["wrist"].shape == (F, 3)
    assert np.isfinite(result.eea_angle_error_deg) and result.eea_angle_error_deg >= 0.0


@dataclass
class Banded:
    """The held-out wrist shifted by 2 standard deviations along x, with a unit band."""

    truth: np.ndarray
    name: str = "banded"

    def predict(self, task: ReachTask) -> Prediction:
        std = np.full((len(self.truth), 2, 3), 0.01)
        wrist = self.truth[:, 2] + np.array([0.02, 0.0, 0.0])
        return Prediction(self.truth[:, 0].copy(), wrist, std=std, radii=(1.9, 2.1))


def test_band_coverage_measures(rigid: ArmTrials) -> None:
    split = Split("leave-one-segment-out", np.arange(1, 10), 0)
    truth = rigid.trials.positions[0]
    result, _ = run_split(rigid, split, [Banded(truth), *make_methods(["EM", "MJ"])])
    banded = result.measures["banded"]
    assert banded["wrist_band50_coverage"] == 0.0  # 2 sd outside the radius-1.9 band
    assert banded["wrist_band95_coverage"] == 1.0  # inside the radius-2.1 band
    assert np.isnan(result.measures["MJ"]["wrist_band95_coverage"])  # no band
    em = result.measures["EM"]
    assert 0.0 <= em["wrist_band50_coverage"] <= em["wrist_band95_coverage"] <= 1.0
    assert np.isfinite(result.eea_paper_angle_error_deg) and result.eea_form


@dataclass
class Failing:
    """A method that cannot do any test."""

    name: str = "failing"

    def predict(self, task: ReachTask) -> Prediction:
        raise InputError("cannot do this one")


def test_a_failing_method_is_counted_not_fatal(rigid: ArmTrials) -> None:
    split = Split("leave-one-segment-out", np.arange(1, 10), 0)
    result, _ = run_split(rigid, split, [Failing(), *make_methods(["EM", "MJ"])])
    assert all(np.isnan(v) for v in result.measures["failing"].values())
    assert result.errors == ("failing: cannot do this one",)
    block = summarise([result], ["EM", "MJ", "failing"])["protocols"]["leave-one-segment-out"]
    assert block["failures"] == {"EM": 0, "MJ": 0, "failing": 1}
    assert block["methods"]["failing"]["wrist_position_rms_m"]["n"] == 0
    assert block["failure_examples"] == ["rig/r s0: failing: cannot do this one"]


def test_vsdh_on_an_exact_arm_covers_95_percent(rigid: ArmTrials) -> None:
    trials = rigid.trials
    task = ReachTask(
        trials.subset(range(1, 10)),
        trials.positions[0, 0],
        trials.positions[0, -1],
        float(trials.durations[0]),
        "r",
        arm_lengths(rigid),
        ("rig", 0),
    )
    method = VSDHMethod()
    pred = method.predict(task)
    assert pred.elbow is not None
    np.testing.assert_allclose(pred.wrist[0], task.start[2], atol=1e-9)
    np.testing.assert_allclose(pred.elbow[0], task.start[1], atol=1e-9)
    assert pred.info["start_pose_residual_m"] < 1e-6
    assert pred.info["goal_pose_residual_m"] < 1e-6
    # the stiffness sweep: 95 % of the start-goal distance at the test duration
    dist = np.linalg.norm(task.goal[2] - task.start[2])
    assert np.linalg.norm(pred.wrist[-1] - task.goal[2]) == pytest.approx(0.05 * dist, abs=2e-3)
    # the rigid arm keeps its segment lengths
    np.testing.assert_allclose(
        np.linalg.norm(pred.elbow - pred.shoulder, axis=1), LENGTHS[0], atol=1e-6
    )
    assert method.predict(task) is pred  # cached per held-out trial


def test_every_method_runs_and_meets_the_start(rigid: ArmTrials) -> None:
    split = Split("leave-one-segment-out", np.arange(1, 10), 0)
    result, curves = run_split(rigid, split, make_methods(), keep_curves=True)
    assert set(result.measures) == set(METHODS)
    assert curves is not None
    start = rigid.trials.positions[0, 0, 2]
    for name, c in curves.methods.items():
        np.testing.assert_allclose(c["wrist"][0], start, atol=1e-6, err_msg=name)
        banded = name == "EM"  # the only method with a calibrated band here
        for key, v in result.measures[name].items():
            assert np.isfinite(v) or (key.startswith("wrist_band") and not banded), (name, key)


def _result(protocol: str, em: float, mj: float, participant: str = "p") -> SplitResult:
    measures = {
        "EM": dict.fromkeys(MEASURES, em),
        "MJ": dict.fromkeys(MEASURES, mj),
    }
    return SplitResult(participant, participant, protocol, "1", 0, 5, measures, 1.0, 0.01)


def test_compare_and_summarise() -> None:
    results = [_result("a", 0.01 * i, 0.01 * i + 0.005) for i in range(1, 11)]
    results += [_result("b", 0.02, 0.01, "q") for _ in range(3)]
    comp = compare([r for r in results if r.protocol == "a"], "EM", ["MJ"])
    c = comp["wrist_position_rms_m"]["MJ"]
    assert c["win_rate"] == 1.0 and c["wins_median"] and comp["beats_every_baseline"]
    assert c["median_difference"] == pytest.approx(-0.005)
    assert c["wilcoxon_p"] < 0.01
    doc = summarise(results, ["EM", "MJ"])
    a = doc["protocols"]["a"]
    assert a["n_tests"] == 10
    assert a["methods"]["EM"]["wrist_position_rms_m"]["median"] == pytest.approx(0.055)
    assert a["methods"]["MJ"]["elbow_position_rms_m"]["mean"] == pytest.approx(0.06)
    assert a["eea_angle_error_deg"] == {"median": 1.0, "mean": 1.0, "n": 10}
    assert not doc["protocols"]["b"]["em_vs_baselines"]["beats_every_baseline"]
    assert set(doc["participants"]) == {"p", "q"}
    assert set(doc["participants"]["q"]["protocols"]) == {"b"}


def test_run_tests_in_two_processes_matches_one(rigid: ArmTrials) -> None:
    options = BenchmarkOptions(methods=("EM", "MJ"), protocols=("nearest-8",))
    one = run_tests([rigid], options)  # 10 tests = 2 work units
    two = run_tests([rigid], BenchmarkOptions(**{**options.__dict__, "jobs": 2}))
    assert [(r.protocol, r.test) for r in one] == [("nearest-8", i) for i in range(10)]
    for a, b in zip(one, two, strict=True):
        assert (a.protocol, a.test) == (b.protocol, b.test)
        assert a.measures == b.measures


def test_options_and_data_errors(rigid: ArmTrials, tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown method"):
        BenchmarkOptions(methods=("EM", "nope"))
    with pytest.raises(InputError, match="--jobs"):
        BenchmarkOptions(jobs=0)
    with pytest.raises(InputError, match="--targets"):
        splits_for(rigid, BenchmarkOptions(targets=("zzz",)))
    with pytest.raises(InputError, match="nothing to run"):
        run_tests([rigid], BenchmarkOptions(protocols=("paper-3x3",)))
    with pytest.raises(InputError, match="no such file or folder"):
        load_arm_trials([tmp_path / "missing"], "roag")
    with pytest.raises(InputError, match="no roag files"):
        load_arm_trials([tmp_path], "roag")


def test_missing_movement_primitives_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "movement_primitives" else real(name, *a),
    )
    with pytest.raises(InputError, match="DMP, ProMP need the package movement-primitives"):
        make_methods(["EM", "DMP", "ProMP"])
    assert [m.name for m in make_methods(["EM", "MJ"])] == ["EM", "MJ"]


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


def test_csv_recording_through_the_verb(arm, tmp_path: Path) -> None:
    """The generic path: an unlabelled CSV of a rigid arm reaching out and back, cut by speed."""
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
    out = tmp_path / "out"
    args = _parser().parse_args(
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
            "--methods",
            "EM,MJ,ProMP",
            "--out",
            str(out),
            "--no-figures",
            "--quiet",
        ]
    )
    assert args.func(args) == 0
    doc = json.loads((out / "benchmark.json").read_text())
    assert doc["format"] == "csv" and list(doc["arms"]) == ["subject/r"]
    assert doc["arms"]["subject/r"]["n_trials"] == 16  # 8 reaches and 8 returns
    assert set(doc["protocols"]) == {"leave-one-segment-out", "nearest-8"}
    assert doc["protocols"]["leave-one-segment-out"]["n_tests"] == 16
    assert "figures" not in doc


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
        with pytest.raises(InputError, match=message):
            args.func(args)
    assert not (tmp_path / "c").exists()  # nothing half written
