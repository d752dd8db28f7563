"""Grip force loop, slip detection and payload estimate, on a model of the squeezed ball."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.sim.grip import GripController, GripParams, hand_forces

U = np.array([0.0, 1.0, 0.0])  # right-to-left


def _wrench(normal: float, tangential: float = 0.0, down: float = 0.0) -> np.ndarray:
    """Environment wrenches (2, 6) of a ball squeezed with ``normal`` N per hand."""
    w = np.zeros((2, 6))
    w[0, :3] = [tangential, normal, -down]
    w[1, :3] = [tangential, -normal, -down]
    return w


def test_hand_forces_split_normal_and_tangential():
    normal, tangential = hand_forces(_wrench(7.0, tangential=3.0, down=4.0), U)
    np.testing.assert_allclose(normal, [7.0, 7.0])
    np.testing.assert_allclose(tangential, [5.0, 5.0])  # sqrt(3² + 4²)


@pytest.mark.parametrize("radius", [0.12, 0.15, 0.18])
def test_force_converges_to_the_set_point(radius):
    """A compliant hand on a ball: F = (R − r_hand)/c with the hand lagging its command."""
    dt, compliance = 1e-3, 0.6 / 45.0
    params = GripParams()
    grip = GripController(params, radius, dt, compliance)
    grip.start(radius + 0.05)
    hand = radius + 0.05
    for k in range(4000):
        force = max(radius - hand, 0.0) / compliance
        command = grip.update(k * dt, _wrench(force), U)
        hand += (command - hand) * dt / 0.05  # 50 ms lag of the hand
    assert grip.contact
    assert grip.events.contact_time < 2.0
    assert force == pytest.approx(params.set_point, abs=0.05)
    assert not grip.events.slip_times


def test_contact_needs_both_hands():
    grip = GripController(GripParams(), 0.15, 1e-3, 0.01)
    grip.start(0.2)
    w = _wrench(5.0)
    w[1] = 0.0
    for k in range(200):
        grip.update(k * 1e-3, w, U)
    assert not grip.contact
    assert grip.radius == pytest.approx(0.2 - 200 * 1e-3 * GripParams().approach_speed)


def test_slip_is_detected_and_answered():
    params = GripParams()
    grip = GripController(params, 0.15, 1e-3, 0.01)
    grip.start(0.15)
    for k in range(100):  # contact, no slip
        grip.update(k * 1e-3, _wrench(7.0, down=1.0), U)
    assert grip.contact and not grip.events.slip_times
    t_slip = 0.2
    for k in range(200, 300):  # tangential / normal = 0.8 > 0.9 × 0.5
        grip.update(k * 1e-3, _wrench(5.0, down=4.0), U)
    assert len(grip.events.slip_times) == 1
    assert grip.events.slip_times[0] >= t_slip + params.slip_time - 1e-9
    assert grip.set_point == pytest.approx(params.set_point + params.slip_boost)
    assert grip.speed(0.31) == params.slow_rate
    assert grip.speed(grip.events.slip_times[0] + params.slow_time + 1e-3) == 1.0


def test_payload_is_estimated_from_the_ft():
    grip = GripController(GripParams(), 0.15, 1e-3, 0.01)
    grip.start(0.15)
    rng = np.random.default_rng(0)
    for k in range(3000):  # 0.42 kg ball carried by both hands, 0.7 N noise
        w = _wrench(7.0, down=0.42 * 9.81 / 2) + rng.normal(0, 0.7, (2, 6))
        grip.update(k * 1e-3, w, U)
    assert grip.payload == pytest.approx(0.42 * 9.81, abs=0.3)
    grip.weighing = False  # set back near the support: the estimate is kept
    for k in range(3000, 4000):
        grip.update(k * 1e-3, _wrench(7.0, down=0.5), U)
    assert grip.payload == pytest.approx(0.42 * 9.81, abs=0.3)


def test_bad_grip_params():
    with pytest.raises(InputError, match="set_point"):
        GripParams(set_point=0.0)
    with pytest.raises(InputError, match="slow_rate"):
        GripParams(slow_rate=0.0)
