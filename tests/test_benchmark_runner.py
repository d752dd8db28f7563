"""Running every split: worker processes, option and data errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eigenmotion.benchmark.data import ArmTrials, load_arm_trials
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.runner import run_tests, splits_for
from eigenmotion.errors import InputError


@pytest.mark.slow
def test_run_tests_in_two_processes_matches_one(rigid: ArmTrials) -> None:
    options = BenchmarkOptions(methods=("EM", "MJ"), protocols=("nearest-8",))
    one = run_tests([rigid], options)  # 10 tests = 2 work units
    two = run_tests([rigid], BenchmarkOptions(**{**options.__dict__, "jobs": 2}))
    assert [(r.protocol, r.test) for r in one] == [("nearest-8", i) for i in range(10)]
    for a, b in zip(one, two, strict=True):
        assert (a.protocol, a.test) == (b.protocol, b.test)
        np.testing.assert_equal(a.measures, b.measures)  # NaN where a method has no band


@pytest.mark.slow
def test_run_tests_on_ray_matches_one_process(rigid: ArmTrials) -> None:
    pytest.importorskip("ray", reason="Ray not installed (pip install 'eigenmotion[cluster]')")
    options = BenchmarkOptions(methods=("EM", "MJ"), protocols=("nearest-8",))
    one = run_tests([rigid], options)
    on_ray = run_tests(
        [rigid], BenchmarkOptions(**{**options.__dict__, "executor": "ray", "jobs": 2})
    )
    assert [(r.protocol, r.test) for r in one] == [(r.protocol, r.test) for r in on_ray]
    for a, b in zip(one, on_ray, strict=True):
        np.testing.assert_equal(a.measures, b.measures)  # NaN where a method has no band


def test_options_and_data_errors(rigid: ArmTrials, tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown method"):
        BenchmarkOptions(methods=("EM", "nope"))
    with pytest.raises(InputError, match="`jobs`"):
        BenchmarkOptions(jobs=0)
    with pytest.raises(InputError, match="`executor`"):
        BenchmarkOptions(executor="threads")
    with pytest.raises(InputError, match="`address`"):
        BenchmarkOptions(address="10.0.0.1:6379")
    with pytest.raises(InputError, match="`targets`"):
        splits_for(rigid, BenchmarkOptions(targets=("zzz",)))
    with pytest.raises(InputError, match="nothing to run"):
        run_tests([rigid], BenchmarkOptions(protocols=("paper-3x3",)))
    with pytest.raises(InputError, match="no such file or folder"):
        load_arm_trials([tmp_path / "missing"], "roag")
    with pytest.raises(InputError, match="no roag files"):
        load_arm_trials([tmp_path], "roag")
