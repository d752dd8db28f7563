"""Reading ``trajectory.npz`` (written by ``eigenmotion generate``) into a :class:`Motion`.

The file's arrays (``.npz``, read without pickle)::

    t (T,) s, increasing; q (T, n) rad; qd (T, n) rad/s; joint_names (n,) str; fps ();
    points (T, P, 3) m, the Cartesian targets; point_names (P,) str;
    optionally the ball: ball_position (3,) or (T, 3) m, ball_quat (4,) or (T, 4) (w, x, y, z),
    ball_radius () m -- or ball (4,): x, y, z, radius.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.robot.model import RobotModel
from eigenmotion.viz.scene_data import load_npz

TRAJECTORY_FILE = "trajectory.npz"
DEFAULT_BALL_RADIUS = 0.15


@dataclass(frozen=True, eq=False)
class Motion:
    """A robot motion with its targets and, optionally, a ball.

    Attributes:
        source: the file it came from.
        times: ``(T,)`` s, increasing.
        q: ``(T, n)`` joint angles, rad, columns in ``joint_names`` order.
        joint_names: the ``n`` joints.
        target_names: the ``P`` target points.
        targets: ``(T, P, 3)`` target positions, m (``None`` without targets).
        ball_position: ``(T, 3)`` m or ``None``; ball_quat: ``(T, 4)`` (w, x, y, z) or ``None``.
        ball_radius: m.
    """

    source: Path
    times: np.ndarray
    q: np.ndarray
    joint_names: tuple[str, ...]
    target_names: tuple[str, ...] = ()
    targets: np.ndarray | None = None
    ball_position: np.ndarray | None = None
    ball_quat: np.ndarray | None = None
    ball_radius: float = DEFAULT_BALL_RADIUS

    @classmethod
    def from_arrays(
        cls,
        source: Path,
        times: np.ndarray,
        q: np.ndarray,
        joint_names: Sequence[str] | np.ndarray,
        target_names: Sequence[str] | np.ndarray = (),
        targets: np.ndarray | None = None,
        ball_position: np.ndarray | None = None,
        ball_quat: np.ndarray | None = None,
        ball_radius: float = DEFAULT_BALL_RADIUS,
    ) -> Motion:
        """Check shapes and values; ``DataFormatError`` naming ``source`` and the array."""
        times = np.asarray(times, dtype=float)
        if times.ndim != 1 or len(times) < 1 or not np.all(np.isfinite(times)):
            raise DataFormatError(source, f"t must be a finite (T,) array, got shape {times.shape}")
        if len(times) > 1 and not np.all(np.diff(times) > 0):
            raise DataFormatError(source, "t must increase")
        n_t = len(times)
        names = tuple(str(n) for n in np.atleast_1d(joint_names))
        q = np.asarray(q, dtype=float)
        if q.shape != (n_t, len(names)) or not np.all(np.isfinite(q)):
            raise DataFormatError(
                source, f"q must be finite ({n_t}, {len(names)}) (T, joints), got {q.shape}"
            )
        tnames = tuple(str(n) for n in np.atleast_1d(target_names)) if len(target_names) else ()
        if targets is not None:
            targets = np.asarray(targets, dtype=float)
            if targets.shape != (n_t, len(tnames), 3):
                raise DataFormatError(
                    source,
                    f"points must be ({n_t}, {len(tnames)}, 3) (T, point_names, xyz), "
                    f"got {targets.shape}",
                )
        if ball_position is not None:
            ball_position = _per_frame(source, "ball_position", ball_position, n_t, 3)
        if ball_quat is not None:
            ball_quat = _per_frame(source, "ball_quat", ball_quat, n_t, 4)
        if not np.isfinite(ball_radius) or ball_radius <= 0:
            raise DataFormatError(source, f"ball_radius must be > 0, got {ball_radius}")
        return cls(source, times, q, names, tnames, targets, ball_position, ball_quat, ball_radius)

    def for_robot(self, robot: RobotModel) -> Motion:
        """This motion with ``q``'s columns in ``robot``'s joint order.

        Raises:
            InputError: the joint names are not the robot's (names the missing and extra ones).
        """
        if self.joint_names == robot.joint_names:
            return self
        missing = [j for j in robot.joint_names if j not in self.joint_names]
        extra = [j for j in self.joint_names if j not in robot.joint_names]
        if missing or extra or len(set(self.joint_names)) != len(self.joint_names):
            raise InputError(
                f"{self.source}: its joints do not match the robot "
                f"({robot.description}): "
                + "; ".join(
                    s
                    for s in (
                        f"robot joints not in the file: {', '.join(missing[:6])}"
                        if missing
                        else "",
                        f"file joints not in the robot: {', '.join(extra[:6])}" if extra else "",
                    )
                    if s
                )
                + (" (pass the robot it was made for with --robot)" if missing or extra else "")
            )
        order = [self.joint_names.index(j) for j in robot.joint_names]
        return replace(self, q=self.q[:, order], joint_names=robot.joint_names)


def _per_frame(source: Path, key: str, value: np.ndarray, n_t: int, width: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (width,):
        arr = np.broadcast_to(arr, (n_t, width)).copy()
    if arr.shape != (n_t, width) or not np.all(np.isfinite(arr)):
        raise DataFormatError(source, f"{key} must be finite ({width},) or ({n_t}, {width})")
    return arr


def read_trajectory(path: str | Path) -> Motion:
    """Read a ``trajectory.npz`` (see the module docstring).

    Raises:
        DataFormatError: not readable, a required array missing, or wrong shapes.
    """
    path = Path(path)
    data = load_npz(path, ("t", "q", "joint_names"))
    ball_position, ball_radius = data.get("ball_position"), DEFAULT_BALL_RADIUS
    if "ball_radius" in data:
        ball_radius = float(data["ball_radius"])
    if "ball" in data and ball_position is None:
        ball = np.asarray(data["ball"], dtype=float).reshape(-1)
        if ball.shape != (4,):
            raise DataFormatError(path, f"ball must be (4,): x, y, z, radius; got {ball.shape}")
        ball_position, ball_radius = ball[:3], float(ball[3])
    has_points = "points" in data
    return Motion.from_arrays(
        path,
        times=data["t"],
        q=data["q"],
        joint_names=data["joint_names"],
        target_names=data["point_names"] if has_points and "point_names" in data else (),
        targets=data["points"] if has_points and "point_names" in data else None,
        ball_position=ball_position,
        ball_quat=data.get("ball_quat"),
        ball_radius=ball_radius,
    )
