"""Data preparation: segmentation, gap filling, smoothing, time normalisation, human-to-robot scaling.

docs/method.md §3: recordings of named points become a :class:`~eigenmotion.types.TrialSet` of trials
resampled to ``f`` frames on normalised time (cubic spline), each keeping its real duration, target
and label. Geometric scaling (§3.4) removes the difference between human and robot arm lengths.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

from eigenmotion.errors import InputError
from eigenmotion.types import DEFAULT_FRAMES, SIDES, Recording, TrialSet

if TYPE_CHECKING:
    from eigenmotion.robot.model import RobotModel


@dataclass(frozen=True)
class PrepareOptions:
    """How recordings become trials.

    Attributes:
        n_frames: frames per trial after time normalisation (f).
        smooth: apply a Savitzky-Golay smoother before resampling.
        smooth_window: smoother window, samples (odd).
        smooth_order: smoother polynomial order.
        max_gap: longest run of missing samples (NaN) that is interpolated, samples; longer gaps are
            an error naming the trial and the frame range.
        min_samples: trials shorter than this are an error (too short to resample).
    """

    n_frames: int = DEFAULT_FRAMES
    smooth: bool = True
    smooth_window: int = 9
    smooth_order: int = 3
    max_gap: int = 12
    min_samples: int = 8

    def __post_init__(self) -> None:
        if self.n_frames < 2:
            raise InputError(f"n_frames must be >= 2, got {self.n_frames}")
        if self.smooth_window % 2 == 0 or self.smooth_window <= self.smooth_order:
            raise InputError("smooth_window must be odd and larger than smooth_order")


# --- gaps and smoothing -------------------------------------------------------------------------


def _nan_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges ``[a, b)`` where ``mask`` is True."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return list(zip(edges[::2], edges[1::2], strict=True))


def fill_gaps(positions: np.ndarray, max_gap: int, name: str = "trial") -> np.ndarray:
    """Interpolate short runs of missing samples.

    Args:
        positions: ``(T, P, 3)`` array, m, NaN where a sample is missing.
        max_gap: longest run of missing samples that is filled (cubic spline through the valid
            samples; linear where fewer than four are valid).
        name: used in the error message.
    Returns:
        A filled copy.
    Raises:
        InputError: a gap is longer than ``max_gap`` or touches the start or end of the trial.
    """
    out = np.array(positions, dtype=float, copy=True)
    t = np.arange(out.shape[0])
    for p in range(out.shape[1]):
        missing = ~np.isfinite(out[:, p]).all(axis=1)
        if not missing.any():
            continue
        for a, b in _nan_runs(missing):
            if b - a > max_gap or a == 0 or b == out.shape[0]:
                where = "at the start" if a == 0 else "at the end" if b == out.shape[0] else ""
                raise InputError(
                    f"{name}: point {p} is missing in frames {a}-{b - 1} "
                    f"({b - a} samples {where}; at most {max_gap} interior samples are filled)".replace(
                        " )", ")"
                    )
                )
        valid = ~missing
        if valid.sum() >= 4:
            out[missing, p] = CubicSpline(t[valid], out[valid, p], axis=0)(t[missing])
        else:
            for k in range(3):
                out[missing, p, k] = np.interp(t[missing], t[valid], out[valid, p, k])
    return out


def smooth(positions: np.ndarray, window: int = 9, order: int = 3) -> np.ndarray:
    """Savitzky-Golay smoothing along time of a ``(T, P, 3)`` array (window shrunk for short trials)."""
    n = positions.shape[0]
    w = min(window, n if n % 2 else n - 1)
    if w <= order:
        return np.array(positions, copy=True)
    return savgol_filter(positions, w, order, axis=0, mode="interp")


def sampled_velocities(recording: Recording, window: int = 9, order: int = 3) -> np.ndarray:
    """Velocities of a raw recording by a Savitzky-Golay derivative, ``(T, P, 3)`` m/s."""
    n = recording.n_samples
    w = min(window, n if n % 2 else n - 1)
    if w <= order:
        return np.gradient(recording.positions, 1.0 / recording.frame_rate, axis=0)
    return savgol_filter(
        recording.positions,
        w,
        order,
        deriv=1,
        delta=1.0 / recording.frame_rate,
        axis=0,
        mode="interp",
    )


# --- segmentation -------------------------------------------------------------------------------


def label_segments(labels: np.ndarray) -> list[tuple[int, int, int]]:
    """Contiguous runs of equal non-zero labels as ``(label, start, stop)`` (stop exclusive)."""
    labels = np.asarray(labels)
    change = np.flatnonzero(np.diff(labels)) + 1
    bounds = np.concatenate([[0], change, [labels.size]])
    return [
        (int(labels[a]), int(a), int(b)) for a, b in itertools.pairwise(bounds) if labels[a] != 0
    ]


@dataclass(frozen=True)
class SpeedSegmentation:
    """Onset / offset detection on the speed of one point.

    A movement starts where the (smoothed) speed rises above ``onset_fraction`` of the segment's
    peak speed and ends where it falls below it; ``threshold`` (m/s) is the absolute speed that
    separates motion from rest in the first place.

    Attributes:
        point: the point whose speed is used (e.g. ``"r_wrist"``); ``None`` = the fastest of the hand
            points / wrists present.
        threshold: speed above which the subject is moving, m/s.
        onset_fraction: fraction of each movement's peak speed that marks its onset and offset.
        min_duration: shorter movements are dropped, s.
        merge_gap: pauses shorter than this inside a movement are bridged, s.
    """

    point: str | None = None
    threshold: float = 0.10
    onset_fraction: float = 0.05
    min_duration: float = 0.3
    merge_gap: float = 0.15


def _speed_point(recording: Recording, point: str | None) -> int:
    if point is not None:
        if point not in recording.point_names:
            raise InputError(f"segmentation point {point!r} not in {list(recording.point_names)}")
        return recording.point_names.index(point)
    for cand in (f"{s}_{p}" for p in ("wrist", "middle", "thumb") for s in SIDES):
        if cand in recording.point_names:
            return recording.point_names.index(cand)
    return 0


def speed_segments(
    recording: Recording, options: SpeedSegmentation | None = None
) -> list[tuple[int, int]]:
    """Movement segments of a continuous recording, ``[(start, stop), ...]`` sample indices.

    Args:
        recording: an unsegmented recording (NaN-free on the segmentation point).
        options: thresholds; defaults of :class:`SpeedSegmentation`.
    """
    opt = options or SpeedSegmentation()
    p = _speed_point(recording, opt.point)
    vel = sampled_velocities(recording.select([recording.point_names[p]]))[:, 0]
    speed = np.linalg.norm(vel, axis=1)
    moving = speed > opt.threshold
    runs = _nan_runs(moving)
    merged: list[list[int]] = []
    gap = round(opt.merge_gap * recording.frame_rate)
    for a, b in runs:
        if merged and a - merged[-1][1] <= gap:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    out = []
    min_len = round(opt.min_duration * recording.frame_rate)
    for a, b in merged:
        peak = speed[a:b].max()
        level = opt.onset_fraction * peak
        start = a
        while start > 0 and speed[start - 1] > level and speed[start - 1] < speed[start] + 1e-12:
            start -= 1
        stop = b
        while stop < speed.size and speed[stop] > level and speed[stop] < speed[stop - 1] + 1e-12:
            stop += 1
        if stop - start >= max(min_len, 2):
            out.append((int(start), int(stop)))
    return out


# --- trials -------------------------------------------------------------------------------------


def resample(positions: np.ndarray, n_frames: int) -> np.ndarray:
    """Cubic-spline resampling of a ``(T, ...)`` array onto ``n_frames`` uniform samples."""
    t = np.linspace(0.0, 1.0, positions.shape[0])
    return CubicSpline(t, positions, axis=0)(np.linspace(0.0, 1.0, n_frames))


def _trial(
    recording: Recording, start: int, stop: int, options: PrepareOptions, name: str
) -> tuple[np.ndarray, float]:
    seg = recording.positions[start:stop]
    if seg.shape[0] < options.min_samples:
        raise InputError(
            f"{name}: only {seg.shape[0]} samples (at least {options.min_samples} are needed)"
        )
    seg = fill_gaps(seg, options.max_gap, name)
    if options.smooth:
        seg = smooth(seg, options.smooth_window, options.smooth_order)
    return resample(seg, options.n_frames), (seg.shape[0] - 1) / recording.frame_rate


def trials_from_segments(
    recording: Recording,
    segments: Sequence[tuple[int, int]],
    options: PrepareOptions | None = None,
    labels: Sequence[str] | None = None,
    target_point: str | None = None,
) -> TrialSet:
    """Cut, clean and time-normalise segments of a recording.

    Args:
        recording: the source recording.
        segments: ``[(start, stop), ...]`` sample ranges (stop exclusive).
        options: preparation options.
        labels: one label per segment; default ``"<source>#<k>"``.
        target_point: the point whose last sample is the trial's target; default: the wrist (or
            middle finger) of the first side present, else the last point.
    Returns:
        The :class:`TrialSet`.
    """
    opt = options or PrepareOptions()
    if not segments:
        raise InputError(
            f"{recording.source or recording.dataset}: no segments to make trials from"
        )
    tp = _target_index(recording, target_point)
    labels = (
        list(labels)
        if labels is not None
        else [f"{recording.dataset}#{k}" for k in range(len(segments))]
    )
    pos, dur, tgt = [], [], []
    for (a, b), lab in zip(segments, labels, strict=True):
        p, d = _trial(recording, a, b, opt, f"{recording.source or recording.dataset} trial {lab}")
        pos.append(p)
        dur.append(d)
        tgt.append(p[-1, tp])
    return TrialSet(
        positions=np.stack(pos),
        point_names=recording.point_names,
        durations=np.asarray(dur),
        targets=np.stack(tgt),
        labels=tuple(labels),
        dataset=recording.dataset,
        synthetic=recording.synthetic,
    )


def _target_index(recording: Recording, target_point: str | None) -> int:
    if target_point is not None:
        return _speed_point(recording, target_point)
    for cand in (f"{s}_{p}" for s in SIDES for p in ("wrist", "middle")):
        if cand in recording.point_names:
            return recording.point_names.index(cand)
    return len(recording.point_names) - 1


def trials_from_labels(recording: Recording, options: PrepareOptions | None = None) -> TrialSet:
    """One trial per labelled interval of a recording (labels 0 are ignored).

    Targets are the recording's own per-label targets where it has them, else the last sample
    of the wrist. Labels are the label numbers as strings.
    """
    if recording.labels is None:
        raise InputError(
            f"{recording.source or recording.dataset}: recording has no segment labels"
        )
    runs = label_segments(recording.labels)
    trials = trials_from_segments(
        recording, [(a, b) for _, a, b in runs], options, labels=[str(k) for k, _, _ in runs]
    )
    if recording.targets:
        tgt = np.array(
            [recording.targets.get(k, trials.targets[i]) for i, (k, _, _) in enumerate(runs)]
        )
        trials = replace(trials, targets=tgt)
    return trials


def trials_from_speed(
    recording: Recording,
    options: PrepareOptions | None = None,
    segmentation: SpeedSegmentation | None = None,
) -> TrialSet:
    """One trial per movement found by speed-threshold onset / offset detection."""
    segs = speed_segments(recording, segmentation)
    if not segs:
        raise InputError(
            f"{recording.source or recording.dataset}: no movement found above "
            f"{(segmentation or SpeedSegmentation()).threshold} m/s"
        )
    return trials_from_segments(recording, segs, options)


def trials_from_recordings(
    recordings: Sequence[Recording], options: PrepareOptions | None = None
) -> TrialSet:
    """One trial per recording (each recording already holds exactly one movement)."""
    sets = [
        trials_from_segments(r, [(0, r.n_samples)], options, labels=[r.dataset or str(i)])
        for i, r in enumerate(recordings)
    ]
    out = TrialSet.concatenate(sets)
    targets = np.array(
        [
            next(iter(r.targets.values())) if r.targets else out.targets[i]
            for i, r in enumerate(recordings)
        ]
    )
    names = {r.dataset.split("#")[0] for r in recordings}
    return replace(out, targets=targets, dataset=" + ".join(sorted(names)))


# --- human -> robot scaling ---------------------------------------------------------------------


@dataclass(frozen=True)
class ArmDimensions:
    """Arm and shoulder dimensions of a body (human or robot).

    Attributes:
        upper_arm: shoulder-elbow length, m.
        forearm: elbow-wrist length, m.
        shoulder_width: distance between the two shoulder centres, m (0 for one-arm data).
        shoulder_centre: ``(3,)`` mid-shoulder point (or the shoulder of one-arm data) at rest, m.
    """

    upper_arm: float
    forearm: float
    shoulder_width: float
    shoulder_centre: np.ndarray

    @property
    def reach(self) -> float:
        return self.upper_arm + self.forearm


def _distal_point(trials: TrialSet, side: str) -> str | None:
    for part in ("wrist", "middle"):
        if f"{side}_{part}" in trials.point_names:
            return f"{side}_{part}"
    return None


def _sides(trials: TrialSet) -> list[str]:
    return [s for s in SIDES if {f"{s}_shoulder", f"{s}_elbow"} <= set(trials.point_names)]


def measure_arms(trials: TrialSet) -> ArmDimensions:
    """Median arm dimensions of the demonstrator in a trial set (docs/method.md §3.4).

    Upper arm = median |E - S|, forearm = median |W - E| over all frames of all trials and both
    sides (the wrist, or the middle finger if there is no wrist); the shoulder centre is the
    median first-frame mid-shoulder point.
    """
    sides = _sides(trials)
    if not sides:
        raise InputError(f"{trials.dataset}: needs shoulder and elbow points to measure the arms")
    up, fore = [], []
    for s in sides:
        sh, el = trials.point(f"{s}_shoulder"), trials.point(f"{s}_elbow")
        up.append(np.linalg.norm(el - sh, axis=-1).ravel())
        distal = _distal_point(trials, s)
        if distal is not None:
            fore.append(np.linalg.norm(trials.point(distal) - el, axis=-1).ravel())
    if not fore:
        raise InputError(
            f"{trials.dataset}: needs a wrist or middle-finger point to measure the forearm"
        )
    shoulders = np.stack([trials.point(f"{s}_shoulder")[:, 0] for s in sides])  # (sides, N, 3)
    width = (
        float(np.median(np.linalg.norm(shoulders[0] - shoulders[1], axis=-1)))
        if len(sides) == 2
        else 0.0
    )
    return ArmDimensions(
        upper_arm=float(np.median(np.concatenate(up))),
        forearm=float(np.median(np.concatenate(fore))),
        shoulder_width=width,
        shoulder_centre=np.median(shoulders.mean(axis=0), axis=0),
    )


def scale_to_robot(
    trials: TrialSet, robot: ArmDimensions, human: ArmDimensions | None = None
) -> TrialSet:
    """Geometric scaling of human demonstrations to robot size (docs/method.md §3.4).

    With ``s = robot.reach / human.reach`` and ``w = robot.shoulder_width / human.shoulder_width``:
    the mid-shoulder point moves by ``w`` times its human displacement from the human rest centre,
    each shoulder sits at ``w`` times its human offset from the mid-shoulder point, and every other
    point of an arm is ``p_R = S_R + s (p_H - S_H)`` about its own shoulder. One-arm data (no
    shoulder width) uses ``w = s``.

    Args:
        trials: human trials (our frame, m).
        robot: the robot's dimensions (``shoulder_centre`` in the robot frame).
        human: the demonstrator's dimensions; measured from ``trials`` if omitted.
    Returns:
        The scaled trials, in the robot frame.
    """
    human = human or measure_arms(trials)
    s = robot.reach / human.reach
    w = (
        robot.shoulder_width / human.shoulder_width
        if human.shoulder_width > 0 and robot.shoulder_width > 0
        else s
    )
    sides = _sides(trials)
    pos = trials.positions.copy()
    names = trials.point_names
    sh_idx = {side: names.index(f"{side}_shoulder") for side in sides}
    mid_h = np.mean([trials.positions[:, :, i] for i in sh_idx.values()], axis=0)  # (N, f, 3)
    mid_r = robot.shoulder_centre + w * (mid_h - human.shoulder_centre)
    for side, i in sh_idx.items():
        s_h = trials.positions[:, :, i]
        s_r = mid_r + w * (s_h - mid_h)
        for j, name in enumerate(names):
            if name.startswith(f"{side}_") and j != i:
                pos[:, :, j] = s_r + s * (trials.positions[:, :, j] - s_h)
        pos[:, :, i] = s_r
    targets = trials.targets
    if sides and np.isfinite(targets).all():
        # Targets follow the points they belong to: scale them about the mean shoulder at the end.
        s_end = np.mean([pos[:, -1, i] for i in sh_idx.values()], axis=0)
        s_end_h = np.mean([trials.positions[:, -1, i] for i in sh_idx.values()], axis=0)
        targets = s_end + s * (targets - s_end_h)
    return replace(
        trials, positions=pos, targets=targets, dataset=f"{trials.dataset} (robot-scaled)"
    )


def robot_dimensions(robot: RobotModel) -> ArmDimensions:
    """The robot's arm lengths, shoulder width and mid-shoulder point at its rest pose."""
    from eigenmotion.robot.model import point_positions, rest_pose

    sh = point_positions(robot, robot.create_data(), rest_pose(robot), ["l_shoulder", "r_shoulder"])
    return ArmDimensions(
        upper_arm=robot.link_lengths["upper_arm"],
        forearm=robot.link_lengths["forearm"],
        shoulder_width=float(np.linalg.norm(sh[0] - sh[1])),
        shoulder_centre=sh.mean(axis=0),
    )


def robot_scaled(robot: RobotModel, trials: TrialSet) -> TrialSet:
    """``trials`` scaled from the demonstrator's to the robot's size (docs/method.md §3.4)."""
    return scale_to_robot(trials, robot_dimensions(robot))
