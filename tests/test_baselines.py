"""Tests of the baselines: minimum jerk, and the DMP / ProMP adapters of movement_primitives."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.generate import (
    DMPBaseline,
    EigenMotion,
    ProMPBaseline,
    minimum_jerk,
    minimum_jerk_parameters,
    minimum_jerk_trajectory,
)
from eigenmotion.types import TrialSet, normalised_time

F = 101
POINTS = ("r_shoulder", "r_elbow", "r_wrist")


@settings(max_examples=50, deadline=None)
@given(
    sg=st.lists(st.floats(-2, 2), min_size=6, max_size=6).map(
        lambda v: np.array(v).reshape(2, 1, 3)
    ),
    duration=st.floats(0.2, 5.0),
)
def test_minimum_jerk_ends_and_bell_shape(sg, duration):
    traj = minimum_jerk_trajectory(sg[0], sg[1], duration, ["r_wrist"])
    pos = traj.positions
    np.testing.assert_array_equal(pos[0], sg[0])
    np.testing.assert_allclose(pos[-1], sg[1], atol=1e-12)
    dist = np.linalg.norm(sg[1] - sg[0])
    speed = np.linalg.norm(traj.velocities()[:, 0], axis=-1)
    assert speed[50] == pytest.approx(1.875 * dist / duration, rel=1e-3, abs=1e-9)
    assert speed.argmax() == 50 or dist < 1e-9
    # straight line: every frame on the segment
    if dist > 1e-6:
        u = (sg[1] - sg[0])[0] / dist
        off = (pos[:, 0] - sg[0][0]) - np.outer((pos[:, 0] - sg[0][0]) @ u, u)
        assert np.abs(off).max() < 1e-9


def test_minimum_jerk_shapes_and_zero_end_derivatives():
    rng = np.random.default_rng(0)
    s, g = rng.normal(size=(2, 5, 4, 3))
    out = minimum_jerk(s, g)
    assert out.shape == (5, F, 4, 3)
    tau = normalised_time(F)
    profile = np.polyval([6, -15, 10, 0, 0, 0], tau)  # independent evaluation of the quintic
    np.testing.assert_allclose(
        out, s[:, None] + (g - s)[:, None] * profile[:, None, None], atol=1e-12
    )
    # velocity and acceleration vanish at both ends (finite differences, O(h^2) and O(h))
    h = 1.0 / (F - 1)
    vel = np.gradient(out, h, axis=1, edge_order=2)
    acc = np.gradient(vel, h, axis=1, edge_order=2)
    scale = np.abs(g - s).max()
    assert np.abs(vel[:, [0, -1]]).max() < 3e-3 * scale  # peak speed is 1.875 * scale
    assert np.abs(acc[:, [0, -1]]).max() < 1.0 * scale  # peak acceleration is 5.77 * scale
    assert minimum_jerk_parameters(s[0, 0], g[0, 0]).shape == (F, 3)
    with pytest.raises(InputError, match="one shape"):
        minimum_jerk(s, g[:2])


def reach_trials(seed: int, n: int = 12) -> TrialSet:
    rng = np.random.default_rng(seed)
    tau = normalised_time(F)
    start = rng.normal(0, 0.03, (n, 3, 3)) + [[0, -0.2, 0.4], [0, -0.2, 0.1], [0.05, -0.2, -0.1]]
    goal = start + rng.normal([0.3, 0.0, 0.2], 0.1, (n, 3, 3))
    pos = minimum_jerk(start, goal) + 0.05 * np.sin(np.pi * tau)[:, None, None] * rng.normal(
        1, 0.2, (n, 1, 3, 3)
    )
    return TrialSet(pos, POINTS, np.full(n, 1.2), dataset="random reaches", synthetic=True)


def test_promp_meets_start_and_goal_with_em_shapes():
    trials = reach_trials(1)
    promp = ProMPBaseline.fit(trials)
    em = EigenMotion.fit(trials)
    s, g = trials.positions[0, 0] + 0.02, trials.positions[1, -1]
    traj = promp.generate(s, g)
    ref = em.generate(s, g)
    assert traj.positions.shape == ref.positions.shape and traj.point_names == ref.point_names
    np.testing.assert_allclose(traj.positions[0], s, atol=1e-6)
    np.testing.assert_allclose(traj.positions[-1], g, atol=1e-6)
    batch = promp.generate_batch(np.stack([s, s]), np.stack([g, s]))
    assert batch.shape == em.generate_batch(np.stack([s, s]), np.stack([g, s])).shape
    np.testing.assert_allclose(batch[0], traj.positions, atol=1e-10)


def test_dmp_starts_at_start_and_converges_to_goal():
    trials = reach_trials(2)
    dmp = DMPBaseline.fit(trials)
    s, g = trials.positions[0, 0], trials.positions[0, -1] + 0.05
    traj = dmp.generate(s, g, duration=1.0)
    assert traj.positions.shape == (F, 3, 3)
    np.testing.assert_allclose(traj.positions[0], s, atol=1e-12)
    assert np.abs(traj.positions[-1] - g).max() < 0.02  # converges, does not meet it exactly
    # with the mean's own ends it reproduces the mean demonstration closely
    mean = trials.positions.mean(axis=0)
    again = dmp.generate(mean[0], mean[-1]).positions
    assert np.sqrt(np.mean((again - mean) ** 2)) < 0.01
    assert dmp.generate_batch(np.stack([s]), np.stack([g])).shape == (1, F, 3, 3)


def test_missing_movement_primitives_is_a_clear_input_error(monkeypatch):
    import sys

    # a None entry in sys.modules makes any import of that module raise ImportError
    for mod in ("movement_primitives", "movement_primitives.promp", "movement_primitives.dmp"):
        monkeypatch.setitem(sys.modules, mod, None)
    with pytest.raises(InputError, match="movement-primitives"):
        ProMPBaseline.fit(reach_trials(3))
    with pytest.raises(InputError, match="movement-primitives"):
        DMPBaseline.fit(reach_trials(3))
