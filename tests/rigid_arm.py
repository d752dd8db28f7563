"""An exact rigid 4-DOF arm and its reaches, for the benchmark's tests (fixtures in conftest)."""

from __future__ import annotations

import numpy as np

from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.robot.model import point_positions
from eigenmotion.types import TrialSet, normalised_time

LENGTHS = (0.30, 0.26)
POINTS = ("r_shoulder", "r_elbow", "r_wrist")
F = 51


def rigid_reaches(arm, n: int = 10, seed: int = 0) -> TrialSet:
    """Reaches of an exact 4-DOF arm: joint-space minimum jerk from a common rest posture to
    random postures (so the wrist paths are curved), shoulder fixed at the origin."""
    rng = np.random.default_rng(seed)
    data = arm.create_data()
    q0 = np.array([0.1, 0.2, 0.0, 0.4])
    m = minimum_jerk_profile(normalised_time(F))
    pos = np.empty((n, F, 3, 3))
    for i in range(n):
        q1 = np.array(
            [
                rng.uniform(-1.6, -0.4),
                rng.uniform(0.1, 0.6),
                rng.uniform(-0.5, 0.5),
                rng.uniform(0.6, 1.6),
            ]
        )
        for k, mk in enumerate(m):
            q = (1 - mk) * q0 + mk * q1
            pos[i, k, 0] = 0.0
            pos[i, k, 1:] = point_positions(arm, data, q, ["r_elbow", "r_wrist"])
    durations = rng.uniform(0.8, 1.2, n)
    return TrialSet(
        pos,
        POINTS,
        durations,
        pos[:, -1, 2],
        tuple(f"s{i}" for i in range(n)),
        dataset="rigid-arm (synthetic)",
        synthetic=True,
    )
