"""The palm forces from the palm contact sensors' slots, and their overflow."""

from __future__ import annotations

import numpy as np

from eigenmotion.sim.contact_kernel import SLOT, sensed_after_step, sensor_index


def _sensors(found: list[int], normals: list[list[float]], num: int) -> np.ndarray:
    """Sensordata with a 2-value prefix, then one sensor per hand of ``num`` slots."""
    data = [7.0, -3.0]
    for n, forces in zip(found, normals, strict=True):
        for c in range(num):
            normal = forces[c] if c < min(n, num) else 0.0
            data += [float(n) if c < n else 0.0, normal, 0.25, -0.5][:SLOT]
    return np.array(data)


def test_the_palm_forces_are_the_slot_normals_summed_in_order():
    num, vadr = 3, np.array([0, 2])
    sensordata = _sensors([2, 0], [[1.5, 0.1 + 0.2], []], num)
    index = sensor_index(2, num, [2, 2 + SLOT * num], vadr)
    qacc, accel, grip = np.array([4.0, 5.0, 6.0]), np.zeros(2), np.array([1.0, 0.0, 9, 9, 2.0])
    assert sensed_after_step(index, qacc, accel, sensordata, grip)
    np.testing.assert_array_equal(accel, [4.0, 6.0])
    left = 0.0 + 1.5 + (0.1 + 0.2)  # (the slots in order; a sum that depends on it)
    np.testing.assert_array_equal(grip, [1.0 + left, 0.0, left, 0.0, 3.0])


def test_more_contacts_than_slots_are_left_to_the_contact_arrays():
    num = 2
    sensordata = _sensors([1, 3], [[2.0], [1.0, 1.0]], num)
    index = sensor_index(1, num, [2, 2 + SLOT * num], np.array([0]))
    accel, grip = np.zeros(1), np.zeros(5)
    assert not sensed_after_step(index, np.array([1.0]), accel, sensordata, grip)
    np.testing.assert_array_equal(grip, 0.0)
