"""What the robot sees of the ball: the true pose plus a perception error and noise.

In simulation the camera reports the ball's true centre plus a constant ``error`` (calibration)
and white noise of σ ``noise`` per axis at ``rate`` Hz, each draw from ``seed``; the radius is
reported exactly. The task averages the reports of the static ball (the running mean: σ/√n) and
re-targets the rest of the motion when the estimate moves (:mod:`eigenmotion.sim.replan`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError


@dataclass(frozen=True)
class PerceptionParams:
    """Perception of the ball.

    Attributes:
        error: constant error of the reported centre ``(3,)``, m.
        noise: σ of the white noise on each reported coordinate, m.
        rate: reports per second, Hz (at most the control rate).
        seed: seed of the noise.
    """

    error: tuple[float, float, float] = (0.0, 0.0, 0.0)
    noise: float = 0.0
    rate: float = 100.0
    seed: int = 0

    def __post_init__(self) -> None:
        if len(self.error) != 3 or not np.all(np.isfinite(self.error)):
            raise InputError(f"perception error must be 3 finite numbers, got {self.error!r}")
        if not (np.isfinite(self.noise) and self.noise >= 0):
            raise InputError(f"perception noise must be >= 0 m, got {self.noise}")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise InputError(f"perception rate must be > 0 Hz, got {self.rate}")


class BallObserver:
    """Running estimate of a static ball's centre from noisy reports.

    Args:
        params: perception settings.
        dt: control period, s (reports come every ``round(1 / (rate dt))`` steps).
    """

    def __init__(self, params: PerceptionParams, dt: float) -> None:
        self.params = params
        self.every = max(round(1.0 / (params.rate * dt)), 1)
        self._rng = np.random.default_rng(params.seed)
        self._sum = np.zeros(3)
        self.n = 0

    def report(self, true_centre: np.ndarray) -> np.ndarray:
        """One camera report ``(3,)`` m of the ball at ``true_centre``."""
        noise = self._rng.standard_normal(3) * self.params.noise
        return np.asarray(true_centre, float) + np.asarray(self.params.error) + noise

    def update(self, step: int, true_centre: np.ndarray) -> np.ndarray | None:
        """The new centre estimate ``(3,)`` m when a report arrives at control ``step``, else
        ``None``."""
        if step % self.every:
            return None
        self._sum += self.report(true_centre)
        self.n += 1
        return self._sum / self.n
