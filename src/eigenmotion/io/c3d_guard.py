"""Safe C3D parsing: check the file's structure ourselves, then let ``ezc3d`` read it in a child.

``ezc3d`` is a C++ library: some malformed files crash it (a segmentation fault kills the whole
process) or make it run for a long time. A user's file must never do that, so:

1. :func:`check_structure` walks the header and the parameter section in Python (C3D User Guide,
   "The C3D file format"): the key byte, the parameter section's place and size, every group and
   parameter record (name length, group id, data type, dimensions, data and description lengths,
   the offset to the next record) within the section, every parameter in a group that exists, and
   the data section within the file. Anything out of place is a :class:`DataFormatError`.
2. :func:`read_in_child` runs ``ezc3d`` in a forked child process with a time limit and passes the
   arrays back through a pipe (``.npz`` bytes, no pickle). A crash or a hang of the child is a
   :class:`DataFormatError` naming the file; the caller's process is never affected.
"""

from __future__ import annotations

import faulthandler
import io
import os
import select
import signal
import struct
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import DataFormatError

#: Seconds the child may take to parse a file: a base plus a time per MB.
CHILD_TIMEOUT = 20.0
CHILD_TIMEOUT_PER_MB = 1.0
#: Address-space limit of the child: a base plus a multiple of the file size, bytes.
CHILD_MEMORY = 2 << 30
CHILD_MEMORY_PER_BYTE = 16
_PROCESSORS = {84: "<", 85: "<", 86: ">"}  # Intel, DEC (little-endian words), MIPS
_TYPES = (-1, 1, 2, 4)


@dataclass(frozen=True)
class C3dContent:
    """What the reader needs from a C3D file.

    Attributes:
        points: ``(4, M, T)`` marker data from ezc3d (x, y, z, 1), file units.
        residuals: ``(1, M, T)`` marker residuals, or None.
        labels: the ``M`` marker labels (``POINT:LABELS``, ``LABELS2`` ...).
        units: ``POINT:UNITS`` (``""`` if absent).
        rate: ``POINT:RATE`` in Hz, or the header's frame rate where the parameter is absent.
    """

    points: np.ndarray
    residuals: np.ndarray | None
    labels: tuple[str, ...]
    units: str
    rate: float


def _bad(path: Path, problem: str) -> DataFormatError:
    return DataFormatError(path, f"not a readable C3D file ({problem})")


def check_structure(path: Path) -> None:
    """Validate the header and the parameter section (see the module docstring).

    Raises:
        DataFormatError: the first problem found.
    """
    size = path.stat().st_size
    with path.open("rb") as f:
        header = f.read(512)
        if len(header) < 512:
            raise _bad(path, f"{size} bytes, shorter than the 512-byte header")
        if header[1] != 0x50:
            raise _bad(path, "no C3D key byte 0x50 in the header")
        first_block = header[0]
        if first_block < 2 or (first_block - 1) * 512 + 4 > size:
            raise _bad(path, f"parameter section at block {first_block} is outside the file")
        f.seek((first_block - 1) * 512)
        start = f.read(4)
        n_blocks, processor = start[2], start[3]
        if processor not in _PROCESSORS:
            raise _bad(path, f"unknown processor type {processor} in the parameter section")
        if n_blocks < 1:
            raise _bad(path, "empty parameter section")
        end = min(size, (first_block - 1 + n_blocks) * 512)
        f.seek((first_block - 1) * 512)
        section = f.read(end - (first_block - 1) * 512)
    endian = _PROCESSORS[processor]
    groups, params, data_start = _walk(path, section, endian)
    missing = sorted({g for g in params if g not in groups})
    if missing:
        raise _bad(path, f"parameter(s) of undefined group id(s) {missing[:5]}")
    if data_start is not None and (data_start < first_block or (data_start - 1) * 512 > size):
        raise _bad(path, f"POINT:DATA_START block {data_start} is outside the file")


def _walk(path: Path, section: bytes, endian: str) -> tuple[set[int], list[int], int | None]:
    """Group ids, the group id of every parameter and POINT:DATA_START (if found)."""
    groups: dict[int, str] = {}
    params: list[int] = []
    pending: list[tuple[int, str, int | None]] = []
    pos = 4
    n = len(section)
    while pos + 2 <= n:
        name_len = abs(struct.unpack_from("b", section, pos)[0])
        group_id = struct.unpack_from("b", section, pos + 1)[0]
        if name_len == 0 or group_id == 0:
            break
        name_end = pos + 2 + name_len
        if name_end + 2 > n:
            raise _bad(path, f"parameter record at byte {pos} runs past the parameter section")
        name = section[pos + 2 : name_end].decode("latin-1").strip().upper()
        offset = struct.unpack_from(endian + "h", section, name_end)[0]
        body = name_end + 2
        if group_id < 0:
            desc_at = body
        else:
            if body + 2 > n:
                raise _bad(path, f"parameter {name!r} runs past the parameter section")
            dtype = struct.unpack_from("b", section, body)[0]
            ndims = section[body + 1]
            if dtype not in _TYPES:
                raise _bad(path, f"parameter {name!r}: data type {dtype}")
            if ndims > 7 or body + 2 + ndims > n:
                raise _bad(path, f"parameter {name!r}: {ndims} dimensions")
            dims = list(section[body + 2 : body + 2 + ndims])
            count = abs(dtype) * int(np.prod(dims)) if dims else abs(dtype)
            data_at = body + 2 + ndims
            desc_at = data_at + count
            if desc_at + 1 > n:
                raise _bad(path, f"parameter {name!r}: its data runs past the parameter section")
            value = None
            if name == "DATA_START" and dtype == 2 and count >= 2:
                value = struct.unpack_from(endian + "H", section, data_at)[0]
            pending.append((group_id, name, value))
            params.append(group_id)
        if desc_at + 1 > n or desc_at + 1 + section[desc_at] > n:
            raise _bad(path, f"record {name!r}: its description runs past the parameter section")
        if group_id < 0:
            groups[-group_id] = name
        if offset == 0:
            break
        nxt = name_end + offset
        if offset < 0 or nxt > n or nxt < desc_at + 1 + section[desc_at]:
            raise _bad(path, f"record {name!r}: offset {offset} to the next record is out of place")
        pos = nxt
    data_start = next(
        (v for g, name, v in pending if name == "DATA_START" and groups.get(g) == "POINT"), None
    )
    return set(groups), params, data_start


def _extract(path: Path) -> bytes:
    """Read with ezc3d (in the child) and pack the needed arrays as ``.npz`` bytes."""
    import ezc3d

    c3d = ezc3d.c3d(str(path))
    point = c3d["parameters"].get("POINT", {})

    def values(name: str) -> list[Any]:
        return list(point[name]["value"]) if name in point else []

    labels = values("LABELS")
    k = 2
    while f"LABELS{k}" in point:  # more than 255 markers
        labels += values(f"LABELS{k}")
        k += 1
    units = values("UNITS")
    rate = values("RATE")
    points = np.asarray(c3d["data"]["points"], dtype=float)
    residuals = c3d["data"].get("meta_points", {}).get("residuals")
    buffer = io.BytesIO()
    np.savez(
        buffer,
        points=points,
        residuals=np.zeros(0) if residuals is None else np.asarray(residuals, dtype=float),
        labels=np.array([str(x).strip() for x in labels], dtype=str),
        units=np.array(str(units[0]).strip() if units else ""),
        rate=np.array(float(rate[0]) if rate else float(c3d["header"]["points"]["frame_rate"])),
    )
    return buffer.getvalue()


def _unpack(path: Path, payload: bytes) -> C3dContent:
    with np.load(io.BytesIO(payload), allow_pickle=False) as f:
        residuals = f["residuals"]
        return C3dContent(
            points=f["points"],
            residuals=residuals if residuals.size else None,
            labels=tuple(str(x) for x in f["labels"]),
            units=str(f["units"]),
            rate=float(f["rate"]),
        )


def _error_text(err: BaseException) -> str:
    text = str(err).splitlines()[0][:120] if str(err).strip() else type(err).__name__
    return text


def _limit_memory(size: int) -> None:
    try:
        import resource

        limit = CHILD_MEMORY + CHILD_MEMORY_PER_BYTE * size
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        if soft == resource.RLIM_INFINITY or soft > limit:
            resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    except (ImportError, ValueError, OSError):  # pragma: no cover - no limits on this system
        pass


def read_in_child(path: Path, timeout: float | None = None) -> C3dContent:
    """Parse ``path`` with ezc3d in a forked child (in-process where ``fork`` is unavailable).

    The child's time (``timeout``, default :data:`CHILD_TIMEOUT` plus
    :data:`CHILD_TIMEOUT_PER_MB` per MB) and address space are limited.

    Raises:
        DataFormatError: ezc3d refused the file, crashed on it or took longer than ``timeout``.
    """
    if not hasattr(os, "fork"):  # pragma: no cover - Windows
        try:
            return _unpack(path, _extract(path))
        except Exception as err:  # ezc3d raises OSError, RuntimeError, ValueError ...
            raise _bad(path, _error_text(err)) from None
    size = path.stat().st_size
    if timeout is None:
        timeout = CHILD_TIMEOUT + CHILD_TIMEOUT_PER_MB * size / 1e6
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns
        code = 0
        try:
            os.close(read_fd)
            faulthandler.disable()  # a crash of ezc3d is reported by the parent, not dumped
            _limit_memory(size)
            try:
                message = b"D" + _extract(path)
            except Exception as err:
                message = b"E" + _error_text(err).encode("utf-8", "replace")
            with os.fdopen(write_fd, "wb") as out:
                out.write(message)
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    os.close(write_fd)
    chunks: list[bytes] = []
    deadline = time.monotonic() + timeout
    try:
        with os.fdopen(read_fd, "rb", buffering=0) as pipe:
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise _bad(path, f"the C3D parser took longer than {timeout:g} s")
                ready, _, _ = select.select([pipe], [], [], min(left, 1.0))
                if not ready:
                    continue
                chunk = pipe.read(1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
    except BaseException:
        os.kill(pid, signal.SIGKILL)
        raise
    finally:
        _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        name = signal.Signals(os.WTERMSIG(status)).name
        raise _bad(path, f"the C3D parser crashed on it ({name})")
    payload = b"".join(chunks)
    if not payload or payload[:1] not in (b"D", b"E"):
        raise _bad(path, "the C3D parser stopped without a result")
    if payload[:1] == b"E":
        raise _bad(path, payload[1:].decode("utf-8", "replace"))
    return _unpack(path, payload[1:])


__all__ = ["CHILD_TIMEOUT", "C3dContent", "check_structure", "read_in_child"]
