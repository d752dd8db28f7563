"""Real recordings -> per-arm trial sets for the human-likeness benchmark.

Every format becomes a list of :class:`ArmTrials`: the reaches of one arm of one participant,
with points ``{side}_shoulder {side}_elbow {side}_wrist`` (the wrist is the hand centre
``(thumb + pinky) / 2`` where a data set has a hand triangle but no wrist), time-normalised to
``f`` frames, one trial per movement.

* ``roag``: one participant per file, one reach per ``interval_label`` (labels = target indices
  on the 7x7 grid, so the grid protocols apply).
* ``openpose`` and unlabelled recordings of the other formats: continuous motion, segmented by
  the speed of each arm's wrist (onset / offset, :class:`~eigenmotion.prepare.SpeedSegmentation`);
  every segment is its own "target" (its goal = its end point). Segments whose wrist moves less
  than ``min_distance`` are dropped (noise, not reaches).
* labelled recordings of the other formats: one trial per label (equal labels = same target).

Participants: ``"file"`` (one per file; the ROAG default), ``"folder"`` (files in folders of the
same name are pooled, e.g. ``Task1/Human1`` and ``Task2/Human1``; the default otherwise).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.benchmark.protocols import GridFunction, roag_grid
from eigenmotion.errors import InputError
from eigenmotion.generate.hand import hand_centre
from eigenmotion.io import FORMATS, read_recording
from eigenmotion.prepare import (
    PrepareOptions,
    SpeedSegmentation,
    speed_segments,
    trials_from_labels,
    trials_from_segments,
)
from eigenmotion.types import DEFAULT_FRAMES, SIDES, Recording, TrialSet

#: File patterns searched when a ``--data`` path is a folder.
PATTERNS = {
    "roag": ("*_complete_data.csv", "*.csv"),
    "openpose": ("trial*.txt", "*.txt"),
    "bvh": ("*.bvh",),
    "c3d": ("*.c3d",),
    "csv": ("*.csv",),
}
SEGMENTATIONS = ("auto", "labels", "speed", "none")
PARTICIPANT_FROM = ("auto", "file", "folder")
#: Speed segmentation for 30 Hz OpenPose fits (jittery): a little stricter than the default.
OPENPOSE_SEGMENTATION = SpeedSegmentation(threshold=0.12, min_duration=0.4, merge_gap=0.2)
#: Fewest trials an arm needs: leave-one-out must leave npc + 1 = 5 training trials.
MIN_TRIALS = 6


@dataclass(frozen=True, eq=False)
class ArmTrials:
    """The movements of one arm of one participant.

    Attributes:
        participant: participant id (e.g. ``"p01"``, ``"Human1"``).
        side: ``"l"`` or ``"r"``.
        trials: ``(N, f, 3, 3)`` trials of the points ``{side}_shoulder, {side}_elbow,
            {side}_wrist``, m; labels name the targets.
        grid: ``label -> (row, col)`` when the targets lie on a grid (ROAG), else ``None``.
        sources: the files the trials come from.
        notes: caveats found while loading (assumed frame rate, constant shoulders, ...).
        end_point: ``"wrist"`` or ``"hand centre"`` (what the ``{side}_wrist`` point is).
        segmentation: ``"labels"``, ``"speed"`` or ``"none"`` (joined by ``+`` when files differ).
    """

    participant: str
    side: str
    trials: TrialSet
    grid: GridFunction | None
    sources: tuple[str, ...]
    notes: tuple[str, ...] = ()
    end_point: str = "wrist"
    segmentation: str = "labels"

    @property
    def name(self) -> str:
        """``participant/side``, e.g. ``p01/r``."""
        return f"{self.participant}/{self.side}"

    @property
    def points(self) -> tuple[str, str, str]:
        """``(shoulder, elbow, wrist)`` point names."""
        return (f"{self.side}_shoulder", f"{self.side}_elbow", f"{self.side}_wrist")


def expand_paths(paths: Sequence[str | Path], fmt: str) -> list[Path]:
    """Files named by ``paths``: files as given, folders searched recursively for ``fmt`` files.

    Raises:
        InputError: a path does not exist, or a folder holds no file of the format.
    """
    if fmt not in FORMATS:
        raise InputError(f"`fmt` {fmt!r}: choose one of {', '.join(FORMATS)}")
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found: list[Path] = []
            for pattern in PATTERNS[fmt]:
                found = sorted(q for q in p.rglob(pattern) if q.is_file())
                if found:
                    break
            if not found:
                raise InputError(
                    f"`paths` {raw}: no {fmt} files ({', '.join(PATTERNS[fmt])}) in it"
                )
            out.extend(found)
        elif p.exists():
            out.append(p)
        else:
            raise InputError(f"`paths` {raw}: no such file or folder")
    if not out:
        raise InputError("`paths`: no files given")
    return list(dict.fromkeys(out))


def _participant(path: Path, fmt: str, how: str) -> str:
    if how == "auto":
        how = "file" if fmt == "roag" else "folder"
    if how == "folder":
        return path.parent.name or path.stem
    return path.stem.split("_")[0] if fmt == "roag" else path.stem


def _arm_recording(recording: Recording, side: str) -> tuple[Recording, str] | None:
    """The recording restricted to one arm's shoulder, elbow and wrist, or ``None``."""
    names = recording.point_names
    sh, el, wr = f"{side}_shoulder", f"{side}_elbow", f"{side}_wrist"
    if sh not in names or el not in names:
        return None
    if wr in names:
        return recording.select([sh, el, wr]), "wrist"
    hand = [f"{side}_thumb", f"{side}_pinky"]
    if all(h in names for h in hand):
        centre = hand_centre(recording.positions, names, side)
        pos = np.stack([recording.point(sh), recording.point(el), centre], axis=1)
        return replace(recording, positions=pos, point_names=(sh, el, wr)), "hand centre"
    return None


def _segments(
    arm: Recording, side: str, segmentation: str, speed: SpeedSegmentation, min_distance: float
) -> list[tuple[int, int]]:
    if segmentation == "none":
        return [(0, arm.n_samples)]
    segs = speed_segments(arm, replace(speed, point=f"{side}_wrist"))
    wrist = arm.point(f"{side}_wrist")
    return [(a, b) for a, b in segs if np.linalg.norm(wrist[b - 1] - wrist[a]) >= min_distance]


def _notes(
    recording: Recording,
    arm: Recording,
    side: str,
    fmt: str,
    how: str,
    speed: SpeedSegmentation,
    min_distance: float,
) -> list[str]:
    notes = []
    if how == "speed":
        notes.append(
            f"continuous motion cut by wrist speed (above {speed.threshold:g} m/s, at least "
            f"{speed.min_duration:g} s, wrist moving at least {100 * min_distance:g} cm): every "
            "segment is its own target, its goal is its end point"
        )
    if fmt == "openpose":
        notes.append(
            "OpenPose joints from RGB-D fitted to a fixed-length arm: jittery (jumps up to about "
            "13 cm a frame); 'up' is only roughly vertical (the camera looks down at the table), "
            "which the elbow elevation angle relies on"
        )
    if recording.frame_rate_assumed:
        notes.append(
            f"frame rate not stated in the source; {recording.frame_rate:g} Hz assumed "
            "(scales every velocity)"
        )
    shoulder = arm.point(f"{side}_shoulder")
    if np.ptp(shoulder, axis=0).max() < 1e-3:
        notes.append("shoulder constant over the recording (a fitted model, not a measurement)")
    if recording.synthetic:
        notes.append("SYNTHETIC data, not a recording")
    return notes


def load_arm_trials(
    paths: Sequence[str | Path],
    fmt: str,
    *,
    reader_options: Mapping[str, Any] | None = None,
    participant_from: str = "auto",
    segmentation: str = "auto",
    speed: SpeedSegmentation | None = None,
    min_distance: float = 0.03,
    n_frames: int = DEFAULT_FRAMES,
) -> list[ArmTrials]:
    """Read recordings and cut them into per-arm, per-participant trial sets.

    Args:
        paths: files or folders (searched recursively for the format's files).
        fmt: one of ``roag openpose bvh c3d csv``.
        reader_options: passed to the reader (``frame_rate``, ``point_map``, ``units`` ...).
        participant_from: ``"file"``, ``"folder"`` or ``"auto"`` (see the module docstring).
        segmentation: ``"labels"``, ``"speed"``, ``"none"`` (one trial per file) or ``"auto"``
            (labels where the recording has them, else speed).
        speed: speed-segmentation thresholds (default: :data:`OPENPOSE_SEGMENTATION` for
            OpenPose, :class:`SpeedSegmentation` defaults otherwise).
        min_distance: speed segments whose wrist moves less than this are dropped, m.
        n_frames: frames per trial.
    Returns:
        One :class:`ArmTrials` per participant and arm with at least :data:`MIN_TRIALS` trials,
        ordered by participant then side.
    Raises:
        InputError: bad options, unreadable files, or no arm with enough trials.
    """
    if segmentation not in SEGMENTATIONS:
        raise InputError(
            f"`segmentation` {segmentation!r}: choose one of {', '.join(SEGMENTATIONS)}"
        )
    if participant_from not in PARTICIPANT_FROM:
        raise InputError(
            f"`participant_from` {participant_from!r}: choose one of {', '.join(PARTICIPANT_FROM)}"
        )
    files = expand_paths(paths, fmt)
    speed = speed or (OPENPOSE_SEGMENTATION if fmt == "openpose" else SpeedSegmentation())
    prep = PrepareOptions(n_frames=n_frames)
    groups: dict[tuple[str, str], list[tuple[TrialSet, str, str, list[str], str]]] = {}
    for path in files:
        rec = read_recording(path, fmt, **dict(reader_options or {}))
        who = _participant(path, fmt, participant_from)
        how = segmentation
        if how == "auto":
            how = "labels" if rec.labels is not None else "speed"
        if how == "labels" and rec.labels is None:
            raise InputError(f"{path}: `segmentation` labels, but the file has no segment labels")
        for side in SIDES:
            arm = _arm_recording(rec, side)
            if arm is None:
                continue
            arm_rec, end_point = arm
            if how == "labels":
                trials = trials_from_labels(arm_rec, prep)
            else:
                segs = _segments(arm_rec, side, how, speed, min_distance)
                if not segs:
                    continue
                stem = "/".join(path.parts[-3:]) if fmt == "openpose" else path.name
                labels = [f"{stem}#{k}" for k in range(len(segs))]
                trials = trials_from_segments(
                    arm_rec, segs, prep, labels=labels, target_point=f"{side}_wrist"
                )
            groups.setdefault((who, side), []).append(
                (
                    trials,
                    str(path),
                    end_point,
                    _notes(rec, arm_rec, side, fmt, how, speed, min_distance),
                    how,
                )
            )
    if not groups:
        raise InputError(
            f"no arm with shoulder, elbow and wrist (or hand) points in {len(files)} {fmt} file(s)"
        )
    out = []
    for (who, side), parts in sorted(groups.items()):
        trials = TrialSet.concatenate([p[0] for p in parts])
        if len(trials) < MIN_TRIALS:
            continue
        notes = tuple(dict.fromkeys(n for p in parts for n in p[3]))
        how = "+".join(dict.fromkeys(p[4] for p in parts))
        out.append(
            ArmTrials(
                participant=who,
                side=side,
                trials=replace(trials, dataset=f"{fmt}:{who}/{side}"),
                grid=roag_grid if fmt == "roag" else None,
                sources=tuple(p[1] for p in parts),
                notes=notes,
                end_point=parts[0][2],
                segmentation=how,
            )
        )
    if not out:
        counts = ", ".join(
            f"{w}/{s}: {sum(len(p[0]) for p in ps)}" for (w, s), ps in groups.items()
        )
        raise InputError(
            f"no arm has at least {MIN_TRIALS} trials ({counts}); give more recordings or "
            "change `segmentation`"
        )
    return out


def select_participants(
    arms: Sequence[ArmTrials], participants: Sequence[str] | None
) -> list[ArmTrials]:
    """The arms of ``participants`` (all arms when ``None``).

    Raises:
        InputError: a participant is not in the data.
    """
    if not participants:
        return list(arms)
    wanted = set(participants)
    known = sorted({a.participant for a in arms})
    missing = sorted(wanted - set(known))
    if missing:
        raise InputError(
            f"`participants`: {', '.join(missing)} not in the data (have {', '.join(known)})"
        )
    return [a for a in arms if a.participant in wanted]


def arm_lengths(arm: ArmTrials) -> tuple[float, float]:
    """The participant's median upper-arm and forearm lengths over all frames, m."""
    sh, el, wr = (arm.trials.point(p) for p in arm.points)
    return (
        float(np.median(np.linalg.norm(el - sh, axis=-1))),
        float(np.median(np.linalg.norm(wr - el, axis=-1))),
    )
