"""Compiled per-step work of the plant (:mod:`eigenmotion.sim.plant`): the servo feed-forward and
the wrist wrenches, on the robot's own tree (:func:`~eigenmotion.robot.tree.extract_tree`, real
inertias, gravity on) instead of a handful of Pinocchio calls and NumPy operations on 3-vectors
per control step.

* :func:`servo_command` writes the servo set-points and the feed-forward of one physics step:
  τ_ff = D_s q̇_d + g(q), clipped so that feedback + feed-forward stays within ±τ_max
  (docs/method.md §7 step 6);
* :func:`wrist_wrenches` gives, at the measured state, the wrench each free hand needs for its
  own weight and motion (the RNEA force transmitted by the hand's joint, world axes, moment about
  the wrist point), the bias-corrected sensor wrench rotated into the world and the wrist
  rotations;
* :func:`palm_levers` gives the palm centre (T + Pk)/2 minus the wrist point of each hand.

Spatial vectors follow :mod:`eigenmotion.robot.tree`: world coordinates at the world origin,
forces ``(n_O, f)``. The kernels match Pinocchio to rounding (``tests/test_plant_kernel.py``).
"""

from __future__ import annotations

import numpy as np

from eigenmotion.robot.tree import forward_kinematics, njit

#: ``mode`` codes of :func:`wrist_wrenches` (PlantParams.ft_compensation).
COMPENSATION = {"none": 0, "static": 1, "dynamic": 2}


@njit(cache=True)
def _body_forces(tree, gravity, q, v, qdd, need, force, rot, pos, motion):
    """RNEA without external forces: ``force (n, 6)`` = the spatial force (n_O, f) each joint
    transmits to its subtree (the subtree's I a + V ×* I V, gravity as a base acceleration), for
    the joints where ``need (n,)`` (whose subtrees must all be needed too); ``rot (n, 3, 3)``,
    ``pos (n, 3)``, ``motion (n, 6)``: the joint frames and motion subspaces at ``q``. The
    products are those of :func:`eigenmotion.robot.tree.inverse_dynamics`."""
    parent, rotation0, position0, axis, mass, com, inertia = tree[:7]
    n = parent.shape[0]
    velocity = np.empty((n, 6))
    forward_kinematics(parent, rotation0, position0, axis, q, v, rot, pos, motion, velocity)
    acc = np.empty((n, 6))
    h = np.empty(3)
    ibar = np.empty((3, 3))
    c = np.empty(3)
    x = np.empty(6)
    tmp = np.empty(6)
    tmp2 = np.empty(6)
    for i in range(n):
        k = parent[i]
        w = velocity[i]
        s = motion[i]
        for r in range(6):
            if k >= 0:
                acc[i, r] = acc[k, r]
            else:
                acc[i, r] = 0.0 if r < 3 else -gravity[r - 3]
            acc[i, r] += s[r] * qdd[i]
        acc[i, 0] += (w[1] * s[2] - w[2] * s[1]) * v[i]
        acc[i, 1] += (w[2] * s[0] - w[0] * s[2]) * v[i]
        acc[i, 2] += (w[0] * s[1] - w[1] * s[0]) * v[i]
        acc[i, 3] += (w[1] * s[5] - w[2] * s[4] + w[4] * s[2] - w[5] * s[1]) * v[i]
        acc[i, 4] += (w[2] * s[3] - w[0] * s[5] + w[5] * s[0] - w[3] * s[2]) * v[i]
        acc[i, 5] += (w[0] * s[4] - w[1] * s[3] + w[3] * s[1] - w[4] * s[0]) * v[i]
        if not need[i]:
            continue
        # h = m c and ibar = R I_c Rᵀ + m(|c|² 1 − c cᵀ) as eigenmotion.robot.tree.body_inertias
        for r in range(3):
            c[r] = (
                pos[i, r]
                + rot[i, r, 0] * com[i, 0]
                + rot[i, r, 1] * com[i, 1]
                + rot[i, r, 2] * com[i, 2]
            )
            h[r] = mass[i] * c[r]
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for r in range(3):
            for col in range(3):
                total = 0.0
                for a in range(3):
                    for b in range(3):
                        total += rot[i, r, a] * inertia[i, a, b] * rot[i, col, b]
                total -= mass[i] * c[r] * c[col]
                if r == col:
                    total += mass[i] * cc
                ibar[r, col] = total
        for r in range(6):
            x[r] = acc[i, r]
        _inertia_times(mass[i], h, ibar, x, tmp)
        _inertia_times(mass[i], h, ibar, w, tmp2)
        force[i, 0] = tmp[0] + w[1] * tmp2[2] - w[2] * tmp2[1] + w[4] * tmp2[5] - w[5] * tmp2[4]
        force[i, 1] = tmp[1] + w[2] * tmp2[0] - w[0] * tmp2[2] + w[5] * tmp2[3] - w[3] * tmp2[5]
        force[i, 2] = tmp[2] + w[0] * tmp2[1] - w[1] * tmp2[0] + w[3] * tmp2[4] - w[4] * tmp2[3]
        force[i, 3] = tmp[3] + w[1] * tmp2[5] - w[2] * tmp2[4]
        force[i, 4] = tmp[4] + w[2] * tmp2[3] - w[0] * tmp2[5]
        force[i, 5] = tmp[5] + w[0] * tmp2[4] - w[1] * tmp2[3]
    for i in range(n - 1, -1, -1):
        k = parent[i]
        if k >= 0 and need[i] and need[k]:
            for r in range(6):
                force[k, r] += force[i, r]


@njit(cache=True)
def _inertia_times(m, h, ibar, x, out):
    """Spatial inertia (m, h, ibar) times motion x = (ω, v): (ibar ω + h × v, m v − h × ω)."""
    for r in range(3):
        out[r] = ibar[r, 0] * x[0] + ibar[r, 1] * x[1] + ibar[r, 2] * x[2]
    out[0] += h[1] * x[5] - h[2] * x[4]
    out[1] += h[2] * x[3] - h[0] * x[5]
    out[2] += h[0] * x[4] - h[1] * x[3]
    out[3] = m * x[3] - (h[1] * x[2] - h[2] * x[1])
    out[4] = m * x[4] - (h[2] * x[0] - h[0] * x[2])
    out[5] = m * x[5] - (h[0] * x[1] - h[1] * x[0])


@njit(cache=True)
def _gravity_torques(tree, gravity, q, out):
    """g(q) ``out (n,)`` N·m: each joint's share of its subtree's weight, S_iᵀ Σ (h × (−g), −m g)
    with h = m c (world centres of mass), the values of the RNEA at v = q̈ = 0."""
    parent, rotation0, position0, axis, mass, com = tree[:6]
    n = parent.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    motion = np.empty((n, 6))
    zeros = np.zeros(n)
    forward_kinematics(
        parent, rotation0, position0, axis, q, zeros, rot, pos, motion, np.empty((n, 6))
    )
    force = np.empty((n, 6))
    gx, gy, gz = -gravity[0] + 0.0, -gravity[1] + 0.0, -gravity[2] + 0.0  # the base acceleration
    h = np.empty(3)
    for i in range(n):
        for r in range(3):
            h[r] = mass[i] * (
                pos[i, r]
                + rot[i, r, 0] * com[i, 0]
                + rot[i, r, 1] * com[i, 1]
                + rot[i, r, 2] * com[i, 2]
            )
        force[i, 0] = 0.0 + (h[1] * gz - h[2] * gy)
        force[i, 1] = 0.0 + (h[2] * gx - h[0] * gz)
        force[i, 2] = 0.0 + (h[0] * gy - h[1] * gx)
        force[i, 3] = mass[i] * gx
        force[i, 4] = mass[i] * gy
        force[i, 5] = mass[i] * gz
    for i in range(n - 1, -1, -1):
        total = 0.0
        for r in range(6):
            total += motion[i, r] * force[i, r]
        out[i] = total
        k = parent[i]
        if k >= 0:
            for r in range(6):
                force[k, r] += force[i, r]


@njit(cache=True)
def servo_command(servo, q_des, v_des, flags):
    """Servo set-points and feed-forward for the next physics step, written into MuJoCo's arrays.

    Args:
        servo: ``(tree, gravity, qpos, qvel, ctrl, qfrc, idx, gains, state)``: the robot's tree
            arrays (real inertias; the first six are used), gravity ``(3,)`` m/s², MuJoCo's
            ``qpos``, ``qvel``, ``ctrl`` and ``qfrc_applied``, ``idx (3, nv)`` the qpos
            addresses, dof addresses and actuators of the robot joints, ``gains (3, nv)`` K_s,
            D_s and τ_max, and ``state (3, nv)`` whose first two rows get the joint angles and
            velocities the step starts from.
        q_des, v_des: ``(nv,)`` set-points, rad and rad/s.
        flags: ``(3,)`` velocity feed-forward, gravity feed-forward, clip (0/1).
    """
    tree, gravity, qpos, qvel, ctrl, qfrc, idx, gains, state = servo
    n = q_des.shape[0]
    qadr, vadr, act = idx[0], idx[1], idx[2]
    k_p, k_d, limit = gains[0], gains[1], gains[2]
    q_meas, v_meas = state[0], state[1]
    for i in range(n):
        ctrl[act[i]] = q_des[i]
        q_meas[i] = qpos[qadr[i]]
        v_meas[i] = qvel[vadr[i]]
    g = np.zeros(n)
    if flags[1]:
        _gravity_torques(tree, gravity, q_meas, g)
    for i in range(n):
        ff = 0.0
        if flags[0]:
            ff += k_d[i] * v_des[i]
        if flags[1]:
            ff += g[i]
        if flags[2]:
            fb = k_p[i] * (q_des[i] - q_meas[i]) - k_d[i] * v_meas[i]
            lo = -limit[i] - fb
            hi = limit[i] - fb
            if ff < lo:
                ff = lo
            if ff > hi:
                ff = hi
        qfrc[vadr[i]] = ff


@njit(cache=True)
def wrist_wrenches(
    tree, gravity, mode, q, v, a, wrist, wrist_offset, wrist_rotation, need, sensors, bias, hand,
    measured, rot_out,
):  # fmt: skip
    """Hand compensation, measured sensor wrench and wrist rotation of each hand at (q, v, a).

    Args:
        tree, gravity: the robot's tree arrays (real inertias) and gravity ``(3,)`` m/s².
        mode: :data:`COMPENSATION` code (0: no hand wrench, 1: its weight, 2: weight + motion).
        q, v, a: ``(nv,)`` measured joint state, rad, rad/s, rad/s².
        wrist: ``(K,)`` tree index of each wrist frame's joint (the hand's joint);
            wrist_offset ``(K, 3)`` m and wrist_rotation ``(K, 3, 3)``: the frame in that joint.
        need: ``(n,)`` the joints in the hands' subtrees (whose dynamics the hands need).
        sensors: ``(sensordata, index (K, 6), simulated bias (K, 6), noise (K, 6), noisy)``:
            the raw readings (site frame) are ``sensordata[index] + bias (+ noise)``.
        bias: ``(K, 6)`` the tared bias, subtracted from the raw readings.
        hand, measured: ``(K, 6)`` outputs (force N, moment about the wrist point N·m, world):
            the wrench the forearm must exert on the hand, and the sensor's.
        rot_out: ``(K, 3, 3)`` output: the wrist frames' world rotations.
    """
    n = q.shape[0]
    force = np.zeros((n, 6))
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    motion = np.empty((n, 6))
    zeros = np.zeros(n)
    if mode == 2:
        _body_forces(tree, gravity, q, v, a, need, force, rot, pos, motion)
    elif mode == 1:
        _body_forces(tree, gravity, q, zeros, zeros, need, force, rot, pos, motion)
    else:
        parent, rotation0, position0, axis = tree[:4]
        forward_kinematics(
            parent, rotation0, position0, axis, q, zeros, rot, pos, np.empty((n, 6)),
            np.empty((n, 6)),
        )  # fmt: skip
    sensordata, index, raw_bias, noise, noisy = sensors
    raw = np.empty(6)
    p = np.empty(3)
    for k in range(wrist.shape[0]):
        for c in range(6):
            x = sensordata[index[k, c]] + raw_bias[k, c]
            if noisy:
                x += noise[k, c]
            raw[c] = x - bias[k, c]
        j = wrist[k]
        for r in range(3):
            p[r] = pos[j, r]
            for c in range(3):
                p[r] += rot[j, r, c] * wrist_offset[k, c]
                acc = 0.0
                for m in range(3):
                    acc += rot[j, r, m] * wrist_rotation[k, m, c]
                rot_out[k, r, c] = acc
        f = force[j]
        hand[k, 0] = f[3]
        hand[k, 1] = f[4]
        hand[k, 2] = f[5]
        hand[k, 3] = f[0] - (p[1] * f[5] - p[2] * f[4])
        hand[k, 4] = f[1] - (p[2] * f[3] - p[0] * f[5])
        hand[k, 5] = f[2] - (p[0] * f[4] - p[1] * f[3])
        for r in range(3):
            fr = 0.0
            tr = 0.0
            for c in range(3):
                fr += rot_out[k, r, c] * raw[c]
                tr += rot_out[k, r, c] * raw[3 + c]
            measured[k, r] = fr
            measured[k, 3 + r] = tr


@njit(cache=True)
def palm_levers(tree, q, point_joint, point_offset, out):
    """Palm centre (T + Pk)/2 − wrist point ``out (K, 3)`` m of each hand at ``q``; the points
    are ``(3K,)`` joints and ``(3K, 3)`` offsets ordered thumb, pinky, wrist per hand."""
    parent, rotation0, position0, axis = tree[:4]
    n = parent.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    zeros = np.zeros(n)
    forward_kinematics(
        parent, rotation0, position0, axis, q, zeros, rot, pos, np.empty((n, 6)), np.empty((n, 6))
    )
    pts = np.empty((point_joint.shape[0], 3))
    for j in range(point_joint.shape[0]):
        i = point_joint[j]
        for r in range(3):
            if i < 0:
                pts[j, r] = point_offset[j, r]
            else:
                pts[j, r] = pos[i, r] + (
                    rot[i, r, 0] * point_offset[j, 0]
                    + rot[i, r, 1] * point_offset[j, 1]
                    + rot[i, r, 2] * point_offset[j, 2]
                )
    for k in range(out.shape[0]):
        for r in range(3):
            out[k, r] = 0.5 * (pts[3 * k, r] + pts[3 * k + 1, r]) - pts[3 * k + 2, r]


@njit(cache=True)
def environment_wrenches(tree, gravity, mode, state, wrist, sensors, bias, payload, out, scratch):
    """The wrench ``out (K, 6)`` the environment exerts on each hand (force N, moment about the
    wrist point N·m, world): hand compensation − sensor wrench of :func:`wrist_wrenches` at the
    measured ``state (3, nv)`` (q, v, a), then, when ``payload = (on, share, q, joints,
    offsets)`` is on, a downward force of ``share`` N at each palm centre (the points of
    :func:`palm_levers` at the angles ``q``) removed: what a held object's weight adds.
    ``wrist``: (joints, offsets, rotations, need) as :func:`wrist_wrenches` takes them; ``scratch``:
    ``((K, 6), (K, 3, 3))`` work arrays."""
    measured, rot = scratch
    joints, offsets, rotations, need = wrist
    wrist_wrenches(
        tree, gravity, mode, state[0], state[1], state[2], joints, offsets, rotations, need,
        sensors, bias, out, measured, rot,
    )  # fmt: skip
    for k in range(out.shape[0]):
        for c in range(6):
            out[k, c] -= measured[k, c]
    on, share, q, point_joint, point_offset = payload
    if on:
        levers = np.empty((out.shape[0], 3))
        palm_levers(tree, q, point_joint, point_offset, levers)
        for k in range(out.shape[0]):  # + (0, 0, share, lever × (0, 0, share))
            out[k, 0] += 0.0
            out[k, 1] += 0.0
            out[k, 2] += share
            out[k, 3] += levers[k, 1] * share
            out[k, 4] += -levers[k, 0] * share
            out[k, 5] += 0.0
