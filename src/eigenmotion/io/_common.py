"""Helpers shared by the readers: file checks and point-map handling."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError


def check_file(path: str | Path) -> Path:
    """Return ``path`` as a :class:`Path` if it is a readable, non-empty file.

    Raises:
        DataFormatError: the file does not exist, is a directory or is empty.
    """
    p = Path(path)
    if not p.exists():
        raise DataFormatError(p, "no such file")
    if p.is_dir():
        raise DataFormatError(p, "is a directory, expected a file")
    if p.stat().st_size == 0:
        raise DataFormatError(p, "empty file")
    return p


def merge_point_map(
    default: Mapping[str, str], override: Mapping[str, str] | None
) -> dict[str, str]:
    """Point map ``our point name -> source name``: ``override`` replaces ``default`` if given."""
    return dict(default if override is None else override)


def require_finite(path: str | Path, positions: np.ndarray, names: tuple[str, ...]) -> None:
    """Raise if any point is never finite (a missing or empty joint / marker)."""
    never = [n for i, n in enumerate(names) if not np.isfinite(positions[:, i]).any()]
    if never:
        raise DataFormatError(path, f"no finite samples for point(s) {never}")
