"""Compiled per-step arithmetic of the closed-loop task (:mod:`eigenmotion.sim.closed_loop`): the
commanded points of one step, the wrench fed back to the VDM while holding, and the whole control
step around them.

:func:`held_targets` and :func:`fed_wrench` do on a handful of 3-vectors what NumPy does with a
dozen small-array calls per step; :func:`closed_loop_control` chains, in one call, the wrist
wrenches, the grip period (:func:`~eigenmotion.sim.grip_kernel.grip_update`), the commanded
points and velocities and the fed-back wrench; :func:`closed_loop_act` adds the VDM's RK4 step,
the servo command and the physics step (what :func:`~eigenmotion.sim.control_step.control_step`
runs compiled); :func:`closed_loop_table` runs it on the loop's fixed arrays passed as address
tables (:mod:`eigenmotion.sim.array_table`) and writes the log row when one is due. The
operations (and their order) are those the closed-loop module documents.
"""

from __future__ import annotations

import numpy as np

from eigenmotion.control.vdm_kernel import vdm_rk4
from eigenmotion.robot.tree import njit
from eigenmotion.sim.array_table import f64, f64_2, f64_3, i64, i64_2, ints
from eigenmotion.sim.contact_kernel import record_row
from eigenmotion.sim.control_step import advance, servo_steps
from eigenmotion.sim.grip_kernel import (
    CONTACT,
    CONTACT_TIME,
    NORMAL,
    PAYLOAD,
    SLIPPED,
    WEIGHING,
    grip_update,
    set_point,
    speed,
)
from eigenmotion.sim.plant_kernel import _palm_levers, environment, unpack
from eigenmotion.sim.plant_table import plant_views


@njit(cache=True)
def held_targets(base, follow, offset, hands, on_surface, u, shift, surface, out):
    """The commanded points ``out (P, 3)`` m of one step: the planned ``base (P, 3)``, the
    points ``follow`` moved by ``offset[:3]``, then the hand points ``hands (2, H)`` (left, right)
    moved along ±``u (3,)`` by ``surface`` m where ``on_surface (H,)`` and ``shift`` m elsewhere."""
    for j in range(base.shape[0]):
        for r in range(3):
            out[j, r] = base[j, r]
    for j in follow:
        for r in range(3):
            out[j, r] += offset[r]
    for h in range(hands.shape[1]):
        d = surface if on_surface[h] else shift
        left, right = hands[0, h], hands[1, h]
        for r in range(3):
            du = d * u[r]
            out[left, r] += du
            out[right, r] -= du


@njit(cache=True)
def fed_wrench(wrench, along, u, levers, share, tangential, torsion, out):
    """The wrench ``out (2, 6)`` fed back while holding (see
    :func:`eigenmotion.sim.closed_loop._fed_wrench`): each hand's normal force along ±``u``
    plus ``tangential`` × (the rest of its force + ``share`` N upward), the moment changed by
    lever × (the force added or removed), and the measured torsion (the moment about ``u`` at
    the palm centre) scaled by ``torsion``. ``along (2,)``: each hand's force · ``u``, given as
    NumPy's ``wrench[:, :3] @ u`` (a loop would not reproduce its summation order)."""
    added = [0.0, 0.0, 0.0]
    for k in range(wrench.shape[0]):
        for r in range(3):
            force = (1.0 - tangential) * along[k] * u[r] + tangential * wrench[k, r]
            if r == 2:
                force += tangential * share
            added[r] = force - wrench[k, r]
            out[k, r] = force
        lx, ly, lz = levers[k, 0], levers[k, 1], levers[k, 2]
        out[k, 3] = wrench[k, 3] + (ly * added[2] - lz * added[1])
        out[k, 4] = wrench[k, 4] + (lz * added[0] - lx * added[2])
        out[k, 5] = wrench[k, 5] + (lx * added[1] - ly * added[0])
        if torsion != 1.0:  # the moment about u at the palm centre, scaled
            fx, fy, fz = wrench[k, 0], wrench[k, 1], wrench[k, 2]
            cx = wrench[k, 3] - (ly * fz - lz * fy)
            cy = wrench[k, 4] - (lz * fx - lx * fz)
            cz = wrench[k, 5] - (lx * fy - ly * fx)
            about = cx * u[0] + cy * u[1] + cz * u[2]
            out[k, 3] -= (1.0 - torsion) * about * u[0]
            out[k, 4] -= (1.0 - torsion) * about * u[1]
            out[k, 5] -= (1.0 - torsion) * about * u[2]


@njit(cache=True)
def closed_loop_control(plant, grip, plan, geometry, step, out):
    """One control period of the closed loop up to the VDM: writes ``out = (target (P, 3) m,
    velocity (P, 3) m/s, wrench (2, 6), fed (2, 6), levers (2, 3) m)``; returns the commanded
    radius (m) and the motion rate.

    Args:
        plant: ``(fdata, idata, mdata, mj, sensordata)``: the plant's packed kernel inputs
            (:attr:`Plant.servo_inputs <eigenmotion.sim.plant.Plant.servo_inputs>`) and MuJoCo's
            sensor data: ``wrench`` gets the environment wrenches now (no payload removed).
        grip: ``(settings, state)`` of the grip (:mod:`eigenmotion.sim.grip_kernel`).
        plan: ``(targets (N, P, 3) m, velocities (N, P, 3) m/s, u (N, 3), radius (N,) m)``: the
            schedule, its right-to-left unit vectors and planned radii.
        geometry: ``(follow, hands (2, H), on_surface (H,), r_surface m, tangential, torsion)``
            as :func:`held_targets` and :func:`fed_wrench` take them.
        step: ``(k, t s, offset (4,) m, dz m, grip_on, weighing, moving, refresh,
            compensate)``: the schedule row, the time, the target correction (its z raised by
            ``dz``, the lift, when non-zero), whether the grip runs (after the reach), refines
            its payload estimate and sets the motion rate (the move), whether the palm levers
            are due for an update (then at the encoder angles now) and whether the estimated
            payload is removed from the fed wrench.
    """
    fdata, idata, _, _, _ = plant
    return _control(unpack(fdata, idata), plant, grip, plan, geometry, step, out)


@njit(cache=True)
def _control(fixed, plant, grip, plan, geometry, step, out):
    """:func:`closed_loop_control` with the plant's fixed inputs unpacked (``fixed``)."""
    _, idata, mdata, mj, sensordata = plant
    settings, state = grip
    targets, velocities, u_all, r_plan = plan
    follow, hands, on_surface, r_surface, tangential, torsion = geometry
    k, t, offset, dz, grip_on, weighing, moving, refresh, compensate = step
    if dz != 0.0:
        offset = offset.copy()
        offset[2] += dz
    target, velocity, wrench, fed, levers = out
    environment(fixed, idata, mdata, sensordata, mj[0], -1.0, wrench)
    u, r_k = u_all[k], r_plan[k]
    if grip_on:
        state[WEIGHING] = 1.0 if weighing else 0.0
        radius = grip_update(settings, state, t, wrench, u)
    else:
        radius = r_k + offset[3]
    rate = speed(settings, state, t) if moving else 1.0
    held_targets(
        targets[k], follow, offset, hands, on_surface, u, radius - r_k,
        max(radius, r_surface) - r_k, target,
    )  # fmt: skip
    v_k = velocities[k]
    for j in range(v_k.shape[0]):
        for r in range(3):
            velocity[j, r] = v_k[j, r] if rate == 1.0 else v_k[j, r] * rate
    if state[CONTACT] != 0.0:  # holding
        if refresh or np.isnan(levers[0, 0]):
            n = idata[0]
            q = np.empty(n)
            for i in range(n):
                q[i] = mj[0][fixed[11][0, i]]  # the encoder angles now
            _palm_levers(fixed, idata, mdata, q, levers)
        share = 0.5 * state[PAYLOAD] if compensate else 0.0
        force = np.empty((2, 3))
        for h in range(2):
            for r in range(3):
                force[h, r] = wrench[h, r]
        along = np.dot(force, u)  # NumPy's wrench[:, :3] @ u (BLAS)
        fed_wrench(wrench, along, u, levers, share, tangential, torsion, fed)
    else:
        for h in range(2):
            for r in range(6):
                fed[h, r] = wrench[h, r]
    return radius, rate


@njit(cache=True)
def closed_loop_act(plant, grip, plan, geometry, step, out, vdm, physics):
    """:func:`closed_loop_control`, then the VDM's RK4 step on its target, velocity and fed
    wrench and (unless it diverged) the servo command on the new set-points and the physics
    steps (:func:`~eigenmotion.sim.control_step.servo_steps` on ``physics``), the new state then
    copied to ``q``, ``v`` (:func:`~eigenmotion.sim.control_step.advance`); returns
    ``(energy J, radius m, rate, the physics step's status (2: not run), the steps done)``.

    ``vdm = (model, q, v, dt, k_p, k_d, f_fixed, q_out, v_out, a_out, max_energy)``: the VDM's
    kernel tuple, state, gains and buffers as :func:`vdm_rk4` takes them.
    """
    fdata, idata, mdata, mj, _ = plant
    fixed = unpack(fdata, idata)
    radius, rate = _control(fixed, plant, grip, plan, geometry, step, out)
    model, q, v, dt, k_p, k_d, f_fixed, q_out, v_out, a_out, max_energy = vdm
    target, velocity, _, fed, _ = out
    inputs = (target, velocity, k_p, k_d, False, f_fixed, fed)  # KernelInputs order
    energy = vdm_rk4(model, q, v, dt, inputs, q_out, v_out, a_out)
    status, done = 2, 0
    if energy <= max_energy:
        status, done = servo_steps(fixed, idata, mdata, mj, q_out, v_out, physics)
        advance(q_out, v_out, q, v)
    return energy, radius, rate, status, done


#: The rows of the loop's table (:class:`~eigenmotion.sim.array_table.ArrayTable`) that
#: :func:`closed_loop_table` takes: the grip's settings and state, the plan (targets,
#: velocities, u, radii), the geometry (follow, hands, on_surface as ints, then
#: ``[r_surface, tangential, torsion]``) and the outputs (target, velocity, wrench, fed, levers).
LAYOUT = "f1 f1 f3 f3 f2 f1 i1 i2 i1 f1 f2 f2 f2 f2 f2"

#: The rows that follow :data:`LAYOUT` when the loop logs in the compiled call: the scheduled
#: object targets ``(N, 3)``, the log's columns (times, phases, targets, q, q of the VDM, fed
#: wrenches, ball position and orientation, object targets, grip forces), the plant's qpos
#: addresses of the joints and ``(ball,)``, then the signals (radius, F/T normal force,
#: set-point, payload).
LOG_LAYOUT = "f2 f1 i1 f3 f2 f2 f3 f2 f2 f2 f2 i1 n f1 f1 f1 f1"


@njit(cache=True)
def closed_loop_table(plant, loop, step, vdm, row):
    """:func:`closed_loop_act` on the arrays of the tables ``plant``
    (:func:`~eigenmotion.sim.plant_table.plant_table`) and ``loop`` (:data:`LAYOUT`, and
    :data:`LOG_LAYOUT` for a log row); then, when ``row = (i, phase, holding)`` has ``i >= 0``
    and the physics step is done (status 0), log row ``i`` (:func:`_log_row`).

    Returns:
        ``(energy J, radius m, rate, status, done, sync, logged)``: as :func:`closed_loop_act`, then
        whether the grip has events to record (a slip, or the contact found at this step:
        :meth:`GripController.sync <eigenmotion.sim.grip.GripController.sync>`) and whether
        the row was logged (0: no, 1: yes, 2: all but the grip forces, an empty window).
    """
    servo, sensordata, physics = plant_views(plant)
    fdata, idata, mdata, mj = servo
    grip = (f64(loop, 0), f64(loop, 1))
    plan = (f64_3(loop, 2), f64_3(loop, 3), f64_2(loop, 4), f64(loop, 5))
    scalars = f64(loop, 9)
    geometry = (i64(loop, 6), i64_2(loop, 7), i64(loop, 8), scalars[0], scalars[1], scalars[2])
    out = (f64_2(loop, 10), f64_2(loop, 11), f64_2(loop, 12), f64_2(loop, 13), f64_2(loop, 14))
    energy, radius, rate, status, done = closed_loop_act(
        (fdata, idata, mdata, mj, sensordata), grip, plan, geometry, step, out, vdm, physics
    )
    state, t = grip[1], step[1]
    sync = step[4] and (state[SLIPPED] != 0.0 or state[CONTACT_TIME] == t)
    logged = 0
    if row[0] >= 0 and status == 0:
        logged = _log_row(plant, loop, row, step, out, vdm[1], radius, grip)
    return energy, radius, rate, status, done, sync, logged


@njit(cache=True)
def _log_row(plant, loop, row, step, out, q_vdm, radius, grip):
    """Row ``row[0]`` of the loop's log (:data:`LOG_LAYOUT`), as the loop writes it in Python:
    the time, phase, commanded points, the plant's :func:`record_row`, the VDM's angles, the fed
    wrench, the object target (its z raised by ``dz`` while ``row[2]``, holding) and the
    signals; returns 1, or 2 when the grip window was empty (its forces not written)."""
    i, phase, holding = row
    k, t, offset, dz = step[0], step[1], step[2], step[3]
    target, fed = out[0], out[3]
    f64(loop, 16)[i] = t
    i64(loop, 17)[i] = phase
    targets = f64_3(loop, 18)
    for j in range(target.shape[0]):
        for r in range(3):
            targets[i, j, r] = target[j, r]
    ball_qadr, _, _ = ints(loop, 27)
    full = record_row(
        f64(plant, 3), i64(loop, 26), ball_qadr, f64(plant, 11), f64_2(loop, 19)[i],
        f64_2(loop, 22)[i], f64_2(loop, 23)[i], f64_2(loop, 25)[i],
    )  # fmt: skip
    q_log = f64_2(loop, 20)
    for j in range(q_vdm.shape[0]):
        q_log[i, j] = q_vdm[j]
    wrist = f64_3(loop, 21)
    for h in range(fed.shape[0]):
        for r in range(6):
            wrist[i, h, r] = fed[h, r]
    scheduled, obj = f64_2(loop, 15), f64_2(loop, 24)
    for r in range(3):
        o = offset[r] + dz if r == 2 and holding else offset[r]
        obj[i, r] = scheduled[k, r] + o
    settings, state = grip
    f64(loop, 28)[i] = radius
    f64(loop, 29)[i] = 0.5 * (state[NORMAL] + state[NORMAL + 1])
    f64(loop, 30)[i] = set_point(settings, state)
    f64(loop, 31)[i] = state[PAYLOAD]
    return 1 if full else 2
