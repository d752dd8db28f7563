"""The command line: help, version, inspect, and one-line errors with exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eigenmotion import __version__
from eigenmotion.cli import main


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "eigenmotion.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def _openpose_file(tmp_path: Path, frames: int = 40) -> Path:
    t = np.linspace(0, 1, frames)[:, None]
    base = np.array(
        [
            0.25,
            0.1,
            0.7,
            -0.15,
            0.1,
            0.7,
            0.23,
            -0.07,
            0.85,
            -0.23,
            -0.07,
            0.85,
            0.23,
            -0.25,
            0.86,
            -0.12,
            -0.25,
            0.84,
        ]
    )
    rows = base + 0.1 * np.sin(3 * t) * np.r_[np.ones(12), np.zeros(6)]
    p = tmp_path / "trial1.txt"
    np.savetxt(p, rows)
    return p


def test_version_and_help() -> None:
    out = _run("--version")
    assert out.returncode == 0 and __version__ in out.stdout
    out = _run("--help")
    assert out.returncode == 0 and "inspect" in out.stdout
    for verb in ("inspect", "demo", "benchmark"):
        out = _run(verb, "--help")
        assert out.returncode == 0 and "--" in out.stdout, verb


def test_inspect_prints_per_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _openpose_file(tmp_path)
    assert main(["inspect", "--format", "openpose", str(p), str(p)]) == 0
    out = capsys.readouterr().out
    assert out.count("points (6)") == 2
    assert "points (6): l_shoulder l_elbow l_wrist r_shoulder r_elbow r_wrist" in out
    assert "frame rate: 30 Hz (assumed" in out
    assert "trials: 1" in out and "path length (l_wrist)" in out


def test_inspect_real_roag(roag_files: list[Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", "--format", "roag", str(roag_files[0])]) == 0
    out = capsys.readouterr().out
    assert "trials: 49 (segmentation: labels)" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["inspect", "--format", "roag", "/no/such/file.csv"], "/no/such/file.csv: no such file"),
        (["inspect", "--format", "nope", "x"], "invalid choice"),
        (["inspect", "--format", "csv", "x.csv"], "--format csv needs --columns and --frame-rate"),
        (["inspect", "--format", "bvh", "--frame-rate", "-3", "x"], "must be > 0"),
        (["inspect", "--format", "roag", "--point-map", "a=b", "x"], "fixed layout"),
        (["benchmark", "--format", "roag", "--data", "/no/such/dir"], "/no/such/dir"),
        (["benchmark", "--format", "roag", "--data", "x", "--jobs", "0"], "must be >= 1"),
        (["demo", "--seed", "-1"], "must be >= 0"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args: list[str], message: str) -> None:
    out = _run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], out.stderr
    assert "Traceback" not in out.stderr


def test_malformed_file_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "broken.txt"
    bad.write_text("1 2 3\n")
    out = _run("inspect", "--format", "openpose", str(bad))
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "broken.txt" in out.stderr and "expected 18 numbers" in out.stderr


def test_library_errors_name_parameters_and_the_cli_names_flags(tmp_path) -> None:
    from eigenmotion.cli_args import error_message, flag
    from eigenmotion.errors import InputError
    from eigenmotion.evaluate.report import ResultDir

    assert flag("out_dir") == "--out" and flag("participant_from") == "--participant-from"
    with pytest.raises(InputError) as caught:
        ResultDir(tmp_path)
    assert str(caught.value).startswith("`out_dir` ") and "--" not in str(caught.value)
    assert error_message(caught.value) == (
        f"--out {tmp_path}: already exists (use --force to replace it)"
    )
    plain = InputError("x.csv: line 3: bad number `1e`")  # unknown names are left as they are
    assert error_message(plain) == "x.csv: line 3: bad number `1e`"
