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


def _reference_update(ref: dict, p: GripParams, t: float, w: np.ndarray, u: np.ndarray) -> float:
    """The grip period written out in plain Python (the module docstring's formulas)."""
    a = 1e-3 / (p.filter_time + 1e-3)
    forces = []
    for k in (0, 1):
        along = float(w[k, :3] @ u)
        forces.append((along, np.sqrt(max(float(w[k, :3] @ w[k, :3]) - along**2, 0.0))))
    for k, sign in ((0, 1.0), (1, -1.0)):
        ref["n"][k] += a * (sign * forces[k][0] - ref["n"][k])
        ref["t"][k] += a * (forces[k][1] - ref["t"][k])

    def set_point():
        carry = p.payload_margin * ref["payload"] / (2 * p.friction)
        return min(max(p.set_point, carry) + ref["boost"], p.set_point + p.max_boost)

    if not ref["contact"]:
        if min(ref["n"]) > p.contact_threshold:
            ref.update(contact=True, r_c=ref["r"], i=-p.k_p * (set_point() - np.mean(ref["n"])))
        else:
            ref["r"] = max(ref["r"] - p.close_speed * 1e-3, 0.15 - p.max_squeeze)
            return ref["r"]
    carried = max(-(w[0, 2] + w[1, 2]), 0.0)
    ref["payload"] += 1e-3 / (p.payload_filter_time + 1e-3) * (carried - ref["payload"])
    limit = p.slip_ratio * p.friction
    if min(ref["n"]) < 0.5 * p.set_point:
        ref["slip_for"] = min(ref["slip_for"], 0.0)
    elif ref["t"][0] > limit * ref["n"][0] or ref["t"][1] > limit * ref["n"][1]:
        ref["slip_for"] += 1e-3
        if ref["slip_for"] >= p.slip_time:
            ref["slips"].append(t)
            ref["boost"] = min(ref["boost"] + p.slip_boost, p.max_boost)
            ref["slip_for"] = -p.slow_time
    elif ref["slip_for"] > 0:
        ref["slip_for"] = 0.0
    error = set_point() - np.mean(ref["n"])
    r = ref["r_c"] - 0.01 * (p.k_p * error + ref["i"])
    r_min = 0.15 - p.max_squeeze
    if not ((r <= r_min and error > 0) or (r >= ref["r_c"] and error < 0)):
        ref["i"] += p.k_i * error * 1e-3
    ref["r"] = min(max(r, r_min), ref["r_c"])
    return ref["r"]


def test_compiled_grip_period_matches_a_plain_python_reference():
    """Contact, squeeze, slips and payload of the compiled period against the formulas written
    out above, on noisy wrenches that close, squeeze, slip and carry (close agreement: the
    reference sums in its own order)."""
    params = GripParams(approach_speed=0.04)
    grip = GripController(params, 0.15, 1e-3, 0.01)
    grip.start(0.16)
    ref = {"n": [0.0, 0.0], "t": [0.0, 0.0], "payload": 0.0, "boost": 0.0, "contact": False,
           "r": 0.16, "r_c": 0.0, "i": 0.0, "slip_for": 0.0, "slips": []}  # fmt: skip
    rng = np.random.default_rng(2)
    for k in range(1500):
        normal = 0.0 if k < 100 else 7.0 + 0.2 * np.sin(k / 30)
        down = 4.0 if 600 <= k < 700 else 1.0  # a slip, then carrying
        w = _wrench(normal, tangential=0.5, down=down) + rng.normal(0, 0.05, (2, 6))
        r = grip.update(k * 1e-3, w, U)
        assert r == pytest.approx(_reference_update(ref, params, k * 1e-3, w, U), abs=1e-12)
    assert grip.contact and grip.events.slip_times == pytest.approx(ref["slips"])
    assert len(ref["slips"]) >= 1
    assert grip.payload == pytest.approx(ref["payload"], abs=1e-9)
    np.testing.assert_allclose(grip.normal, ref["n"], atol=1e-9)
