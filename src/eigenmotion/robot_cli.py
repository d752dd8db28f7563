"""The ``robot check`` and ``generate`` verbs of the command line."""

from __future__ import annotations

import argparse
import importlib.util
from typing import Any

import numpy as np

from eigenmotion.errors import InputError

EXIT_PROBLEMS = 1


def _robot(path: str | None):
    from eigenmotion.robot.loader import default_robot, load_robot

    return default_robot() if path is None else load_robot(path)


def _cmd_robot_check(args: argparse.Namespace) -> int:
    from eigenmotion.robot.check import check_robot

    robot = _robot(args.config)
    result = check_robot(robot, seed=args.seed)
    print(f"{args.config}: {robot.config.name if robot.config else robot.description}")
    for line in result.facts:
        print(f"  {line}")
    for line in result.problems:
        print(f"problem: {line}")
    print("ok" if not result.problems else f"{len(result.problems)} problem(s)")
    return EXIT_PROBLEMS if result.problems else 0


def _triple(value: str) -> tuple[float, float, float]:
    try:
        x = tuple(float(v) for v in value.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {value!r}") from None
    if len(x) != 3 or not all(np.isfinite(x)):
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {value!r}")
    return x  # type: ignore[return-value]


def _mcap_available() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in ("mcap", "mcap_ros2"))


def _cmd_generate(args: argparse.Namespace) -> int:
    from eigenmotion.evaluate.report import ResultDir, write_json
    from eigenmotion.export import write_all
    from eigenmotion.motion import MotionRequest, generate_motion, read_points
    from eigenmotion.robot.scene import BallParams

    if args.goal is None and args.start is not None:
        raise InputError("--start needs --goal (or use --ball for the ball task)")
    if args.goal is not None and (args.ball is not None or args.radius is not None):
        raise InputError("give either --ball/--radius (ball task) or --start/--goal (a reach)")
    mcap = not args.no_mcap
    if mcap and not _mcap_available():
        raise InputError(
            "writing trajectory.mcap needs the mcap and mcap-ros2-support packages: "
            "pip install 'eigenmotion[ros]' (or pass --no-mcap)"
        )
    robot = _robot(args.robot)
    ball = None
    if args.goal is None:
        given = robot.placement.ball_radius if robot.placement else None
        radius = args.radius or given or BallParams().radius
        ball = BallParams(position=args.ball, radius=radius)
    request = MotionRequest(
        ball=ball,
        start=read_points(args.start) if args.start else None,
        goal=read_points(args.goal) if args.goal else None,
        simulate=args.simulate,
        fps=args.fps,
        seed=args.seed,
    )
    traj, metrics = generate_motion(robot, request, args.model)
    with ResultDir(args.out, force=args.force) as out:
        files = write_all(traj, out.path, mcap=mcap)
        summary: dict[str, Any] = {
            "robot": robot.config.path if robot.config else robot.description,
            "task": "ball" if ball is not None else "reach",
            "source": "MuJoCo" if args.simulate else "VDM, ideal servo",
            "duration_s": float(traj.t[-1]),
            "samples": len(traj.t),
            "joints": list(traj.joint_names),
        }
        if metrics:
            summary["task_metrics"] = metrics
        write_json(out.path / "summary.json", summary)
    names = ", ".join(f.name for f in files.values())
    print(
        f"{args.out}: {names}, summary.json ({len(traj.t)} samples at {traj.fps:g} Hz, "
        f"{traj.t[-1]:.2f} s, {len(traj.joint_names)} joints, from "
        f"{'MuJoCo' if args.simulate else 'the VDM with an ideal servo'})"
    )
    if metrics:
        print(
            f"task: {'success' if metrics['success'] else 'FAILED'}, grip "
            f"{metrics['grip_force_mean_N']:.1f} N, ball path {100 * metrics['ball_path_rms_m']:.1f} "
            "cm RMS"
        )
    return 0


def add_robot_verbs(subparsers: Any) -> None:
    """Register ``robot check`` and ``generate``."""
    from eigenmotion.cli_args import positive_float, whole_number

    p = subparsers.add_parser("robot", help="robot configs: check one")
    robot_sub = p.add_subparsers(dest="robot_verb", metavar="ACTION", parser_class=type(p))
    robot_sub.required = True
    c = robot_sub.add_parser(
        "check",
        help="load a robot config and check it (limits, Pinocchio vs MuJoCo, workspace, VDM)",
        description="Load CONFIG (TOML) and report one line per problem: rest pose inside the "
        "joint-limit margin, Pinocchio and MuJoCo disagreeing (mass matrix, points, F/T frames), "
        "coinciding points, the ball outside the hands' workspace, an unstable VDM settle. "
        "Exit status 0: no problem, 1: problems, 2: a bad config.",
    )
    c.add_argument("config", metavar="CONFIG", help="robot config (.toml)")
    c.add_argument("--seed", type=whole_number(0), default=0, help="seed of the random poses")
    c.set_defaults(func=_cmd_robot_check)

    g = subparsers.add_parser(
        "generate",
        help="generate a motion for a robot and export q(t) (npz, csv, ROS 2 mcap)",
        description="Generate the ball task (--ball/--radius, default: the robot's placed ball) "
        "or a reach (--start/--goal point files, JSON {point: [x, y, z]}) with an eigenmotion, "
        "turn it into joint angles with the VDM (ideal servo; --simulate: in MuJoCo) and write "
        "OUT/trajectory.npz, trajectory.csv, trajectory.mcap and summary.json.",
    )
    g.add_argument("--robot", metavar="CONFIG", help="robot config (default: the built-in robot)")
    g.add_argument(
        "--model",
        metavar="MODEL.npz",
        help="a saved eigenmotion (default: fitted on the embedded synthetic set)",
    )
    g.add_argument("--ball", type=_triple, metavar="X,Y,Z", help="ball centre, m (robot frame)")
    g.add_argument("--radius", type=positive_float, metavar="R", help="ball radius, m")
    g.add_argument("--start", metavar="FILE", help="start points (JSON; default: the rest pose)")
    g.add_argument("--goal", metavar="FILE", help="goal points (JSON)")
    g.add_argument(
        "--simulate", action="store_true", help="run it in MuJoCo, export what the robot did"
    )
    g.add_argument(
        "--fps", type=positive_float, default=100.0, help="export rate, Hz (default 100)"
    )
    g.add_argument("--seed", type=whole_number(0), default=0, help="seed of the synthetic data set")
    g.add_argument("--no-mcap", action="store_true", help="skip trajectory.mcap")
    g.add_argument("--out", required=True, help="result folder")
    g.add_argument("--force", action="store_true", help="replace an existing --out folder")
    g.set_defaults(func=_cmd_generate)
