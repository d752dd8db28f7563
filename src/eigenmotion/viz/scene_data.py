"""Motion data of the result folders for the viewer: ``scene.npz`` (demo), ``paths.npz`` (benchmark).

Both are plain ``.npz`` archives (strings as unicode arrays, read with ``allow_pickle=False``).

``DIR/scene.npz`` of ``eigenmotion demo``: the task as simulated and the reaching comparison::

    t (N,) s; q (N, n) rad; joint_names (n,); point_names (P,); targets (N, P, 3) m (the springs'
    commanded points); points (N, P, 3) m (the robot's points); ball_position (N, 3) m;
    ball_quat (N, 4) (w, x, y, z); ball_radius () m; phase (N,) index into phase_names;
    reach_methods (M,) (first "HM", the held-out human trial); reach_points ("hand", "elbow");
    reach_paths (M, 2, f, 3) m, NaN where a method has no curve of that point; reach_durations (M,) s;
    reach_shown (M,) bool, the methods shown at first (not the variants named "X (...)").

``DIR/paths.npz`` of ``eigenmotion benchmark``: every test's human and predicted arm::

    arm, participant, protocol, label (K,) of each test; duration (K,) s; methods (M,) (first
    "human"); points ("shoulder", "elbow", "wrist"); paths (K, M, 3, f, 3) m, float32, NaN where a
    method failed; shown (M,) bool, the methods shown at first.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import DataFormatError

SCENE_FILE = "scene.npz"
PATHS_FILE = "paths.npz"
REACH_POINTS = ("hand", "elbow")
ARM_POINTS = ("shoulder", "elbow", "wrist")
HUMAN = "human"


@dataclass(frozen=True, eq=False)
class PathSet:
    """Human and method curves of one test on normalised time.

    Attributes:
        title: what the test is (e.g. ``"p01/r leave-one-target-out 25"``).
        duration: the test's duration, s (the curves span it uniformly).
        points: point names of the curves (e.g. ``("shoulder", "elbow", "wrist")``).
        paths: method -> ``(len(points), f, 3)`` m; NaN rows where the method has no curve.
        reference: the method that is the human (``"human"`` or ``"HM"``).
        shown: the methods to show at first (the others start hidden).
    """

    title: str
    duration: float
    points: tuple[str, ...]
    paths: dict[str, np.ndarray]
    reference: str
    shown: tuple[str, ...] = ()


def _save(path: Path, arrays: Mapping[str, Any]) -> Path:
    tmp = path.with_name(path.name + ".part.npz")
    np.savez_compressed(tmp, **arrays)
    tmp.replace(path)
    return path


def load_npz(path: str | Path, required: Sequence[str]) -> dict[str, np.ndarray]:
    """All arrays of an ``.npz`` without pickle; ``DataFormatError`` if unreadable or a key is missing."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError) as exc:
        raise DataFormatError(path, f"not a readable .npz archive ({exc})") from exc
    missing = [k for k in required if k not in data]
    if missing:
        raise DataFormatError(path, f"missing array(s) {', '.join(missing)}")
    return data


def _curve_stack(
    curves: Sequence[Mapping[str, tuple[np.ndarray, float]]], methods: Sequence[str], f: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(M, len(curves), f, 3)`` paths (NaN where absent) and ``(M,)`` durations."""
    paths = np.full((len(methods), len(curves), f, 3), np.nan)
    durations = np.full(len(methods), np.nan)
    for j, per_method in enumerate(curves):
        for i, m in enumerate(methods):
            if m in per_method:
                c, d = per_method[m]
                paths[i, j] = np.asarray(c, dtype=float).reshape(f, 3)
                durations[i] = d
    return paths, durations


def save_demo_scene(
    path: str | Path, robot: Any, task: Any, reaching: Any, ball_radius: float
) -> Path:
    """Write ``scene.npz`` from the demo's robot, ``TaskResult``, ``ReachingResult`` and ball
    radius (m).

    The reaching curves are the left hand's and left elbow's (``reaching.hands`` /
    ``reaching.elbows``: method -> ``((f, 3) m, duration s)``, including ``"HM"``).
    """
    from eigenmotion.sim.task import PHASES

    log = task.log
    hands, elbows = reaching.hands.curves, reaching.elbows.curves
    methods = ["HM", *[m for m in (*hands, *elbows) if m != "HM"]]
    methods = list(dict.fromkeys(methods))
    f = len(next(iter(hands.values()))[0])
    paths, durations = _curve_stack([hands, elbows], methods, f)
    return _save(
        Path(path),
        {
            "t": np.asarray(log.times, float),
            "q": np.asarray(log.q, float),
            "joint_names": np.array(robot.joint_names, dtype=str),
            "point_names": np.array(log.point_names, dtype=str),
            "targets": np.asarray(log.targets, float),
            "points": np.asarray(log.points, float),
            "ball_position": np.asarray(log.ball_position, float),
            "ball_quat": np.asarray(log.ball_quat, float),
            "ball_radius": np.array(float(ball_radius)),
            "phase": np.asarray(log.phase, int),
            "phase_names": np.array(PHASES, dtype=str),
            "reach_methods": np.array(methods, dtype=str),
            "reach_points": np.array(REACH_POINTS, dtype=str),
            "reach_paths": paths,
            "reach_durations": durations,
            "reach_shown": np.array(["(" not in m for m in methods]),
        },
    )


def load_demo_reach(data: Mapping[str, np.ndarray]) -> PathSet:
    """The reaching comparison of a loaded ``scene.npz`` as a :class:`PathSet`."""
    methods = [str(m) for m in data["reach_methods"]]
    durations = np.asarray(data["reach_durations"], float)
    return PathSet(
        title="reaching test: left hand and elbow",
        duration=float(durations[0]),
        points=tuple(str(p) for p in data["reach_points"]),
        paths={m: np.asarray(data["reach_paths"][i], float) for i, m in enumerate(methods)},
        reference=methods[0],
        shown=_shown(methods, data.get("reach_shown")),
    )


def _shown(methods: Sequence[str], flags: np.ndarray | None) -> tuple[str, ...]:
    if flags is None or len(flags) != len(methods):
        return tuple(methods)
    return tuple(m for m, f in zip(methods, flags, strict=True) if f)


def save_benchmark_paths(
    path: str | Path, results: Sequence[Any], shown: Sequence[str] | None = None
) -> Path | None:
    """Write ``paths.npz`` from the benchmark's ``SplitResult`` list (those with ``curves``);
    ``shown``: the methods the viewer shows at first (default all; the human always).

    Returns the path, or ``None`` when no result carries curves.
    """
    kept = [r for r in results if getattr(r, "curves", None) is not None]
    if not kept:
        return None
    methods = [HUMAN, *dict.fromkeys(m for r in kept for m in r.curves.methods)]
    f = len(kept[0].curves.truth["wrist"])
    paths = np.full((len(kept), len(methods), len(ARM_POINTS), f, 3), np.nan, dtype=np.float32)
    for k, r in enumerate(kept):
        per_method = {HUMAN: r.curves.truth, **r.curves.methods}
        for i, m in enumerate(methods):
            if m in per_method:
                for j, p in enumerate(ARM_POINTS):
                    paths[k, i, j] = per_method[m][p]
    return _save(
        Path(path),
        {
            "arm": np.array([r.arm for r in kept], dtype=str),
            "participant": np.array([r.participant for r in kept], dtype=str),
            "protocol": np.array([r.protocol for r in kept], dtype=str),
            "label": np.array([r.label for r in kept], dtype=str),
            "duration": np.array([r.duration_s for r in kept], dtype=float),
            "methods": np.array(methods, dtype=str),
            "points": np.array(ARM_POINTS, dtype=str),
            "paths": paths,
            "shown": np.array([m == HUMAN or shown is None or m in shown for m in methods]),
        },
    )


PATHS_KEYS = ("arm", "participant", "protocol", "label", "duration", "methods", "points", "paths")


def load_benchmark_paths(path: str | Path) -> dict[str, dict[str, PathSet]]:
    """``paths.npz`` as arm (``participant/side``) -> ``"<protocol> <label>"`` -> :class:`PathSet`."""
    data = load_npz(path, PATHS_KEYS)
    methods = [str(m) for m in data["methods"]]
    points = tuple(str(p) for p in data["points"])
    shown = _shown(methods, data.get("shown"))
    paths = np.asarray(data["paths"], float)
    k = len(data["arm"])
    if paths.shape[:3] != (k, len(methods), len(points)) or paths.shape[-1] != 3:
        raise DataFormatError(
            path,
            f"paths has shape {paths.shape}, expected ({k}, {len(methods)}, {len(points)}, f, 3)",
        )
    out: dict[str, dict[str, PathSet]] = {}
    for i in range(k):
        arm, test = str(data["arm"][i]), f"{data['protocol'][i]} {data['label'][i]}"
        out.setdefault(arm, {})[test] = PathSet(
            title=f"{arm} {test}",
            duration=float(data["duration"][i]),
            points=points,
            paths={m: paths[i, j] for j, m in enumerate(methods)},
            reference=methods[0],
            shown=shown,
        )
    return out
