"""The blend of the VDM's point springs (control.gain_blend)."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.control.gain_blend import GainBlend, blend_gain_arrays
from eigenmotion.control.vdm import VDMGains, blend_gains
from eigenmotion.sim.grip import grasp_hold_gains

NAMES = ("l_thumb", "l_middle", "l_pinky", "l_elbow", "r_thumb", "r_middle", "r_pinky")


def test_blend_ends_and_middle():
    kp0, kd0, kp1, kd1 = np.full(3, 10.0), np.full(3, 1.0), np.full(3, 30.0), np.full(3, 3.0)
    for s, w in ((-1.0, 0.0), (0.0, 0.0), (0.5, 0.5), (1.0, 1.0), (2.0, 1.0)):
        k_p, k_d = blend_gain_arrays(kp0, kd0, kp1, kd1, s)
        np.testing.assert_array_equal(k_p, 10.0 + 20.0 * w)  # exact at the ends and the middle
        np.testing.assert_array_equal(k_d, 1.0 + 2.0 * w)
    k_p, _ = blend_gain_arrays(kp0, kd0, kp1, kd1, 0.25)
    np.testing.assert_allclose(k_p, 10.0 + 20.0 * (0.0625 * 2.5))  # s² (3 − 2 s)


@pytest.mark.parametrize("s", [0.0, 0.1, 0.37, 0.5, 0.9, 1.0])
def test_gain_blend_gives_the_gains_of_blend_gains(s):
    start, end = VDMGains.stiff(), grasp_hold_gains()
    expected = blend_gains(start, end, NAMES, s)
    got = GainBlend(start, end, NAMES).gains(s)
    for a, b in zip(got, expected, strict=True):
        np.testing.assert_array_equal(a, b)
