"""What the viewer shows, read from one of the three kinds of path.

- a ``trajectory.npz`` of ``eigenmotion generate`` (or a folder holding one): the robot playing
  q(t), its target points and, when present, the ball;
- a demo result folder (``scene.npz``): the task as simulated plus the reaching test's human vs
  generated hand and elbow paths;
- a benchmark result folder (``paths.npz``): per participant and test, the human's and each
  method's shoulder, elbow and wrist paths.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel
from eigenmotion.viewer.trajectory_file import (
    DEFAULT_BALL_RADIUS,
    TRAJECTORY_FILE,
    Motion,
    read_trajectory,
)
from eigenmotion.viz.scene_data import (
    PATHS_FILE,
    SCENE_FILE,
    PathSet,
    load_benchmark_paths,
    load_demo_reach,
    load_npz,
)

SCENE_KEYS = ("t", "q", "joint_names", "point_names", "targets", "reach_methods", "reach_paths")


@dataclass(frozen=True, eq=False)
class ViewContent:
    """Everything one ``eigenmotion view PATH`` shows.

    Attributes:
        kind: ``"trajectory"``, ``"demo"`` or ``"benchmark"``.
        source: the path given.
        motion: the robot's motion (``None`` for a benchmark: human data has no robot).
        path_sets: group (participant/arm, or ``"reaching"``) -> test -> :class:`PathSet`.
    """

    kind: str
    source: Path
    motion: Motion | None = None
    path_sets: dict[str, dict[str, PathSet]] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """The longest of the motion and the path sets, s."""
        spans = [float(self.motion.times[-1])] if self.motion is not None else []
        spans += [p.duration for g in self.path_sets.values() for p in g.values()]
        return max(spans, default=1.0)


def _demo(folder: Path, robot: RobotModel) -> ViewContent:
    data = load_npz(folder / SCENE_FILE, SCENE_KEYS)
    motion = Motion.from_arrays(
        folder / SCENE_FILE,
        times=data["t"],
        q=data["q"],
        joint_names=data["joint_names"],
        target_names=data["point_names"],
        targets=data["targets"],
        ball_position=data.get("ball_position"),
        ball_quat=data.get("ball_quat"),
        ball_radius=float(data.get("ball_radius", DEFAULT_BALL_RADIUS)),
    ).for_robot(robot)
    reach = load_demo_reach(data)
    return ViewContent("demo", folder, motion, {"reaching": {reach.title: reach}})


def load_content(path: str | Path, robot: RobotModel) -> ViewContent:
    """Read ``path`` (a ``trajectory.npz``, a demo or a benchmark result folder).

    Raises:
        InputError: the path is none of the three kinds, or its joints do not match ``robot``.
        DataFormatError: a file of the right name that cannot be read.
    """
    path = Path(path)
    if path.is_file():
        if path.suffix != ".npz":
            raise InputError(f"{path}: expected a trajectory .npz or a result folder")
        if path.name == SCENE_FILE:
            return _demo(path.parent, robot)
        if path.name == PATHS_FILE:
            return ViewContent("benchmark", path.parent, None, load_benchmark_paths(path))
        return ViewContent("trajectory", path, read_trajectory(path).for_robot(robot))
    if not path.is_dir():
        raise InputError(f"{path}: no such file or folder")
    if (path / SCENE_FILE).is_file():
        return _demo(path, robot)
    if (path / PATHS_FILE).is_file():
        return ViewContent("benchmark", path, None, load_benchmark_paths(path / PATHS_FILE))
    if (path / TRAJECTORY_FILE).is_file():
        return load_content(path / TRAJECTORY_FILE, robot)
    if (path / "metrics.json").is_file() or (path / "benchmark.json").is_file():
        raise InputError(
            f"{path}: a result folder without {SCENE_FILE} / {PATHS_FILE} (written by an older "
            "version); run the demo or benchmark again"
        )
    raise InputError(
        f"{path}: not a {TRAJECTORY_FILE}, a demo result folder ({SCENE_FILE}) or a benchmark "
        f"result folder ({PATHS_FILE})"
    )


def path_extent(
    motion: Motion | None, path_sets: Iterable[PathSet] = ()
) -> tuple[np.ndarray, float]:
    """Centre ``(3,)`` m and radius m of the motion's targets and the path sets' curves."""
    chunks = []
    if motion is not None and motion.targets is not None:
        chunks.append(motion.targets.reshape(-1, 3))
    for ps in path_sets:
        chunks += [p.reshape(-1, 3) for p in ps.paths.values()]
    pts = np.concatenate(chunks) if chunks else np.zeros((1, 3))
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        return np.zeros(3), 1.0
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return 0.5 * (lo + hi), max(0.5 * float(np.linalg.norm(hi - lo)), 0.3)
