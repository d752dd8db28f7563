"""Sweeps of the task over conditions: the SPEC file, its runs and their results.

A SPEC is a TOML file with one ``[sweep]`` table. Axes (each a list, or a scalar for one value;
an axis not given keeps its default): ``ball_x``, ``ball_y``, ``ball_z`` (m, robot frame),
``ball_mass`` (kg), ``ball_radius`` (m), ``palm_friction``, ``placement_error`` (a list of
``[dx, dy, dz]`` m: the plan is made for the unperturbed pose and the ball is placed off it),
``perception_noise`` (m, σ of the observed centre), ``ft_noise`` (N, σ of the wrist F/T forces)
and ``seeds``. Options: ``zip`` (false: the product of the axes; true: the i-th values of every
axis form run i, all lists of one length), ``targets = "eigenmotion" | "minimum_jerk"``,
``mode = "closed_loop" | "paper"`` and ``robot`` (``"default"`` or a robot MJCF path).

Each run is independent and deterministic (every draw from its seed), so the results do not
depend on how the runs are spread over processes or machines.
"""

from __future__ import annotations

import itertools
import time
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import DivergenceError, InputError

#: Axis name -> (default, lowest, highest) for the scalar axes.
AXES: dict[str, tuple[float, float, float]] = {
    "ball_x": (0.40, -1.5, 1.5),
    "ball_y": (0.0, -1.5, 1.5),
    "ball_z": (0.20, -0.9, 1.5),
    "ball_mass": (0.28, 0.01, 5.0),
    "ball_radius": (0.15, 0.03, 0.3),
    "palm_friction": (0.8, 0.05, 2.0),
    "perception_noise": (0.0, 0.0, 0.05),
    "ft_noise": (0.0, 0.0, 10.0),
}
VECTOR_AXES = {"placement_error": ((0.0, 0.0, 0.0), 0.2)}
OPTIONS = {
    "targets": ("eigenmotion", "minimum_jerk"),
    "mode": ("closed_loop", "paper"),
}
RUN_KEYS = (
    "success",
    "ball_dropped",
    "failure",
    "grip_force_mean_N",
    "grip_force_min_N",
    "ball_path_rms_m",
    "hand_tracking_rms_m",
    "wall_s",
)


def _values(key: str, raw: Any, vector: bool = False) -> list:
    items = (
        raw
        if isinstance(raw, list) and (not vector or (raw and isinstance(raw[0], list)))
        else [raw]
    )
    if not items:
        raise InputError(f"SPEC key {key!r}: empty axis")
    out = []
    for v in items:
        if vector:
            ok = isinstance(v, list) and len(v) == 3
            ok = ok and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
            if not ok:
                raise InputError(f"SPEC key {key!r}: expected [dx, dy, dz] numbers, got {v!r}")
            limit = VECTOR_AXES[key][1]
            if not all(np.isfinite(x) and abs(x) <= limit for x in v):
                raise InputError(f"SPEC key {key!r}: {v} outside ±{limit} m")
            out.append(tuple(float(x) for x in v))
        elif key == "seeds":
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise InputError(f"SPEC key 'seeds': expected whole numbers >= 0, got {v!r}")
            out.append(int(v))
        else:
            if not isinstance(v, int | float) or isinstance(v, bool):
                raise InputError(f"SPEC key {key!r}: expected numbers, got {v!r}")
            _, lo, hi = AXES[key]
            if not (np.isfinite(v) and lo <= v <= hi):
                raise InputError(f"SPEC key {key!r}: {v} outside the physical range [{lo}, {hi}]")
            out.append(float(v))
    return out


def parse_spec(text: str, source: str = "SPEC") -> dict[str, Any]:
    """Parse a SPEC's TOML text into ``{"axes": {name: [values]}, "zip", "targets", "mode",
    "robot"}`` (defaults filled in).

    Raises:
        InputError: one line naming the key and what is wrong.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source}: not valid TOML ({exc})") from None
    extra = sorted(set(doc) - {"sweep"})
    if extra or not isinstance(doc.get("sweep"), dict):
        raise InputError(f"{source}: expected one [sweep] table, got keys {sorted(doc)}")
    table = doc["sweep"]
    known = {*AXES, *VECTOR_AXES, "seeds", "zip", "robot", *OPTIONS}
    unknown = sorted(set(table) - known)
    if unknown:
        raise InputError(f"SPEC key {unknown[0]!r}: unknown (known: {', '.join(sorted(known))})")
    spec: dict[str, Any] = {"zip": table.get("zip", False), "robot": table.get("robot", "default")}
    if not isinstance(spec["zip"], bool):
        raise InputError(f"SPEC key 'zip': expected true or false, got {spec['zip']!r}")
    if not isinstance(spec["robot"], str) or not spec["robot"]:
        raise InputError(f"SPEC key 'robot': expected 'default' or a path, got {spec['robot']!r}")
    for key, choices in OPTIONS.items():
        value = table.get(key, choices[0])
        if value not in choices:
            raise InputError(f"SPEC key {key!r}: expected one of {choices}, got {value!r}")
        spec[key] = value
    axes: dict[str, list] = {}
    for key, (default, _, _) in AXES.items():
        axes[key] = _values(key, table[key]) if key in table else [default]
    for key, (default, _) in VECTOR_AXES.items():
        axes[key] = _values(key, table[key], vector=True) if key in table else [default]
    axes["seeds"] = _values("seeds", table["seeds"]) if "seeds" in table else [0]
    if spec["zip"]:
        given = {k: len(v) for k, v in axes.items() if k in table and len(v) > 1}
        if len(set(given.values())) > 1:
            raise InputError(f"SPEC key 'zip': the axes need one length, got {given}")
    spec["axes"] = axes
    return spec


def read_spec(path: str | Path) -> dict[str, Any]:
    """:func:`parse_spec` of a file."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read ({exc})") from None
    return parse_spec(text, str(path))


def conditions(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """The runs' conditions (dicts of every axis value plus the options), in a fixed order."""
    axes = spec["axes"]
    names = list(axes)
    if spec["zip"]:
        n = max(len(v) for v in axes.values())
        rows = [
            tuple(axes[k][i] if len(axes[k]) > 1 else axes[k][0] for k in names) for i in range(n)
        ]
    else:
        rows = list(itertools.product(*(axes[k] for k in names)))
    options = {k: spec[k] for k in ("targets", "mode", "robot")}
    out = []
    for row in rows:
        cond = dict(zip(names, row, strict=True))
        cond["placement_error"] = list(cond["placement_error"])
        cond["seed"] = cond.pop("seeds")
        out.append({**cond, **options})
    return out


# -- one run (in a worker) -------------------------------------------------------------------------
_CACHE: dict[str, Any] = {}


def _models(robot_spec: str):
    """Robot, robot-scaled trials and the task's models fitted on them (cached per process)."""
    if robot_spec not in _CACHE:
        from eigenmotion import synthetic
        from eigenmotion.prepare import robot_scaled
        from eigenmotion.robot import default_robot, load_robot
        from eigenmotion.sim.targets import fit_task_models

        robot = default_robot() if robot_spec == "default" else load_robot(robot_spec)
        reach = robot_scaled(robot, synthetic.reaching_trials(seed=0))
        move = robot_scaled(robot, synthetic.moving_trials(seed=0))
        _CACHE[robot_spec] = (robot, reach, move, fit_task_models(reach, move))
    return _CACHE[robot_spec]


def run_condition(cond: dict[str, Any]) -> dict[str, Any]:
    """Simulate one condition; returns ``{"conditions": cond, **metrics}`` with the keys of
    :data:`RUN_KEYS` (``failure`` is ``"unreachable"``/``"colliding: ..."`` etc. when refused)."""
    from eigenmotion.robot.scene import BallParams
    from eigenmotion.sim.feasibility import check_request
    from eigenmotion.sim.observation import PerceptionParams
    from eigenmotion.sim.plant import PlantParams
    from eigenmotion.sim.targets import minimum_jerk_targets, task_targets
    from eigenmotion.sim.task import TaskParams, run_task
    from eigenmotion.sim.world import TaskWorld

    wall = time.perf_counter()
    robot, reach, move, models = _models(cond["robot"])
    plan = BallParams(position=(cond["ball_x"], cond["ball_y"], cond["ball_z"]))
    true = replace(
        plan,
        position=tuple(np.add(plan.position, cond["placement_error"])),
        mass=cond["ball_mass"],
        radius=cond["ball_radius"],
        friction=cond["palm_friction"],
    )
    row: dict[str, Any] = {"conditions": cond}
    try:
        check_request(robot, true)
        check_request(robot, plan)
        if cond["targets"] == "eigenmotion":
            targets = task_targets(robot, reach, move, TaskWorld(ball=plan), models=models)
        else:
            targets = minimum_jerk_targets(robot, TaskWorld(ball=plan))
        targets = replace(targets, ball=plan)
        params = TaskParams(
            mode=cond["mode"],
            world=TaskWorld(ball=true),
            plant=PlantParams(ft_noise=cond["ft_noise"], ft_seed=cond["seed"]),
            perception=PerceptionParams(noise=cond["perception_noise"], seed=cond["seed"]),
        )
        metrics = run_task(robot, targets, params).metrics
    except InputError as exc:
        metrics = {"success": False, "ball_dropped": False, "failure": str(exc)}
    except DivergenceError:
        metrics = {"success": False, "ball_dropped": False, "failure": "diverged"}
    for key in RUN_KEYS[:-1]:
        value = metrics.get(key, float("nan"))
        row[key] = float(value) if isinstance(value, float | np.floating) else value
    row["wall_s"] = time.perf_counter() - wall
    return row


def summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """``{"n", "n_success", "failures": {reason: count}}``."""
    failures: dict[str, int] = {}
    for r in runs:
        if not r["success"]:
            reason = str(r["failure"]).split(":")[0]
            failures[reason] = failures.get(reason, 0) + 1
    return {
        "n": len(runs),
        "n_success": sum(bool(r["success"]) for r in runs),
        "failures": failures,
    }
