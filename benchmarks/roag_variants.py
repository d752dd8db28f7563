"""Compare eigenmotion variants and baselines on the real ROAG reaches (participants p01-p05).

Protocols (issue 6), per participant, pooled over participants:
- ``loto``: leave one target out, train on the other 48 targets (245 tests);
- ``loto-front``: the same, testing only the targets in front of the chest (rows 1-3, columns 2-5);
- ``3x3``: for each 3x3 block of the 7x7 grid train on its 8 border targets, test its centre (125).

Every method gets the same training trials and the test trial's start, goal and duration. Measure:
RMS over normalised time of the wrist position error (m) and velocity error (m/s), median and
mean over tests. Also the elbow elevation angle model (leave one target out, true shoulder and
wrist of the held-out reach): RMS angle error (degrees) and elbow position error (m) per variant. Nothing is tuned on the test trials: npc = 4 and k = 8 neighbours are the paper's
values; the kernel regression's length scale and ridge are chosen by leave-one-out on the
training trials of each test.

Run: ``.venv/bin/python benchmarks/roag_variants.py [--data DIR] [--no-primitives]``
Prints ``name: value`` lines.
"""

from __future__ import annotations

import argparse
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from eigenmotion.errors import ConditioningWarning
from eigenmotion.generate import (
    DMPBaseline,
    EigenMotion,
    EigenMotionOptions,
    ElbowElevationModel,
    ElbowOptions,
    ProMPBaseline,
    minimum_jerk,
)
from eigenmotion.io.roag import grid_position, load_roag_trials
from eigenmotion.types import TrialSet, time_derivative

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/mocap/roag-imperial-mtl"

Method = Callable[[TrialSet, np.ndarray, np.ndarray], np.ndarray]


def em(options: EigenMotionOptions) -> Method:
    def run(train: TrialSet, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return EigenMotion.fit(train, options=options).generate(start, goal, 1.0).positions

    return run


def methods(primitives: bool) -> dict[str, Method]:
    out: dict[str, Method] = {
        "MJ": lambda train, s, g: minimum_jerk(s, g, train.n_frames),
        "EM-paper-uniform": em(EigenMotionOptions.paper()),
        "EM-paper-eigenvalue": em(EigenMotionOptions.paper(weighting="eigenvalue")),
        "EM-paper-uniform-knn8": em(EigenMotionOptions.paper(neighbours=8)),
        "EM-residual-mean": em(EigenMotionOptions(conditioning="none")),
        "EM-residual-mean-knn8": em(EigenMotionOptions(conditioning="none", neighbours=8)),
        "EM-residual-kernel-goal": em(EigenMotionOptions(condition_on="goal")),
        "EM-residual-kernel-knn8": em(EigenMotionOptions(neighbours=8)),
        "EM-default": em(EigenMotionOptions()),
    }
    if primitives:
        out["ProMP"] = lambda train, s, g: ProMPBaseline.fit(train).generate(s, g).positions
        out["DMP"] = lambda train, s, g: DMPBaseline.fit(train).generate(s, g).positions
    return out


def protocols(trials: TrialSet) -> dict[str, list[tuple[list[int], int]]]:
    """Per protocol, the (training indices, test index) pairs of one participant."""
    index = {int(label): i for i, label in enumerate(trials.labels)}
    grid = {grid_position(label): i for label, i in index.items()}
    every = sorted(index.values())
    loto = [([j for j in every if j != i], i) for i in every]
    front = [
        (train, i)
        for train, i in loto
        if 1 <= grid_position(int(trials.labels[i]))[0] <= 3
        and 2 <= grid_position(int(trials.labels[i]))[1] <= 5
    ]
    blocks = []
    for r in range(1, 6):
        for c in range(1, 6):
            border = [
                grid[(r + a, c + b)] for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)
            ]
            blocks.append((border, grid[(r, c)]))
    return {"loto": loto, "loto-front": front, "3x3": blocks}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="ROAG folder")
    parser.add_argument("--no-primitives", action="store_true", help="skip DMP and ProMP")
    args = parser.parse_args()
    files = sorted(args.data.glob("p0*_h_complete_data.csv"))
    if not files:
        raise SystemExit(f"no ROAG files in {args.data}")
    table = methods(not args.no_primitives)
    pos_err: dict[tuple[str, str], list[float]] = {}
    vel_err: dict[tuple[str, str], list[float]] = {}
    t0 = time.perf_counter()
    for path in files:
        trials = load_roag_trials(path)
        w = trials.point_names.index("r_wrist")
        for proto, tests in protocols(trials).items():
            for train_idx, test in tests:
                train = trials.subset(train_idx)
                truth = trials.positions[test]
                duration = float(trials.durations[test])
                true_vel = time_derivative(truth[:, w], duration, axis=0)
                for name, method in table.items():
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", ConditioningWarning)
                        y = method(train, truth[0], truth[-1])
                    e = y[:, w] - truth[:, w]
                    ev = time_derivative(y[:, w], duration, axis=0) - true_vel
                    pos_err.setdefault((proto, name), []).append(
                        float(np.sqrt(np.mean(np.sum(e**2, -1))))
                    )
                    vel_err.setdefault((proto, name), []).append(
                        float(np.sqrt(np.mean(np.sum(ev**2, -1))))
                    )
    print(f"participants: {' '.join(p.name[:3] for p in files)}")
    for (proto, name), errs in pos_err.items():
        v = np.array(errs)
        ve = np.array(vel_err[(proto, name)])
        print(f"{proto}.{name}.n_tests: {v.size}")
        print(f"{proto}.{name}.wrist_position_rms_m.median: {np.median(v):.4f}")
        print(f"{proto}.{name}.wrist_position_rms_m.mean: {v.mean():.4f}")
        print(f"{proto}.{name}.wrist_velocity_rms_mps.median: {np.median(ve):.4f}")
    eea(files)
    print(f"wall_time_s: {time.perf_counter() - t0:.1f}")


EEA_VARIANTS = {
    "quadratic-ols": ElbowOptions(order=2),
    "cubic-ols": ElbowOptions(order=3),
    "quadratic-ridge-1e-3": ElbowOptions(order=2, ridge=1e-3),
    "default-order-by-cv": ElbowOptions(),
}


def eea(files: list[Path]) -> None:
    """Leave-one-target-out error of the elbow elevation angle model variants."""
    for name, options in EEA_VARIANTS.items():
        deg, pos = [], []
        for path in files:
            trials = load_roag_trials(path)
            for t in range(len(trials)):
                model = ElbowElevationModel.fit(
                    trials.subset(np.delete(np.arange(len(trials)), t)), options
                )
                test = trials.subset([t])
                deg.append(float(np.degrees(np.sqrt(np.mean(model.angle_errors(test) ** 2)))))
                elbow = model.elbows(test.positions[0], test.point_names, "r")
                pos.append(
                    float(np.sqrt(np.mean(np.sum((elbow - test.point("r_elbow")[0]) ** 2, -1))))
                )
        print(f"eea.loto.{name}.n_tests: {len(deg)}")
        print(f"eea.loto.{name}.angle_rms_deg.median: {np.median(deg):.2f}")
        print(f"eea.loto.{name}.angle_rms_deg.mean: {np.mean(deg):.2f}")
        print(f"eea.loto.{name}.elbow_position_rms_m.median: {np.median(pos):.4f}")


if __name__ == "__main__":
    main()
