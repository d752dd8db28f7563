"""Fuzz suite of the five readers and ``eigenmotion inspect``: mutated files, one child process.

Every case is run by a worker process with a time limit (see ``fuzz_tools``): a crash, a signal
or a hang fails the test instead of killing the run. The oracle: a valid recording (finite or NaN
samples within 100 m, a frame rate in (0, 10 kHz]) or the project's one-line error naming the
file. The default run draws a few hundred cases; ``-m slow`` runs thousands.
"""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings

from fuzz_tools import (
    BINARY_KINDS,
    TEXT_KINDS,
    Mutation,
    base_files,
    judge,
    judge_cli,
    mutations,
    parameter_section,
)

FORMATS = ("bvh", "c3d", "csv", "roag", "openpose")
#: Cases per format in the default run and in the ``slow`` run.
DEFAULT_CASES = 50
SLOW_CASES = 800
_counter = itertools.count()


@pytest.fixture(scope="module")
def bases(tmp_path_factory) -> dict[str, tuple[Path, dict]]:
    return base_files(tmp_path_factory.mktemp("fuzz-base"))


@pytest.fixture(scope="module")
def cases_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz-cases")


def _write_case(folder: Path, base: Path, m: Mutation) -> Path:
    data = base.read_bytes()
    section = parameter_section(data) if base.suffix == ".c3d" else None
    name = base.name if base.stem.startswith("p0") else f"case{next(_counter)}{base.suffix}"
    sub = folder / f"c{next(_counter)}"
    sub.mkdir()
    path = sub / name
    path.write_bytes(m.apply(data, section))
    return path


def _fuzz(worker, folder, base: Path, options: dict, fmt: str, kinds, n: int) -> list[str]:
    failures: list[str] = []

    @settings(
        max_examples=n,
        derandomize=True,
        deadline=None,
        database=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(m=mutations(kinds))
    def run(m: Mutation) -> None:
        path = _write_case(folder, base, m)
        answer = worker.run({"kind": "read", "path": str(path), "format": fmt, "options": options})
        problem = judge(answer, path)
        if problem:
            failures.append(f"{fmt} {m}: {problem}")

    run()
    return failures


def _kinds(fmt: str) -> tuple[str, ...]:
    return BINARY_KINDS if fmt == "c3d" else TEXT_KINDS


@pytest.mark.parametrize("fmt", FORMATS)
def test_mutated_files_read_or_fail_with_one_line(fmt, worker, bases, cases_dir):
    base, options = bases[fmt]
    failures = _fuzz(worker, cases_dir, base, options, fmt, _kinds(fmt), DEFAULT_CASES)
    assert not failures, "\n".join(failures[:20])


@pytest.mark.slow
@pytest.mark.parametrize("fmt", FORMATS)
def test_mutated_files_long_run(fmt, worker, bases, cases_dir, request):
    if "slow" not in (request.config.option.markexpr or ""):
        pytest.skip("the long fuzz run: select it with -m slow")
    base, options = bases[fmt]
    failures = _fuzz(worker, cases_dir, base, options, fmt, _kinds(fmt), SLOW_CASES)
    assert not failures, "\n".join(failures[:20])


def test_mutated_real_cmu_bvh(worker, mocap_dir, cases_dir):
    path = mocap_dir / "cmu-mocap" / "115_01.bvh"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    failures = _fuzz(worker, cases_dir, path, {}, "bvh", TEXT_KINDS, 30)
    assert not failures, "\n".join(failures[:20])


def test_base_files_are_valid(worker, bases):
    for fmt, (path, options) in bases.items():
        answer = worker.run({"kind": "read", "path": str(path), "format": fmt, "options": options})
        assert answer["status"] == "ok", (fmt, answer)


# ---------------------------------------------------------------------------------------------
# Deep and wide BVH hierarchies


def _hierarchy(depth: int, width: int) -> str:
    lines = [
        "HIERARCHY",
        "ROOT Hips",
        "{",
        "OFFSET 0 0 0",
        "CHANNELS 3 Xposition Yposition Zposition",
    ]
    for k in range(width):
        lines += [f"JOINT W{k}", "{", "OFFSET 1 0 0", "End Site", "{", "OFFSET 0 1 0", "}", "}"]
    for k in range(depth):
        lines += [f"JOINT D{k}", "{", "OFFSET 0 0.01 0", "CHANNELS 1 Zrotation"]
    lines += ["}"] * (depth + 1)
    channels = 3 + depth
    lines += ["MOTION", "Frames: 3", "Frame Time: 0.01"] + [" ".join(["1"] * channels)] * 3
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("depth", "width"), [(1500, 0), (6000, 0), (0, 2000), (0, 20_000), (3000, 3000)]
)
def test_deep_and_wide_bvh(worker, cases_dir, depth, width):
    path = cases_dir / f"tree_{depth}_{width}.bvh"
    path.write_text(_hierarchy(depth, width))
    for options in ({}, {"point_map": {"l_shoulder": "Hips"}, "units": "m"}):
        answer = worker.run(
            {"kind": "read", "path": str(path), "format": "bvh", "options": options}
        )
        assert judge(answer, path) is None, answer


# ---------------------------------------------------------------------------------------------
# The command line: one line on stderr and exit 2, or a summary and exit 0


def _cli_args(fmt: str, path: Path, segment: str) -> list[str]:
    args = ["inspect", "--format", fmt, "--segment", segment]
    if fmt == "csv":
        args += [
            "--frame-rate",
            "100",
            "--columns",
            "r_shoulder=sx,sy,sz;r_elbow=ex,ey,ez;r_wrist=wx,wy,wz",
        ]
    return [*args, str(path)]


@pytest.mark.parametrize("fmt", FORMATS)
def test_inspect_on_mutated_files(fmt, worker, bases, cases_dir):
    base, _ = bases[fmt]
    failures: list[str] = []

    @settings(
        max_examples=12,
        derandomize=True,
        deadline=None,
        database=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(m=mutations(_kinds(fmt)))
    def run(m: Mutation) -> None:
        path = _write_case(cases_dir, base, m)
        for segment in ("auto", "speed"):
            answer = worker.run({"kind": "cli", "argv": _cli_args(fmt, path, segment)})
            problem = judge_cli(answer, path)
            if problem:
                failures.append(f"{fmt} {segment} {m}: {problem}")

    run()
    assert not failures, "\n".join(failures[:20])


def test_inspect_entry_point_in_its_own_process(bases, cases_dir):
    """The installed entry point (``python -m eigenmotion.cli``), not the in-process main."""
    base, _ = bases["bvh"]
    text = base.read_text()
    path = cases_dir / "offset_far.bvh"
    path.write_text(text.replace("OFFSET", "OFFSET 1e35 0 0 #", 1).replace("#", "", 1))
    for target in (path, cases_dir / "missing.bvh"):
        run = subprocess.run(
            [sys.executable, "-m", "eigenmotion.cli", *_cli_args("bvh", target, "auto")],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert run.returncode == 2, run.stderr
        assert len(run.stderr.splitlines()) == 1 and target.name in run.stderr
        assert "Traceback" not in run.stderr
