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

from eigenmotion.robot.tree import (
    RevoluteTree,
    body_inertia,
    forward_kinematics,
    inertia_times,
    njit,
)

#: ``mode`` codes of :func:`wrist_wrenches` (PlantParams.ft_compensation).
COMPENSATION = {"none": 0, "static": 1, "dynamic": 2}


@njit(cache=True)
def _body_forces(tree, gravity, v, qdd, need, force, rot, pos, motion):
    """RNEA without external forces: ``force (n, 6)`` = the spatial force (n_O, f) each joint
    transmits to its subtree (the subtree's I a + V ×* I V, gravity as a base acceleration), for
    the joints where ``need (n,)`` (whose subtrees must all be needed too); ``rot (n, 3, 3)``,
    ``pos (n, 3)``, ``motion (n, 6)``: the joint frames and motion subspaces (:func:`_frames`).
    The products are those of :func:`eigenmotion.robot.tree.inverse_dynamics`."""
    parent, mass, com, inertia = tree[0], tree[4], tree[5], tree[6]
    n = parent.shape[0]
    velocity = np.empty((n, 6))
    for i in range(n):  # body velocities, as eigenmotion.robot.tree.forward_kinematics
        k = parent[i]
        for r in range(6):
            base = velocity[k, r] if k >= 0 else 0.0
            velocity[i, r] = base + motion[i, r] * v[i]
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
        body_inertia(i, mass, com, inertia, rot, pos, c, h, ibar)
        for r in range(6):
            x[r] = acc[i, r]
        inertia_times(mass[i], h, ibar, x, tmp)
        inertia_times(mass[i], h, ibar, w, tmp2)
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
def _gravity_torques(tree, gravity, rot, pos, motion, out):
    """g(q) ``out (n,)`` N·m: each joint's share of its subtree's weight, S_iᵀ Σ (h × (−g), −m g)
    with h = m c (world centres of mass), the values of the RNEA at v = q̈ = 0; the frames
    ``rot``, ``pos``, ``motion`` at q from :func:`_frames`."""
    parent, mass, com = tree[0], tree[4], tree[5]
    n = parent.shape[0]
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


def pack(
    tree: RevoluteTree,
    index: np.ndarray,
    gains: np.ndarray,
    flags: np.ndarray,
    wrist: tuple[np.ndarray, np.ndarray, np.ndarray],
    sensors: tuple[np.ndarray, np.ndarray],
    levers: tuple[np.ndarray, np.ndarray],
    mode: int,
    noisy: bool,
    substeps: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """The fixed inputs of the kernels as one float and one int array (the kernels unpack them
    with :func:`unpack`; a call then types three arrays instead of some thirty).

    Args:
        tree: the robot's tree (real inertias, gravity on), ``n`` joints.
        index: ``(3, n)`` qpos addresses, dof addresses and actuators of the robot joints.
        gains: ``(3, n)`` servo K_s, D_s and τ_max.
        flags: ``(3,)`` velocity feed-forward, gravity feed-forward, clip the feed-forward.
        wrist: ``(K,)`` joint of each wrist frame, ``(K, 3)`` its offset (m) and ``(K, 3, 3)``
            its rotation in that joint.
        sensors: ``(K, 6)`` sensordata addresses of the F/T readings and ``(K, 6)`` their
            simulated bias.
        levers: ``(3K,)`` joints and ``(3K, 3)`` offsets of each hand's thumb, pinky and wrist
            points (empty: the robot lacks them).
        mode: :data:`COMPENSATION` code of the wrist wrenches; noisy: add the F/T noise.
        substeps: physics steps per control period (:func:`physics_substeps` reads it).
    """
    n, k = tree.n, len(wrist[0])
    floats = [
        tree.rotation0, tree.position0, tree.axis, tree.mass, tree.com, tree.inertia,
        tree.gravity, wrist[1], wrist[2], sensors[1], gains,
        levers[1] if len(levers[0]) else np.zeros((3 * k, 3)),
    ]  # fmt: skip
    lever_joint = np.asarray(levers[0]) if len(levers[0]) else np.full(3 * k, -1)
    need = _subtrees(tree.parent, np.asarray(wrist[0]))
    header = [n, k, int(len(levers[0]) == 3 * k), *np.asarray(flags, dtype=int), mode, noisy]
    header.append(substeps)
    ints = [header, tree.parent, index, wrist[0], need, sensors[0], lever_joint]
    return (
        np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in floats]),
        np.concatenate([np.ravel(np.asarray(x, dtype=np.int64)) for x in ints]),
    )


def _subtrees(parent: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """``(n,)`` whether each joint of the tree ``parent`` is one of ``roots`` or below one."""
    need = np.zeros(len(parent), dtype=bool)
    for i in range(len(parent)):
        k = i
        while k >= 0 and not need[i]:
            need[i] = k in roots
            k = parent[k]
    return need


@njit(cache=True)
def unpack(fdata, idata):
    """Views of the arrays :func:`pack` packed: ``(tree, gravity, wrist, wrist_offset,
    wrist_rotation, need, sensor_index, raw_bias, gains, lever_joint, lever_offset, index,
    flags, has_levers)``."""
    n, k, has_levers = idata[0], idata[1], idata[2]
    flags = idata[3:6]
    a0 = 9 * n  # the float blocks, in pack's order
    a1 = a0 + 3 * n
    a2 = a1 + 3 * n
    a3 = a2 + n
    a4 = a3 + 3 * n
    a5 = a4 + 9 * n
    a6 = a5 + 3
    a7 = a6 + 3 * k
    a8 = a7 + 9 * k
    a9 = a8 + 6 * k
    a10 = a9 + 3 * n
    rotation0 = fdata[:a0].reshape((n, 3, 3))
    position0 = fdata[a0:a1].reshape((n, 3))
    axis = fdata[a1:a2].reshape((n, 3))
    mass = fdata[a2:a3]
    com = fdata[a3:a4].reshape((n, 3))
    inertia = fdata[a4:a5].reshape((n, 3, 3))
    gravity = fdata[a5:a6]
    wrist_offset = fdata[a6:a7].reshape((k, 3))
    wrist_rotation = fdata[a7:a8].reshape((k, 3, 3))
    raw_bias = fdata[a8:a9].reshape((k, 6))
    gains = fdata[a9:a10].reshape((3, n))
    lever_offset = fdata[a10 : a10 + 9 * k].reshape((3 * k, 3))
    at = 9  # after the header: n, K, has_levers, flags (3), mode, noisy, substeps
    parent = idata[at : at + n]
    at += n
    index = idata[at : at + 3 * n].reshape((3, n))
    at += 3 * n
    wrist = idata[at : at + k]
    at += k
    need = idata[at : at + n]
    at += n
    sensor_index = idata[at : at + 6 * k].reshape((k, 6))
    at += 6 * k
    lever_joint = idata[at : at + 3 * k]
    tree = (parent, rotation0, position0, axis, mass, com, inertia)
    return (
        tree, gravity, wrist, wrist_offset, wrist_rotation, need, sensor_index, raw_bias, gains,
        lever_joint, lever_offset, index, flags, has_levers,
    )  # fmt: skip


@njit(cache=True)
def physics_substeps(idata):
    """The physics steps per control period :func:`pack` packed."""
    return idata[8]


@njit(cache=True)
def _buffers(idata, mdata):
    """Views of the mutable buffer: the measured ``state (3, n)`` (q, q̇, q̈), the tared
    ``bias (K, 6)`` and the current F/T ``noise (K, 6)``."""
    n, k = idata[0], idata[1]
    state = mdata[: 3 * n].reshape((3, n))
    bias = mdata[3 * n : 3 * n + 6 * k].reshape((k, 6))
    noise = mdata[3 * n + 6 * k : 3 * n + 12 * k].reshape((k, 6))
    return state, bias, noise


def buffer_size(n: int, k: int) -> int:
    """Length of the mutable buffer of the kernels for ``n`` joints and ``K`` hands."""
    return 3 * n + 12 * k + n + 1 + 18 * n


@njit(cache=True)
def _frames(tree, idata, mdata, q):
    """World joint rotations ``(n, 3, 3)``, origins ``(n, 3)`` and motion subspaces ``(n, 6)`` at
    ``q`` (:func:`~eigenmotion.robot.tree.forward_kinematics`), kept in the buffer with the q they
    belong to: the servo command, the next wrist wrenches and the palm levers of one state share
    one pass."""
    n, k = idata[0], idata[1]
    at = 3 * n + 12 * k
    fk_q = mdata[at : at + n]
    valid = mdata[at + n : at + n + 1]
    at += n + 1
    rot = mdata[at : at + 9 * n].reshape((n, 3, 3))
    pos = mdata[at + 9 * n : at + 12 * n].reshape((n, 3))
    motion = mdata[at + 12 * n : at + 18 * n].reshape((n, 6))
    same = valid[0] == 1.0
    for i in range(n):
        if not same:
            break
        same = fk_q[i] == q[i]
    if not same:
        parent, rotation0, position0, axis = tree[:4]
        forward_kinematics(
            parent, rotation0, position0, axis, q, np.zeros(n), rot, pos, motion, np.empty((n, 6))
        )
        for i in range(n):
            fk_q[i] = q[i]
        valid[0] = 1.0
    return rot, pos, motion


@njit(cache=True)
def servo_command(fdata, idata, mdata, mj, q_des, v_des, velocity_feedforward):
    """:func:`servo` on the packed inputs."""
    servo(unpack(fdata, idata), idata, mdata, mj, q_des, v_des, velocity_feedforward)


@njit(cache=True)
def servo(fixed, idata, mdata, mj, q_des, v_des, velocity_feedforward):
    """Servo set-points and feed-forward for the next physics step, written into MuJoCo's arrays.

    Args:
        fixed: the unpacked fixed inputs (:func:`unpack`), idata: the packed ints; mdata: the
            mutable buffer (its state rows q, q̇ get the joint angles and velocities the step
            starts from).
        mj: MuJoCo's ``(qpos, qvel, ctrl, qfrc_applied)``.
        q_des, v_des: ``(nv,)`` set-points, rad and rad/s.
        velocity_feedforward: add D_s q̇_d (when the packed flag is set too).
    """
    tree, gravity, _, _, _, _, _, _, gains, _, _, idx, flags, _ = fixed
    state = _buffers(idata, mdata)[0]
    qpos, qvel, ctrl, qfrc = mj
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
        rot, pos, motion = _frames(tree, idata, mdata, q_meas)
        _gravity_torques(tree, gravity, rot, pos, motion, g)
    for i in range(n):
        ff = 0.0
        if flags[0] and velocity_feedforward:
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
def wrist_wrenches(fdata, idata, mdata, sensordata, mode, hand, measured, rot_out):
    """:func:`_wrist_wrenches` on the packed inputs."""
    fixed = unpack(fdata, idata)
    _wrist_wrenches(fixed, idata, mdata, sensordata, mode, hand, measured, rot_out)


@njit(cache=True)
def _wrist_wrenches(fixed, idata, mdata, sensordata, mode, hand, measured, rot_out):
    """Hand compensation, measured sensor wrench and wrist rotation of each hand at the measured
    state (the buffer's q, q̇, q̈).

    Args:
        fixed, idata, mdata: the unpacked fixed inputs (:func:`unpack`), the packed ints and
            the mutable buffer.
        sensordata: MuJoCo's sensor data: the raw readings (site frame) are
            ``sensordata[index] + simulated bias (+ the buffer's noise when noisy)``.
        mode: :data:`COMPENSATION` code (0: no hand wrench, 1: its weight, 2: weight + motion).
        hand, measured: ``(K, 6)`` outputs (force N, moment about the wrist point N·m, world):
            the wrench the forearm must exert on the hand, and the sensor's (bias removed).
        rot_out: ``(K, 3, 3)`` output: the wrist frames' world rotations.
    """
    tree, gravity, wrist, wrist_offset, wrist_rotation, need, index, raw_bias = fixed[:8]
    state, bias, noise = _buffers(idata, mdata)
    noisy = idata[7]
    q, v, a = state[0], state[1], state[2]
    n = q.shape[0]
    force = np.zeros((n, 6))
    rot, pos, motion = _frames(tree, idata, mdata, q)
    zeros = np.zeros(n)
    if mode == 2:
        _body_forces(tree, gravity, v, a, need, force, rot, pos, motion)
    elif mode == 1:
        _body_forces(tree, gravity, zeros, zeros, need, force, rot, pos, motion)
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
def environment_wrenches(fdata, idata, mdata, sensordata, qpos, share, out):
    """:func:`environment` on the packed inputs."""
    environment(unpack(fdata, idata), idata, mdata, sensordata, qpos, share, out)


@njit(cache=True)
def environment(fixed, idata, mdata, sensordata, qpos, share, out):
    """The wrench ``out (K, 6)`` the environment exerts on each hand (force N, moment about the
    wrist point N·m, world): hand compensation − sensor wrench of :func:`wrist_wrenches` (mode
    from the packed flags), then, for ``share`` > 0 N, a held object's weight removed: a downward
    force of ``share`` N at each palm centre (:func:`palm_levers` at the angles in ``qpos``)."""
    k = out.shape[0]
    measured = np.empty((k, 6))
    rot = np.empty((k, 3, 3))
    _wrist_wrenches(fixed, idata, mdata, sensordata, idata[6], out, measured, rot)
    for j in range(k):
        for c in range(6):
            out[j, c] -= measured[j, c]
    if share >= 0.0:
        idx = fixed[11]
        n = idata[0]
        q = np.empty(n)
        for i in range(n):
            q[i] = qpos[idx[0, i]]
        levers = np.empty((k, 3))
        _palm_levers(fixed, idata, mdata, q, levers)
        for j in range(k):  # + (0, 0, share, lever × (0, 0, share))
            out[j, 0] += 0.0
            out[j, 1] += 0.0
            out[j, 2] += share
            out[j, 3] += levers[j, 1] * share
            out[j, 4] += -levers[j, 0] * share
            out[j, 5] += 0.0


@njit(cache=True)
def palm_levers(fdata, idata, mdata, q, out):
    """:func:`_palm_levers` on the packed inputs."""
    _palm_levers(unpack(fdata, idata), idata, mdata, q, out)


@njit(cache=True)
def _palm_levers(fixed, idata, mdata, q, out):
    """Palm centre (T + Pk)/2 − wrist point ``out (K, 3)`` m of each hand at the angles ``q``
    (``mdata``: the mutable buffer, for :func:`_frames`)."""
    tree, point_joint, point_offset = fixed[0], fixed[9], fixed[10]
    rot, pos, _ = _frames(tree, idata, mdata, q)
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
