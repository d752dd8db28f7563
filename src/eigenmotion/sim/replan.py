"""Re-targeting the rest of the motion when the observed ball moves (closed-loop task).

The targets are planned for a ball pose; the observation of the real ball (true pose + error +
noise, :mod:`eigenmotion.sim.observation`) may differ. Each time the estimate moves by more than
``threshold`` (at most ``max_rate`` times a second) the remaining reach is regenerated from the
current commanded state: the correction c(t) of the hand points (centre shift d ``(3,)`` and the
radial shift of the hands for the observed radius) goes from its current value c(t₀) to the new
one c* along a minimum-jerk blend over ``lead`` of the remaining reach (at least ``min_blend`` s,
so late corrections may end after the reach), and stays there for the rest of the task (the move is planned relative to
the grasp, so it follows). Eigenmotion targets stay eigenmotion targets: the blend is added to
them, the start is untouched and the new goal is met exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.generate.baselines import minimum_jerk_profile


@dataclass(frozen=True)
class ReplanParams:
    """Re-targeting settings: ``threshold`` m of estimate change that triggers a re-plan,
    ``max_rate`` Hz, ``min_blend`` s, ``lead`` (the share of the remaining reach over which a
    correction is blended in: below 1 the hands take their new course early, so a ball larger or
    farther aside than planned is passed around, not hit on the way) and ``enabled``."""

    threshold: float = 0.002
    max_rate: float = 100.0
    min_blend: float = 0.3
    lead: float = 0.5
    enabled: bool = True


class Retarget:
    """Correction ``(4,)`` (dx, dy, dz, dr in m) of the planned targets over time.

    Args:
        params: re-targeting settings.
        plan: planned ball centre ``(3,)`` and radius ``(m)`` as ``(x, y, z, R)``.
        goal_time: time the reach ends, s.
    """

    def __init__(self, params: ReplanParams, plan: np.ndarray, goal_time: float) -> None:
        self.params = params
        self.plan = np.asarray(plan, dtype=float)
        self.goal_time = goal_time
        self.times: list[float] = []
        self._c0 = np.zeros(4)
        self._c1 = np.zeros(4)
        self._t0 = 0.0
        self._t1 = 1e-9
        self._last = -np.inf

    def offset(self, t: float) -> np.ndarray:
        """Correction ``(4,)`` at time ``t`` (s)."""
        if t >= self._t1:
            return self._c1
        s = minimum_jerk_profile(np.array([(t - self._t0) / (self._t1 - self._t0)]))[0]
        return self._c0 + (self._c1 - self._c0) * s

    def update(self, t: float, estimate: np.ndarray) -> bool:
        """Re-plan for the estimated ``(x, y, z, R)`` at time ``t`` if it moved; returns whether
        it did."""
        p = self.params
        target = np.asarray(estimate, dtype=float) - self.plan
        if not p.enabled or t - self._last < 1.0 / p.max_rate - 1e-9:
            return False
        if np.linalg.norm(target - self._c1) <= p.threshold:
            return False
        self._c0 = self.offset(t).copy()
        self._c1 = target
        self._t0, self._t1 = t, t + max(p.lead * (self.goal_time - t), p.min_blend)
        self._last = t
        self.times.append(t)
        return True
