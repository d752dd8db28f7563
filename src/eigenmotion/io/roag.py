"""Reader for the ROAG single-arm reaching data set (Spiers, Gloumakov & Dollar 2024).

Each CSV holds one participant: right-arm shoulder, elbow and wrist markers in millimetres in a lab
frame, one outward reach per ``interval_label`` (1..49, a 7x7 target grid). Axes, inferred from the
data (the arm hangs along -z at rest, the targets lie in +y of the lab): lab x is lateral (the
subject's right), lab y points from the subject to the target board, lab z is up. Our frame is
x forward, y left, z up, so ``ours = (lab_y, -lab_x, lab_z) / 1000``.

The frame rate is not documented anywhere; peak wrist speeds fit 100-120 Hz, so 120 Hz is assumed
(``Recording.frame_rate_assumed`` is set). Pass ``frame_rate=`` to override.
"""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

import numpy as np

from eigenmotion.errors import DataFormatError
from eigenmotion.io._common import check_file, check_positions, require_finite, to_frame
from eigenmotion.io._table import check_line, loadtxt, no_infinity, number, read_table
from eigenmotion.types import DEFAULT_FRAMES, Recording, TrialSet
from eigenmotion.validate import check_frame_rate

#: Our point name -> ROAG column prefix.
POINT_COLUMNS = {"r_shoulder": "h_Sh", "r_elbow": "h_Elbow", "r_wrist": "h_Wrist"}
LABEL_COLUMN = "interval_label"
GOAL_COLUMNS = ("goal_x", "goal_y", "goal_z")
#: Rotation from the ROAG lab axes to ours (rows: our x, y, z).
LAB_TO_OURS = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
GRID_SIZE = 7
DEFAULT_FRAME_RATE = 120.0


def grid_position(label: int) -> tuple[int, int]:
    """Row (0 = top row) and column (0 = the subject's far right) of target ``label`` (1..49)."""
    return (label - 1) // GRID_SIZE, (label - 1) % GRID_SIZE


def _header(path: Path, line: str, required: list[str]) -> list[str]:
    names = [h.strip() for h in check_line(path, 1, line).strip().split(",")]
    if not line.strip():
        raise DataFormatError(path, "empty file")
    missing = [c for c in required if c not in names]
    if missing:
        raise DataFormatError(
            path,
            f"not a ROAG file: missing column(s) {', '.join(missing[:4])}"
            + (f" and {len(missing) - 4} more" if len(missing) > 4 else ""),
        )
    repeated = [c for c in required if names.count(c) > 1]
    if repeated:
        raise DataFormatError(path, f"column(s) {repeated} appear more than once in the header")
    return names


def _parse_rows(
    path: Path, first: int, lines: list[str], n_fields: int, use: list[int]
) -> np.ndarray:
    """Line-by-line parse of a chunk (the used columns): ``nan`` a gap, text or inf an error."""
    rows = []
    for lineno, line in enumerate(lines, start=first):
        if not check_line(path, lineno, line).strip():
            continue
        fields = line.rstrip("\r\n").split(",")
        if len(fields) != n_fields:
            raise DataFormatError(
                path, f"line {lineno}: {len(fields)} fields, the header has {n_fields}"
            )
        rows.append([number(path, lineno, fields[i].strip(), "value") for i in use])
    return np.asarray(rows, dtype=float).reshape(-1, len(use))


def _fast_rows(lines: list[str] | TextIO, n_fields: int, use: list[int]) -> np.ndarray | None:
    """numpy parse of a chunk or the whole file: None (-> line by line) unless every row has
    ``n_fields`` numbers."""
    a = loadtxt(lines, n_fields, ",")
    return None if a is None else a[:, use]


def _labels(path: Path, lab: np.ndarray) -> np.ndarray:
    bad = ~np.isfinite(lab) | (lab != np.round(lab)) | (lab < 1) | (lab > GRID_SIZE**2)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise DataFormatError(
            path,
            f"sample {k}: {LABEL_COLUMN} {lab[k]:g} is not a target number 1..{GRID_SIZE**2}",
        )
    return lab.astype(int)


def _last_finite(rows: np.ndarray) -> np.ndarray | None:
    ok = np.flatnonzero(np.isfinite(rows).all(axis=-1))
    return None if ok.size == 0 else rows[ok[-1]]


def read_roag(path: str | Path, frame_rate: float = DEFAULT_FRAME_RATE) -> Recording:
    """Read one ROAG participant file.

    Args:
        path: a ``p0*_h_complete_data.csv`` file.
        frame_rate: sampling rate, Hz (undocumented in the source; 120 Hz assumed), in (0, 10 kHz].
    Returns:
        A :class:`Recording` with points ``r_shoulder r_elbow r_wrist`` in metres in our frame
        (NaN where a cell is ``nan`` or empty: a missing sample), ``labels`` = the interval label of
        each sample (the target index 1..49) and ``targets`` per label: the last valid ``goal_*``
        values of the interval where present, else its last valid wrist sample.
    Raises:
        DataFormatError: missing columns, non-numeric or infinite values, coordinates beyond
            100 m, labels that are not target numbers 1..49.
        InputError: a frame rate outside (0, 10 kHz].
    """
    frame_rate = check_frame_rate(frame_rate)
    p = check_file(path)
    cols = [f"{prefix}_{a}" for prefix in POINT_COLUMNS.values() for a in "xyz"]
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        names = _header(p, fh.readline(), [*cols, LABEL_COLUMN])
        has_goal = set(GOAL_COLUMNS) <= set(names)
        wanted = [*cols, LABEL_COLUMN, *(GOAL_COLUMNS if has_goal else ())]
        use = [names.index(c) for c in wanted]
        n = len(names)
        table = read_table(
            fh,
            2,
            lambda lines: _fast_rows(lines, n, use),
            lambda first, lines: _parse_rows(p, first, lines, n, use),
            len(use),
            accept=no_infinity,
        )
    if not table.shape[0]:
        raise DataFormatError(p, "header only, no samples")
    labels = _labels(p, table[:, len(cols)])
    positions = to_frame(table[:, : len(cols)].reshape(-1, len(POINT_COLUMNS), 3), LAB_TO_OURS)
    positions /= 1000.0
    if np.isnan(positions).any():
        positions[np.isnan(positions).any(axis=-1)] = np.nan
    goals = to_frame(table[:, len(cols) + 1 :], LAB_TO_OURS) / 1000.0 if has_goal else None
    del table
    check_positions(p, positions, tuple(POINT_COLUMNS))
    if goals is not None:
        check_positions(p, goals[:, None], ("goal",))
    require_finite(p, positions, tuple(POINT_COLUMNS))
    wrist = list(POINT_COLUMNS).index("r_wrist")
    targets: dict[int, np.ndarray] = {}
    for label in np.unique(labels):
        rows = np.nonzero(labels == label)[0]
        target = None if goals is None else _last_finite(goals[rows])
        if target is None:
            target = _last_finite(positions[rows, wrist])
        if target is not None:
            targets[int(label)] = target.copy()
    return Recording(
        positions=positions,
        point_names=tuple(POINT_COLUMNS),
        frame_rate=frame_rate,
        labels=labels,
        targets=targets,
        source=str(p),
        dataset=f"roag:{p.stem.split('_')[0]}",
        synthetic=False,
        frame_rate_assumed=True,
    )


def load_roag_trials(
    path: str | Path,
    n_frames: int = DEFAULT_FRAMES,
    frame_rate: float = DEFAULT_FRAME_RATE,
    smooth: bool = True,
) -> TrialSet:
    """Read a ROAG file and return one time-normalised trial per target label.

    Args:
        path: a ROAG participant CSV.
        n_frames: frames per trial after time normalisation.
        frame_rate: sampling rate, Hz (assumed; see :func:`read_roag`).
        smooth: apply the Savitzky-Golay smoother (window 9, order 3) before resampling.
    Returns:
        A :class:`TrialSet` with labels ``"1".."49"`` and the targets of :func:`read_roag`.
    """
    from eigenmotion.prepare import PrepareOptions, trials_from_labels

    return trials_from_labels(
        read_roag(path, frame_rate=frame_rate),
        PrepareOptions(n_frames=n_frames, smooth=smooth),
    )
