"""The ``eigenmotion`` command line.

User errors (bad files, bad arguments) print one line ``eigenmotion: error: ...`` and exit with
status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from eigenmotion import __version__
from eigenmotion.errors import InputError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def _point_map(value: str | None) -> dict[str, str] | None:
    """``--point-map``: a JSON file ``{"l_elbow": "LeftForeArm", ...}`` or ``name=source,...``."""
    if value is None:
        return None
    path = Path(value)
    if path.suffix == ".json" or path.is_file():
        try:
            data = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"--point-map {value}: cannot read JSON ({exc})") from None
        if not isinstance(data, dict) or not all(isinstance(v, str) for v in data.values()):
            raise InputError(f"--point-map {value}: expected an object of point name -> name")
        return data
    out = {}
    for item in value.split(","):
        name, sep, source = item.partition("=")
        if not sep or not name.strip() or not source.strip():
            raise InputError(f"--point-map: expected name=source[,name=source...], got {item!r}")
        out[name.strip()] = source.strip()
    return out


def reader_options(args: argparse.Namespace) -> dict[str, Any]:
    """Reader keyword options from the common ``--format/--frame-rate/--units/--columns/--point-map``."""
    opts: dict[str, Any] = {}
    if args.format == "csv":
        from eigenmotion.io.csv import parse_column_map

        if not args.columns or args.frame_rate is None:
            raise InputError("--format csv needs --columns and --frame-rate")
        opts.update(columns=parse_column_map(args.columns), frame_rate=args.frame_rate)
        if args.units:
            opts["units"] = args.units
    else:
        if args.columns:
            raise InputError("--columns is only for --format csv")
        if args.frame_rate is not None:
            if args.format in ("bvh", "c3d"):
                raise InputError(f"--frame-rate: {args.format} files state their own frame rate")
            opts["frame_rate"] = args.frame_rate
        if args.units:
            if args.format not in ("bvh", "c3d"):
                raise InputError("--units is only for --format bvh, c3d or csv")
            opts["units"] = args.units
    point_map = _point_map(args.point_map)
    if point_map is not None:
        if args.format in ("roag", "openpose"):
            raise InputError(f"--point-map: {args.format} files have a fixed layout")
        opts["point_map"] = point_map
    return opts


def positive_float(value: str) -> float:
    """argparse type: a number > 0."""
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {value!r}") from None
    if not x > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value}")
    return x


def add_reader_arguments(p: argparse.ArgumentParser) -> None:
    """The reader options shared by every verb that reads files (``--format`` and friends)."""
    from eigenmotion.io import FORMATS

    p.add_argument("--format", required=True, choices=FORMATS, help="file format")
    p.add_argument(
        "--frame-rate", type=positive_float, help="sampling rate, Hz (csv; roag/openpose override)"
    )
    p.add_argument(
        "--units",
        choices=("m", "cm", "mm", "inch", "cmu", "auto"),
        help="length unit (bvh, c3d, csv)",
    )
    p.add_argument("--columns", help='csv column map: "r_wrist=wx,wy,wz;r_elbow=ex,ey,ez"')
    p.add_argument(
        "--point-map", help="our point name -> joint/marker: a JSON file or name=src,..."
    )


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
    from eigenmotion.evaluate.demo import DemoOptions, run_demo
    from eigenmotion.evaluate.report import default_out_dir

    out = Path(args.out) if args.out else default_out_dir("eigenmotion-demo")
    metrics = run_demo(out, DemoOptions(seed=args.seed, video=not args.no_video, force=args.force))
    task = metrics["task"]
    print(
        f"results in {out}: metrics.json, report.md, figures/"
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


def whole_number(minimum: int) -> Callable[[str], int]:
    """argparse type: a whole number >= ``minimum``."""

    def parse(value: str) -> int:
        try:
            n = int(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {value!r}") from None
        if n < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return n

    return parse


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every verb."""
    parser = _Parser(
        prog="eigenmotion",
        description="Human-like dual-arm motion for humanoids: learn from motion capture, generate, "
        "control and evaluate (Shin & Kim, IEEE TIE 2015, and beyond).",
    )
    parser.add_argument("--version", action="version", version=f"eigenmotion {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=_Parser)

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
        "figures/ and task.mp4.",
    )
    p.add_argument("--out", help="result folder (default: a new ./eigenmotion-demo[-N])")
    p.add_argument("--no-video", action="store_true", help="skip rendering task.mp4")
    p.add_argument(
        "--seed", type=whole_number(0), default=0, help="seed of the synthetic data set (default 0)"
    )
    p.add_argument("--force", action="store_true", help="replace an existing --out folder")
    p.set_defaults(func=_cmd_demo)

    for register in _EXTRA_VERBS:
        register(sub)
    return parser


def _add_benchmark(subparsers: Any) -> None:
    from eigenmotion.evaluate.benchmark_cli import add_benchmark_verb

    add_benchmark_verb(subparsers)


def _add_robot(subparsers: Any) -> None:
    from eigenmotion.robot_cli import add_robot_verbs

    add_robot_verbs(subparsers)


#: Functions adding further verbs (``register(subparsers)``); each sets ``func``.
_EXTRA_VERBS: list[Callable[[Any], None]] = [_add_benchmark, _add_robot]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``eigenmotion`` console script; returns the exit status."""
    from eigenmotion.viz.video import choose_gl_backend

    choose_gl_backend()  # before anything imports mujoco
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"eigenmotion: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("eigenmotion: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
