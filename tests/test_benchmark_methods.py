"""The compared methods on an exact rigid arm: inverse kinematics, VSDH, every method's start, a missing optional package."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.benchmark.data import ArmTrials, arm_lengths
from eigenmotion.benchmark.measure import run_split
from eigenmotion.benchmark.methods import (
    METHODS,
    ReachTask,
    VSDHMethod,
    arm_inverse_kinematics,
    make_methods,
)
from eigenmotion.benchmark.protocols import Split
from eigenmotion.errors import InputError
from eigenmotion.robot.model import point_positions
from rigid_arm import LENGTHS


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
