"""Success criteria of the task and their evaluation from its log (see :mod:`eigenmotion.sim.task`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.robot.scene import BallParams
from eigenmotion.types import HAND_POINTS


@dataclass(frozen=True)
class TaskCriteria:
    """Success thresholds: the paper-mode defaults, :meth:`closed_loop` for the regulated grip.

    ``grip_force`` bounds the mean and ``min_grip_force`` the least measured contact force of the
    left palm from the end of the grasp ramp on, N."""

    grip_force: tuple[float, float] = (5.0, 9.0)
    ball_path_rms: float = 0.03
    hand_tracking_rms: float = 0.02
    max_contact_gap: float = 0.1
    drop_height: float = 0.05
    min_grip_force: float = 0.0

    @staticmethod
    def closed_loop() -> TaskCriteria:
        """Mean grip 7 ± 1 N, least grip ≥ 4 N, ball path ≤ 2 cm RMS, reach tracking ≤ 2 cm."""
        return TaskCriteria(grip_force=(6.0, 8.0), ball_path_rms=0.02, min_grip_force=4.0)


def _rms(errors: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum(errors**2, axis=-1)))) if errors.size else float("nan")


def _longest_run(flags: np.ndarray) -> int:
    best = run = 0
    for f in flags:
        run = run + 1 if f else 0
        best = max(best, run)
    return best


def evaluate_task(
    log, criteria: TaskCriteria | None = None, ball: BallParams | None = None
) -> dict[str, float | bool]:
    """Success criteria of the task from its log (see the module docstring).

    The grip is the measured normal contact force of the ball on the left palm (not the F/T
    reading, which after the ball is gone would still hold the payload-compensation term);
    ``failure`` names the first criterion missed: ``"dropped"``, ``"slipped"`` (ball path),
    ``"force out of band"`` or ``"reach tracking"`` (``None`` on success)."""
    criteria = criteria or TaskCriteria()
    ball = ball or BallParams()
    names = list(log.point_names)
    reach = log.mask("reach")
    held = log.mask("hold", "move", "final_hold")
    move = log.mask("move")
    hand_idx = [i for i, n in enumerate(names) if n.split("_", 1)[-1] in HAND_POINTS]
    hand_rms = _rms((log.points - log.targets)[reach][:, hand_idx])
    path_rms = _rms(log.ball_position[move] - log.object_target[move])
    left = log.wrist_sides.index("l") if "l" in log.wrist_sides else 0
    grip = log.grip_force[held, left] if log.grip_force.size else np.zeros(0)
    wrist = np.linalg.norm(log.wrist[held, left, :3], axis=-1) if log.wrist.size else np.zeros(0)
    step = float(np.median(np.diff(log.times))) if len(log.times) > 1 else 1.0
    both = np.all(log.palm_contact, axis=1) if log.palm_contact.size else np.zeros(len(held), bool)
    gap = _longest_run(~both[held]) * step
    rest_z = ball.position[2] if ball.position is not None else log.ball_position[0, 2]
    floor = rest_z - criteria.drop_height
    dropped = bool(np.any(log.ball_position[held, 2] < floor) or gap > criteria.max_contact_gap)
    lo, hi = criteria.grip_force
    grip_mean = float(grip.mean()) if grip.size else float("nan")
    grip_min = float(grip.min()) if grip.size else float("nan")
    metrics: dict[str, float | bool | str | None] = {
        "ball_dropped": dropped,
        "grip_force_mean_N": grip_mean,
        "grip_force_min_N": grip_min,
        "grip_force_max_N": float(grip.max()) if grip.size else float("nan"),
        "wrist_force_mean_N": float(wrist.mean()) if wrist.size else float("nan"),
        "hand_tracking_rms_m": hand_rms,
        "ball_path_rms_m": path_rms,
        "longest_contact_gap_s": gap,
        "ball_min_height_m": float(log.ball_position[held, 2].min())
        if held.any()
        else float("nan"),
    }
    failure = None
    if dropped:
        failure = "dropped"
    elif not path_rms <= criteria.ball_path_rms:
        failure = "slipped"
    elif not (lo <= grip_mean <= hi and grip_min >= criteria.min_grip_force):
        failure = "force out of band"
    elif not hand_rms <= criteria.hand_tracking_rms:
        failure = "reach tracking"
    metrics["success"] = failure is None
    metrics["failure"] = failure
    return metrics
