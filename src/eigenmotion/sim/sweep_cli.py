"""The ``eigenmotion sweep SPEC.toml --out DIR`` verb: run the task over a SPEC's conditions and
write ``DIR/sweep.json``, ``DIR/sweep.csv`` and ``DIR/figures/{success,force}_map.png``.

The SPEC is checked whole before anything runs (a bad key: one line, exit 2, nothing written);
results go to a temporary folder renamed to ``DIR`` when complete.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.executor import EXECUTORS, run_jobs
from eigenmotion.sim.sweep import RUN_KEYS, conditions, read_spec, run_condition, summary


def _progress(done: int, total: int, eta: float) -> None:
    print(f"sweep: {done}/{total} runs, ETA {eta:.0f} s", file=sys.stderr, flush=True)


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


def write_results(out: Path, runs: list[dict[str, Any]], force: bool = False) -> None:
    """Write sweep.json, sweep.csv and the figures to ``out`` (temporary folder, then rename)."""
    if out.exists() and not force:
        raise InputError(f"--out {out}: exists (use --force to replace it)")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
    try:
        doc = {
            "runs": [{k: _json_value(v) for k, v in r.items()} for r in runs],
            "summary": summary(runs),
        }
        (tmp / "sweep.json").write_text(json.dumps(doc, indent=1) + "\n")
        cond_keys = list(runs[0]["conditions"]) if runs else []
        with open(tmp / "sweep.csv", "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([*cond_keys, *RUN_KEYS])
            for r in runs:
                c = r["conditions"]
                cells = [
                    " ".join(map(str, c[k])) if isinstance(c[k], list) else c[k] for k in cond_keys
                ]
                writer.writerow([*cells, *(r[k] for k in RUN_KEYS)])
        (tmp / "figures").mkdir()
        from eigenmotion.viz.sweep_plots import plot_maps

        plot_maps(runs, tmp / "figures")
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _cmd_sweep(args: argparse.Namespace) -> int:
    spec = read_spec(args.spec)
    out = Path(args.out)
    if out.exists() and not args.force:
        raise InputError(f"--out {out}: exists (use --force to replace it)")
    if args.address is not None and args.executor != "ray":
        raise InputError("--address is only for --executor ray")
    conds = conditions(spec)
    print(f"sweep: {len(conds)} runs on {args.executor} x{args.jobs}", file=sys.stderr)
    runs = run_jobs(
        run_condition, conds, args.executor, args.jobs, args.address, progress=_progress
    )
    write_results(out, runs, force=args.force)
    s = summary(runs)
    print(f"results in {out}: sweep.json, sweep.csv, figures/")
    print(
        f"success {s['n_success']}/{s['n']}"
        + "".join(f", {k} {v}" for k, v in s["failures"].items())
    )
    return 0


def add_sweep_verb(subparsers: Any) -> None:
    """Register ``eigenmotion sweep``."""
    from eigenmotion.cli_args import whole_number

    p = subparsers.add_parser(
        "sweep",
        help="run the reach -> grasp -> move task over the conditions of a SPEC.toml",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep's axes and options")
    p.add_argument("--out", required=True, help="result folder")
    p.add_argument("--executor", choices=EXECUTORS, default="process", help="default process")
    p.add_argument("--jobs", type=whole_number(1), default=1, help="worker processes (default 1)")
    p.add_argument("--address", help="Ray cluster address (--executor ray; default: local)")
    p.add_argument("--force", action="store_true", help="replace an existing --out folder")
    p.set_defaults(func=_cmd_sweep)
