"""Core data types: recordings, trial sets and trajectories of named 3-D points.

Conventions (see the README):

* SI units: metres, seconds, radians.
* World frame: x forward from the chest, y to the left, z up.
* Point names: ``l_thumb l_middle l_pinky l_elbow l_shoulder`` and the same with ``r_``, optionally
  ``l_wrist`` / ``r_wrist``. Data sets with fewer points use a subset; nothing requires all ten.
* Positions are ``(..., T, P, 3)`` arrays: time, point, xyz.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.interpolate import CubicSpline

from eigenmotion.errors import InputError
from eigenmotion.validate import (
    MAX_COORDINATE,
    MAX_DURATION,
    check_frame_rate,
    finite_within,
    max_abs,
)
from eigenmotion.validate import duration as check_duration

SIDES = ("l", "r")
HAND_POINTS = ("thumb", "middle", "pinky")
ARM_POINTS = (*HAND_POINTS, "elbow", "shoulder")
#: The ten points of interest of the paper: thumb, middle, pinky, elbow, shoulder of each arm.
POINTS_OF_INTEREST = tuple(f"{s}_{p}" for s in SIDES for p in ARM_POINTS)
#: Every point name the library knows.
KNOWN_POINTS = (*POINTS_OF_INTEREST, "l_wrist", "r_wrist")
DEFAULT_FRAMES = 101


def point_name(side: str, part: str) -> str:
    """Return the point name of ``part`` (e.g. ``"elbow"``) on ``side`` (``"l"`` or ``"r"``)."""
    if side not in SIDES:
        raise InputError(f"side must be 'l' or 'r', got {side!r}")
    return f"{side}_{part}"


def normalised_time(n_frames: int) -> np.ndarray:
    """Normalised time grid τ ∈ [0, 1] with ``n_frames`` samples, shape ``(n_frames,)``."""
    return np.linspace(0.0, 1.0, n_frames)


def time_derivative(
    positions: np.ndarray, duration: float | np.ndarray, axis: int = -3
) -> np.ndarray:
    """Velocity of curves sampled on the uniform normalised grid τ ∈ [0, 1].

    Args:
        positions: array whose ``axis`` is normalised time (second-order central differences,
            one-sided at the ends).
        duration: real duration(s) in seconds; broadcast against the leading axes.
    Returns:
        ``dp/dt = (dp/dτ) / T`` with the shape of ``positions`` (m/s for positions in m).
    """
    n = positions.shape[axis]
    dp_dtau = np.gradient(positions, 1.0 / (n - 1), axis=axis, edge_order=2)
    duration = np.asarray(duration, dtype=float)
    if duration.ndim:
        duration = duration.reshape(duration.shape + (1,) * (positions.ndim - duration.ndim))
    return dp_dtau / duration


def _names(point_names: Iterable[str]) -> tuple[str, ...]:
    names = tuple(point_names)
    if len(set(names)) != len(names):
        raise InputError(f"duplicate point names in {names}")
    return names


def _index(point_names: Sequence[str], names: Sequence[str]) -> list[int]:
    missing = [n for n in names if n not in point_names]
    if missing:
        raise InputError(f"unknown point(s) {missing}; available: {list(point_names)}")
    return [point_names.index(n) for n in names]


@dataclass(frozen=True, eq=False)
class Recording:
    """Named 3-D points over time, as read from one motion-capture file.

    Attributes:
        positions: ``(T, P, 3)`` array, m, in the world frame.
        point_names: the ``P`` point names.
        frame_rate: samples per second, Hz.
        labels: ``(T,)`` integer segment label per sample (0 = unlabelled), or ``None``.
        targets: per label, the target (goal) position ``(3,)`` in m where the source gives one.
        source: the file it came from.
        dataset: data set name; synthetic data sets say so in their name.
        synthetic: whether the motion was generated rather than recorded.
        frame_rate_assumed: True when the source does not state its frame rate.
    """

    positions: np.ndarray
    point_names: tuple[str, ...]
    frame_rate: float
    labels: np.ndarray | None = None
    targets: dict[int, np.ndarray] = field(default_factory=dict)
    source: str = ""
    dataset: str = ""
    synthetic: bool = False
    frame_rate_assumed: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "point_names", _names(self.point_names))
        pos = np.asarray(self.positions, dtype=float)
        if pos.ndim != 3 or pos.shape[2] != 3 or pos.shape[1] != len(self.point_names):
            raise InputError(
                f"{self.source or 'recording'}: positions must be (T, {len(self.point_names)}, 3), "
                f"got {pos.shape}"
            )
        object.__setattr__(self, "positions", pos)
        if self.labels is not None:
            labels = np.asarray(self.labels, dtype=int)
            if labels.shape != (pos.shape[0],):
                raise InputError(f"{self.source or 'recording'}: labels must be ({pos.shape[0]},)")
            object.__setattr__(self, "labels", labels)
        try:
            rate = check_frame_rate(self.frame_rate, "frame rate")
        except InputError as err:
            raise InputError(f"{self.source or 'recording'}: {err}") from None
        object.__setattr__(self, "frame_rate", rate)
        if (pos.shape[0] - 1) / rate > MAX_DURATION:
            raise InputError(
                f"{self.source or 'recording'}: {pos.shape[0]} samples at {rate:g} Hz last "
                f"{(pos.shape[0] - 1) / rate:.3g} s, more than {MAX_DURATION:g} s (check the "
                "frame rate)"
            )
        if max_abs(pos) > MAX_COORDINATE:
            raise InputError(
                f"{self.source or 'recording'}: positions must be NaN (missing) or within "
                f"{MAX_COORDINATE:g} m of the origin"
            )

    @property
    def n_samples(self) -> int:
        return self.positions.shape[0]

    @property
    def duration(self) -> float:
        """Duration in seconds from the first to the last sample."""
        return (self.n_samples - 1) / self.frame_rate

    def point(self, name: str) -> np.ndarray:
        """Positions of one point, ``(T, 3)`` m."""
        return self.positions[:, _index(self.point_names, [name])[0]]

    def select(self, names: Sequence[str]) -> Recording:
        """The same recording restricted to the points ``names`` (in that order)."""
        idx = _index(self.point_names, names)
        return replace(self, positions=self.positions[:, idx], point_names=tuple(names))


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One motion of named points on normalised time, with its real duration.

    Attributes:
        positions: ``(f, P, 3)`` array, m, sampled uniformly on τ ∈ [0, 1].
        point_names: the ``P`` point names.
        duration: real duration of the motion, s.
        dataset: where the motion comes from (a data set name or a method name).
    """

    positions: np.ndarray
    point_names: tuple[str, ...]
    duration: float
    dataset: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "point_names", _names(self.point_names))
        pos = np.asarray(self.positions, dtype=float)
        if pos.ndim != 3 or pos.shape[1:] != (len(self.point_names), 3) or pos.shape[0] < 2:
            raise InputError(
                f"trajectory positions must be (f >= 2, {len(self.point_names)}, 3), got {pos.shape}"
            )
        object.__setattr__(self, "duration", check_duration(self.duration, "trajectory duration"))
        if not finite_within(pos, MAX_COORDINATE):
            raise InputError(
                f"trajectory {self.dataset or ''} positions must be finite and within "
                f"{MAX_COORDINATE:g} m of the origin".replace("  ", " ")
            )
        object.__setattr__(self, "positions", pos)

    @property
    def n_frames(self) -> int:
        return self.positions.shape[0]

    @property
    def tau(self) -> np.ndarray:
        """Normalised time, ``(f,)``."""
        return normalised_time(self.n_frames)

    @property
    def times(self) -> np.ndarray:
        """Real time of each frame, ``(f,)`` s."""
        return self.tau * self.duration

    def point(self, name: str) -> np.ndarray:
        """Positions of one point, ``(f, 3)`` m."""
        return self.positions[:, _index(self.point_names, [name])[0]]

    def velocities(self) -> np.ndarray:
        """Velocities, ``(f, P, 3)`` m/s."""
        return time_derivative(self.positions, self.duration)

    def select(self, names: Sequence[str]) -> Trajectory:
        """The same trajectory restricted to the points ``names`` (in that order)."""
        idx = _index(self.point_names, names)
        return replace(self, positions=self.positions[:, idx], point_names=tuple(names))

    def with_points(self, names: Sequence[str], positions: np.ndarray) -> Trajectory:
        """A copy with the points ``names`` added or replaced by ``positions`` ``(f, k, 3)``."""
        positions = np.asarray(positions, dtype=float).reshape(self.n_frames, len(names), 3)
        out_names = list(self.point_names)
        out = [self.positions[:, i] for i in range(len(out_names))]
        for j, name in enumerate(names):
            if name in out_names:
                out[out_names.index(name)] = positions[:, j]
            else:
                out_names.append(name)
                out.append(positions[:, j])
        return replace(self, positions=np.stack(out, axis=1), point_names=tuple(out_names))

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities at real times ``times`` (s), by cubic spline on τ.

        Times outside ``[0, duration]`` hold the end values with zero velocity.

        Returns:
            ``(positions, velocities)``, each ``(len(times), P, 3)``, m and m/s.
        """
        spline = CubicSpline(self.tau, self.positions, axis=0)
        t = np.asarray(times, dtype=float)
        tau = np.clip(t / self.duration, 0.0, 1.0)
        inside = ((t >= 0) & (t <= self.duration))[:, None, None]
        return spline(tau), np.where(inside, spline(tau, 1) / self.duration, 0.0)


@dataclass(frozen=True, eq=False)
class TrialSet:
    """N demonstrations time-normalised to f frames.

    Attributes:
        positions: ``(N, f, P, 3)`` array, m, on normalised time τ ∈ [0, 1].
        point_names: the ``P`` point names.
        durations: ``(N,)`` real duration of each trial, s.
        targets: ``(N, 3)`` target (goal) position of each trial, m; NaN where unknown.
        labels: ``N`` trial labels (e.g. the target index or file and segment).
        dataset: data set name; synthetic data sets say so in their name.
        synthetic: whether the trials were generated rather than recorded.
    """

    positions: np.ndarray
    point_names: tuple[str, ...]
    durations: np.ndarray
    targets: np.ndarray | None = None
    labels: tuple[str, ...] = ()
    dataset: str = ""
    synthetic: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "point_names", _names(self.point_names))
        pos = np.asarray(self.positions, dtype=float)
        if pos.ndim != 4 or pos.shape[2:] != (len(self.point_names), 3):
            raise InputError(
                f"trial positions must be (N, f, {len(self.point_names)}, 3), got {pos.shape}"
            )
        n = pos.shape[0]
        if not finite_within(pos, MAX_COORDINATE):
            raise InputError(
                f"{self.dataset or 'trials'}: positions must be finite (fill gaps first) and "
                f"within {MAX_COORDINATE:g} m of the origin"
            )
        durations = np.asarray(self.durations, dtype=float).reshape(-1)
        if (
            durations.shape != (n,)
            or not np.all(np.isfinite(durations) & (durations > 0))
            or np.any(durations > MAX_DURATION)
        ):
            raise InputError(
                f"durations must be {n} numbers in (0, {MAX_DURATION:g}] s, got {durations}"
            )
        targets = (
            np.full((n, 3), np.nan)
            if self.targets is None
            else np.asarray(self.targets, dtype=float).reshape(n, 3)
        )
        labels = tuple(str(x) for x in self.labels) if self.labels else tuple(map(str, range(n)))
        if len(labels) != n:
            raise InputError(f"{len(labels)} labels for {n} trials")
        object.__setattr__(self, "positions", pos)
        object.__setattr__(self, "durations", durations)
        object.__setattr__(self, "targets", targets)
        object.__setattr__(self, "labels", labels)

    def __len__(self) -> int:
        return self.positions.shape[0]

    @property
    def n_trials(self) -> int:
        return self.positions.shape[0]

    @property
    def n_frames(self) -> int:
        return self.positions.shape[1]

    @property
    def tau(self) -> np.ndarray:
        """Normalised time, ``(f,)``."""
        return normalised_time(self.n_frames)

    def point(self, name: str) -> np.ndarray:
        """Positions of one point over all trials, ``(N, f, 3)`` m."""
        return self.positions[:, :, _index(self.point_names, [name])[0]]

    def select(self, names: Sequence[str]) -> TrialSet:
        """The same trials restricted to the points ``names`` (in that order)."""
        idx = _index(self.point_names, names)
        return replace(self, positions=self.positions[:, :, idx], point_names=tuple(names))

    def subset(self, indices: Sequence[int] | np.ndarray) -> TrialSet:
        """The trials at ``indices`` (integer indices or a boolean mask)."""
        idx = np.arange(self.n_trials)[np.asarray(indices)]
        return replace(
            self,
            positions=self.positions[idx],
            durations=self.durations[idx],
            targets=self.targets[idx],
            labels=tuple(self.labels[i] for i in idx),
        )

    def trial(self, i: int) -> Trajectory:
        """Trial ``i`` as a :class:`Trajectory`."""
        return Trajectory(
            self.positions[i], self.point_names, float(self.durations[i]), self.dataset
        )

    def velocities(self) -> np.ndarray:
        """Velocities of every trial, ``(N, f, P, 3)`` m/s."""
        return time_derivative(self.positions, self.durations)

    def mean(self) -> Trajectory:
        """The mean trial (positions averaged frame by frame, mean duration)."""
        return Trajectory(
            self.positions.mean(axis=0),
            self.point_names,
            float(self.durations.mean()),
            f"mean of {self.dataset}",
        )

    @staticmethod
    def concatenate(sets: Sequence[TrialSet]) -> TrialSet:
        """Stack trial sets that share point names and frame count."""
        if not sets:
            raise InputError("no trial sets to concatenate")
        first = sets[0]
        for s in sets[1:]:
            if s.point_names != first.point_names or s.n_frames != first.n_frames:
                raise InputError(
                    f"cannot concatenate trial sets with points {s.point_names} x {s.n_frames} "
                    f"frames and {first.point_names} x {first.n_frames} frames"
                )
        names = sorted({s.dataset for s in sets})
        return TrialSet(
            positions=np.concatenate([s.positions for s in sets]),
            point_names=first.point_names,
            durations=np.concatenate([s.durations for s in sets]),
            targets=np.concatenate([s.targets for s in sets]),
            labels=tuple(lab for s in sets for lab in s.labels),
            dataset=" + ".join(names),
            synthetic=any(s.synthetic for s in sets),
        )
