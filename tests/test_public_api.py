"""``import eigenmotion``: the small public API, with the heavy parts imported on first use."""

from __future__ import annotations

import subprocess
import sys

import pytest

import eigenmotion
from eigenmotion.generate import EigenMotion, ElbowElevationModel, ObjectMotionModel
from eigenmotion.io import read_recording
from eigenmotion.robot import default_robot, load_robot

PUBLIC = {
    "EigenMotion": EigenMotion,
    "ElbowElevationModel": ElbowElevationModel,
    "ObjectMotionModel": ObjectMotionModel,
    "read_recording": read_recording,
    "load_robot": load_robot,
    "default_robot": default_robot,
}


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_top_level_names_are_the_library_objects(name: str) -> None:
    assert getattr(eigenmotion, name) is PUBLIC[name]
    assert name in eigenmotion.__all__ and name in dir(eigenmotion)


def test_types_and_errors_are_top_level() -> None:
    for name in ("Recording", "TrialSet", "Trajectory", "InputError", "DataFormatError"):
        assert name in eigenmotion.__all__ and hasattr(eigenmotion, name)


def test_unknown_names_are_attribute_errors() -> None:
    with pytest.raises(AttributeError, match="no_such_thing"):
        eigenmotion.no_such_thing  # noqa: B018


def test_pinocchio_is_imported_on_first_use_only() -> None:
    code = (
        "import sys, eigenmotion; before = 'pinocchio' in sys.modules; "
        "eigenmotion.default_robot; print(before, 'pinocchio' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
