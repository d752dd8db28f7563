"""The viewer: a viser server showing a :class:`~eigenmotion.viewer.content.ViewContent`.

:class:`Viewer` starts the server (bound to ``127.0.0.1`` unless told otherwise), builds the
scene and the controls (play / pause, time, speed, what to show, which test) and plays the
motion on a background thread; :func:`serve` is the ``eigenmotion view`` verb's loop.
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading
import time
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel
from eigenmotion.robot.scene import placed
from eigenmotion.viewer.content import ViewContent, path_extent
from eigenmotion.viewer.controls import Controls
from eigenmotion.viewer.robot_geometry import robot_geometry
from eigenmotion.viewer.scene_nodes import MotionNodes, PathNodes, method_colours


@dataclass(frozen=True)
class ViewerOptions:
    """Server settings.

    Attributes:
        host: address to listen on (``127.0.0.1``: this machine only).
        port: TCP port (0: any free port).
        fps: playback updates per second.
    """

    host: str = "127.0.0.1"
    port: int = 8080
    fps: float = 30.0


def check_port(host: str, port: int) -> None:
    """Raise ``InputError`` when nothing can listen on ``host:port`` (in use, or a bad host)."""
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            reason = "in use" if exc.errno == 98 else exc.strerror or str(exc)
            raise InputError(f"--port {port} on {host}: cannot listen ({reason})") from None


class Viewer:
    """A running viewer of ``content`` (call :meth:`close` to stop it).

    Attributes:
        server: the ``viser.ViserServer``.
        motion_nodes: the robot's nodes (``None`` for a benchmark folder).
        path_nodes: the curves of the selected test (``None`` without path sets).
        controls: the GUI handles.
    """

    def __init__(
        self, content: ViewContent, robot: RobotModel, options: ViewerOptions | None = None
    ) -> None:
        import viser

        self.content, self.options = content, options or ViewerOptions()
        check_port(self.options.host, self.options.port)
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints its own URL box
            self.server = viser.ViserServer(
                host=self.options.host, port=self.options.port, label="eigenmotion", verbose=False
            )
        if self.options.port and self.server.get_port() != self.options.port:
            self.server.stop()
            raise InputError(f"--port {self.options.port}: in use")
        self._lock = threading.RLock()
        self.time = 0.0
        self.motion_nodes: MotionNodes | None = None
        self.path_nodes: PathNodes | None = None
        self._build_scene(robot)
        self.controls = Controls(self)
        self.select_test(*self.controls.selected_test())
        self.set_time(0.0)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._play, name="eigenmotion-view", daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        host = self.options.host
        shown = "localhost" if host in ("127.0.0.1", "localhost") else host
        return f"http://{shown}:{self.server.get_port()}/"

    def _build_scene(self, robot: RobotModel) -> None:
        sc, content = self.server.scene, self.content
        self.server.gui.configure_theme(
            control_width="medium", show_logo=False, show_share_button=False
        )
        first = [next(iter(g.values())) for g in content.path_sets.values()][:1]
        centre, radius = path_extent(content.motion, first)
        if content.motion is not None:
            self.motion_nodes = MotionNodes(
                self.server, robot, robot_geometry(robot), content.motion
            )
            self.motion_nodes.robot.set_q(content.motion.q[0])
            bodies = [h.position for h in self.motion_nodes.robot.frames.values()]
            lo = np.minimum(np.min(bodies, axis=0), centre - radius / 2)
            hi = np.maximum(np.max(bodies, axis=0), centre + radius / 2)
            centre, radius = 0.5 * (lo + hi), max(0.5 * float(np.linalg.norm(hi - lo)), 0.8)
        floor = centre[2] - radius if content.motion is None else placed(robot)[1].floor_height
        sc.add_grid(
            "/grid",
            width=3.0,
            height=3.0,
            cell_size=0.1,
            section_size=0.5,
            cell_color=(225, 225, 225),
            section_color=(185, 185, 185),
            position=(float(centre[0]), float(centre[1]), float(floor)),
        )
        sc.add_light_directional("/sun", intensity=1.2, position=(2.0, 1.0, 3.0))
        camera = self.server.initial_camera
        view = np.array([1.3, 0.95, 0.6])  # from the front left, above
        right = np.cross(-view, [0.0, 0.0, 1.0])
        look = centre + 0.3 * radius * right / np.linalg.norm(right)  # clear of the controls
        camera.look_at = look
        camera.position = look + radius * view
        camera.up = (0.0, 0.0, 1.0)

    def select_test(self, group: str | None, test: str | None) -> None:
        """Show the paths of ``content.path_sets[group][test]`` (no-op without path sets)."""
        if group is None or test is None:
            return
        with self._lock:
            if self.path_nodes is not None:
                self.path_nodes.remove()
            paths = self.content.path_sets[group][test]
            methods = list(paths.paths)
            self.path_nodes = PathNodes(
                self.server, paths, method_colours(methods, paths.reference)
            )
            for m in methods:
                self.path_nodes.show(m, self.controls.method_shown(m))
            self.controls.set_duration(self.duration())
            self.path_nodes.set_time(self.time)

    def duration(self) -> float:
        """Length of what is played, s: the motion's, else the selected test's."""
        if self.content.motion is not None:
            return float(self.content.motion.times[-1])
        if self.path_nodes is not None:
            return self.path_nodes.paths.duration
        return self.content.duration

    def set_time(self, t: float) -> None:
        """Pose everything at time ``t`` s (the time slider's callback); :attr:`time` is set
        once everything is posed, so a reader that sees the new time sees the new pose."""
        t = float(t)
        with self._lock, self.server.atomic():
            if self.motion_nodes is not None:
                self.motion_nodes.set_time(t)
            if self.path_nodes is not None:
                self.path_nodes.set_time(t)
            self.time = t

    def _play(self) -> None:
        period = 1.0 / self.options.fps
        last = time.perf_counter()
        while not self._stop.wait(period):
            now = time.perf_counter()
            dt, last = now - last, now
            c = self.controls
            if not c.playing:
                continue
            t = self.time + dt * c.speed_factor
            end = self.duration()
            if t > end:
                t = 0.0 if c.loop else end
                c.playing = c.loop
            c.show_time(t)

    def close(self) -> None:
        """Stop playback and the server."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()


def serve(content: ViewContent, robot: RobotModel, options: ViewerOptions, browser: bool) -> int:
    """Run a viewer of ``content`` until Ctrl-C; opens the page in a browser when ``browser``."""
    viewer = Viewer(content, robot, options)
    print(f"eigenmotion view: {content.kind} {content.source} at {viewer.url} (Ctrl-C to stop)")
    if browser:
        import webbrowser

        webbrowser.open(viewer.url)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.close()
    return 0
