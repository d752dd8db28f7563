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
from eigenmotion.io._common import check_file
from eigenmotion.types import Recording

#: Column order of the files (groups of three).
FILE_POINTS = ("l_wrist", "r_wrist", "l_elbow", "r_elbow", "l_shoulder", "r_shoulder")
#: Rotation from the camera axes to ours (rows: our x, y, z).
CAMERA_TO_OURS = np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
DEFAULT_FRAME_RATE = 30.0
OUR_ORDER = ("l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist")


def read_openpose(path: str | Path, frame_rate: float = DEFAULT_FRAME_RATE) -> Recording:
    """Read one ``trial*.txt`` file of the assembly data set.

    Args:
        path: the text file.
        frame_rate: sampling rate, Hz (undocumented; 30 Hz assumed).
    Returns:
        A :class:`Recording` of both arms' shoulder, elbow and wrist, in metres in our frame,
        unsegmented (no labels).
    Raises:
        DataFormatError: wrong column count, non-numeric or non-finite values.
    """
    p = check_file(path)
    rows = []
    with p.open("r", encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            fields = line.split()
            if not fields:
                continue
            if len(fields) != 3 * len(FILE_POINTS):
                raise DataFormatError(
                    p, f"line {lineno}: expected {3 * len(FILE_POINTS)} numbers, got {len(fields)}"
                )
            try:
                values = [float(v) for v in fields]
            except ValueError:
                raise DataFormatError(p, f"line {lineno}: non-numeric value") from None
            if not np.all(np.isfinite(values)):
                raise DataFormatError(p, f"line {lineno}: non-finite value")
            rows.append(values)
    if not rows:
        raise DataFormatError(p, "no data rows")
    cam = np.asarray(rows).reshape(-1, len(FILE_POINTS), 3)
    ours = cam @ CAMERA_TO_OURS.T
    order = [FILE_POINTS.index(n) for n in OUR_ORDER]
    parts = p.parts
    name = "/".join(parts[-3:]) if len(parts) >= 3 else p.name
    return Recording(
        positions=ours[:, order],
        point_names=OUR_ORDER,
        frame_rate=frame_rate,
        source=str(p),
        dataset=f"openpose:{name}",
        synthetic=False,
        frame_rate_assumed=True,
    )
