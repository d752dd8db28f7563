"""Compiled right-hand side and RK4 step of the virtual dynamics model (METHOD eqs. 9-12).

One call integrates one control period: four evaluations of

    q̈ = M(q)⁻¹ [ Σ_j J_jᵀ F_j + α Σ_k J_kᵀ F_FT,k − C₀ q̇ + τ_v(q, q̇) − C(q, q̇) q̇ ],
    F_j = k_p,j (p_d,j − p_c,j) − k_d,j (ṗ_c,j − r ṗ_d,j),

with r = 0 (damper on ṗ_c, the paper) or 1 (damper on the tracking error). Spring points and
wrist points share one list of "points": a wrist point has k_p = k_d = 0 and carries the measured
wrench (already multiplied by α). The generalized forces Σ Jᵀ F are applied as external body
forces inside one inverse-dynamics pass, so no point Jacobian is ever formed.
"""

from __future__ import annotations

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


@njit(cache=True)
def _rhs(tree, q, v, inputs, work, qdd):
    """Joint accelerations ``qdd`` at (q, v); returns the kinetic energy ½ vᵀ M v (J).

    ``tree``, ``inputs`` and ``work`` are the tuples built by :func:`vdm_rk4` / :func:`vdm_rhs`.
    """
    parent, rot0, pos0, axis, mass, com, inertia, armature, point_joint, point_offset = tree
    (p_d, v_d, k_p, k_d, relative, fixed, f_fixed, wrench, alpha, moments,
     c0, q_min, q_max, k_l, c_l, delta) = inputs  # fmt: skip
    rot, pos, motion, velocity, h, ibar, pp, pv, fext, mm, rhs, zeros, gravity = work
    n = parent.shape[0]
    forward_kinematics(parent, rot0, pos0, axis, q, v, rot, pos, motion, velocity)
    point_kinematics(point_joint, point_offset, rot, pos, velocity, pp, pv)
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
            nx = alpha * moments * w[3]
            ny = alpha * moments * w[4]
            nz = alpha * moments * w[5]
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
    for i in range(n):
        tau = -c0[i] * v[i]
        upper = q_max[i] - delta
        lower = q_min[i] + delta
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
def vdm_rk4(
    parent,
    rot0,
    pos0,
    axis,
    mass,
    com,
    inertia,
    armature,
    point_joint,
    point_offset,
    q,
    v,
    dt,
    p_d,
    v_d,
    k_p,
    k_d,
    relative,
    fixed,
    f_fixed,
    wrench,
    alpha,
    moments,
    c0,
    q_min,
    q_max,
    k_l,
    c_l,
    delta,
    q_out,
    v_out,
    a_out,
):
    """One RK4 step of length ``dt`` (targets and wrenches held over the step).

    Writes the new ``q_out``, ``v_out`` and the step's mean acceleration ``a_out``
    (= (k1 + 2 k2 + 2 k3 + k4) / 6, so v_out = v + dt a_out); returns the kinetic energy at the
    start of the step, J, or NaN when the new state is not finite.

    Points: the first ``P = len(p_d)`` points carry springs (targets ``p_d``, ``v_d`` (P, 3),
    gains ``k_p``, ``k_d`` (P,)); the remaining ``K`` points carry the measured wrenches
    ``wrench (K, 6)`` (force, moment), scaled by ``alpha`` (the moments by ``alpha * moments``).
    """
    n = parent.shape[0]
    tree = (parent, rot0, pos0, axis, mass, com, inertia, armature, point_joint, point_offset)
    inputs = (p_d, v_d, k_p, k_d, relative, fixed, f_fixed, wrench, alpha, moments,
              c0, q_min, q_max, k_l, c_l, delta)  # fmt: skip
    work = _work(n, point_joint.shape[0])
    k1, k2, k3, k4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    v2, v3, v4, qs = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    energy = _rhs(tree, q, v, inputs, work, k1)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v[i]
        v2[i] = v[i] + 0.5 * dt * k1[i]
    _rhs(tree, qs, v2, inputs, work, k2)
    for i in range(n):
        qs[i] = q[i] + 0.5 * dt * v2[i]
        v3[i] = v[i] + 0.5 * dt * k2[i]
    _rhs(tree, qs, v3, inputs, work, k3)
    for i in range(n):
        qs[i] = q[i] + dt * v3[i]
        v4[i] = v[i] + dt * k3[i]
    _rhs(tree, qs, v4, inputs, work, k4)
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
def vdm_rhs(
    parent,
    rot0,
    pos0,
    axis,
    mass,
    com,
    inertia,
    armature,
    point_joint,
    point_offset,
    q,
    v,
    p_d,
    v_d,
    k_p,
    k_d,
    relative,
    fixed,
    f_fixed,
    wrench,
    alpha,
    moments,
    c0,
    q_min,
    q_max,
    k_l,
    c_l,
    delta,
    qdd,
):
    """One evaluation of the VDM dynamics (for tests and reference solvers); returns the
    kinetic energy, J, and writes ``qdd``."""
    tree = (parent, rot0, pos0, axis, mass, com, inertia, armature, point_joint, point_offset)
    inputs = (p_d, v_d, k_p, k_d, relative, fixed, f_fixed, wrench, alpha, moments,
              c0, q_min, q_max, k_l, c_l, delta)  # fmt: skip
    return _rhs(tree, q, v, inputs, _work(parent.shape[0], point_joint.shape[0]), qdd)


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
def point_states(parent, rot0, pos0, axis, point_joint, point_offset, q, v, out_pos, out_vel):
    """World positions and velocities ``(P, 3)`` of the points at (q, v)."""
    n = parent.shape[0]
    rot = np.empty((n, 3, 3))
    pos = np.empty((n, 3))
    motion = np.empty((n, 6))
    velocity = np.empty((n, 6))
    forward_kinematics(parent, rot0, pos0, axis, q, v, rot, pos, motion, velocity)
    point_kinematics(point_joint, point_offset, rot, pos, velocity, out_pos, out_vel)
