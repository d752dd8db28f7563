"""Train / test splits of the human-likeness benchmark (grid and gridless protocols)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.benchmark.protocols import (
    PROTOCOL_DESCRIPTIONS,
    front_targets,
    grid_protocols,
    leave_one_target_out,
    nearest_goals,
    paper_3x3,
    restrict_tests,
    roag_grid,
    segment_protocols,
)
from eigenmotion.errors import InputError
from eigenmotion.types import TrialSet


def _trials(labels: list[str], goals: np.ndarray | None = None, f: int = 11) -> TrialSet:
    n = len(labels)
    rng = np.random.default_rng(0)
    pos = rng.normal(size=(n, f, 3, 3))
    if goals is not None:
        pos[:, -1, -1] = goals
    return TrialSet(pos, ("r_shoulder", "r_elbow", "r_wrist"), np.ones(n), goals, tuple(labels))


def test_roag_grid_layout() -> None:
    assert roag_grid("1") == (0, 0)
    assert roag_grid("7") == (0, 6)
    assert roag_grid("8") == (1, 0)
    assert roag_grid("49") == (6, 6)


def test_grid_protocols_on_the_full_grid() -> None:
    trials = _trials([str(k) for k in range(1, 50)])
    splits = grid_protocols(trials)
    assert set(splits) == {"leave-one-target-out", "leave-one-target-out-front", "paper-3x3"}
    assert set(splits) <= set(PROTOCOL_DESCRIPTIONS)
    loto = splits["leave-one-target-out"]
    assert len(loto) == 49
    for s in loto:
        assert s.test not in s.train and len(s.train) == 48
    front = splits["leave-one-target-out-front"]
    assert len(front) == 12  # rows 1-3 x columns 2-5
    for s in front:
        r, c = roag_grid(trials.labels[s.test])
        assert 1 <= r <= 3 and 2 <= c <= 5
    blocks = splits["paper-3x3"]
    assert len(blocks) == 25  # centres on rows 1-5, columns 1-5
    for s in blocks:
        r, c = roag_grid(trials.labels[s.test])
        border = {roag_grid(trials.labels[i]) for i in s.train}
        assert border == {(r + a, c + b) for a in (-1, 0, 1) for b in (-1, 0, 1)} - {(r, c)}


def test_paper_3x3_skips_blocks_with_a_missing_target() -> None:
    labels = [str(k) for k in range(1, 50) if k != 9]  # (1, 1) missing
    trials = _trials(labels)
    centres = {trials.labels[s.test] for s in paper_3x3(trials)}
    # every block touching (1, 1): centres (1,1), (1,2), (2,1), (2,2) -> labels 9, 10, 16, 17
    assert not centres & {"9", "10", "16", "17"}
    assert len(centres) == 25 - 4


def test_repeated_targets_never_train_on_their_own_label() -> None:
    trials = _trials(["a", "b", "a", "c", "b", "d"])
    for s in leave_one_target_out(trials):
        assert all(trials.labels[i] != trials.labels[s.test] for i in s.train)
        assert len(s.train) == sum(lab != trials.labels[s.test] for lab in trials.labels)
    for s in nearest_goals(_trials(["a", "b", "a", "c", "b", "d"], np.eye(6)[:, :3]), k=2):
        assert all(
            ["a", "b", "a", "c", "b", "d"][i] != ["a", "b", "a", "c", "b", "d"][s.test]
            for i in s.train
        )


def test_front_targets_of_a_partial_set() -> None:
    trials = _trials(["10", "11", "1", "26", "27", "28"])
    assert [trials.labels[i] for i in front_targets(trials)] == ["10", "11", "26", "27"]


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(4, 25),
    k=st.integers(1, 3),
)
def test_nearest_goals_are_the_k_nearest(seed: int, n: int, k: int) -> None:
    rng = np.random.default_rng(seed)
    goals = rng.normal(size=(n, 3))
    trials = _trials([f"s{i}" for i in range(n)], goals)
    splits = list(nearest_goals(trials, k))
    assert len(splits) == n
    for s in splits:
        assert len(s.train) == k and s.test not in s.train
        assert list(s.train) == sorted(s.train)
        d = np.linalg.norm(goals - goals[s.test], axis=1)
        others = [i for i in range(n) if i != s.test and i not in s.train]
        # independent reference: a brute-force ranking by distance
        ranked = sorted((i for i in range(n) if i != s.test), key=lambda i: (d[i], i))
        assert set(s.train) == set(ranked[:k])
        if others:
            assert d[s.train].max() <= d[others].min()


def test_nearest_goals_fall_back_to_the_last_point_without_targets() -> None:
    goals = np.array([[0.0, 0, 0], [1, 0, 0], [5, 0, 0], [1.2, 0, 0]])
    trials = _trials(["0", "1", "2", "3"], goals)
    trials = TrialSet(trials.positions, trials.point_names, trials.durations, None, trials.labels)
    s = next(iter(nearest_goals(trials, 1, tests=[1])))
    assert list(s.train) == [3]


def test_segment_protocols_and_their_limits() -> None:
    goals = np.random.default_rng(1).normal(size=(12, 3))
    out = segment_protocols(_trials([f"s{i}" for i in range(12)], goals))
    assert set(out) == {"leave-one-segment-out", "nearest-8"}
    assert all(len(s.train) == 8 for s in out["nearest-8"])
    assert all(len(s.train) == 11 for s in out["leave-one-segment-out"])
    few = segment_protocols(_trials([f"s{i}" for i in range(6)], goals[:6]))
    assert set(few) == {"leave-one-segment-out"}
    with pytest.raises(InputError, match="only 5 other trials"):
        list(nearest_goals(_trials([f"s{i}" for i in range(6)], goals[:6]), 8))
    with pytest.raises(InputError, match="k >= 1"):
        list(nearest_goals(_trials(["a", "b"]), 0))


def test_restrict_tests_keeps_training_sets() -> None:
    trials = _trials([str(k) for k in range(1, 50)])
    full = grid_protocols(trials)
    some = restrict_tests(full, trials, ["25", "1", "18"])
    assert [trials.labels[s.test] for s in some["leave-one-target-out"]] == ["1", "18", "25"]
    assert [trials.labels[s.test] for s in some["leave-one-target-out-front"]] == ["18", "25"]
    assert [trials.labels[s.test] for s in some["paper-3x3"]] == ["18", "25"]
    for s in some["paper-3x3"]:
        ref = next(r for r in full["paper-3x3"] if r.test == s.test)
        np.testing.assert_array_equal(s.train, ref.train)
    with pytest.raises(InputError, match="unknown target label"):
        restrict_tests(full, trials, ["50"])
