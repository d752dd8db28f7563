"""Train / test splits for the human-likeness benchmark on a target grid.

Each split is a ``(name, train_indices, test_index)`` triple over the trials of one participant.
Grid positions come from the trial labels through a ``grid`` function ``label -> (row, col)``
(ROAG: a 7x7 vertical grid, label ``k`` at row ``(k-1)//7``, column ``(k-1)%7``).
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
    """Every benchmark protocol for one participant, by name."""
    return {
        "leave-one-target-out": list(leave_one_target_out(trials)),
        "leave-one-target-out-front": list(
            leave_one_target_out(trials, front_targets(trials, grid), "leave-one-target-out-front")
        ),
        "paper-3x3": list(paper_3x3(trials, grid)),
    }
