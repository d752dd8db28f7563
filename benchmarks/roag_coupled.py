"""The coupled, calibrated eigenmotion and the elbow signal model on a few ROAG participants.

A quick loop for model work (the full comparison is ``eigenmotion benchmark``): the library
default EM (coupled GP), the previous default (EM-kernel), minimum jerk and ProMP on the grid
protocols of the participants given, with the same measures as the benchmark, plus the band
coverage, what the GP chose on the training trials, the elbow angle errors (signal model vs the
paper's response surface) and the wrist error on the grid's edge rows and columns.

Run: ``.venv/bin/python benchmarks/roag_coupled.py [--participants p01,p02] [--jobs N]`` — prints
``name: value`` lines.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from eigenmotion.benchmark.data import load_arm_trials
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.protocols import roag_grid
from eigenmotion.benchmark.runner import run_tests
from eigenmotion.benchmark.summary import summarise

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/mocap/roag-imperial-mtl"
METHODS = ("EM", "EM-kernel", "MJ", "ProMP")
EDGE = (0, 6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="ROAG folder")
    parser.add_argument("--participants", default="p01,p02", help="comma-separated ids")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    args = parser.parse_args()
    t0 = time.perf_counter()
    files = [args.data / f"{p}_h_complete_data.csv" for p in args.participants.split(",")]
    arms = load_arm_trials(files, "roag")
    results = run_tests(
        arms,
        BenchmarkOptions(methods=METHODS, jobs=args.jobs),
        progress=lambda msg: print(msg, file=sys.stderr),
    )
    doc = summarise(results, METHODS)
    for protocol, block in doc["protocols"].items():
        for name in METHODS:
            m = block["methods"][name]
            for key in ("wrist_position_rms_m", "elbow_position_rms_m"):
                print(f"{protocol}.{name}.{key}.median: {m[key]['median']:.4f}")
        em = block["methods"]["EM"]
        for key in ("wrist_band50_coverage", "wrist_band95_coverage"):
            print(f"{protocol}.EM.{key}.mean: {em[key]['mean']:.3f}")
        print(
            f"{protocol}.eea_angle_error_deg.median: {block['eea_angle_error_deg']['median']:.2f}"
        )
        paper = block["eea_paper_angle_error_deg"]["median"]
        print(f"{protocol}.eea_paper_angle_error_deg.median: {paper:.2f}")
        rows = [r for r in results if r.protocol == protocol]
        edge = [r for r in rows if any(c in EDGE for c in roag_grid(r.label))]
        for name in METHODS:
            if edge:
                med = np.median([r.measures[name]["wrist_position_rms_m"] for r in edge])
                print(f"{protocol}.edge.{name}.wrist_position_rms_m.median: {med:.4f}")
        shrink = [r.info["EM"].get("shrinkage", np.nan) for r in rows]
        print(f"{protocol}.EM.shrinkage.median: {np.nanmedian(shrink):.2f}")
    print(f"wall_time_s: {time.perf_counter() - t0:.1f}")


if __name__ == "__main__":
    main()
