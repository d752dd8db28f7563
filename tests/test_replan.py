"""Perception of the ball and re-targeting of the rest of the motion."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.sim.observation import BallObserver, PerceptionParams
from eigenmotion.sim.replan import ReplanParams, Retarget


def test_retarget_is_continuous_and_meets_the_goal():
    plan = np.array([0.4, 0.0, 0.2, 0.15])
    rt = Retarget(ReplanParams(), plan, goal_time=1.5)
    assert rt.update(0.5, plan + [0.03, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(rt.offset(0.5), 0.0)
    np.testing.assert_allclose(rt.offset(1.5), [0.03, 0, 0, 0])
    before = rt.offset(1.0).copy()
    assert rt.update(1.0, plan + [0.03, -0.02, 0.0, 0.0])  # a new estimate mid-way
    np.testing.assert_allclose(rt.offset(1.0), before)  # no jump
    np.testing.assert_allclose(rt.offset(1.5), [0.03, -0.02, 0, 0])  # the new goal, on time
    assert not rt.update(1.2, plan + [0.0305, -0.02, 0.0, 0.0])  # below the threshold
    assert len(rt.times) == 2


@pytest.mark.parametrize("lead", [0.5, 1.0])
def test_a_correction_is_complete_after_its_lead_of_the_remaining_reach(lead):
    plan = np.array([0.4, 0.0, 0.2, 0.15])
    rt = Retarget(ReplanParams(lead=lead, min_blend=0.1), plan, goal_time=1.2)
    assert rt.update(0.2, plan + [0.0, 0.03, 0.0, 0.03])
    done = 0.2 + lead * 1.0
    np.testing.assert_allclose(rt.offset(done), [0, 0.03, 0, 0.03])
    assert np.all(np.abs(rt.offset(done - 0.05)) < [1, 0.03, 1, 0.03])  # still blending before
    np.testing.assert_allclose(rt.offset(1.2), [0, 0.03, 0, 0.03])


def test_replanning_rate_is_limited():
    rt = Retarget(ReplanParams(max_rate=100.0), np.zeros(4), goal_time=1.0)
    assert rt.update(0.100, np.array([0.01, 0, 0, 0]))
    assert not rt.update(0.105, np.array([0.02, 0, 0, 0]))
    assert rt.update(0.110, np.array([0.02, 0, 0, 0]))


def test_observer_mean_is_seeded_and_converges():
    params = PerceptionParams(error=(0.01, 0.0, 0.0), noise=0.005, rate=100.0, seed=3)
    estimates = []
    for _ in range(2):
        obs = BallObserver(params, 1e-3)
        last = [obs.update(k, np.array([0.4, 0.0, 0.2])) for k in range(2000)]
        estimates.append([e for e in last if e is not None][-1])
    np.testing.assert_array_equal(estimates[0], estimates[1])
    np.testing.assert_allclose(estimates[0], [0.41, 0.0, 0.2], atol=3 * 0.005 / np.sqrt(200))


def test_bad_perception():
    with pytest.raises(InputError, match="noise"):
        PerceptionParams(noise=-1.0)
