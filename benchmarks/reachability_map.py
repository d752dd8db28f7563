"""Reachability map of the grasp over the synthetic grid's box (x 0.25-0.60 m, y ±0.14 m,
z 0.10-0.40 m, robot frame) for the default robot and a 0.15 m ball.

Prints the share of positions the pre-simulation check accepts and writes the figure.

    .venv/bin/python benchmarks/reachability_map.py [--out reachability.png]
"""

from __future__ import annotations

import argparse

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot import default_robot
from eigenmotion.robot.scene import BallParams
from eigenmotion.sim.feasibility import check_request
from eigenmotion.viz.sweep_plots import plot_reachability


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reachability.png")
    args = parser.parse_args()
    robot = default_robot()
    xs, ys, zs = np.linspace(0.25, 0.6, 15), np.linspace(-0.14, 0.14, 8), np.array([0.1, 0.25, 0.4])
    ok = np.zeros((len(zs), len(xs), len(ys)), dtype=bool)
    for i, z in enumerate(zs):
        for j, x in enumerate(xs):
            for k, y in enumerate(ys):
                try:
                    check_request(robot, BallParams(position=(x, y, z)))
                    ok[i, j, k] = True
                except InputError:
                    pass
    for i, z in enumerate(zs):
        reach = xs[ok[i].all(axis=1)]
        print(f"z_{z:.2f}_max_x_all_y_m: {reach.max() if reach.size else float('nan'):.3f}")
    print(f"reachable_share: {ok.mean():.3f}")
    print(f"figure: {plot_reachability(ok, xs, ys, zs, args.out)}")


if __name__ == "__main__":
    main()
