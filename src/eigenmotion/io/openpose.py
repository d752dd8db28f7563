"""Reader for the Human_Assembly_Data OpenPose trajectories (Intelligent Control Lab, CMU).

Plain text, 18 whitespace-separated numbers per frame, no header: left wrist, right wrist, left
elbow, right elbow, left shoulder, right shoulder (xyz each), metres, in the camera frame of an
RGB-D camera facing the subject: camera x is the subject's left, camera y points down, camera z is
depth away from the camera. Our frame is x forward (towards the camera), y left, z up, so
``ours = (-cam_z, cam_x, -cam_y)``. The camera looks down at a table, so "up" is only roughly
vertical. The frame rate is not documented; 30 Hz (the RealSense default) is assumed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError
from eigenmotion.io._common import check_file, check_positions, require_finite, to_frame
from eigenmotion.io._table import check_line, loadtxt, no_infinity, number, read_table
from eigenmotion.types import Recording
from eigenmotion.validate import check_frame_rate

#: Column order of the files (groups of three).
FILE_POINTS = ("l_wrist", "r_wrist", "l_elbow", "r_elbow", "l_shoulder", "r_shoulder")
#: Rotation from the camera axes to ours (rows: our x, y, z).
CAMERA_TO_OURS = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
DEFAULT_FRAME_RATE = 30.0
OUR_ORDER = ("l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist")


def _parse_rows(path: Path, first: int, lines: list[str]) -> np.ndarray:
    """Line-by-line parse of a chunk: blank lines skipped, ``nan`` a gap, anything else an error."""
    n_fields = 3 * len(FILE_POINTS)
    rows = []
    for lineno, line in enumerate(lines, start=first):
        fields = check_line(path, lineno, line).split()
        if not fields:
            continue
        if len(fields) != n_fields:
            raise DataFormatError(
                path, f"line {lineno}: expected {n_fields} numbers, got {len(fields)}"
            )
        rows.append([number(path, lineno, v, f"value {k}") for k, v in enumerate(fields, 1)])
    return np.asarray(rows, dtype=float).reshape(-1, n_fields)


def read_openpose(path: str | Path, frame_rate: float = DEFAULT_FRAME_RATE) -> Recording:
    """Read one ``trial*.txt`` file of the assembly data set.

    Args:
        path: the text file.
        frame_rate: sampling rate, Hz (undocumented; 30 Hz assumed), in (0, 10 kHz].
    Returns:
        A :class:`Recording` of both arms' shoulder, elbow and wrist, in metres in our frame,
        unsegmented (no labels). A joint written as ``nan`` (not detected) is a missing sample
        (NaN): preparation fills short gaps.
    Raises:
        DataFormatError: wrong column count, non-numeric or infinite values, coordinates beyond
            100 m, or a joint that is never detected.
        InputError: a frame rate outside (0, 10 kHz].
    """
    frame_rate = check_frame_rate(frame_rate)
    p = check_file(path)
    n_fields = 3 * len(FILE_POINTS)
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        table = read_table(
            fh,
            1,
            lambda lines: loadtxt(lines, n_fields),
            lambda first, lines: _parse_rows(p, first, lines),
            n_fields,
            accept=no_infinity,
        )
    if not table.shape[0]:
        raise DataFormatError(p, "no data rows")
    cam = table.reshape(-1, len(FILE_POINTS), 3)
    del table
    order = [FILE_POINTS.index(n) for n in OUR_ORDER]
    ours = to_frame(cam[:, order], CAMERA_TO_OURS)
    del cam
    if np.isnan(ours).any():
        ours[np.isnan(ours).any(axis=-1)] = np.nan
    check_positions(p, ours, OUR_ORDER)
    require_finite(p, ours, OUR_ORDER)
    parts = p.parts
    name = "/".join(parts[-3:]) if len(parts) >= 3 else p.name
    return Recording(
        positions=ours,
        point_names=OUR_ORDER,
        frame_rate=frame_rate,
        source=str(p),
        dataset=f"openpose:{name}",
        synthetic=False,
        frame_rate_assumed=True,
    )
