"""One split measured: the measures of an oracle and a known method, failing methods."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from eigenmotion.benchmark.data import ArmTrials
from eigenmotion.benchmark.measure import MEASURES, run_split
from eigenmotion.benchmark.methods import (
    Prediction,
    ReachTask,
    make_methods,
)
from eigenmotion.benchmark.protocols import Split
from eigenmotion.benchmark.summary import summarise
from eigenmotion.errors import InputError
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.types import normalised_time
from rigid_arm import F


@dataclass
class Oracle:
    """A method that returns the held-out trial itself (to check the measures)."""

    truth: np.ndarray
    name: str = "oracle"

    def predict(self, task: ReachTask) -> Prediction:
        return Prediction(self.truth[:, 0].copy(), self.truth[:, 2].copy())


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
