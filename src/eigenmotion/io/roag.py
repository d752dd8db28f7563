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

import numpy as np

from eigenmotion.errors import DataFormatError
from eigenmotion.io._common import check_file
from eigenmotion.types import DEFAULT_FRAMES, Recording, TrialSet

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


def _read_table(path: Path, required: list[str]) -> tuple[list[str], np.ndarray]:
    with path.open("r", encoding="utf-8", errors="replace") as fh:
        header = fh.readline().strip()
        if not header:
            raise DataFormatError(path, "empty file")
        names = [h.strip() for h in header.split(",")]
        missing = [c for c in required if c not in names]
        if missing:
            raise DataFormatError(
                path,
                f"not a ROAG file: missing column(s) {', '.join(missing[:4])}"
                + (f" and {len(missing) - 4} more" if len(missing) > 4 else ""),
            )
        rows = []
        for lineno, line in enumerate(fh, start=2):
            if not line.strip():
                continue
            fields = line.rstrip("\n").split(",")
            if len(fields) != len(names):
                raise DataFormatError(
                    path, f"line {lineno}: {len(fields)} fields, the header has {len(names)}"
                )
            try:
                rows.append([float(v) for v in fields])
            except ValueError:
                bad = next(v for v in fields if not _is_float(v))
                raise DataFormatError(
                    path, f"line {lineno}: non-numeric value {bad[:20]!r}"
                ) from None
    if not rows:
        raise DataFormatError(path, "header only, no samples")
    return names, np.asarray(rows)


def _is_float(value: str) -> bool:
    try:
        float(value)
    except ValueError:
        return False
    return True


def read_roag(path: str | Path, frame_rate: float = DEFAULT_FRAME_RATE) -> Recording:
    """Read one ROAG participant file.

    Args:
        path: a ``p0*_h_complete_data.csv`` file.
        frame_rate: sampling rate, Hz (undocumented in the source; 120 Hz assumed).
    Returns:
        A :class:`Recording` with points ``r_shoulder r_elbow r_wrist`` in metres in our frame,
        ``labels`` = the interval label of each sample (the target index 1..49) and ``targets`` per
        label: the ``goal_*`` columns where present, else the last wrist sample of the interval.
    Raises:
        DataFormatError: missing columns, non-numeric or non-finite values, bad labels.
    """
    p = check_file(path)
    cols = [f"{prefix}_{a}" for prefix in POINT_COLUMNS.values() for a in "xyz"]
    names, table = _read_table(p, [*cols, LABEL_COLUMN])
    bad_rows = np.nonzero(~np.isfinite(table).all(axis=1))[0]
    if bad_rows.size:
        raise DataFormatError(p, f"non-finite value on line {bad_rows[0] + 2}")
    idx = [names.index(c) for c in [*cols, LABEL_COLUMN]]
    lab = table[:, idx[-1]]
    if np.any(lab != np.round(lab)) or np.any(lab < 1):
        raise DataFormatError(p, f"{LABEL_COLUMN} must hold positive integers")
    labels = lab.astype(int)
    positions = table[:, idx[:-1]].reshape(-1, len(POINT_COLUMNS), 3) / 1000.0 @ LAB_TO_OURS.T
    goal_idx = [names.index(c) for c in GOAL_COLUMNS] if set(GOAL_COLUMNS) <= set(names) else None
    wrist = list(POINT_COLUMNS).index("r_wrist")
    targets: dict[int, np.ndarray] = {}
    for label in np.unique(labels):
        rows = np.nonzero(labels == label)[0]
        if goal_idx is not None:
            targets[int(label)] = table[rows[-1], goal_idx] / 1000.0 @ LAB_TO_OURS.T
        else:
            targets[int(label)] = positions[rows[-1], wrist].copy()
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
