"""Compare eigenmotion variants and baselines on the real ROAG reaches (participants p01-p05).

A thin wrapper over the library benchmark (:mod:`eigenmotion.benchmark`: the same
protocols, methods and measures as ``eigenmotion benchmark``), printing ``name: value`` lines
instead of writing a report, plus what the benchmark does not run: ablations of the library
default (no kernel prior; goal-only regression inputs) and the elbow elevation model's fitting
options, leave one target out.

Run: ``.venv/bin/python benchmarks/roag_variants.py [--data DIR] [--no-primitives] [--jobs N]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from eigenmotion.benchmark.data import ArmTrials, load_arm_trials
from eigenmotion.benchmark.methods import DEFAULT_METHODS, EigenMotionMethod
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.protocols import leave_one_target_out
from eigenmotion.benchmark.runner import run_tests
from eigenmotion.benchmark.summary import summarise
from eigenmotion.generate import EigenMotionOptions, ElbowElevationModel, ElbowOptions

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/mocap/roag-imperial-mtl"
PRIMITIVES = ("DMP", "DMP-nearest", "ProMP", "ProMP-knn8")
#: Ablations of the library default (which part of it wins): no kernel prior, goal-only inputs.
ABLATIONS = (
    EigenMotionMethod("EM-residual-mean", EigenMotionOptions(conditioning="none")),
    EigenMotionMethod(
        "EM-residual-mean-knn8", EigenMotionOptions(conditioning="none", neighbours=8)
    ),
    EigenMotionMethod("EM-kernel-goal", EigenMotionOptions(condition_on="goal")),
)

EEA_VARIANTS = {
    "quadratic-ols": ElbowOptions(order=2),
    "cubic-ols": ElbowOptions(order=3),
    "quadratic-ridge-1e-3": ElbowOptions(order=2, ridge=1e-3),
    "default-order-by-cv": ElbowOptions(),
}


def eea(arms: list[ArmTrials]) -> None:
    """Leave-one-target-out error of the elbow elevation model variants (true shoulder, wrist)."""
    for name, options in EEA_VARIANTS.items():
        deg, pos = [], []
        for arm in arms:
            trials = arm.trials
            for split in leave_one_target_out(trials):
                model = ElbowElevationModel.fit(trials.subset(split.train), options)
                test = trials.subset([split.test])
                deg.append(float(np.degrees(np.sqrt(np.mean(model.angle_errors(test) ** 2)))))
                elbow = model.elbows(test.positions[0], test.point_names, arm.side)
                true = test.point(arm.points[1])[0]
                pos.append(float(np.sqrt(np.mean(np.sum((elbow - true) ** 2, -1)))))
        print(f"eea.loto.{name}.n_tests: {len(deg)}")
        print(f"eea.loto.{name}.angle_rms_deg.median: {np.median(deg):.2f}")
        print(f"eea.loto.{name}.angle_rms_deg.mean: {np.mean(deg):.2f}")
        print(f"eea.loto.{name}.elbow_position_rms_m.median: {np.median(pos):.4f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="ROAG folder")
    parser.add_argument("--no-primitives", action="store_true", help="skip DMP and ProMP")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    args = parser.parse_args()
    t0 = time.perf_counter()
    arms = load_arm_trials([args.data], "roag")
    methods = tuple(m for m in DEFAULT_METHODS if not (args.no_primitives and m in PRIMITIVES))
    results = run_tests(
        arms,
        BenchmarkOptions(methods=methods, jobs=args.jobs),
        progress=lambda msg: print(msg, file=sys.stderr),
        extra_methods=ABLATIONS,
    )
    methods = (*methods, *(m.name for m in ABLATIONS))
    doc = summarise(results, methods)
    print(f"participants: {' '.join(a.participant for a in arms)}")
    for protocol, block in doc["protocols"].items():
        for name in methods:
            m = block["methods"][name]
            print(f"{protocol}.{name}.n_tests: {m['wrist_position_rms_m']['n']}")
            for key in ("wrist_position_rms_m", "wrist_velocity_rms_mps", "elbow_position_rms_m"):
                print(f"{protocol}.{name}.{key}.median: {m[key]['median']:.4f}")
                print(f"{protocol}.{name}.{key}.mean: {m[key]['mean']:.4f}")
    eea(arms)
    print(f"wall_time_s: {time.perf_counter() - t0:.1f}")


if __name__ == "__main__":
    main()
