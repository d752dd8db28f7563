"""Compiled right-hand side and RK4 step of the virtual dynamics model (eqs. (9)-(12)).

One call integrates one control period: four evaluations of

    q̈ = M(q)⁻¹ [ Σ_j J_jᵀ F_j + α Σ_k J_kᵀ F_FT,k − C₀ q̇ + τ_v(q, q̇) − C(q, q̇) q̇ ],
    F_j = k_p,j (p_d,j − p_c,j) − k_d,j (ṗ_c,j − r ṗ_d,j),

with r = 0 (damper on ṗ_c, the paper) or 1 (damper on the tracking error). Spring points and
wrist points share one list of "points": a wrist point has k_p = k_d = 0 and carries the measured
wrench (already multiplied by α). The generalized forces Σ Jᵀ F are applied as external body
forces inside one inverse-dynamics pass, so no point Jacobian is ever formed.

The kernels take three typed groups: :class:`KernelModel` (what is fixed for a VDM: the scaled
tree, the points and the model-level settings), :class:`KernelInputs` (what changes each step:
targets, spring gains, wrenches) and the work buffers of :func:`_work`. The entry points take the
first two as plain tuples in field order (numba dispatches a plain tuple about twice as fast as a
named one) and name them inside. A new model-level setting is one field of :class:`KernelModel`,
its value in ``vdm.make_vdm`` and its use in :func:`_rhs`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from eigenmotion.robot.tree import (
    body_inertias,
    cholesky_solve,
    forward_kinematics,
    inverse_dynamics,
    mass_matrix,
    njit,
    point_kinematics,
)


class KernelModel(NamedTuple):
    """Fixed inputs of the kernels for one VDM (``n`` joints, ``P + K`` points).

    Attributes:
        tree: the scaled, gravity-free tree as
            :meth:`RevoluteTree.arrays() <eigenmotion.robot.tree.RevoluteTree.arrays>` gives it.
        point_joint: ``(P + K,)`` joint of each point (-1: the fixed base).
        point_offset: ``(P + K, 3)`` offset of each point in its joint frame, m.
        damping: C₀ ``(n,)``, N·m·s/rad.
        q_min, q_max: ``(n,)`` joint limits, rad.
        limit_stiffness, limit_damping, limit_margin: τ_v: k_l N·m/rad, c_l N·m·s/rad, δ rad.
        alpha: force scaling α of eq. (12).
        moment_feedback: fraction of α applied to the wrist moments.
        relative: 1.0 damps ṗ_c − ṗ_d, 0.0 damps ṗ_c.
    """

    tree: tuple
    point_joint: np.ndarray
    point_offset: np.ndarray
    damping: np.ndarray
    q_min: np.ndarray
    q_max: np.ndarray
    limit_stiffness: float
    limit_damping: float
    limit_margin: float
    alpha: float
    moment_feedback: float
    relative: float


class KernelInputs(NamedTuple):
    """Inputs of one step, held over the step (``P`` spring points, ``K`` wrists).

    Attributes:
        p_d, v_d: ``(P, 3)`` target positions (m) and velocities (m/s).
        k_p, k_d: ``(P,)`` spring stiffness N/m and damper N·s/m.
        fixed: use ``f_fixed`` instead of evaluating the springs on the VDM state.
        f_fixed: ``(P, 3)`` spring forces held over the step, N.
        wrench: ``(K, 6)`` measured wrist force (N) and moment (N·m), world frame.
    """

    p_d: np.ndarray
    v_d: np.ndarray
    k_p: np.ndarray
    k_d: np.ndarray
    fixed: bool
    f_fixed: np.ndarray
    wrench: np.ndarray


@njit(cache=True)
def _rhs(model, q, v, inputs, work, qdd):
    """Joint accelerations ``qdd`` at (q, v); returns the kinetic energy ½ vᵀ M v (J)."""
    parent, rotation0, position0, axis, mass, com, inertia, armature = model.tree
    point_joint = model.point_joint
    p_d, v_d, k_p, k_d, fixed, f_fixed, wrench = inputs  # KernelInputs field order
    rot, pos, motion, velocity, h, ibar, pp, pv, fext, mm, rhs, zeros, gravity = work
    alpha, relative = model.alpha, model.relative
    moments = model.alpha * model.moment_feedback
    n = parent.shape[0]
    forward_kinematics(parent, rotation0, position0, axis, q, v, rot, pos, motion, velocity)
    point_kinematics(point_joint, model.point_offset, rot, pos, velocity, pp, pv)
    body_inertias(mass, com, inertia, rot, pos, h, ibar)
    for i in range(n):
        for r in range(6):
            fext[i, r] = 0.0
    f = np.empty(3)
    n_springs = p_d.shape[0]
    for j in range(point_joint.shape[0]):
        i = point_joint[j]
        nx = 0.0
        ny = 0.0
        nz = 0.0
        if j < n_springs:
            for r in range(3):
                if fixed:
                    f[r] = f_fixed[j, r]
                else:
                    f[r] = k_p[j] * (p_d[j, r] - pp[j, r]) - k_d[j] * (
                        pv[j, r] - relative * v_d[j, r]
                    )
        else:
            w = wrench[j - n_springs]
            for r in range(3):
                f[r] = alpha * w[r]
            nx = moments * w[3]
            ny = moments * w[4]
            nz = moments * w[5]
        if i < 0:  # a point on the fixed base: no joint feels it
            continue
        p = pp[j]
        fext[i, 0] += p[1] * f[2] - p[2] * f[1] + nx
        fext[i, 1] += p[2] * f[0] - p[0] * f[2] + ny
        fext[i, 2] += p[0] * f[1] - p[1] * f[0] + nz
        fext[i, 3] += f[0]
        fext[i, 4] += f[1]
        fext[i, 5] += f[2]
    # rhs = C v - Jᵀ F (gravity-free, zero acceleration)
    inverse_dynamics(
        parent, mass, h, ibar, armature, motion, velocity, v, zeros, gravity, fext, rhs
    )
    k_l, c_l, delta = model.limit_stiffness, model.limit_damping, model.limit_margin
    for i in range(n):
        tau = -model.damping[i] * v[i]
        upper = model.q_max[i] - delta
        lower = model.q_min[i] + delta
        if q[i] > upper:
            tau += -k_l * (q[i] - upper) - c_l * v[i]
        elif q[i] < lower:
            tau += -k_l * (q[i] - lower) - c_l * v[i]
        rhs[i] = tau - rhs[i]
    mass_matrix(parent, mass, h, ibar, armature, motion, mm)
    energy = 0.0
    for i in range(n):
        row = 0.0
        for r in range(n):
            row += mm[i, r] * v[r]
        energy += 0.5 * v[i] * row
    ok = cholesky_solve(mm, rhs, qdd)
    if not ok:
        for i in range(n):
            qdd[i] = np.nan
    return energy


@njit(cache=True)
def vdm_rk4(model, q, v, dt, inputs, q_out, v_out, a_out):
    """One RK4 step of length ``dt`` s of the VDM ``model`` (a :class:`KernelModel` as a tuple)
    with the step's ``inputs`` (a :class:`KernelInputs` as a tuple).

    Writes the new ``q_out``, ``v_out`` and the step's mean acceleration ``a_out``
    (= (k1 + 2 k2 + 2 k3 + k4) / 6, so v_out = v + dt a_out); returns the kinetic energy at the
    start of the step, J, or NaN when the new state is not finite.
    """
    model = KernelModel(*model)
    inputs = KernelInputs(*inputs)
    n = model.tree[0].shape[0]
    work = _work(n, model.point_joint.shape[0])
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    v2, v3, v4, qs = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    energy = _rhs(model, q, v, inputs, work, k1)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v[i]
        v2[i] = v[i] + 0.5 * dt * k1[i]
    _rhs(model, qs, v2, inputs, work, k2)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v2[i]
        v3[i] = v[i] + 0.5 * dt * k2[i]
    _rhs(model, qs, v3, inputs, work, k3)
    for i in range(n):
        qs[i] = q[i] + dt * v3[i]
        v4[i] = v[i] + dt * k3[i]
    _rhs(model, qs, v4, inputs, work, k4)
    for i in range(n):
        a_mean = (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0
        q_out[i] = q[i] + dt * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0
        v_out[i] = v[i] + dt * a_mean
        a_out[i] = a_mean
    for i in range(n):
        if not (np.isfinite(q_out[i]) and np.isfinite(v_out[i])):
            return np.nan
    return energy


@njit(cache=True)
def vdm_rhs(model, q, v, inputs, qdd):
    """One evaluation of the VDM dynamics (for tests and reference solvers); returns the
    kinetic energy, J, and writes ``qdd``."""
    model = KernelModel(*model)
    inputs = KernelInputs(*inputs)
    work = _work(model.tree[0].shape[0], model.point_joint.shape[0])
    return _rhs(model, q, v, inputs, work, qdd)


@njit(cache=True)
def _work(n, n_points):
    """Work buffers of :func:`_rhs` for ``n`` joints and ``n_points`` points."""
    return (
        np.empty((n, 3, 3)),  # rot
        np.empty((n, 3)),  # pos
        np.empty((n, 6)),  # motion
        np.empty((n, 6)),  # velocity
        np.empty((n, 3)),  # h
        np.empty((n, 3, 3)),  # ibar
        np.empty((n_points, 3)),  # pp
        np.empty((n_points, 3)),  # pv
        np.empty((n, 6)),  # fext
        np.empty((n, n)),  # mm
        np.empty(n),  # rhs
        np.zeros(n),  # zeros
        np.zeros(3),  # gravity
    )


@njit(cache=True)
def point_states(model, q, v, out_pos, out_vel):
    """World positions and velocities ``(P + K, 3)`` of the points of ``model`` at (q, v)."""
    model = KernelModel(*model)
    parent, rotation0, position0, axis = model.tree[:4]
    n = parent.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    motion = np.empty((n, 6))
    velocity = np.empty((n, 6))
    forward_kinematics(parent, rotation0, position0, axis, q, v, rot, pos, motion, velocity)
    point_kinematics(model.point_joint, model.point_offset, rot, pos, velocity, out_pos, out_vel)


@njit(cache=True)
def point_positions(model, qs, out_pos):
    """World positions ``out_pos (T, P + K, 3)`` m of the points of ``model`` at each joint
    vector of ``qs (T, n)`` rad (:func:`point_states` at rest, row by row, in one call)."""
    n = qs.shape[1]
    zeros = np.zeros(n)
    velocity = np.empty((out_pos.shape[1], 3))
    for i in range(qs.shape[0]):
        point_states(model, qs[i], zeros, out_pos[i], velocity)
