"""Cost of the human-likeness benchmark: milliseconds per test of every method and of the elbow
model fit, on a few leave-one-target-out tests of one real ROAG participant, and the projected
single-process time of the whole shared ROAG set (5 participants, 430 tests, 245 held-out trials).

Run: ``.venv/bin/python benchmarks/bench_benchmark_runtime.py [--data FILE] [--tests N]``
Prints ``name: value`` lines. The measured time of a full run is printed by
``eigenmotion benchmark`` itself (``wall_time_s`` in ``benchmark.json``).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from eigenmotion.benchmark.data import arm_lengths, load_arm_trials
from eigenmotion.benchmark.methods import ReachTask, make_methods
from eigenmotion.benchmark.protocols import leave_one_target_out
from eigenmotion.generate import ElbowElevationModel

DEFAULT = (
    Path(__file__).resolve().parents[2]
    / "shared/data/mocap/roag-imperial-mtl/p01_h_complete_data.csv"
)
#: Tests and distinct held-out trials of the whole shared ROAG set (all protocols).
FULL_TESTS, FULL_HELD_OUT = 430, 245
PER_HELD_OUT = ("VSDH", "VSDH-no-elbow")  # run once per held-out trial (cached)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT, help="one ROAG participant file")
    parser.add_argument("--tests", type=int, default=7, help="held-out targets to time")
    args = parser.parse_args()
    arm = load_arm_trials([args.data], "roag")[0]
    lengths = arm_lengths(arm)
    splits = list(leave_one_target_out(arm.trials))[:: max(1, 49 // args.tests)][: args.tests]
    methods = make_methods()
    cost = {m.name: 0.0 for m in methods}
    eea = 0.0
    for split in splits:
        trials = arm.trials
        task = ReachTask(
            trials.subset(split.train),
            trials.positions[split.test, 0],
            trials.positions[split.test, -1],
            float(trials.durations[split.test]),
            arm.side,
            lengths,
        )
        t = time.perf_counter()
        ElbowElevationModel.fit(task.train)
        eea += time.perf_counter() - t
        for m in methods:
            t = time.perf_counter()
            m.predict(task)
            cost[m.name] += time.perf_counter() - t
    n = len(splits)
    print(f"tests_timed: {n}")
    print(f"eea_fit.ms_per_test: {1e3 * eea / n:.1f}")
    for name, c in cost.items():
        print(f"method.{name}.ms_per_test: {1e3 * c / n:.1f}")
    per_test = (eea + sum(c for k, c in cost.items() if k not in PER_HELD_OUT)) / n
    per_held_out = sum(cost[k] for k in PER_HELD_OUT if k in cost) / n
    projected = FULL_TESTS * per_test + FULL_HELD_OUT * per_held_out
    print(f"roag_full.projected_single_process_s: {projected:.0f}")
    print(f"roag_full.budget_s: {600}")
    print(f"roag_full.vsdh_share: {FULL_HELD_OUT * per_held_out / projected:.2f}")


if __name__ == "__main__":
    main()
