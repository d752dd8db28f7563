"""The README's Python example runs, and its two commands are the ones dev.py and .ci/run use."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


@pytest.mark.slow
def test_python_example_runs(capsys) -> None:
    blocks = re.findall(r"```python\n(.*?)```", README, re.S)
    assert blocks, "README has a Python example"
    exec(compile(blocks[0], "README.md", "exec"), {})
    assert "l_elbow" in capsys.readouterr().out


def test_two_commands_and_ci() -> None:
    first = re.search(r"```sh\n(.*?)```", README, re.S).group(1).strip().splitlines()
    commands = [line.split("#")[0].strip() for line in first]
    assert commands == ["python3 dev.py demo", "python3 dev.py test"]
    assert "python3 dev.py test" in (ROOT / ".ci" / "run").read_text()
