"""Shared fixtures. Real-data tests read ``../shared/data/mocap`` and skip when it is absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parents[1]
MOCAP = Path(os.environ.get("EIGENMOTION_MOCAP", REPO.parent / "shared" / "data" / "mocap"))


@pytest.fixture(scope="session")
def robot():
    """The default 15-DOF upper body (immutable, shared by every test)."""
    from eigenmotion.robot.loader import default_robot

    return default_robot()


@pytest.fixture(scope="session")
def mocap_dir() -> Path:
    """The shared real-data folder; skips the test when it is absent."""
    if not MOCAP.is_dir():
        pytest.skip(f"real mocap data not found at {MOCAP} (set EIGENMOTION_MOCAP to its folder)")
    return MOCAP


@pytest.fixture(scope="session")
def roag_files(mocap_dir: Path) -> list[Path]:
    files = sorted((mocap_dir / "roag-imperial-mtl").glob("p0*_h_complete_data.csv"))
    if not files:
        pytest.skip(f"no ROAG files in {mocap_dir / 'roag-imperial-mtl'}")
    return files


@pytest.fixture(scope="session")
def openpose_files(mocap_dir: Path) -> list[Path]:
    files = sorted((mocap_dir / "human-assembly-openpose").glob("Task*/Human*/trial*.txt"))
    if not files:
        pytest.skip(f"no OpenPose files in {mocap_dir / 'human-assembly-openpose'}")
    return files


@pytest.fixture(scope="module")
def arm():
    """An exact 4-DOF right arm (:mod:`rigid_arm`)."""
    from eigenmotion.robot.arm import build_arm_model
    from eigenmotion.robot.mjcf import ArmParams
    from rigid_arm import LENGTHS

    return build_arm_model(ArmParams(*LENGTHS, "r", n_dof=4))


@pytest.fixture(scope="module")
def rigid(arm):
    """The benchmark's arm trials of the exact arm's reaches."""
    from eigenmotion.benchmark.data import ArmTrials
    from rigid_arm import rigid_reaches

    return ArmTrials("rig", "r", rigid_reaches(arm), None, ("made in the test",))


@pytest.fixture(scope="module")
def worker():
    """A fuzz worker: a child process that runs one case at a time with a time limit, so a
    crash or hang fails the case (``tests/fuzz_tools.py``)."""
    from fuzz_tools import Worker

    w = Worker()
    yield w
    w.stop()
