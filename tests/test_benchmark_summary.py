"""Summaries of the per-test measures: paired comparisons and pooled summaries."""

from __future__ import annotations

import pytest

from eigenmotion.benchmark.measure import MEASURES, SplitResult
from eigenmotion.benchmark.report import _participant_losses
from eigenmotion.benchmark.summary import compare, summarise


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


def test_participant_losses_give_the_paired_comparison() -> None:
    # p wins everywhere; q loses on medians but is lower in 3 of its 8 tests
    results = [_result("a", 0.01 * i, 0.01 * i + 0.005) for i in range(1, 11)]
    em_q = (0.03, 0.03, 0.035, 0.05, 0.05, 0.05, 0.05, 0.05)
    results += [_result("a", e, 0.04, "q") for e in em_q]
    lines = _participant_losses(summarise(results, ["EM", "MJ"]))
    assert len(lines) == 1 and lines[0].startswith("- q, a (8 tests): MJ on wrist")
    assert "(4.0 vs 5.0 cm; EM lower in 3 of 8 tests, Wilcoxon p " in lines[0]
    p = float(lines[0].split("Wilcoxon p ")[1].split(")")[0])
    assert 0.0 < p < 1.0
