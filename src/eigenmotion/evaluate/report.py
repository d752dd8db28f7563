"""Markdown reports and atomic result writing."""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from eigenmotion.errors import InputError


def fmt(value: Any, digits: int = 3) -> str:
    """A number for a table (``-`` for missing / non-finite)."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "-"
        return f"{value:.{digits}f}"
    return str(value)


def table(header: Sequence[str], rows: Sequence[Sequence[Any]], digits: int = 3) -> str:
    """A Markdown table."""
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "|".join(" --- " for _ in header) + "|",
    ]
    lines += ["| " + " | ".join(fmt(v, digits) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def json_ready(value: Any) -> Any:
    """Convert numpy scalars / arrays and tuples inside ``value`` to plain JSON types."""
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if hasattr(value, "tolist"):
        return json_ready(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: str | Path, data: Mapping[str, Any]) -> Path:
    """Write JSON atomically (temporary name in the same folder, then rename)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(json_ready(data), indent=2, allow_nan=False) + "\n")
    os.replace(tmp, path)
    return path


def write_text(path: str | Path, text: str) -> Path:
    """Write a text file atomically."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def default_out_dir(stem: str, cwd: Path | None = None) -> Path:
    """A new folder name in ``cwd``: ``stem``, else ``stem-2``, ``stem-3``, ..."""
    base = (cwd or Path.cwd()) / stem
    if not base.exists():
        return base
    k = 2
    while (base.parent / f"{stem}-{k}").exists():
        k += 1
    return base.parent / f"{stem}-{k}"


class ResultDir:
    """A result folder written under a temporary name and renamed into place when complete.

    Use as a context manager: files go into :attr:`path` (the temporary folder); on success the
    folder is renamed to ``final`` (replacing an existing result only with ``force``); on error
    the temporary folder is removed, so nothing half written is left.
    """

    def __init__(self, final: str | Path, force: bool = False) -> None:
        self.final = Path(final).resolve()
        self.force = force
        if self.final.exists() and not force:
            raise InputError(f"`out_dir` {final}: already exists (use `force` to replace it)")
        if self.final.exists() and not self.final.is_dir():
            raise InputError(f"`out_dir` {final}: exists and is not a folder")
        self.final.parent.mkdir(parents=True, exist_ok=True)
        self.path = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.", dir=self.final.parent))

    def __enter__(self) -> ResultDir:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        if exc_type is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            return
        if self.final.exists():
            old = self.final.with_name(f".{self.final.name}.old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(self.final, old)
            os.replace(self.path, self.final)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(self.path, self.final)
