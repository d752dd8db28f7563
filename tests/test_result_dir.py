"""Result folders: atomic publication, never replacing without force, disk faults, signals."""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from eigenmotion.cli import main
from eigenmotion.errors import InputError
from eigenmotion.result_dir import MARKER, ResultDir, clean_stale, out_path, rename_no_replace

SRC = str(Path(__file__).resolve().parents[1] / "src")


def hidden(parent: Path, name: str) -> list[Path]:
    return sorted(parent.glob(f".{name}.*"))


def test_success_renames_and_leaves_nothing_hidden(tmp_path):
    out = tmp_path / "res"
    with ResultDir(out) as r:
        (r.path / "a.txt").write_text("x")
        assert r.path.parent == tmp_path and r.path.name.startswith(".res.")
    assert (out / "a.txt").read_text() == "x"
    assert not (out / MARKER).exists()
    assert hidden(tmp_path, "res") == []


def test_error_inside_removes_the_temporary_folder(tmp_path):
    with pytest.raises(ZeroDivisionError), ResultDir(tmp_path / "res") as r:
        (r.path / "a.txt").write_text("x")
        _ = 1 / 0
    assert not (tmp_path / "res").exists() and hidden(tmp_path, "res") == []


def test_existing_folder_needs_force_and_a_file_is_never_replaced(tmp_path):
    out = tmp_path / "res"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(InputError, match="already exists"):
        ResultDir(out)
    with ResultDir(out, force=True) as r:
        (r.path / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["new.txt"]
    user_file = tmp_path / "notes.txt"
    user_file.write_text("mine")
    with pytest.raises(InputError, match="exists and is not a folder"):
        ResultDir(user_file, force=True)
    assert user_file.read_text() == "mine"


@pytest.mark.parametrize("content", ["empty", "full", "file"])
def test_competing_writer_at_the_rename_is_never_replaced(tmp_path, content):
    out = tmp_path / "res"
    with pytest.raises(InputError, match="appeared while the run was going") as err:
        with ResultDir(out) as r:
            (r.path / "ours.txt").write_text("ours")
            if content == "file":
                out.write_text("theirs")
            else:
                out.mkdir()
                if content == "full":
                    (out / "theirs.txt").write_text("theirs")
    assert "res-2" in str(err.value) and "\n" not in str(err.value)
    if content == "file":
        assert out.read_text() == "theirs"
    else:
        assert [p.name for p in out.iterdir()] == ([] if content == "empty" else ["theirs.txt"])
    assert (tmp_path / "res-2" / "ours.txt").read_text() == "ours"
    assert hidden(tmp_path, "res") == []


def test_rename_no_replace_refuses_an_empty_folder(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    with pytest.raises(FileExistsError):
        rename_no_replace(a, b)
    assert a.is_dir() and b.is_dir()


def test_file_in_the_path_symlink_loop_and_empty_out(tmp_path):
    (tmp_path / "FILE").write_text("x")
    with pytest.raises(InputError, match=r"FILE is a file, not a folder"):
        ResultDir(tmp_path / "FILE" / "sub")
    (tmp_path / "loop1").symlink_to(tmp_path / "loop2")
    (tmp_path / "loop2").symlink_to(tmp_path / "loop1")
    with pytest.raises(InputError, match="symbolic link loop"):
        ResultDir(tmp_path / "loop1" / "sub")
    for blank in ("", "  "):
        with pytest.raises(InputError, match="`out_dir` is empty"):
            out_path(blank, "demo")
        with pytest.raises(InputError, match="`out_dir` is empty"):
            ResultDir(blank)


def _cli(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(argv)
    return rc, err.getvalue()


def test_cli_out_problems_are_one_line(tmp_path):
    weird = tmp_path / "a\nb"
    weird.mkdir()
    for out, message in ((str(weird), r"a\nb: already exists"), ("", "--out is empty")):
        rc, stderr = _cli(["demo", "--no-video", "--out", out])
        assert rc == 2 and len(stderr.splitlines()) == 1 and message in stderr, stderr


# ---------------------------------------------------------------------------------------------
# Disk faults: a read-only and a full file system (tmpfs, when the test may mount one)


@contextlib.contextmanager
def tmpfs(path: Path, options: str):
    path.mkdir()
    try:
        done = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
            capture_output=True,
            text=True,
            check=False,
        )
    except OSError as err:
        pytest.skip(f"cannot mount a tmpfs ({err})")
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs: {done.stderr.strip() or done.returncode}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def test_read_only_location(tmp_path):
    with tmpfs(tmp_path / "ro", "ro,size=1m") as ro:
        with pytest.raises(InputError, match=r"`out_dir` .*ro/res: Read-only file system"):
            ResultDir(ro / "res")


def test_full_disk_is_one_line_and_leaves_nothing(tmp_path):
    with tmpfs(tmp_path / "small", "size=64k") as small:
        with pytest.raises(InputError, match="No space left on device") as err:
            with ResultDir(small / "res") as r:
                (r.path / "big.bin").write_bytes(b"\0" * (1 << 20))
        assert "\n" not in str(err.value)
        assert sorted(p.name for p in small.iterdir()) == []


# ---------------------------------------------------------------------------------------------
# Signals: SIGKILL leaves a marked folder that later runs clean; SIGINT is one line, exit 130

# (Ctrl-C raises KeyboardInterrupt even where the suite runs with SIGINT ignored, as a shell's
# background job does: the CLI installs its own handler likewise.)
_WRITER = """
import signal, sys, time
from eigenmotion.result_dir import ResultDir
signal.signal(signal.SIGINT, signal.default_int_handler)
with ResultDir(sys.argv[1]) as r:
    (r.path / "part.txt").write_text("half")
    print("ready", flush=True)
    time.sleep(120)
"""


def _writer(out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": SRC}
    proc = subprocess.Popen(
        [sys.executable, "-c", _WRITER, str(out)], stdout=subprocess.PIPE, text=True, env=env
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    return proc


def test_sigkill_leaves_a_folder_that_the_next_run_cleans(tmp_path):
    out = tmp_path / "res"
    killed = _writer(out)
    alive = _writer(out)
    killed.kill()
    killed.wait()
    try:
        assert len(hidden(tmp_path, "res")) == 2
        with ResultDir(out) as r:
            (r.path / "done.txt").write_text("ok")
        left = hidden(tmp_path, "res")
        assert len(left) == 1  # the live writer's folder is not touched
        assert json.loads((left[0] / MARKER).read_text())["pid"] == alive.pid
        assert (out / "done.txt").is_file()
    finally:
        alive.kill()
        alive.wait()


def test_a_result_set_aside_by_a_killed_replacement_is_put_back(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    aside = tmp_path / ".res.abc123"
    aside.mkdir()
    (aside / "result.txt").write_text("previous")
    info = {"pid": dead.pid, "host": socket.gethostname(), "kind": "replaced"}
    (aside / MARKER).write_text(json.dumps(info))
    other = tmp_path / ".res.userstuff"
    other.mkdir()  # no marker: not ours, never touched
    assert clean_stale(tmp_path, "res") == [aside]
    assert (tmp_path / "res" / "result.txt").read_text() == "previous"
    assert not (tmp_path / "res" / MARKER).exists()
    assert other.is_dir()


def test_sigint_mid_run_removes_the_temporary_folder(tmp_path):
    out = tmp_path / "res"
    proc = _writer(out)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)
    assert proc.returncode != 0
    assert hidden(tmp_path, "res") == [] and not out.exists()


@pytest.mark.parametrize("delay", [0.3, 1.5])
def test_sigint_during_cli_start_up_is_one_line_and_130(tmp_path, delay):
    out = tmp_path / "demo"
    env = {**os.environ, "PYTHONPATH": SRC}
    entry = "import sys; from eigenmotion.cli import main; sys.exit(main())"  # the console script
    proc = subprocess.Popen(
        [sys.executable, "-c", entry, "demo", "--no-video", "--out", str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    lines = [x for x in stderr.splitlines() if "] " not in x]  # progress lines "[k/n] ..." aside
    assert lines == ["eigenmotion: interrupted"], stderr
    assert "Traceback" not in stderr
    assert hidden(tmp_path, "demo") == [] and not out.exists()
