"""Cost of the viewer: milliseconds to pose one frame (forward kinematics of every body and
point, springs, ball; the scene updates queued for the browser) on a motion of the built-in
robot.

Run: ``.venv/bin/python benchmarks/bench_viewer.py [--frames N]`` (needs the ``viewer`` extra).
Prints ``name: value`` lines.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from eigenmotion.robot.model import default_robot, point_positions
from eigenmotion.viewer.app import Viewer, ViewerOptions
from eigenmotion.viewer.content import load_content

POINTS = ("l_thumb", "l_middle", "l_pinky", "l_elbow", "r_thumb", "r_middle", "r_pinky", "r_elbow")


def _trajectory(path: Path, n: int = 600) -> None:
    robot = default_robot()
    t = np.linspace(0.0, 6.0, n)
    q = robot.q_rest + np.sin(t)[:, None] * np.linspace(-0.5, 0.5, robot.nq)
    data = robot.create_data()
    pts = np.array([point_positions(robot, data, qk, POINTS) for qk in q])
    np.savez(
        path, t=t, q=q, joint_names=np.array(robot.joint_names), points=pts,
        point_names=np.array(POINTS), ball_position=np.array([0.4, 0.0, 0.2]),
    )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300, help="frames to pose")
    args = parser.parse_args()
    robot = default_robot()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trajectory.npz"
        _trajectory(path)
        viewer = Viewer(load_content(path, robot), robot, ViewerOptions(port=0))
        try:
            times = np.linspace(0.0, 6.0, args.frames)
            t0 = time.perf_counter()
            for t in times:
                viewer.set_time(float(t))
            per_frame = (time.perf_counter() - t0) / args.frames
        finally:
            viewer.close()
    print(f"viewer_frame_ms (8 points, 16 bodies, ball): {1000 * per_frame:.2f}")
    print(f"viewer_max_fps: {1 / per_frame:.0f}")


if __name__ == "__main__":
    main()
