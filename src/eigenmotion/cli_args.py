"""Command-line pieces shared by the verbs: the parser class, argument types, the reader flags
and the translation of library errors into the flags' words.

Library errors (:class:`~eigenmotion.errors.InputError`) name the parameter they are about in
backquotes (```out_dir```); :func:`error_message` rewrites each to its flag (``--out``).
"""

from __future__ import annotations

import argparse
import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from eigenmotion.errors import InputError

EXIT_USAGE = 2
#: Library parameters whose flag is not ``--`` plus the name with dashes.
FLAGS = {"out_dir": "--out", "paths": "--data", "fmt": "--format", "segmentation": "--segment"}
_PARAMETER = re.compile(r"`([a-z][a-z0-9_]*)`")


def flag(parameter: str) -> str:
    """The command-line flag of a library parameter: ``out_dir`` -> ``--out``, ``jobs`` ->
    ``--jobs``."""
    return FLAGS.get(parameter, "--" + parameter.replace("_", "-"))


def error_message(exc: InputError) -> str:
    """``exc``'s message with every backquoted parameter name replaced by its flag."""
    return _PARAMETER.sub(lambda m: flag(m.group(1)), str(exc))


class Parser(argparse.ArgumentParser):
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
