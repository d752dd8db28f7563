"""Result folders written under a hidden temporary name and renamed into place when complete.

Guarantees:

* Nothing half written: files go to ``.NAME.<random>`` next to the target; an error or Ctrl-C
  removes it; success renames it to ``NAME``.
* No result folder is replaced without ``force``, even one that appears while the run is going:
  the final rename is atomic and refuses an existing target (Linux ``renameat2`` with
  ``RENAME_NOREPLACE``; elsewhere a check just before ``os.rename``). If the target appeared, the
  results go to the next free ``NAME-2``, ``NAME-3`` ... and the error says where.
* A user's file is never deleted: a target that is a file is refused even with ``force``.
* Temporary folders of killed runs are cleaned by later runs: each holds a marker with its
  process id and host, and a folder whose process is gone is removed (a folder set aside while
  replacing a result is put back if the replacement never landed).
* Every file-system problem (a file in the path, a read-only or full disk, no permission, a
  symbolic link loop) is an :class:`~eigenmotion.errors.InputError` of one line naming the result folder (``out_dir``, the ``--out`` flag).
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import shutil
import socket
import stat
import sys
import tempfile
from pathlib import Path
from types import TracebackType

from eigenmotion.errors import InputError

MARKER = ".eigenmotion-run.json"
_RENAME_NOREPLACE = 1
_AT_FDCWD = -100


def _os_problem(err: OSError) -> str:
    if err.errno == errno.ELOOP:
        return "symbolic link loop"
    if err.errno in (errno.ENOTDIR, errno.EEXIST) and err.filename:
        return f"{err.filename} is a file, not a folder"
    return os.strerror(err.errno) if err.errno else str(err)


def out_error(out: str | Path, err: OSError) -> InputError:
    """The one-line error for a file-system problem with the result folder ``out``."""
    return InputError(f"`out_dir` {out}: {_os_problem(err)}")


def out_path(value: str | None, stem: str) -> Path:
    """The result folder (``--out``): ``value``, or a new ``./stem[-N]`` when not given.

    Raises:
        InputError: ``value`` is empty or blank.
    """
    if value is None:
        return default_out_dir(stem)
    if not value.strip():
        raise InputError("`out_dir` is empty: give a folder name")
    if "\x00" in value:
        raise InputError(f"`out_dir` {value!r}: contains a NUL byte")
    return Path(value)


def default_out_dir(stem: str, cwd: Path | None = None) -> Path:
    """A new folder name in ``cwd``: ``stem``, else ``stem-2``, ``stem-3``, ..."""
    base = (cwd or Path.cwd()) / stem
    if not os.path.lexists(base):
        return base
    k = 2
    while os.path.lexists(base.parent / f"{stem}-{k}"):
        k += 1
    return base.parent / f"{stem}-{k}"


def rename_no_replace(source: Path, target: Path) -> None:
    """Rename ``source`` to ``target`` atomically, failing with ``FileExistsError`` if ``target``
    exists (as a file, or a folder, empty or not)."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        fn = getattr(libc, "renameat2", None)
        if fn is not None:
            r = fn(
                _AT_FDCWD, os.fsencode(source), _AT_FDCWD, os.fsencode(target), _RENAME_NOREPLACE
            )
            if r == 0:
                return
            code = ctypes.get_errno()
            if code not in (errno.ENOSYS, errno.EINVAL):  # EINVAL: file system without the flag
                raise OSError(code, os.strerror(code), str(target))
    if os.path.lexists(target):
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(target))
    os.rename(source, target)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _mark(folder: Path, kind: str) -> None:
    info = {"pid": os.getpid(), "host": socket.gethostname(), "kind": kind}
    (folder / MARKER).write_text(json.dumps(info))


def clean_stale(parent: Path, name: str) -> list[Path]:
    """Remove ``.name.*`` folders left by killed runs in ``parent``; returns what was handled.

    Only folders with our marker, from this host, whose process is gone, are touched. A folder
    set aside while replacing ``name`` is renamed back when ``name`` is missing.
    """
    handled = []
    try:
        entries = list(parent.glob(f".{name}.*"))
    except OSError:
        return handled
    for folder in entries:
        try:
            info = json.loads((folder / MARKER).read_text())
            pid, host, kind = int(info["pid"]), str(info["host"]), str(info["kind"])
        except (OSError, ValueError, KeyError, TypeError):
            continue  # not ours
        if host != socket.gethostname() or _alive(pid):
            continue
        try:
            if kind == "replaced" and not os.path.lexists(parent / name):
                (folder / MARKER).unlink()
                rename_no_replace(folder, parent / name)
            else:
                shutil.rmtree(folder)
            handled.append(folder)
        except OSError:
            continue
    return handled


class ResultDir:
    """A result folder written under a temporary name and renamed into place when complete.

    Use as a context manager: files go into :attr:`path` (the temporary folder); on success the
    folder is renamed to ``final`` (see the module docstring); on error or Ctrl-C the temporary
    folder is removed. File-system errors inside the block become one-line InputErrors.
    """

    def __init__(self, final: str | Path, force: bool = False) -> None:
        self.given = str(final)
        if not self.given.strip():
            raise InputError("`out_dir` is empty: give a folder name")
        self.force = force
        try:
            self.final = Path(os.path.abspath(final))
            self._check_target()
            self.final.parent.mkdir(parents=True, exist_ok=True)
            clean_stale(self.final.parent, self.final.name)
            self.path = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.", dir=self.final.parent))
            _mark(self.path, "partial")
        except OSError as err:
            raise out_error(self.given, err) from None
        except (RuntimeError, ValueError) as err:  # embedded NUL, resolution loops
            raise InputError(f"`out_dir` {self.given}: {err}") from None

    def _check_target(self) -> None:
        if os.path.lexists(self.final):
            if not self.final.is_dir() or self.final.is_symlink():
                raise InputError(
                    f"`out_dir` {self.given}: exists and is not a folder (it is never replaced)"
                )
            if not self.force:
                raise InputError(
                    f"`out_dir` {self.given}: already exists (use `force` to replace it)"
                )
        else:
            for parent in self.final.parents:
                if os.path.lexists(parent):
                    try:
                        is_dir = stat.S_ISDIR(os.stat(parent).st_mode)
                    except OSError as err:
                        raise out_error(self.given, err) from None
                    if not is_dir:
                        raise InputError(
                            f"`out_dir` {self.given}: {parent} is a file, not a folder"
                        )
                    break

    def __enter__(self) -> ResultDir:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            if isinstance(exc, OSError) and not isinstance(exc, InputError):
                raise out_error(self.given, exc) from None
            return
        try:
            (self.path / MARKER).unlink(missing_ok=True)
            self._publish()
        except OSError as err:
            shutil.rmtree(self.path, ignore_errors=True)
            raise out_error(self.given, err) from None

    def _publish(self) -> None:
        try:
            rename_no_replace(self.path, self.final)
            return
        except FileExistsError:
            pass
        if self.force and self.final.is_dir() and not self.final.is_symlink():
            aside = Path(tempfile.mkdtemp(prefix=f".{self.final.name}.", dir=self.final.parent))
            os.rmdir(aside)
            os.rename(self.final, aside)
            _mark(aside, "replaced")  # put back by a later run if this one is killed now
            try:
                rename_no_replace(self.path, self.final)
            except FileExistsError:  # yet another folder appeared: keep it, and ours elsewhere
                pass
            else:
                shutil.rmtree(aside, ignore_errors=True)
                return
            shutil.rmtree(aside, ignore_errors=True)
        alternative = default_out_dir(self.final.name, self.final.parent)
        rename_no_replace(self.path, alternative)
        raise InputError(
            f"`out_dir` {self.given}: appeared while the run was going and was not replaced "
            f"(use `force` to replace it); the results are in {alternative}"
        )


__all__ = ["MARKER", "ResultDir", "clean_stale", "default_out_dir", "out_path", "rename_no_replace"]
