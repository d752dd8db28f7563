"""Fuzz-suite tools: valid base files of every format, mutations, and the child-process worker.

Mutations (:class:`Mutation`, drawn by the hypothesis strategy :func:`mutations`): truncation, byte
flips, deleted / duplicated / repeated lines, swapped columns, special values (huge, NaN, inf,
denormal, text, empty) in place of a number, non-UTF-8 bytes, random bytes and, for C3D, random
bytes in the parameter section. Each case is run by :class:`Worker` in a child process with a time
limit; the oracle (:func:`judge`) accepts a valid result or the project's one-line error naming
the file, and nothing else.
"""

from __future__ import annotations

import json
import os
import re
import select
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from hypothesis import strategies as st

HERE = Path(__file__).resolve().parent
#: Seconds one case may take in the worker (a C3D child has its own, shorter, limit).
CASE_TIMEOUT = 45.0

SPECIAL_VALUES = (
    b"nan",
    b"NaN",
    b"-nan",
    b"inf",
    b"-inf",
    b"Infinity",
    b"1e308",
    b"-1e300",
    b"1e35",
    b"1e400",
    b"1e-320",
    b"-0",
    b"",
    b"0x1p3",
    b"1_0",
    b"abc",
    b"\xff\xfe",
    b"9" * 400,
    b"1e999999999",
)
NUMBER = re.compile(rb"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?")
TEXT_KINDS = (
    "truncate",
    "flip",
    "delete_line",
    "duplicate_line",
    "repeat_line",
    "swap_columns",
    "special_value",
    "non_utf8",
    "random_bytes",
    "blank_lines",
    "shuffle_lines",
    "join_lines",
)
BINARY_KINDS = ("truncate", "flip", "random_bytes", "special_value", "parameter_bytes")


@dataclass(frozen=True)
class Mutation:
    """One mutation: ``kind`` and its parameters (positions as fractions of the file)."""

    kind: str
    where: float
    other: float
    value: bytes
    count: int

    def apply(self, data: bytes, parameter_section: tuple[int, int] | None = None) -> bytes:
        n = len(data)
        at = min(n - 1, int(self.where * n)) if n else 0
        if self.kind == "truncate":
            return data[:at]
        if self.kind == "flip":
            out = bytearray(data)
            for k in range(self.count):
                out[(at + 7919 * k) % n] = (
                    self.value[k % len(self.value)] if self.value else 0
                ) ^ (0xFF if k % 2 else 0)
            return bytes(out)
        if self.kind == "random_bytes":
            return data[:at] + self.value + data[at + len(self.value) :]
        if self.kind == "parameter_bytes" and parameter_section is not None:
            a, b = parameter_section
            pos = a + int(self.where * max(1, b - a - 1))
            return data[:pos] + self.value[:8] + data[pos + len(self.value[:8]) :]
        if self.kind == "special_value":
            hits = list(NUMBER.finditer(data))
            if not hits:
                return data + self.value
            m = hits[min(len(hits) - 1, int(self.other * len(hits)))]
            return data[: m.start()] + self.value + data[m.end() :]
        if self.kind == "non_utf8":
            return data[:at] + b"\xc3\x28\xff\x80" + data[at:]
        if self.kind == "join_lines":  # no line breaks: one huge line
            return (data.replace(b"\n", b" ") + b" ") * (1 + self.count * 40)
        lines = data.split(b"\n")
        i = min(len(lines) - 1, int(self.where * len(lines)))
        if self.kind == "delete_line":
            del lines[i : i + self.count]
        elif self.kind == "duplicate_line":
            lines[i:i] = [lines[i]] * self.count
        elif self.kind == "repeat_line":
            lines[i:i] = [lines[i]] * (200 * self.count)
        elif self.kind == "blank_lines":
            lines[i:i] = [b"", b"  \t", b"\r"] * self.count
        elif self.kind == "shuffle_lines":
            j = min(len(lines) - 1, int(self.other * len(lines)))
            lines[i], lines[j] = lines[j], lines[i]
        elif self.kind == "swap_columns":
            lines = [_swap_fields(line, self.count, int(self.other * 20)) for line in lines]
        return b"\n".join(lines)


def _swap_fields(line: bytes, a: int, b: int) -> bytes:
    sep = b"," if b"," in line else b" "
    fields = line.split(sep)
    if len(fields) < 2:
        return line
    a, b = a % len(fields), b % len(fields)
    fields[a], fields[b] = fields[b], fields[a]
    return sep.join(fields)


def mutations(kinds: tuple[str, ...] = TEXT_KINDS) -> st.SearchStrategy[Mutation]:
    """Hypothesis strategy of mutations of the given kinds."""
    return st.builds(
        Mutation,
        kind=st.sampled_from(kinds),
        where=st.floats(0.0, 1.0),
        other=st.floats(0.0, 1.0),
        value=st.one_of(st.sampled_from(SPECIAL_VALUES), st.binary(min_size=1, max_size=16)),
        count=st.integers(1, 6),
    )


# ---------------------------------------------------------------------------------------------
# Valid base files


def base_files(folder: Path) -> dict[str, tuple[Path, dict]]:
    """One small valid file per format, and the reader options to read it."""
    from test_io_bvh import bvh_text, cmu_like, random_values
    from test_io_c3d import PIG, markers, write_c3d

    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    out: dict[str, tuple[Path, dict]] = {}
    root = cmu_like()
    bvh = folder / "take.bvh"
    bvh.write_text(bvh_text(root, random_values(root, 12, rng), 1 / 120))
    out["bvh"] = (bvh, {})
    out["c3d"] = (write_c3d(folder / "take.c3d", PIG, markers(12, len(PIG), 0) / 4.0), {})
    t = np.linspace(0, 1, 40)[:, None]
    arm = np.hstack(
        [0.2 + 0.0 * t, 0.1 + 0.0 * t, 1.4 + 0.0 * t, 0.3 * t, 0.1 + 0 * t, 1.1 + 0 * t]
    )
    wrist = np.hstack([0.3 + 0.3 * t, 0.1 + 0.1 * t, 0.9 + 0.4 * t])
    table = np.hstack([arm, wrist])
    csv = folder / "take.csv"
    header = "sx,sy,sz,ex,ey,ez,wx,wy,wz,label"
    rows = [",".join(f"{v:.4f}" for v in r) + f",{1 + k // 20}" for k, r in enumerate(table)]
    csv.write_text(header + "\n" + "\n".join(rows) + "\n")
    columns = {
        "r_shoulder": ["sx", "sy", "sz"],
        "r_elbow": ["ex", "ey", "ez"],
        "r_wrist": ["wx", "wy", "wz"],
    }
    out["csv"] = (csv, {"columns": columns, "frame_rate": 100.0, "label_column": "label"})
    roag = folder / "p01_h_complete_data.csv"
    mm = 1000.0 * table[:, [3, 4, 5, 0, 1, 2, 6, 7, 8]]
    lines = [
        ",".join(f"{v:.3f}" for v in r)
        + f",{1 + k // 20},{mm[-1, 6]:.1f},{mm[-1, 7]:.1f},{mm[-1, 8]:.1f}"
        for k, r in enumerate(mm)
    ]
    roag.write_text(
        "h_Elbow_x,h_Elbow_y,h_Elbow_z,h_Sh_x,h_Sh_y,h_Sh_z,h_Wrist_x,h_Wrist_y,h_Wrist_z,"
        "interval_label,goal_x,goal_y,goal_z\n" + "\n".join(lines) + "\n"
    )
    out["roag"] = (roag, {})
    op = folder / "trial1.txt"
    cam = np.hstack(
        [
            wrist,
            wrist * [-1, 1, 1],
            arm[:, 3:],
            arm[:, 3:] * [-1, 1, 1],
            arm[:, :3],
            arm[:, :3] * [-1, 1, 1],
        ]
    )
    op.write_text("\n".join(" ".join(f"{v:.5f}" for v in r) for r in cam) + "\n")
    out["openpose"] = (op, {})
    return out


def parameter_section(data: bytes) -> tuple[int, int] | None:
    """Byte range of a C3D file's parameter section."""
    if len(data) < 520 or data[0] < 2:
        return None
    start = (data[0] - 1) * 512
    if start + 4 > len(data):
        return None
    return start, min(len(data), start + max(1, data[start + 2]) * 512)


# ---------------------------------------------------------------------------------------------
# The worker and the oracle


class Worker:
    """A long-lived child process running :mod:`fuzz_worker`; restarted after a crash or hang."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None

    def _start(self) -> None:
        env = dict(os.environ)
        src = str(HERE.parent / "src")
        env["PYTHONPATH"] = os.pathsep.join([src, str(HERE), env.get("PYTHONPATH", "")])
        self.proc = subprocess.Popen(
            [sys.executable, str(HERE / "fuzz_worker.py")],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=env,
            text=True,
            bufsize=1,
        )
        ready = self._answer(120.0)
        if ready.get("status") != "ready":
            raise RuntimeError(f"fuzz worker did not start: {ready}")

    def _answer(self, timeout: float) -> dict:
        assert self.proc is not None and self.proc.stdout is not None
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                self.stop()
                return {"status": "hang", "message": f"no answer within {timeout:g} s"}
            ready, _, _ = select.select([self.proc.stdout], [], [], left)
            if ready:
                line = self.proc.stdout.readline()
                if not line:
                    code = self.proc.wait()
                    self.proc = None
                    return {"status": "signal", "message": f"worker died with status {code}"}
                return json.loads(line)

    def run(self, request: dict, timeout: float = CASE_TIMEOUT) -> dict:
        if self.proc is None or self.proc.poll() is not None:
            self._start()
        assert self.proc is not None and self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        return self._answer(timeout)

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


def judge(answer: dict, path: Path) -> str | None:
    """The oracle: None if ``answer`` is a valid result or a one-line project error naming
    ``path``; else what is wrong."""
    status = answer.get("status")
    if status == "ok":
        return None
    if status == "error":
        message = answer["message"]
        if "\n" in message or "\r" in message:
            return f"multi-line message: {message!r}"
        if path.name not in message:
            return f"message does not name the file: {message!r}"
        return None
    if status == "invalid":
        return f"accepted an impossible result: {answer['why']}"
    return f"{status}: {answer.get('type', '')} {answer.get('message', '')}\n{answer.get('traceback', '')}"


def judge_cli(answer: dict, path: Path) -> str | None:
    """CLI oracle: exit 0, or exit 2 with exactly one error line (warnings aside) naming the file."""
    if answer.get("status") != "cli":
        return judge(answer, path)
    rc, stderr = answer["rc"], answer["stderr"]
    lines = [x for x in stderr.splitlines() if not x.startswith("eigenmotion: warning:")]
    if rc == 0:
        return None if not lines else f"exit 0 with stderr {stderr!r}"
    if rc != 2:
        return f"exit {rc}, stderr {stderr!r}"
    if len(lines) != 1 or "error" not in lines[0]:
        return f"exit 2 but stderr is not one error line: {stderr!r}"
    if path.name not in lines[0]:
        return f"error line does not name the file: {lines[0]!r}"
    return None
