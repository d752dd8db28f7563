"""Joint trajectories out of the process: ``.npz``, ``.csv`` and ROS 2 ``.mcap``.

A :class:`JointTrajectory` is what a robot stack runs: times, joint angles and velocities with the
joint names, plus the Cartesian targets it was made for. Files:

* ``trajectory.npz`` (numpy, no pickle): ``t`` (T,) s, ``q`` (T, n) rad, ``qd`` (T, n) rad/s,
  ``joint_names`` (n,) and ``point_names`` (P,) fixed-width unicode, ``fps`` () Hz, ``points``
  (T, P, 3) m;
* ``trajectory.csv``: a header row ``t,<joint names>`` then one row per sample (angles, rad);
* ``trajectory.mcap``: one ROS 2 ``trajectory_msgs/msg/JointTrajectory`` on ``/joint_trajectory``
  (CDR, written with the pure-Python ``mcap`` / ``mcap-ros2-support`` packages: the
  ``eigenmotion[ros]`` extra; no ROS install needed).

Every file is written under a temporary name and renamed when complete. ``read_*`` read them back.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eigenmotion.errors import DataFormatError, InputError

TOPIC = "/joint_trajectory"
MSG_TYPE = "trajectory_msgs/msg/JointTrajectory"
_SEP = "=" * 80
#: The ROS 2 message definition with its dependencies (the concatenated form rosbag2 writes).
MSG_DEF = f"""std_msgs/Header header
string[] joint_names
JointTrajectoryPoint[] points
{_SEP}
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
{_SEP}
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
{_SEP}
MSG: trajectory_msgs/JointTrajectoryPoint
float64[] positions
float64[] velocities
float64[] accelerations
float64[] effort
builtin_interfaces/Duration time_from_start
{_SEP}
MSG: builtin_interfaces/Duration
int32 sec
uint32 nanosec
"""


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """A joint trajectory and the Cartesian targets it follows.

    Attributes:
        t: ``(T,)`` times from the start, s (increasing).
        q: ``(T, n)`` joint angles, rad.
        qd: ``(T, n)`` joint velocities, rad/s.
        joint_names: the ``n`` joints.
        points: ``(T, P, 3)`` Cartesian targets of the robot's points, m.
        point_names: the ``P`` points.
        fps: sampling rate, Hz.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    joint_names: tuple[str, ...]
    points: np.ndarray
    point_names: tuple[str, ...]
    fps: float

    def __post_init__(self) -> None:
        n, big_t = len(self.joint_names), len(self.t)
        if self.q.shape != (big_t, n) or self.qd.shape != (big_t, n):
            raise InputError(
                f"q and qd must be ({big_t}, {n}), got {self.q.shape}, {self.qd.shape}"
            )
        if self.points.shape != (big_t, len(self.point_names), 3):
            raise InputError(f"points must be ({big_t}, {len(self.point_names)}, 3)")
        if big_t > 1 and not np.all(np.diff(self.t) > 0):
            raise InputError("trajectory times must increase")

    @staticmethod
    def from_samples(
        t: np.ndarray,
        q: np.ndarray,
        joint_names: Sequence[str],
        points: np.ndarray,
        point_names: Sequence[str],
    ) -> JointTrajectory:
        """A trajectory from uniformly sampled ``t`` (T,), ``q`` (T, n) and targets; ``qd`` by
        central differences."""
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        if len(t) > 1 and not np.all(np.diff(t) > 0):
            raise InputError("trajectory times must increase")
        qd = np.gradient(q, t, axis=0) if len(t) > 1 else np.zeros_like(q)
        fps = 1.0 / float(np.median(np.diff(t))) if len(t) > 1 else 0.0
        return JointTrajectory(
            t, q, qd, tuple(joint_names), np.asarray(points, float), tuple(point_names), fps
        )


def from_task_log(log, joint_names: Sequence[str], fps: float | None = None) -> JointTrajectory:
    """The joint angles the robot had in a task run (:class:`~eigenmotion.sim.task.TaskLog`),
    with the commanded targets; time from the start of the reach, at the log's rate or resampled
    (linearly) at ``fps``."""
    t, q, points = log.times - log.times[0], log.q, log.targets
    if fps is not None:
        if not fps > 0:
            raise InputError(f"fps must be > 0, got {fps}")
        new_t = np.arange(0.0, t[-1] + 1e-9, 1.0 / fps)
        q = np.stack([np.interp(new_t, t, col) for col in q.T], axis=1)
        flat = points.reshape(len(t), -1)
        points = np.stack([np.interp(new_t, t, col) for col in flat.T], axis=1).reshape(
            len(new_t), *points.shape[1:]
        )
        t = new_t
    return JointTrajectory.from_samples(t, q, joint_names, points, log.point_names)


def _replace(tmp: Path, path: Path) -> Path:
    os.replace(tmp, path)
    return path


def _tmp(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp")


def write_npz(traj: JointTrajectory, path: str | Path) -> Path:
    """``trajectory.npz`` (see the module docstring)."""
    path = Path(path)
    tmp = _tmp(path)
    with open(tmp, "wb") as f:
        np.savez(
            f,
            t=traj.t,
            q=traj.q,
            qd=traj.qd,
            joint_names=np.array(traj.joint_names, dtype=str),
            fps=np.array(traj.fps),
            points=traj.points,
            point_names=np.array(traj.point_names, dtype=str),
        )
    return _replace(tmp, path)


def read_npz(path: str | Path) -> JointTrajectory:
    """Read :func:`write_npz`'s file (no pickle)."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            return JointTrajectory(
                z["t"],
                z["q"],
                z["qd"],
                tuple(str(s) for s in z["joint_names"]),
                z["points"],
                tuple(str(s) for s in z["point_names"]),
                float(z["fps"]),
            )
    except (OSError, KeyError, ValueError) as exc:
        raise DataFormatError(path, f"not an eigenmotion trajectory ({exc})") from None


def write_csv(traj: JointTrajectory, path: str | Path) -> Path:
    """``trajectory.csv``: header ``t,<joint names>``, one row per sample (s, rad)."""
    path = Path(path)
    tmp = _tmp(path)
    with open(tmp, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["t", *traj.joint_names])
        for t, q in zip(traj.t, traj.q, strict=True):
            writer.writerow([repr(float(t)), *(repr(float(v)) for v in q)])
    return _replace(tmp, path)


def read_csv(path: str | Path) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """``(joint_names, t (T,), q (T, n))`` of :func:`write_csv`'s file."""
    path = Path(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:1] != ["t"]:
        raise DataFormatError(path, "expected a header row t,<joint names>")
    values = np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(rows[0]))
    return tuple(rows[0][1:]), values[:, 0], values[:, 1:]


def _duration(seconds: float) -> dict[str, int]:
    ns = round(seconds * 1e9)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _ros_modules():
    try:
        from mcap.writer import CompressionType
        from mcap_ros2.writer import Writer
    except ImportError:
        raise InputError(
            "writing .mcap needs the mcap and mcap-ros2-support packages: "
            "pip install 'eigenmotion[ros]'"
        ) from None
    return Writer, CompressionType


def write_mcap(traj: JointTrajectory, path: str | Path, topic: str = TOPIC) -> Path:
    """``trajectory.mcap``: one ``trajectory_msgs/msg/JointTrajectory`` on ``topic``."""
    writer_cls, compression = _ros_modules()
    path = Path(path)
    tmp = _tmp(path)
    message = {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(traj.joint_names),
        "points": [
            {
                "positions": [float(v) for v in q],
                "velocities": [float(v) for v in qd],
                "accelerations": [],
                "effort": [],
                "time_from_start": _duration(float(t)),
            }
            for t, q, qd in zip(traj.t, traj.q, traj.qd, strict=True)
        ],
    }
    with open(tmp, "wb") as f:
        writer = writer_cls(f, compression=compression.NONE)
        schema = writer.register_msgdef(MSG_TYPE, MSG_DEF)
        writer.write_message(topic, schema, message, log_time=0, publish_time=0)
        writer.finish()
    return _replace(tmp, path)


def read_mcap(
    path: str | Path, topic: str = TOPIC
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]:
    """``(joint_names, t (T,), q (T, n), qd (T, n))`` of the first JointTrajectory on ``topic``,
    decoded with the mcap ROS 2 decoder."""
    try:
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory
    except ImportError:
        raise InputError("reading .mcap needs pip install 'eigenmotion[ros]'") from None
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, msg in reader.iter_decoded_messages(topics=[topic]):
            t = np.array(
                [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points]
            )
            q = np.array([p.positions for p in msg.points], dtype=float)
            qd = np.array([p.velocities for p in msg.points], dtype=float)
            return tuple(msg.joint_names), t, q, qd
    raise DataFormatError(Path(path), f"no message on {topic}")


def write_all(traj: JointTrajectory, folder: str | Path, mcap: bool = True) -> dict[str, Path]:
    """``trajectory.npz``, ``.csv`` and (``mcap``) ``.mcap`` in ``folder``."""
    folder = Path(folder)
    out = {
        "npz": write_npz(traj, folder / "trajectory.npz"),
        "csv": write_csv(traj, folder / "trajectory.csv"),
    }
    if mcap:
        out["mcap"] = write_mcap(traj, folder / "trajectory.mcap")
    return out
