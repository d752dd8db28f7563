"""The blend of the VDM's point springs from one set of gains to another (docs/method.md §8 [A]:
the stiff reach gains blended to the soft hold gains at grasp onset), with a smooth step
w = s² (3 − 2 s): k = (1 − w) k₀ + w k₁.

:func:`blend_gain_arrays` is the formula (:func:`eigenmotion.control.vdm.blend_gains` applies it
to two :class:`~eigenmotion.control.vdm.VDMGains`); :class:`GainBlend` evaluates and checks the
two ends once and then sets the blended gains of each period of a blend, a few µs instead of the
tens that looking the gains up by point name and checking them again cost every period.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from eigenmotion.control.vdm_checks import spring_gain_arrays


def blend_gain_arrays(
    kp0: np.ndarray, kd0: np.ndarray, kp1: np.ndarray, kd1: np.ndarray, s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Gains ``(k_p (P,), k_d (P,))`` blended from ``(kp0, kd0)`` (s = 0) to ``(kp1, kd1)``
    (s = 1; N/m and N·s/m, ``(P,)`` each) with the smooth step; ``s`` is clipped to [0, 1]."""
    s = float(np.clip(s, 0.0, 1.0))
    w = s * s * (3.0 - 2.0 * s)
    return (1 - w) * kp0 + w * kp1, (1 - w) * kd0 + w * kd1


class GainBlend:
    """A blend of the springs of one VDM from ``start`` to ``end``
    (:class:`~eigenmotion.control.vdm.VDMGains`) for its points ``names``.

    The ends are checked once (:func:`~eigenmotion.control.vdm.set_gains`' check); the blended
    gains lie between them, so :meth:`apply` sets them unchecked.
    """

    def __init__(self, start, end, names: Sequence[str]) -> None:
        n = len(names)
        self._ends = (
            *spring_gain_arrays(*start.spring_gains(names), n),
            *spring_gain_arrays(*end.spring_gains(names), n),
        )

    def gains(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """The gains ``(k_p (P,), k_d (P,))`` at blend position ``s`` (0: start, 1: end)."""
        return blend_gain_arrays(*self._ends, s)

    def apply(self, data, s: float) -> None:
        """Set the gains at ``s`` on the VDM state ``data`` (as ``set_gains`` would)."""
        data.k_p, data.k_d = self.gains(s)
