"""Which joint ran away when the VDM diverges (for :class:`~eigenmotion.errors.DivergenceError`)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def diverged_joint(model, q: np.ndarray, v: np.ndarray) -> str:
    """``'name' (q = ..., v = ..., range [lo, hi])`` of the joint of the VDM ``model`` with the
    largest share ½ M_ii v_i² of the kinetic energy at ``(q, v)`` (the first non-finite one when
    the state is not finite), noting when it is inside the joint-limit margin."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        i = int(np.argmax(~(np.isfinite(q) & np.isfinite(v))))
    else:
        diag = np.diag(pin.crba(model.nominal, model.nominal.createData(), q))
        with np.errstate(over="ignore"):
            i = int(np.argmax(diag * v * v))
    robot = model.robot
    lo, hi = robot.q_min[i], robot.q_max[i]
    margin = model.options.limit_margin
    near = bool(np.isfinite(q[i]) and (q[i] < lo + margin or q[i] > hi - margin))
    where = ", inside the joint-limit margin" if near else ""
    return (
        f"joint {robot.joint_names[i]!r} (q = {q[i]:.3g} rad, v = {v[i]:.3g} rad/s, range "
        f"[{lo:.3g}, {hi:.3g}]{where})"
    )
