"""Real-time factor of the whole reach -> grasp -> hold -> move -> hold simulation.

Prints ``name: value`` lines (target, issue 4: at least 5x faster than real time) for the default
task: minimum-jerk targets, the paper's r_o = 0.05 m and the default hold gains.

    .venv/bin/python benchmarks/bench_task.py [--repeat N]
"""

from __future__ import annotations

import argparse

import numpy as np

from eigenmotion.robot.model import default_robot
from eigenmotion.sim.targets import minimum_jerk_targets
from eigenmotion.sim.task import SQUEEZE_RADIUS, run_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    robot = default_robot()
    targets = minimum_jerk_targets(robot)
    run_task(robot, targets)  # compile the kernels, warm the caches
    runs = [run_task(robot, targets) for _ in range(args.repeat)]
    rtf = np.array([r.metrics["realtime_factor"] for r in runs])
    m = runs[-1].metrics
    print(f"sim_time_s: {m['sim_time_s']:.2f}")
    print(f"wall_time_s_median: {np.median([r.metrics['wall_time_s'] for r in runs]):.3f}")
    print(f"realtime_factor_median: {np.median(rtf):.2f}")
    print(f"realtime_factor_min: {rtf.min():.2f}")
    print("realtime_factor_target: 5")
    print(f"squeeze_radius_m: {SQUEEZE_RADIUS:.3f}")
    print(f"success: {m['success']}")
    print(f"grip_force_mean_N: {m['grip_force_mean_N']:.2f}")
    print(f"grip_force_min_N: {m['grip_force_min_N']:.2f}")
    print(f"ball_path_rms_m: {m['ball_path_rms_m']:.4f}")
    print(f"hand_tracking_rms_m: {m['hand_tracking_rms_m']:.4f}")


if __name__ == "__main__":
    main()
