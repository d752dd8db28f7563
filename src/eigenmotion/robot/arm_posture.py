"""Which elbow can an arm have with its hand at a given pose? (docs/method.md §6.6)

The elbow elevation model predicts a human elbow for a hand pose; a robot arm's joint limits may
not allow it. Near the body a human-like raised elbow with the palm turned across the chest puts
the built-in robot's wrist against its limits: the VDM then holds the arm twisted with the palm
turned off the ball (docs/method.md §6.6). :func:`feasible_elbow` answers the planning-time
question "where is the elbow of the arm posture that puts the hand there with every arm joint
well inside its limits, as close as possible to the elbow asked for?" by a bounded least-squares
search over the arm's joints (the waist and the other arm held). The controller stays free of
inverse kinematics: the answer only moves the elbow *target* on its circle.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel, point_jacobians, point_positions
from eigenmotion.types import HAND_POINTS


@dataclass(frozen=True)
class ElbowSearch:
    """Settings of :func:`feasible_elbow`.

    Attributes:
        limit_margin: every arm joint is kept this far inside its limits, rad.
        hand_tolerance: largest hand-point error of an accepted posture, m.
        elbow_weight: weight of the elbow's distance to the asked-for elbow against the hand
            points' errors (small: the hand is met first, the elbow chooses among the postures
            that meet it).
        starts: random starts besides the given posture (drawn with ``seed``); the search
            stops at the first posture that also meets the elbow within ``hand_tolerance``.
        seed: seed of the random starts.
        enabled: ``False`` keeps the elbow model's elbows as they are (the paper's targets).
    """

    limit_margin: float = np.deg2rad(15.0)
    hand_tolerance: float = 0.005
    elbow_weight: float = 0.05
    starts: int = 6
    seed: int = 0
    enabled: bool = True

    def __post_init__(self) -> None:
        if not 0.0 <= self.limit_margin < np.pi / 2:
            raise InputError(f"limit_margin must be in [0, π/2) rad, got {self.limit_margin}")
        if not (self.hand_tolerance > 0 and self.elbow_weight > 0 and self.starts >= 0):
            raise InputError("hand_tolerance and elbow_weight must be > 0, starts >= 0")


class ArmPosture(NamedTuple):
    """A posture found by :func:`feasible_elbow`: ``q`` ``(nq,)`` rad and its ``elbow`` ``(3,)`` m."""

    q: np.ndarray
    elbow: np.ndarray


def feasible_elbow(
    robot: RobotModel,
    q: np.ndarray,
    side: str,
    hand: np.ndarray,
    elbow: np.ndarray,
    search: ElbowSearch | None = None,
) -> ArmPosture | None:
    """The arm posture that puts the hand triangle at ``hand`` with the
    arm's joints ``search.limit_margin`` inside their limits, closest to ``elbow``.

    Args:
        robot: the robot (points ``{side}_thumb``, ``_middle``, ``_pinky``, ``_elbow``).
        q: ``(nq,)`` posture, rad: its waist and other arm are held, its arm is the first start.
        side: ``"l"`` or ``"r"``.
        hand: ``(3, 3)`` thumb, middle and pinky targets, m.
        elbow: ``(3,)`` the elbow asked for, m.
    Returns:
        The posture (``q`` with only this arm's joints changed) and its elbow, or ``None`` when
        no start meets the hand within ``search.hand_tolerance``.
    """
    search = search or ElbowSearch()
    joints = _arm_joints(robot, side)
    names = [f"{side}_{p}" for p in HAND_POINTS] + [f"{side}_elbow"]
    target = np.vstack([np.asarray(hand, dtype=float).reshape(3, 3), np.asarray(elbow, float)])
    weight = np.array([1.0, 1.0, 1.0, search.elbow_weight])[:, None]
    lo = robot.q_min[joints] + search.limit_margin
    hi = robot.q_max[joints] - search.limit_margin
    if np.any(lo >= hi):
        raise InputError(f"limit_margin leaves no range for a joint of arm {side!r}")
    data, base = robot.create_data(), np.array(q, dtype=float)

    def posture(x: np.ndarray) -> np.ndarray:
        full = base.copy()
        full[joints] = x
        return full

    def residual(x: np.ndarray) -> np.ndarray:
        return ((point_positions(robot, data, posture(x), names) - target) * weight).ravel()

    def jacobian(x: np.ndarray) -> np.ndarray:
        jac = point_jacobians(robot, data, posture(x), names)[:, :, joints]
        return (jac * weight[:, :, None]).reshape(-1, len(joints))

    rng = np.random.default_rng(search.seed)
    starts = [np.clip(base[joints], lo, hi)] + [rng.uniform(lo, hi) for _ in range(search.starts)]
    best, best_cost = None, np.inf
    for x0 in starts:
        fit = least_squares(residual, x0, jac=jacobian, bounds=(lo, hi), x_scale=1.0)
        error = np.linalg.norm(fit.fun.reshape(4, 3), axis=1) / weight[:, 0]
        if error[:3].max() <= search.hand_tolerance and fit.cost < best_cost:
            best, best_cost = fit.x, fit.cost
            if error[3] <= search.hand_tolerance:
                break  # the elbow asked for is feasible: nothing closer to find
    if best is None:
        return None
    found = posture(best)
    return ArmPosture(found, point_positions(robot, data, found, [f"{side}_elbow"])[0])


def _arm_joints(robot: RobotModel, side: str) -> Sequence[int]:
    if side not in robot.arms or side == "waist":
        raise InputError(f"robot has no arm {side!r}")
    if robot.nq != robot.nv:
        raise InputError("feasible_elbow needs a robot with one coordinate per joint")
    return [robot.joint_names.index(n) for n in robot.arms[side]]


__all__ = ["ArmPosture", "ElbowSearch", "feasible_elbow"]
