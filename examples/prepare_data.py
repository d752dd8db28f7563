"""Read motion capture, cut it into trials, time-normalise and scale it to the robot.

    python examples/prepare_data.py [ROAG_CSV]

Without an argument it uses the embedded *synthetic* data set; with a ROAG participant file
(e.g. ../shared/data/mocap/roag-imperial-mtl/p01_h_complete_data.csv) it reads real reaches.
"""

from __future__ import annotations

import sys

import numpy as np

from eigenmotion import synthetic
from eigenmotion.io.roag import load_roag_trials
from eigenmotion.prepare import ArmDimensions, measure_arms, scale_to_robot

ROBOT = ArmDimensions(upper_arm=0.25, forearm=0.23, shoulder_width=0.42,
                      shoulder_centre=np.array([0.0, 0.0, 0.40]))  # fmt: skip


def main() -> None:
    if len(sys.argv) > 1:
        trials = load_roag_trials(sys.argv[1])  # one trial per target label, 101 frames
        robot = ArmDimensions(0.25, 0.23, 0.0, np.array([0.0, -0.21, 0.40]))  # right arm only
    else:
        trials = synthetic.reaching_trials(seed=0)
        robot = ROBOT
    human = measure_arms(trials)
    print(f"data set: {trials.dataset}")
    print(
        f"trials: {len(trials)} x {trials.n_frames} frames, points: {' '.join(trials.point_names)}"
    )
    print(f"human arm: upper {human.upper_arm:.3f} m, forearm {human.forearm:.3f} m")
    print(f"durations: {trials.durations.min():.2f}-{trials.durations.max():.2f} s")
    robot_trials = scale_to_robot(trials, robot, human)
    scaled = measure_arms(robot_trials)
    print(f"robot-scaled arm: upper {scaled.upper_arm:.3f} m, forearm {scaled.forearm:.3f} m")
    speed = np.linalg.norm(robot_trials.velocities(), axis=-1).max()
    print(f"peak point speed after scaling: {speed:.2f} m/s")


if __name__ == "__main__":
    main()
