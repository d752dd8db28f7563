"""The ``eigenmotion benchmark`` verb: the human-likeness benchmark on real recordings.

Register it on the command line's sub-parsers with :func:`add_benchmark_verb`; it can also run
on its own: ``python -m eigenmotion.benchmark.cli --format roag --data DIR``.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from eigenmotion.benchmark.methods import METHODS
from eigenmotion.benchmark.options import BenchmarkOptions, DataOptions, Progress
from eigenmotion.benchmark.runner import run_benchmark
from eigenmotion.cli_args import (
    EXIT_USAGE,
    add_reader_arguments,
    error_message,
    reader_options,
    whole_number,
)
from eigenmotion.errors import InputError
from eigenmotion.evaluate.report import default_out_dir

EPILOG = (
    "examples:\n"
    "  eigenmotion benchmark --format roag --data ../shared/data/mocap/roag-imperial-mtl\n"
    "  eigenmotion benchmark --format roag --data p01_h_complete_data.csv --quick --out b1\n"
    "  eigenmotion benchmark --format openpose --data ../shared/data/mocap/human-assembly-openpose\n"
    f"methods: {', '.join(METHODS)}"
)


def _csv_list(value: str) -> tuple[str, ...]:
    items = tuple(v.strip() for v in value.split(",") if v.strip())
    if not items:
        raise argparse.ArgumentTypeError("expected a comma-separated list")
    return items


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The benchmark's options on ``p``."""
    add_reader_arguments(p)
    p.add_argument(
        "--data",
        required=True,
        nargs="+",
        metavar="PATH",
        help="files, or folders searched recursively for files of the format",
    )
    p.add_argument("--out", type=Path, help="output folder (default: ./benchmark, -2, -3 ...)")
    p.add_argument("--force", action="store_true", help="replace an existing --out folder")
    p.add_argument(
        "--participants",
        type=_csv_list,
        metavar="ID,...",
        help="run only these participants (e.g. p01,p03; OpenPose: Human1)",
    )
    p.add_argument(
        "--targets",
        type=_csv_list,
        metavar="LABEL,...",
        help="test only these target labels (training sets unchanged), e.g. 18,25,32",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="test only the central 3x3 targets of the ROAG grid (17-19, 24-26, 31-33); "
        "without a grid, every 5th segment",
    )
    p.add_argument(
        "--protocols",
        type=_csv_list,
        metavar="NAME,...",
        help="protocols to run (default all the data allows: leave-one-target-out, "
        "leave-one-target-out-front, paper-3x3; without a grid leave-one-segment-out, nearest-8)",
    )
    p.add_argument("--methods", type=_csv_list, metavar="NAME,...", help="methods (default all)")
    p.add_argument("--jobs", type=whole_number(1), default=1, help="worker processes (default 1)")
    p.add_argument(
        "--segment",
        choices=("auto", "labels", "speed", "none"),
        default="auto",
        help="how recordings become trials (default: labels if the file has them, else speed)",
    )
    p.add_argument(
        "--participant-from",
        choices=("auto", "file", "folder"),
        default="auto",
        help="one participant per file, or per folder name (default: file for roag, else folder)",
    )
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def command_line(args: argparse.Namespace, out: Path) -> str:
    """The ``eigenmotion benchmark`` command that reproduces ``args`` (for the report)."""
    words = ["eigenmotion", "benchmark", "--format", args.format, "--data", *map(str, args.data)]
    words += ["--out", str(out)]
    for flag in ("participants", "targets", "protocols", "methods"):
        value = getattr(args, flag)
        if value:
            words += [f"--{flag}", ",".join(value)]
    for flag in ("quick", "no_figures"):
        if getattr(args, flag):
            words.append("--" + flag.replace("_", "-"))
    if args.jobs != 1:
        words += ["--jobs", str(args.jobs)]
    for flag in ("segment", "participant_from"):
        if getattr(args, flag) != "auto":
            words += ["--" + flag.replace("_", "-"), getattr(args, flag)]
    for flag in ("frame_rate", "units", "columns", "point_map"):
        if getattr(args, flag) is not None:
            words += ["--" + flag.replace("_", "-"), str(getattr(args, flag))]
    return shlex.join(words)


def options_from(args: argparse.Namespace) -> BenchmarkOptions:
    """The library's options from the parsed flags."""
    data = DataOptions(
        reader_options=reader_options(args),
        participant_from=args.participant_from,
        segmentation=args.segment,
        participants=args.participants,
    )
    return BenchmarkOptions(
        methods=tuple(args.methods) if args.methods else BenchmarkOptions().methods,
        protocols=args.protocols,
        targets=args.targets,
        quick=args.quick,
        jobs=args.jobs,
        data=data,
    )


def _progress(quiet: bool) -> Progress:
    def say(message: str) -> None:
        if not quiet:
            print(message, file=sys.stderr, flush=True)

    return say


def _print_summary(doc: dict[str, Any], out: Path) -> None:
    for protocol, block in doc["protocols"].items():
        em = block["methods"].get("EM", {}).get("wrist_position_rms_m", {}).get("median")
        verdict = block.get("em_vs_baselines", {}).get("beats_every_baseline")
        line = f"{protocol}: {block['n_tests']} tests"
        if em is not None:
            line += f", EM wrist median {100 * em:.1f} cm"
        if verdict is not None:
            line += f", EM below every baseline: {'yes' if verdict else 'no'}"
        print(line)
    print(f"wrote {out / 'benchmark.json'} and benchmark.md ({doc['wall_time_s']:.0f} s)")


def run(args: argparse.Namespace) -> int:
    """Run the verb for parsed ``args``; returns the exit status (0)."""
    options = options_from(args)
    out = args.out if args.out is not None else default_out_dir("benchmark")
    doc = run_benchmark(
        args.data,
        args.format,
        out,
        options,
        force=args.force,
        figures=not args.no_figures,
        progress=_progress(args.quiet),
        command=command_line(args, out),
    )
    _print_summary(doc, Path(out))
    return 0


def add_benchmark_verb(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``benchmark`` to the ``eigenmotion`` sub-parsers (sets ``func``); returns its parser."""
    p = subparsers.add_parser(
        "benchmark",
        help="human-likeness benchmark on real recordings: EM against MJ, VSDH, DMP, ProMP",
        description="Human-likeness benchmark on real human recordings: leave-one-target-out, "
        "front targets and the paper's 3x3 protocol (or leave-one-segment-out and nearest-8 "
        "goals for unsegmented data), per participant and pooled; writes OUT/benchmark.json, "
        "OUT/benchmark.md and OUT/figures/.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(p)
    p.set_defaults(func=run)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry point (same options as ``eigenmotion benchmark``)."""
    parser = argparse.ArgumentParser(
        prog="eigenmotion benchmark",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except InputError as exc:
        print(f"eigenmotion: error: {error_message(exc)}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
