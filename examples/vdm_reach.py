"""Reach, grasp and move the ball with the VDM controller on the simulated 15-DOF upper body.

    .venv/bin/python examples/vdm_reach.py [--png task.png]

Uses minimum-jerk target trajectories (a stand-in for eigenmotion + elbow elevation angle); any
reach / move :class:`~eigenmotion.types.Trajectory` of the ten points works the same way.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from eigenmotion.control.vdm import make_data, make_vdm, point_states, vdm_step
from eigenmotion.robot.model import default_robot, rest_pose
from eigenmotion.sim.targets import minimum_jerk_targets
from eigenmotion.sim.task import run_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--png", help="render the robot holding the ball to this PNG file")
    args = parser.parse_args()
    robot = default_robot()
    targets = minimum_jerk_targets(robot)

    # 1. The VDM alone (no plant): follow the reach targets at 1 kHz with RK4.
    vdm = make_vdm(robot, targets.reach.point_names)
    data = make_data(vdm, rest_pose(robot))
    times = np.arange(1, int(targets.reach.duration / 1e-3) + 1) * 1e-3
    p_d, v_d = targets.reach.sample(times)
    for k in range(len(times)):
        vdm_step(vdm, data, p_d[k], v_d[k])
    hands = point_states(vdm, data.q, data.v)[0][:10]
    print(f"VDM alone, final hand-point error: {np.abs(hands - p_d[-1]).max() * 1000:.1f} mm")

    # 2. The whole task in MuJoCo: servos, wrist F/T feedback, the free ball on its stand.
    result = run_task(robot, targets)
    for key, value in result.metrics.items():
        print(f"{key}: {value:.4g}" if isinstance(value, float) else f"{key}: {value}")

    if args.png:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import imageio.v3 as iio
        import mujoco

        from eigenmotion.sim.plant import Plant

        plant = Plant(robot)
        log = result.log
        k = int(np.argmax(log.ball_position[:, 2]))  # the top of the move
        plant.reset(log.q[k], log.ball_position[k])
        renderer = mujoco.Renderer(plant.model, 480, 640)
        renderer.update_scene(plant.data, camera="three_quarter")
        iio.imwrite(args.png, renderer.render())
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
