"""The ``eigenmotion view`` verb: register it with :func:`add_view_verb`."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from eigenmotion.errors import InputError

DESCRIPTION = (
    "Serve a local web page (viser) that plays PATH: a trajectory.npz of `eigenmotion generate` "
    "(the robot playing q(t), its targets and the ball), a demo result folder (the task as "
    "simulated, the reaching test's human vs generated hand and elbow paths) or a benchmark "
    "result folder (pick a participant and a test: human vs each method). Binds 127.0.0.1 unless "
    "--host says otherwise."
)


def _port(value: str) -> int:
    try:
        port = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {value!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be 0..65535, got {value}")
    return port


def run(args: argparse.Namespace) -> int:
    """Run the verb for parsed ``args``."""
    from eigenmotion.robot.loader import default_robot, load_robot
    from eigenmotion.viewer.content import load_content

    robot = load_robot(args.robot) if args.robot else default_robot()
    content = load_content(args.path, robot)
    if args.mujoco:
        from eigenmotion.viewer.mujoco_view import view_in_mujoco

        return view_in_mujoco(content, robot)
    try:
        import viser  # noqa: F401
    except ImportError:
        raise InputError(
            "the browser viewer needs viser: pip install 'eigenmotion[viewer]'"
        ) from None
    from eigenmotion.viewer.app import ViewerOptions, serve

    return serve(content, robot, ViewerOptions(host=args.host, port=args.port), not args.no_browser)


def add_view_verb(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``view`` to the ``eigenmotion`` sub-parsers (sets ``func``); returns its parser."""
    p = subparsers.add_parser(
        "view",
        help="watch a trajectory, demo or benchmark result in the browser",
        description=DESCRIPTION,
    )
    p.add_argument(
        "path", type=Path, metavar="PATH", help="trajectory.npz, or a demo / benchmark folder"
    )
    p.add_argument(
        "--robot", metavar="CONFIG", help="robot point-map JSON (default: the built-in robot)"
    )
    p.add_argument(
        "--port", type=_port, default=8080, help="TCP port (default 8080; 0: any free port)"
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1: this machine only)",
    )
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument(
        "--mujoco", action="store_true", help="MuJoCo's native viewer instead (needs a display)"
    )
    p.set_defaults(func=run)
    return p
