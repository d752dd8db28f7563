"""A small damped-least-squares inverse kinematics for hand frames.

The method itself needs no IK (the VDM replaces it); this is a utility to find test and start
configurations, e.g. a robot posed with its palms on the ball.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel, rest_pose


def solve_hand_ik(
    robot: RobotModel,
    goals: Mapping[str, tuple[np.ndarray, np.ndarray]],
    q0: np.ndarray | None = None,
    iterations: int = 400,
    damping: float = 1e-4,
    tol: float = 1e-8,
) -> tuple[np.ndarray, float]:
    """Joint angles that put each hand frame at its goal pose.

    Args:
        robot: the robot model.
        goals: side -> (rotation ``(3, 3)``, hand-centre position ``(3,)`` m).
        q0: start angles (default the rest pose).
        iterations, damping, tol: DLS iterations, damping λ², stopping error norm.
    Returns:
        ``(q (nv,), residual)``: the angles (within the joint limits) and the final 6-D error
        norm (m and rad mixed).
    """
    missing = [s for s in goals if s not in robot.hands]
    if missing:
        raise InputError(f"robot has no hand(s) {missing}")
    pm = robot.pin_model
    pd = pm.createData()
    q = rest_pose(robot) if q0 is None else np.array(q0, dtype=float)
    err = np.inf
    for _ in range(iterations):
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        errs, jacs = [], []
        for side, (rot, pos) in goals.items():
            fid = robot.hands[side].frame_id
            oMf = pd.oMf[fid]
            errs.append(
                np.r_[np.asarray(pos) - oMf.translation, pin.log3(np.asarray(rot) @ oMf.rotation.T)]
            )
            jacs.append(pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED))
        e, jac = np.concatenate(errs), np.vstack(jacs)
        err = float(np.linalg.norm(e))
        if err < tol:
            break
        step = jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(len(e)), e)
        q = np.clip(q + 0.5 * step, robot.q_min, robot.q_max)
    return q, err


def palms_on_ball(
    robot: RobotModel, centre: np.ndarray, half_gap: float, q0: np.ndarray | None = None
) -> tuple[np.ndarray, float]:
    """Angles with the hand centres at ``centre ± half_gap`` in y, fingers forward (+x), thumbs
    up (+z), so the palms face each other (the grasp pose of the task)."""
    centre = np.asarray(centre, dtype=float)
    offset = np.array([0.0, half_gap, 0.0])
    return solve_hand_ik(
        robot, {"l": (np.eye(3), centre + offset), "r": (np.eye(3), centre - offset)}, q0
    )
