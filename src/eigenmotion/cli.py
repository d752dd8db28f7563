"""The ``eigenmotion`` command line.

User errors (bad files, bad arguments) print one line ``eigenmotion: error: ...`` and exit with
status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from eigenmotion import __version__
from eigenmotion.cli_args import (
    EXIT_USAGE,
    Parser,
    add_reader_arguments,
    error_message,
    reader_options,
    whole_number,
)
from eigenmotion.errors import InputError, one_line


def _cmd_inspect(args: argparse.Namespace) -> int:
    from eigenmotion.io import read_recording
    from eigenmotion.summary import format_summary, summarise

    opts = reader_options(args)
    for i, path in enumerate(args.paths):
        rec = read_recording(path, args.format, **opts)
        if i:
            print()
        print(format_summary(rec, summarise(rec, args.segment)))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from eigenmotion.paper.demo import DemoOptions, run_demo
    from eigenmotion.result_dir import out_path

    out = out_path(args.out, "eigenmotion-demo")
    metrics = run_demo(out, DemoOptions(seed=args.seed, video=not args.no_video, force=args.force))
    task = metrics["task"]
    print(
        f"results in {out}: metrics.json, report.md, figures/, scene.npz"
        + ("" if args.no_video else ", task.mp4")
    )
    print(
        "reaching, left hand RMS (cm): "
        + ", ".join(
            f"{k} {100 * v:.1f}" for k, v in metrics["reach"]["rms_hand_position_m"].items()
        )
    )
    print(
        f"task: {'success' if task['success'] else 'FAILED'}, grip {task['grip_force_mean_N']:.1f} N, "
        f"total {metrics['wall_time_s']['total']:.0f} s"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every verb."""
    parser = Parser(
        prog="eigenmotion",
        description="Human-like dual-arm motion for humanoids: learn from motion capture, generate, "
        "control and evaluate (Shin & Kim, IEEE TIE 2015, and beyond).",
    )
    parser.add_argument("--version", action="version", version=f"eigenmotion {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=Parser)

    p = sub.add_parser(
        "inspect", help="summarise motion-capture files: trials, points, rate, statistics"
    )
    add_reader_arguments(p)
    p.add_argument(
        "--segment",
        choices=("auto", "labels", "speed", "none"),
        default="auto",
        help="how to find trials: file labels, speed onset/offset, or none (default: labels if any)",
    )
    p.add_argument("paths", nargs="+", metavar="PATH", help="files to read")
    p.set_defaults(func=_cmd_inspect)

    p = sub.add_parser(
        "demo",
        help="the paper's experiments end to end on the embedded (synthetic) data set",
        description="Fit the eigenmotion on the synthetic demonstrator's reaches and ball moves, "
        "compare EM, EM-VDM, VSDH and minimum jerk (Tables I-IV, Figs. 8-10), run the "
        "reach -> grasp -> move task in MuJoCo (Fig. 11) and write metrics.json, report.md, "
        "figures/, scene.npz (for eigenmotion view) and task.mp4.",
    )
    p.add_argument("--out", help="result folder (default: a new ./eigenmotion-demo[-N])")
    p.add_argument("--no-video", action="store_true", help="skip rendering task.mp4")
    p.add_argument(
        "--seed", type=whole_number(0), default=0, help="seed of the synthetic data set (default 0)"
    )
    p.add_argument("--force", action="store_true", help="replace an existing --out folder")
    p.set_defaults(func=_cmd_demo)

    from eigenmotion.benchmark.cli import add_benchmark_verb
    from eigenmotion.robot_cli import add_robot_verbs

    add_benchmark_verb(sub)
    add_robot_verbs(sub)
    from eigenmotion.viewer.cli import add_view_verb

    add_view_verb(sub)
    from eigenmotion.sim.sweep_cli import add_sweep_verb

    add_sweep_verb(sub)
    return parser


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """Warnings on the command line: one line each, ``eigenmotion: warning: ...``."""
    print(f"eigenmotion: warning: {one_line(str(message))}", file=sys.stderr)


def _error(message: str) -> None:
    print(f"eigenmotion: error: {one_line(message)}", file=sys.stderr)


def _run(argv: Sequence[str] | None) -> int:
    from eigenmotion.viz.video import choose_gl_backend

    choose_gl_backend()  # before anything imports mujoco
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return EXIT_USAGE
    return int(args.func(args) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``eigenmotion`` console script; returns the exit status.

    Bad input (:class:`InputError`) and a full disk or unwritable folder (:class:`OSError`) give
    one line and status 2; Ctrl-C, at any time, one line and status 130.
    """
    warnings.showwarning = _show_warning
    previous = signal.getsignal(signal.SIGINT)
    interrupted = _watch_interrupts()
    try:
        return _run(argv)
    except InputError as exc:
        _error(error_message(exc))
        return EXIT_USAGE
    except OSError as exc:
        where = one_line(str(exc.filename)) if exc.filename else "output"
        _error(f"{where}: {exc.strerror or exc}")
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("eigenmotion: interrupted", file=sys.stderr)
        return 130
    except Exception:
        # A Ctrl-C inside a C extension's import (numpy, scipy) surfaces as that import's
        # error ("initialization failed"): still an interruption, not a failure.
        if interrupted:
            print("eigenmotion: interrupted", file=sys.stderr)
            return 130
        raise
    finally:
        with contextlib.suppress(ValueError, TypeError):
            signal.signal(signal.SIGINT, previous)


def _watch_interrupts() -> list[bool]:
    """Note every SIGINT (then raise KeyboardInterrupt as Python does): a list that is non-empty
    once one arrived."""
    seen: list[bool] = []

    def handler(signum: int, frame: object) -> None:
        seen.append(True)
        raise KeyboardInterrupt

    with contextlib.suppress(ValueError):  # not the main thread: keep Python's handler
        signal.signal(signal.SIGINT, handler)
    return seen


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
