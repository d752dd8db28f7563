"""Offscreen MuJoCo rendering of a task log to MP4 (or GIF).

MuJoCo picks its OpenGL backend when it is first imported, from ``MUJOCO_GL``. Call
:func:`choose_gl_backend` before anything imports mujoco (the command line does): it keeps a
user's setting, uses the display when there is one, else EGL, else OSMesa. Without any GL the
video is skipped with a one-line reason instead of failing.
"""

from __future__ import annotations

import ctypes.util
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eigenmotion.errors import EigenmotionError


@dataclass(frozen=True)
class FreeCamera:
    """A camera orbiting a point (MuJoCo's free camera): angles in degrees, distance in m."""

    lookat: tuple[float, float, float] = (0.25, 0.0, 0.25)
    azimuth: float = 145.0
    elevation: float = -28.0
    distance: float = 1.7

    def mjv(self) -> object:
        import mujoco

        cam = mujoco.MjvCamera()
        cam.lookat[:] = self.lookat
        cam.azimuth, cam.elevation, cam.distance = self.azimuth, self.elevation, self.distance
        return cam


#: Front-left, above the ball: both palms on the ball and the arms are visible.
DEFAULT_CAMERA = FreeCamera()


class RenderingUnavailable(EigenmotionError):
    """No OpenGL backend is available for offscreen rendering."""


def choose_gl_backend() -> str | None:
    """Set ``MUJOCO_GL`` for headless machines if the user has not; returns the backend chosen."""
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None  # MuJoCo's default (GLFW) works with a display
    for backend, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if ctypes.util.find_library(lib):
            os.environ["MUJOCO_GL"] = backend
            return backend
    return None


def _joint_addresses(model: object, robot_joints: tuple[str, ...]) -> tuple[np.ndarray, int]:
    import mujoco

    qadr = []
    for name in robot_joints:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid < 0:
            raise RenderingUnavailable(f"joint {name!r} is not in the scene")
        qadr.append(model.jnt_qposadr[jid])
    ball = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "ball")
    return np.asarray(qadr), int(model.jnt_qposadr[model.body_jntadr[ball]])


def render_task(
    model: object,
    joint_names: tuple[str, ...],
    times: np.ndarray,
    q: np.ndarray,
    ball_position: np.ndarray,
    ball_quat: np.ndarray,
    path: str | Path,
    fps: int = 30,
    size: tuple[int, int] = (640, 480),
    camera: str | FreeCamera = DEFAULT_CAMERA,
    shadows: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Render a logged motion of the task scene to a video file.

    Args:
        model: the compiled MuJoCo scene (``mujoco.MjModel``) of the run.
        joint_names: the robot joints, in the order of ``q``'s columns.
        times: ``(N,)`` log times, s; q: ``(N, nv)`` joint angles, rad.
        ball_position: ``(N, 3)`` m; ball_quat: ``(N, 4)`` (w, x, y, z).
        path: output ``.mp4`` (H.264) or ``.gif``; written to a temporary name, then renamed.
        fps: frames per second of the video (frames sample the log at the nearest time).
        size: ``(width, height)`` pixels.
        camera: a scene camera name or a :class:`FreeCamera`.
        shadows: render shadows (about 5x slower in software rendering).
        progress: called as ``progress(frame, n_frames)``.
    Raises:
        RenderingUnavailable: no OpenGL context could be made.
    """
    import imageio.v2 as imageio
    import mujoco

    path = Path(path)
    width, height = size
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # any GL failure means no video
        backend = os.environ.get("MUJOCO_GL", "default")
        raise RenderingUnavailable(
            f"no OpenGL for offscreen rendering (MUJOCO_GL={backend}: {exc})"
        ) from None
    data = mujoco.MjData(model)
    view = camera.mjv() if isinstance(camera, FreeCamera) else camera
    qadr, ball_adr = _joint_addresses(model, joint_names)
    frame_times = np.arange(0.0, float(times[-1]) + 1e-9, 1.0 / fps)
    index = np.clip(np.searchsorted(times, frame_times), 0, len(times) - 1)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    kwargs = {"fps": fps}
    if path.suffix == ".mp4":
        kwargs |= {"codec": "libx264", "quality": 7, "macro_block_size": 8}
    try:
        with imageio.get_writer(tmp, **kwargs) as writer:
            for k, i in enumerate(index):
                data.qpos[qadr] = q[i]
                data.qpos[ball_adr : ball_adr + 3] = ball_position[i]
                data.qpos[ball_adr + 3 : ball_adr + 7] = ball_quat[i]
                mujoco.mj_forward(model, data)
                renderer.update_scene(data, camera=view)
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
                writer.append_data(renderer.render())
                if progress is not None:
                    progress(k + 1, len(index))
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    finally:
        renderer.close()
    os.replace(tmp, path)
    return path
