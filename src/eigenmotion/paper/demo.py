"""``eigenmotion demo``: the paper's experiments end to end on the embedded (synthetic) data set.

Writes ``metrics.json`` (the contract keys plus extras), ``report.md``,
``figures/*.png`` and ``task.mp4`` into a result folder that appears only when complete.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion import __version__, synthetic
from eigenmotion.evaluate.report import ResultDir, write_json
from eigenmotion.paper import experiments as ex
from eigenmotion.paper.report import write_figures, write_report
from eigenmotion.prepare import robot_scaled
from eigenmotion.robot.model import RobotModel, default_robot
from eigenmotion.sim.targets import task_targets
from eigenmotion.sim.task import TaskParams, TaskResult, run_task


@dataclass(frozen=True)
class DemoOptions:
    """Options of the demo.

    Attributes:
        seed: seed of the synthetic demonstrator.
        video: render ``task.mp4``.
        force: replace an existing result folder.
        video_fps: frames per second of the video.
        experiments: settings of the experiments and of the task's targets (``npc`` ...).
    """

    seed: int = 0
    video: bool = True
    force: bool = False
    video_fps: int = 30
    experiments: ex.ExperimentConfig = field(default_factory=ex.ExperimentConfig)


class _Progress:
    """Numbered progress lines on stderr: ``[2/6] reaching experiment ...``."""

    def __init__(self, steps: int, stream: Any = None) -> None:
        self.steps, self.k = steps, 0
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()

    def step(self, text: str) -> None:
        self.k += 1
        self(f"[{self.k}/{self.steps}] {text}")

    def __call__(self, text: str) -> None:
        print(f"{time.perf_counter() - self.t0:6.1f} s  {text}", file=self.stream, flush=True)


def _errors(comparison: ex.Comparison, names: tuple[str, ...], kind: str) -> dict[str, float]:
    attr = {"position": "position", "velocity": "velocity"}[kind]
    return {n: getattr(comparison.errors[n], attr) for n in names}


def _per_axis(comparison: ex.Comparison, kind: str) -> dict[str, list[float]]:
    attr = f"{kind}_per_axis"
    return {n: getattr(e, attr).tolist() for n, e in comparison.errors.items()}


def build_metrics(
    dataset: str,
    reaching: ex.ReachingResult,
    moving: ex.MovingResult,
    task: TaskResult,
    timings: dict[str, float],
    npc: int,
) -> dict[str, Any]:
    """metrics.json: the contract keys, then extras (per-axis values, extra method variants)."""
    hand_methods = ("EM", "EM-VDM", "VSDH", "MJ")
    elbow_methods = ("EEA", "EEA-VDM", "VSDH")
    ev = reaching.explained_variance
    return {
        "dataset": dataset,
        "synthetic": True,
        "explained_variance": {
            "npc": npc,
            "mean": ev["mean"],
            "min": ev["min"],
            "moving_mean": moving.explained_variance["mean"],
            "moving_min": moving.explained_variance["min"],
        },
        "reach": {
            "rms_hand_position_m": _errors(reaching.hands, hand_methods, "position"),
            "rms_hand_velocity_mps": _errors(reaching.hands, hand_methods, "velocity"),
            "rms_elbow_position_m": _errors(reaching.elbows, elbow_methods, "position"),
            "rms_elbow_velocity_mps": _errors(reaching.elbows, elbow_methods, "velocity"),
            "rms_hand_position_per_axis_m": _per_axis(reaching.hands, "position"),
            "rms_hand_velocity_per_axis_mps": _per_axis(reaching.hands, "velocity"),
            "rms_elbow_position_per_axis_m": _per_axis(reaching.elbows, "position"),
            "rms_elbow_velocity_per_axis_mps": _per_axis(reaching.elbows, "velocity"),
            "extra_methods": {
                "rms_hand_position_m": {n: e.position for n, e in reaching.hands.errors.items()},
                "rms_elbow_position_m": {n: e.position for n, e in reaching.elbows.errors.items()},
            },
            "train_labels": list(reaching.train_labels),
            "test_label": reaching.test_label,
            "vsdh_stiffness_N_per_m": reaching.vsdh_stiffness,
        },
        "move": {
            "rms_elbow_position_m": _errors(moving.elbows, elbow_methods, "position"),
            "rms_elbow_position_per_axis_m": _per_axis(moving.elbows, "position"),
            "rms_hand_position_m": _errors(moving.hands, elbow_methods, "position"),
            "n_trials": moving.n_trials,
        },
        "task": {
            k: (bool(v) if isinstance(v, (bool, np.bool_)) else float(v))
            for k, v in task.metrics.items()
        },
        "wall_time_s": timings,
        "version": __version__,
    }


def run_demo(
    out: str | Path,
    options: DemoOptions | None = None,
    robot: RobotModel | None = None,
    task_params: TaskParams | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run every experiment and write the result folder ``out``; returns the metrics.

    The task's targets are built around the ball of ``task_params`` (default :class:`TaskParams`),
    the ball the plant simulates.

    Raises:
        InputError: ``out`` exists (without ``force``).
    """
    options = options or DemoOptions()
    config = options.experiments
    params = task_params or TaskParams()
    ball = params.world.ball
    steps = 6 if options.video else 5
    prog = _Progress(steps) if progress is None else None
    say = prog if prog is not None else progress
    step = prog.step if prog is not None else progress
    timings: dict[str, float] = {}
    t_all = time.perf_counter()
    with ResultDir(out, force=options.force) as result:
        step(f"synthetic data set (seed {options.seed}): 27 reaches, 20 ball moves, robot-scaled")
        t = time.perf_counter()
        robot = robot or default_robot()
        reach = robot_scaled(robot, synthetic.reaching_trials(options.seed))
        move = robot_scaled(robot, synthetic.moving_trials(options.seed))
        timings["data"] = time.perf_counter() - t

        step("reaching: EM, EM-VDM, VSDH, MJ against the held-out centre target")
        t = time.perf_counter()
        reaching = ex.reaching_experiment(robot, reach, config, progress=say)
        timings["reaching"] = time.perf_counter() - t

        step("moving: EEA, EEA-VDM, VSDH against the mean moving trial")
        t = time.perf_counter()
        moving = ex.moving_experiment(robot, move, reaching.vsdh_stiffness, config, say)
        timings["moving"] = time.perf_counter() - t

        step(
            "task: reach -> grasp -> hold -> move -> hold in MuJoCo "
            f"(ball {2 * ball.radius:.2f} m, {ball.mass:.2f} kg)"
        )
        t = time.perf_counter()
        targets = task_targets(robot, reach, move, world=params.world, npc=config.npc)
        task = run_task(robot, targets, params)
        timings["task"] = time.perf_counter() - t
        say(
            f"task: {'succeeded' if task.metrics['success'] else 'FAILED'}; "
            f"grip {task.metrics['grip_force_mean_N']:.1f} N, ball path "
            f"{100 * task.metrics['ball_path_rms_m']:.1f} cm RMS"
        )

        step("figures and report")
        t = time.perf_counter()
        figures = write_figures(result.path / "figures", reaching, moving, task, targets)
        timings["figures"] = time.perf_counter() - t

        video_note = "not rendered (video off)"
        if options.video:
            step("video: rendering task.mp4 offscreen")
            t = time.perf_counter()
            video_note = _render(
                robot, task, params, result.path / "task.mp4", options.video_fps, say
            )
            timings["video"] = time.perf_counter() - t
        timings["total"] = time.perf_counter() - t_all
        metrics = build_metrics(reach.dataset, reaching, moving, task, timings, config.npc)
        write_json(result.path / "metrics.json", metrics)
        write_report(
            result.path / "report.md",
            metrics,
            reaching,
            moving,
            task,
            figures,
            options,
            video_note,
            params,
        )
    return metrics


def _render(
    robot: RobotModel,
    task: TaskResult,
    params: TaskParams,
    path: Path,
    fps: int,
    say: Callable[[str], None],
) -> str:
    from eigenmotion.robot.scene import build_scene
    from eigenmotion.viz.video import RenderingUnavailable, render_task

    world = params.world
    model = build_scene(robot, world.ball, world.scene)
    log = task.log
    last = [0]

    def report(k: int, n: int) -> None:
        if k == n or k - last[0] >= max(n // 5, 1):
            last[0] = k
            say(f"video: frame {k}/{n}")

    try:
        render_task(
            model,
            robot.joint_names,
            log.times,
            log.q,
            log.ball_position,
            log.ball_quat,
            path,
            fps=fps,
            progress=report,
        )
    except RenderingUnavailable as exc:
        say(f"video skipped: {exc}")
        return f"skipped: {exc}"
    return f"task.mp4 ({fps} fps, 640x480, front-left view from above)"
