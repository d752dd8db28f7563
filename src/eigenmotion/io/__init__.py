"""Motion-capture readers. Each returns a :class:`~eigenmotion.types.Recording` in our frame and units.

Formats: ``bvh``, ``c3d``, ``csv`` (generic column map), ``roag`` (ROAG reaching CSV) and
``openpose`` (Human_Assembly_Data text files). :func:`read_recording` dispatches on the format name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from eigenmotion.errors import InputError
from eigenmotion.types import Recording

FORMATS = ("bvh", "c3d", "csv", "roag", "openpose")


def _reader(fmt: str) -> Callable[..., Recording]:
    if fmt == "bvh":
        from eigenmotion.io.bvh import read_bvh

        return read_bvh
    if fmt == "c3d":
        from eigenmotion.io.c3d import read_c3d

        return read_c3d
    if fmt == "csv":
        from eigenmotion.io.csv import read_csv

        return read_csv
    if fmt == "roag":
        from eigenmotion.io.roag import read_roag

        return read_roag
    if fmt == "openpose":
        from eigenmotion.io.openpose import read_openpose

        return read_openpose
    raise InputError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")


def read_recording(path: str | Path, format: str, **options: Any) -> Recording:
    """Read one motion-capture file.

    Args:
        path: the file.
        format: one of :data:`FORMATS`.
        **options: reader-specific options (``point_map``, ``frame_rate``, ``units`` ...).
    Raises:
        DataFormatError: the file cannot be read; the message names the file and the problem.
        InputError: unknown format or bad options.
    """
    return _reader(format)(path, **options)


__all__ = ["FORMATS", "read_recording"]
