"""Run the VDM along target trajectories with an ideal servo (joint angles = VDM set-points).

This is the kinematic study of docs/method.md §7 step 6 ("or an ideal servo for kinematic studies"): the
motion the VDM itself produces, as in the paper's EM-VDM / EEA-VDM curves, without the plant.
:func:`settle` uses the same springs to bring the robot to a posture (the VDM needs no inverse
kinematics for that either).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from eigenmotion.control.vdm import VDMGains, VDMOptions, make_data, make_vdm, vdm_step
from eigenmotion.errors import InputError
from eigenmotion.prepare import resample
from eigenmotion.robot.model import RobotModel, point_positions
from eigenmotion.types import Trajectory


def settle(
    robot: RobotModel,
    q0: np.ndarray,
    targets: Mapping[str, np.ndarray],
    gains: VDMGains | None = None,
    duration: float = 3.0,
    options: VDMOptions | None = None,
) -> np.ndarray:
    """Joint angles ``(nv,)`` rad after the VDM pulls the points ``targets`` (name -> ``(3,)`` m)
    from ``q0`` for ``duration`` s with constant targets (stiff, well-damped springs by default).
    """
    if not targets:
        raise InputError("settle needs at least one target point")
    names = tuple(targets)
    gains = gains or VDMGains(k_p=300.0, k_d=30.0)
    vdm = make_vdm(robot, names, gains, options or VDMOptions(alpha=0.0))
    data = make_data(vdm, q0)
    p_d = np.array([np.asarray(targets[n], dtype=float).reshape(3) for n in names])
    for _ in range(round(duration / vdm.options.dt)):
        vdm_step(vdm, data, p_d)
    return data.q.copy()


def track(
    robot: RobotModel,
    q0: np.ndarray,
    targets: Trajectory,
    gains: VDMGains | None = None,
    options: VDMOptions | None = None,
    springs: Sequence[str] | None = None,
    record: Sequence[str] | None = None,
) -> tuple[Trajectory, np.ndarray]:
    """The VDM following ``targets`` from ``q0`` over the targets' duration (ideal servo).

    Args:
        robot: the robot.
        q0: ``(nv,)`` start angles, rad (at rest).
        targets: target trajectory of the spring points (positions and velocities are
            splined to the VDM rate).
        gains, options: VDM gains and options (α is irrelevant here: no contact).
        springs: the target points that get a spring (default: all of ``targets``' points that
            the robot has).
        record: robot points to record (default: the spring points).
    Returns:
        ``(trajectory, q)``: the recorded points resampled to the targets' frame count over the
        same duration, and the ``(f, nv)`` joint angles at those frames.
    """
    springs = tuple(springs or [n for n in targets.point_names if n in robot.point_names])
    missing = [n for n in springs if n not in targets.point_names]
    if missing:
        raise InputError(f"springs {missing} have no target trajectory")
    record = tuple(record or springs)
    vdm = make_vdm(robot, springs, gains or VDMGains(), options or VDMOptions())
    data = make_data(vdm, q0)
    dt = vdm.options.dt
    n = max(round(targets.duration / dt), 1)
    times = (np.arange(n) + 1) * dt
    p_d, v_d = targets.select(springs).sample(times)
    qs = np.empty((n + 1, robot.nv))
    qs[0] = data.q
    for k in range(n):
        vdm_step(vdm, data, p_d[k], v_d[k])
        qs[k + 1] = data.q
    q_frames = resample(qs, targets.n_frames)
    rd = robot.create_data()
    pts = np.array([point_positions(robot, rd, q, record) for q in q_frames])
    return Trajectory(pts, record, targets.duration, dataset="VDM"), q_frames
