"""The viewer's scene: the robot, its points and springs, the ball, and human vs method paths.

Node names (viser scene tree): ``/robot/<body>`` (a frame per body, posed by forward kinematics)
with the body's shapes below it, ``/points/robot/*`` and ``/points/targets/*`` (spheres),
``/springs`` (line segments from the robot's points to their targets), ``/ball`` and
``/stand`` (the task scene's ball stand), and
``/paths/<method>/...`` (a curve per point, a marker at the current time, and the arm as a
stick figure when the paths have shoulder, elbow and wrist).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eigenmotion.robot.model import RobotModel, point_positions
from eigenmotion.viewer.robot_geometry import RobotGeometry, body_poses, task_scene_shapes
from eigenmotion.viewer.trajectory_file import Motion
from eigenmotion.viz.scene_data import PathSet

ROBOT_POINT_RGB = (30, 110, 230)
TARGET_RGB = (235, 60, 50)
SPRING_RGB = (250, 150, 30)
BALL_RGB = (240, 200, 40)
#: Colours of the methods in order of appearance; the human reference is drawn black.
METHOD_RGB = (
    (230, 75, 55),
    (40, 130, 230),
    (50, 170, 90),
    (150, 90, 200),
    (240, 150, 20),
    (20, 170, 180),
    (200, 60, 150),
    (120, 120, 40),
)
HUMAN_RGB = (25, 25, 25)


def sample(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    """``values`` (T, ...) linearly interpolated at time ``t`` (clamped to the ends)."""
    if len(times) == 1 or t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    k = int(np.searchsorted(times, t, side="right")) - 1
    w = (t - times[k]) / (times[k + 1] - times[k])
    return (1 - w) * values[k] + w * values[k + 1]


class RobotNodes:
    """The robot in the scene: one frame per body with its shapes; :meth:`set_q` poses it."""

    def __init__(self, server: Any, robot: RobotModel, geometry: RobotGeometry) -> None:
        self.robot, self.geometry = robot, geometry
        self._data = robot.pin_model.createData()
        self.frames = {
            b: server.scene.add_frame(
                f"/robot/{b}", show_axes=False, axes_length=0.08, axes_radius=0.004
            )
            for b in geometry.bodies
        }
        self.shapes = [
            server.scene.add_mesh_simple(
                f"/robot/{geometry.bodies[s.body]}/{s.name}",
                s.vertices,
                s.faces,
                color=s.rgb,
                flat_shading=s.kind == "box",
            )
            for s in geometry.shapes
        ]

    def set_q(self, q: np.ndarray) -> None:
        """Pose every body at joint angles ``q`` ``(nq,)`` rad."""
        wxyz, pos = body_poses(self.robot, self.geometry, self._data, q)
        for i, handle in enumerate(self.frames.values()):
            handle.wxyz, handle.position = wxyz[i], pos[i]

    def show_frames(self, show: bool) -> None:
        for handle in self.frames.values():
            handle.show_axes = show

    def show_shapes(self, show: bool) -> None:
        for handle in self.shapes:
            handle.visible = show


class MotionNodes:
    """The robot playing a :class:`Motion` with its points, targets, springs and ball."""

    def __init__(
        self, server: Any, robot: RobotModel, geometry: RobotGeometry, motion: Motion
    ) -> None:
        self.motion = motion
        self.robot = RobotNodes(server, robot, geometry)
        self._model, self._data = robot, robot.create_data()
        self.names = tuple(n for n in motion.target_names if n in robot.point_names)
        self._target_index = [motion.target_names.index(n) for n in self.names]
        sc = server.scene
        self.points = [
            sc.add_icosphere(f"/points/robot/{n}", 0.012, ROBOT_POINT_RGB) for n in self.names
        ]
        self.targets = [
            sc.add_icosphere(f"/points/targets/{n}", 0.012, TARGET_RGB, opacity=0.85)
            for n in motion.target_names
        ]
        zeros = np.zeros((max(len(self.names), 1), 2, 3))
        self.springs = sc.add_line_segments(
            "/springs", zeros, SPRING_RGB, thickness=0.004, visible=bool(self.names)
        )
        self.ball, self.stand = None, []
        if motion.ball_position is not None:
            shapes, _ = task_scene_shapes(robot, motion.ball_position[0], motion.ball_radius)
            self.stand = [
                sc.add_mesh_simple(f"/stand/{s.name}", s.vertices, s.faces, color=s.rgb)
                for s in shapes
            ]
            self.ball = sc.add_icosphere(
                "/ball", motion.ball_radius, BALL_RGB, subdivisions=4, opacity=0.9
            )

    def set_time(self, t: float) -> None:
        m = self.motion
        q = sample(m.times, m.q, t)
        self.robot.set_q(q)
        robot_pts = point_positions(self._model, self._data, q, self.names) if self.names else None
        if m.targets is not None:
            targets = sample(m.times, m.targets, t)
            for handle, p in zip(self.targets, targets, strict=True):
                handle.position = p
            if robot_pts is not None:
                for handle, p in zip(self.points, robot_pts, strict=True):
                    handle.position = p
                ends = targets[self._target_index]
                self.springs.points = np.stack([robot_pts, ends], axis=1).astype(np.float32)
        if self.ball is not None:
            self.ball.position = sample(m.times, m.ball_position, t)
            if m.ball_quat is not None:
                quat = sample(m.times, m.ball_quat, t)
                self.ball.wxyz = quat / np.linalg.norm(quat)

    def show(self, part: str, visible: bool) -> None:
        """Show or hide ``robot``, ``frames``, ``points``, ``targets``, ``springs`` or ``ball``."""
        if part == "robot":
            self.robot.show_shapes(visible)
        elif part == "frames":
            self.robot.show_frames(visible)
        elif part == "ball" and self.ball is not None:
            for h in [self.ball, *self.stand]:
                h.visible = visible
        else:
            handles = {"points": self.points, "targets": self.targets, "springs": [self.springs]}
            for h in handles.get(part, []):
                h.visible = visible and (part != "springs" or bool(self.names))


def method_colours(methods: list[str], reference: str) -> dict[str, tuple[int, int, int]]:
    """A colour per method; the reference (the human) in black."""
    others = [m for m in methods if m != reference]
    out = {m: METHOD_RGB[i % len(METHOD_RGB)] for i, m in enumerate(others)}
    out[reference] = HUMAN_RGB
    return out


class PathNodes:
    """Human vs method curves of one :class:`PathSet`, a marker at the current time on each."""

    def __init__(
        self, server: Any, paths: PathSet, colours: dict[str, tuple[int, int, int]]
    ) -> None:
        self.paths = paths
        self.handles: dict[str, list[Any]] = {}
        self.markers: dict[str, list[tuple[int, Any]]] = {}
        self.sticks: dict[str, Any] = {}
        stick = [paths.points.index(p) for p in ("shoulder", "elbow", "wrist") if p in paths.points]
        self._stick = stick if len(stick) == 3 else []
        sc = server.scene
        for method, curves in paths.paths.items():
            rgb = colours[method]
            width = 0.006 if method == paths.reference else 0.004
            nodes, markers = [], []
            for j, point in enumerate(paths.points):
                curve = curves[j]
                if not np.all(np.isfinite(curve)):
                    continue
                base = f"/paths/{_safe(method)}/{point}"
                nodes.append(
                    sc.add_line_segments(
                        base, np.stack([curve[:-1], curve[1:]], axis=1), rgb, thickness=width
                    )
                )
                marker = sc.add_icosphere(f"{base}_now", 0.012, rgb, subdivisions=2)
                nodes.append(marker)
                markers.append((j, marker))
            if self._stick and all(np.all(np.isfinite(curves[j])) for j in self._stick):
                self.sticks[method] = sc.add_line_segments(
                    f"/paths/{_safe(method)}/arm", np.zeros((2, 2, 3)), rgb, thickness=0.012
                )
                nodes.append(self.sticks[method])
            self.handles[method], self.markers[method] = nodes, markers

    def set_time(self, t: float) -> None:
        ps = self.paths
        f = next(iter(ps.paths.values())).shape[1]
        tau = np.linspace(0.0, ps.duration, f)
        for method, curves in ps.paths.items():
            now = sample(tau, np.moveaxis(curves, 1, 0), t)  # (points, 3)
            for j, marker in self.markers.get(method, []):
                marker.position = now[j]
            if method in self.sticks:
                s, e, w = (now[j] for j in self._stick)
                self.sticks[method].points = np.array([[s, e], [e, w]], dtype=np.float32)

    def show(self, method: str, visible: bool) -> None:
        for h in self.handles.get(method, []):
            h.visible = visible

    def remove(self) -> None:
        for nodes in self.handles.values():
            for h in nodes:
                h.remove()
        self.handles, self.markers, self.sticks = {}, {}, {}


def _safe(name: str) -> str:
    """A scene-tree-safe node name (no slashes or spaces)."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
