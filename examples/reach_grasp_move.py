"""Reach, grasp and move a ball with both hands in MuJoCo, from eigenmotion targets.

    python examples/reach_grasp_move.py

Fits the eigenmotion and the elbow elevation model on the embedded *synthetic* demonstrations
(scaled to the robot), builds the reach and move targets, runs the VDM controller on the
simulated robot and prints the success criteria.
"""

from __future__ import annotations

from eigenmotion import synthetic
from eigenmotion.prepare import robot_scaled
from eigenmotion.robot import default_robot
from eigenmotion.sim import run_task
from eigenmotion.sim.targets import task_targets


def main() -> None:
    robot = default_robot()
    reach = robot_scaled(robot, synthetic.reaching_trials(seed=0))
    move = robot_scaled(robot, synthetic.moving_trials(seed=0))
    targets = task_targets(robot, reach, move)
    print(f"reach {targets.reach.duration:.2f} s, move {targets.move.duration:.2f} s")
    result = run_task(robot, targets)
    for name, value in result.metrics.items():
        print(f"{name}: {value:.4g}" if isinstance(value, float) else f"{name}: {value}")
    for phase, (start, end) in result.phase_times.items():
        print(f"phase {phase}: {start:.2f}-{end:.2f} s")


if __name__ == "__main__":
    main()
