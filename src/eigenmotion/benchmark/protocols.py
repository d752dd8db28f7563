"""Train / test splits for the human-likeness benchmark.

Each split is a ``(name, train_indices, test_index)`` triple over the trials of one participant
(one arm). Two families:

* on a target grid (ROAG): grid positions come from the trial labels through a ``grid`` function
  ``label -> (row, col)`` (ROAG: a 7x7 vertical grid, label ``k`` at row ``(k-1)//7``, column
  ``(k-1)%7``): leave-one-target-out over all targets and over the targets in front of the chest,
  and the paper's 3x3 protocol (:func:`grid_protocols`);
* without a grid (continuous recordings segmented by speed, one "target" = one segment's end
  point): leave-one-segment-out and the goal-relevant analogue of the paper's protocol, train on
  the ``k`` segments whose goals are nearest the test goal (:func:`segment_protocols`).

A trial's label names its target: every trial sharing the test trial's label is left out of
training, so repeated reaches to one target never leak into their own test.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.types import TrialSet

GridFunction = Callable[[str], tuple[int, int]]


def roag_grid(label: str) -> tuple[int, int]:
    """Row and column of a ROAG target label (``"1"`` .. ``"49"``)."""
    k = int(label)
    return (k - 1) // 7, (k - 1) % 7


#: ROAG targets in front of the chest: rows 1-3 and columns 2-5 of the 7x7 grid.
FRONT_ROWS = range(1, 4)
FRONT_COLS = range(2, 6)


@dataclass(frozen=True)
class Split:
    """One test: train on ``train`` trial indices, test on trial ``test``."""

    protocol: str
    train: np.ndarray
    test: int


def leave_one_target_out(
    trials: TrialSet, tests: Sequence[int] | None = None, name: str = "leave-one-target-out"
) -> Iterator[Split]:
    """Train on every other target's trials, test on each target in ``tests`` (default: all).

    Every trial with the same label as the test trial is left out of training.
    """
    labels = np.asarray(trials.labels)
    for i in range(len(trials)) if tests is None else tests:
        train = np.flatnonzero(labels != labels[i])
        if train.size == 0:
            raise InputError(f"{trials.dataset}: no training trials left for target {labels[i]}")
        yield Split(name, train, int(i))


def front_targets(trials: TrialSet, grid: GridFunction = roag_grid) -> list[int]:
    """Indices of the trials whose target lies in front of the chest (rows 1-3, columns 2-5)."""
    out = []
    for i, lab in enumerate(trials.labels):
        r, c = grid(lab)
        if r in FRONT_ROWS and c in FRONT_COLS:
            out.append(i)
    return out


def paper_3x3(
    trials: TrialSet, grid: GridFunction = roag_grid, name: str = "paper-3x3"
) -> Iterator[Split]:
    """The paper's protocol on a larger grid: for each 3x3 block, train on its 8 border targets and
    test on its centre. Blocks with a missing target are skipped."""
    where = {grid(lab): i for i, lab in enumerate(trials.labels)}
    rows = sorted({r for r, _ in where})
    cols = sorted({c for _, c in where})
    for r in rows:
        for c in cols:
            block = [(r + dr, c + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)]
            if not all(b in where for b in block):
                continue
            border = [where[b] for b in block if b != (r, c)]
            yield Split(name, np.asarray(border), where[(r, c)])


def protocols(trials: TrialSet, grid: GridFunction = roag_grid) -> dict[str, list[Split]]:
    """Every grid protocol for one participant, by name (same as :func:`grid_protocols`)."""
    return {
        "leave-one-target-out": list(leave_one_target_out(trials)),
        "leave-one-target-out-front": list(
            leave_one_target_out(trials, front_targets(trials, grid), "leave-one-target-out-front")
        ),
        "paper-3x3": list(paper_3x3(trials, grid)),
    }


#: What each protocol means, for reports.
PROTOCOL_DESCRIPTIONS = {
    "leave-one-target-out": "train on every other target, test on each held-out target",
    "leave-one-target-out-front": "leave-one-target-out, tested only on the targets in front "
    "of the chest (rows 1-3, columns 2-5)",
    "paper-3x3": "for each 3x3 block of the grid, train on its 8 border targets and test on its "
    "centre (Shin & Kim's protocol)",
    "leave-one-segment-out": "train on every other segment of the same arm, test on each "
    "held-out segment",
    "nearest-8": "train on the 8 segments whose goals are nearest the held-out segment's goal "
    "(the goal-relevant analogue of paper-3x3)",
}


def grid_protocols(trials: TrialSet, grid: GridFunction = roag_grid) -> dict[str, list[Split]]:
    """The protocols on a target grid: leave-one-target-out (all and front targets), paper-3x3."""
    return protocols(trials, grid)


def _goals(trials: TrialSet) -> np.ndarray:
    """Goal of each trial ``(N, 3)`` m: the trial's target, else its last frame's last point."""
    goals = np.array(trials.targets, dtype=float)
    missing = ~np.isfinite(goals).all(axis=1)
    goals[missing] = trials.positions[missing, -1, -1]
    return goals


def nearest_goals(
    trials: TrialSet,
    k: int = 8,
    tests: Sequence[int] | None = None,
    name: str | None = None,
) -> Iterator[Split]:
    """Train on the ``k`` trials whose goals are nearest the test trial's goal (Euclidean).

    Trials with the test trial's label are never used. Ties are broken by trial order.

    Raises:
        InputError: fewer than ``k`` other-target trials.
    """
    if k < 1:
        raise InputError(f"nearest-goal protocol needs k >= 1, got {k}")
    labels = np.asarray(trials.labels)
    goals = _goals(trials)
    for i in range(len(trials)) if tests is None else tests:
        candidates = np.flatnonzero(labels != labels[i])
        if candidates.size < k:
            raise InputError(
                f"{trials.dataset}: only {candidates.size} other trials for the nearest-{k} "
                f"protocol (test {labels[i]})"
            )
        d = np.linalg.norm(goals[candidates] - goals[i], axis=1)
        train = np.sort(candidates[np.argsort(d, kind="stable")[:k]])
        yield Split(name or f"nearest-{k}", train, int(i))


def segment_protocols(trials: TrialSet, k: int = 8) -> dict[str, list[Split]]:
    """The protocols without a grid: leave-one-segment-out and nearest-``k`` goals.

    The nearest-``k`` protocol is left out when there are not enough other segments.
    """
    out = {
        "leave-one-segment-out": list(leave_one_target_out(trials, name="leave-one-segment-out"))
    }
    if len(set(trials.labels)) - 1 >= k:
        out[f"nearest-{k}"] = list(nearest_goals(trials, k))
    return out


def restrict_tests(
    splits: dict[str, list[Split]], trials: TrialSet, labels: Sequence[str]
) -> dict[str, list[Split]]:
    """Keep only the splits whose test trial has one of ``labels`` (training sets unchanged).

    Raises:
        InputError: a label is not a trial label of ``trials``.
    """
    wanted = {str(x) for x in labels}
    unknown = sorted(wanted - set(trials.labels))
    if unknown:
        raise InputError(
            f"{trials.dataset}: unknown target label(s) {', '.join(unknown[:5])}; "
            f"labels are {', '.join(trials.labels[:3])} ... {trials.labels[-1]}"
        )
    return {
        name: [s for s in group if trials.labels[s.test] in wanted]
        for name, group in splits.items()
    }
