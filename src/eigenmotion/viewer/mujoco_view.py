"""``eigenmotion view --mujoco``: the motion in MuJoCo's native passive viewer (needs a display).

The robot plays q(t) kinematically in the task scene (robot, stand, ball, floor); the ball
follows the logged pose when there is one. Nothing is simulated: ``mj_forward`` only.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel
from eigenmotion.viewer.content import ViewContent
from eigenmotion.viewer.scene_nodes import sample


def display_available() -> bool:
    """Whether a window can be opened (macOS and Windows: always; elsewhere X11 or Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def view_in_mujoco(content: ViewContent, robot: RobotModel) -> int:
    """Play ``content``'s motion in ``mujoco.viewer.launch_passive`` until the window closes.

    Raises:
        InputError: no display, no robot motion (benchmark folders), or no MJCF robot.
    """
    if not display_available():
        raise InputError(
            "--mujoco: no display (DISPLAY / WAYLAND_DISPLAY not set); "
            "run without --mujoco for the browser viewer"
        )
    motion = content.motion
    if motion is None:
        raise InputError(f"--mujoco: {content.source} has human paths only, no robot motion")
    import mujoco
    import mujoco.viewer

    from eigenmotion.robot.scene import BallParams, build_scene

    start = motion.ball_position[0] if motion.ball_position is not None else None
    ball = BallParams(radius=motion.ball_radius)
    if start is not None:
        ball = BallParams(radius=motion.ball_radius, position=tuple(float(x) for x in start))
    model = build_scene(robot, ball)
    data = mujoco.MjData(model)
    qadr = np.array([model.jnt_qposadr[model.joint(j).id] for j in robot.joint_names], dtype=int)
    ball_adr = int(model.jnt_qposadr[model.body("ball").jntadr[0]])
    t0 = time.perf_counter()
    with mujoco.viewer.launch_passive(model, data) as window:
        while window.is_running():
            t = (time.perf_counter() - t0) % max(float(motion.times[-1]), 1e-3)
            data.qpos[qadr] = sample(motion.times, motion.q, t)
            if motion.ball_position is not None:
                data.qpos[ball_adr : ball_adr + 3] = sample(motion.times, motion.ball_position, t)
            if motion.ball_quat is not None:
                quat = sample(motion.times, motion.ball_quat, t)
                data.qpos[ball_adr + 3 : ball_adr + 7] = quat / np.linalg.norm(quat)
            mujoco.mj_forward(model, data)
            window.sync()
            time.sleep(1.0 / 60.0)
    return 0
