"""Argument checks of the VDM's settings (:class:`~eigenmotion.control.vdm.VDMGains`,
:class:`~eigenmotion.control.vdm.VDMOptions`) and of gains changed at run time.

Ranges: gains in [0, :data:`MAX_GAIN`]; 0 <= α < 1 (eq. 12; 0 disables force feedback);
0 < dt <= 0.1 s; inertia scale in (0, 1000]; the kinetic-energy guard in (0, 1e9] J; the limit
margin in [0, π] rad; the wrist-moment fraction in [0, 1]. Each failure is an
:class:`~eigenmotion.errors.InputError` naming the setting.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from eigenmotion import validate
from eigenmotion.errors import InputError

#: Largest spring, damper or limit gain accepted (N/m, N·s/m, N·m/rad ...).
MAX_GAIN = 1e6
#: Option -> (low, high, low end open).
_RANGES = {
    "alpha": (0.0, 1.0, False),
    "dt": (0.0, 0.1, True),
    "inertia_scale": (0.0, 1e3, True),
    "max_kinetic_energy": (0.0, 1e9, True),
    "limit_stiffness": (0.0, MAX_GAIN, False),
    "limit_damping": (0.0, MAX_GAIN, False),
    "limit_margin": (0.0, float(np.pi), False),
    "wrist_moment_feedback": (0.0, 1.0, False),
}


def check_gains(gains: Any) -> None:
    """``k_p``, ``k_d`` and the per-point overrides: finite, in [0, MAX_GAIN]."""
    validate.number(gains.k_p, "k_p (N/m)", 0.0, MAX_GAIN)
    validate.number(gains.k_d, "k_d (N·s/m)", 0.0, MAX_GAIN)
    for name, table in (("point_k_p", gains.point_k_p), ("point_k_d", gains.point_k_d)):
        for point, value in table.items():
            validate.number(value, f"{name}[{point!r}]", 0.0, MAX_GAIN)


def check_options(options: Any) -> None:
    """Every numeric VDM option in its range (see the module docstring)."""
    for name, (low, high, low_open) in _RANGES.items():
        validate.number(
            getattr(options, name), name, low, high, low_open=low_open, high_open=name == "alpha"
        )
    damping = options.joint_damping
    if damping is None:  # the robot config's per-joint values
        return
    table = damping if isinstance(damping, Mapping) else {"": damping}
    for key, value in table.items():
        validate.number(value, f"joint_damping[{key!r}]" if key else "joint_damping", 0.0, MAX_GAIN)


def spring_gain_arrays(k_p: Any, k_d: Any, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Run-time spring gains: one value or ``(P,)`` values each, finite, in [0, MAX_GAIN]."""
    out = []
    for name, value in (("k_p", k_p), ("k_d", k_d)):
        a = validate.array(value, name, limit=MAX_GAIN)
        if a.shape not in ((), (n_points,)) or (a < 0).any():
            raise InputError(f"{name} must be one value or {n_points} values in [0, {MAX_GAIN:g}]")
        out.append(np.broadcast_to(a, (n_points,)).copy())
    return out[0], out[1]


__all__ = ["MAX_GAIN", "check_gains", "check_options", "spring_gain_arrays"]
