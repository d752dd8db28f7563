#!/usr/bin/env python3
"""Set up a local virtual environment (``.venv``) if needed, then run the demo or the tests.

    python3 dev.py demo [ARGS...]   # installs eigenmotion, runs `eigenmotion demo ARGS...`
    python3 dev.py test [ARGS...]   # installs eigenmotion[dev,bench,viewer,cluster,ros,robots], runs `pytest ARGS...`

Needs only Python 3.11+ with venv and pip. Re-installs when pyproject.toml changes.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
EXTRAS = {"demo": "", "test": "[dev,bench,viewer,cluster,ros,robots]"}


def _bin(name: str) -> Path:
    sub = "Scripts" if os.name == "nt" else "bin"
    exe = ".exe" if os.name == "nt" else ""
    return VENV / sub / f"{name}{exe}"


def _ensure(extras: str) -> None:
    """Create ``.venv`` and install eigenmotion with ``extras`` unless already up to date."""
    if not _bin("python").exists():
        print(f"dev.py: creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    stamp = VENV / ".eigenmotion-installed"
    done = stamp.read_text().split() if stamp.exists() else []
    if done and done[0] == digest and (not extras or extras in done[1:]):
        return
    print(
        f"dev.py: installing eigenmotion{extras} into {VENV} (first run: a minute or two)",
        flush=True,
    )
    pip = [str(_bin("python")), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "--upgrade", "pip"], check=True)
    subprocess.run([*pip, "-e", f"{ROOT}{extras}"], check=True)
    kept = done[1:] if done and done[0] == digest else []
    stamp.write_text(" ".join([digest, *kept, extras]))


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in EXTRAS:
        print(__doc__.strip())
        return 2
    verb, rest = argv[0], argv[1:]
    _ensure(EXTRAS[verb])
    env = dict(os.environ, MPLBACKEND=os.environ.get("MPLBACKEND", "Agg"))
    if verb == "demo":
        cmd = [str(_bin("eigenmotion")), "demo", *rest]
    else:
        cmd = [str(_bin("python")), "-m", "pytest", *rest]
    return subprocess.run(cmd, cwd=ROOT, env=env).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
