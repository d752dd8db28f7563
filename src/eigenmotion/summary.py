"""Summaries of recordings: the numbers ``eigenmotion inspect`` prints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.prepare import SpeedSegmentation, label_segments, speed_segments
from eigenmotion.types import SIDES, Recording


@dataclass(frozen=True)
class RecordingSummary:
    """Trials and statistics of one recording.

    Attributes:
        segmentation: ``"labels"``, ``"speed"`` or ``"none"`` (the whole recording is one trial).
        segments: ``[(start, stop), ...]`` sample ranges of the trials.
        durations: ``(n,)`` trial durations, s.
        path_point: the point whose path length is reported.
        path_lengths: ``(n,)`` path length of ``path_point`` per trial, m.
        missing: fraction of missing (NaN) samples over all points.
    """

    segmentation: str
    segments: list[tuple[int, int]]
    durations: np.ndarray
    path_point: str
    path_lengths: np.ndarray
    missing: float


def _path_point(recording: Recording) -> str:
    for part in ("wrist", "middle", "thumb"):
        for side in SIDES:
            if f"{side}_{part}" in recording.point_names:
                return f"{side}_{part}"
    return recording.point_names[0]


def summarise(recording: Recording, segmentation: str = "auto") -> RecordingSummary:
    """Segment a recording (by labels, by speed, or not at all) and measure its trials.

    Args:
        recording: the recording.
        segmentation: ``"auto"`` (labels if the recording has them, else none), ``"labels"``,
            ``"speed"`` or ``"none"``.
    """
    if segmentation == "auto":
        segmentation = "labels" if recording.labels is not None else "none"
    if segmentation == "labels" and recording.labels is not None:
        segs = [(a, b) for _, a, b in label_segments(recording.labels)]
    elif segmentation == "speed":
        segs = speed_segments(recording, SpeedSegmentation())
    else:
        segmentation, segs = "none", [(0, recording.n_samples)]
    point = _path_point(recording)
    p = recording.point(point)
    lengths = np.array(
        [np.nansum(np.linalg.norm(np.diff(p[a:b], axis=0), axis=1)) for a, b in segs]
    )
    durations = np.array([(b - a - 1) / recording.frame_rate for a, b in segs])
    return RecordingSummary(
        segmentation=segmentation,
        segments=segs,
        durations=durations,
        path_point=point,
        path_lengths=lengths,
        missing=float(np.mean(~np.isfinite(recording.positions))),
    )


def _stats(values: np.ndarray, unit: str) -> str:
    if values.size == 0:
        return "-"
    return (
        f"min {values.min():.2f} {unit}, median {np.median(values):.2f} {unit}, "
        f"max {values.max():.2f} {unit}"
    )


def format_summary(recording: Recording, summary: RecordingSummary) -> str:
    """Human-readable summary, several lines."""
    rate = f"{recording.frame_rate:g} Hz"
    if recording.frame_rate_assumed:
        rate += " (assumed: the source does not state it)"
    kind = "synthetic" if recording.synthetic else "recorded"
    lines = [
        f"{recording.source}  [{recording.dataset}, {kind}]",
        f"  points ({len(recording.point_names)}): {' '.join(recording.point_names)}",
        f"  frame rate: {rate}",
        f"  samples: {recording.n_samples} ({recording.duration:.1f} s)"
        + (f", {100 * summary.missing:.1f} % missing" if summary.missing else ""),
        f"  trials: {len(summary.segments)} (segmentation: {summary.segmentation})",
        f"  duration: {_stats(summary.durations, 's')}",
        f"  path length ({summary.path_point}): {_stats(summary.path_lengths, 'm')}",
    ]
    return "\n".join(lines)
