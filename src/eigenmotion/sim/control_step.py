"""One control step of the task: the wrist wrenches (unless given), the VDM's RK4 step
(docs/method.md §7), the servo command on its new set-points and the physics step
(:func:`~eigenmotion.sim.raw_step.physics_step`) in one compiled call.

:func:`control_step` gives the numbers of ``wrench = plant.wrist_wrenches(payload)``,
``vdm_step(vdm, data, p_d, v_d, wrench)`` and ``plant.step(data.q, data.v)``
(``tests/test_control_step.py`` checks them bit for bit) without the Python between the compiled
parts. It falls back to those two calls where the fused call
does not apply: the Pinocchio backend or springs on the encoder state (docs/method.md §13 #2).
With several physics steps per control step (``PlantParams.substeps``) the servo command is
renewed before each of them, as ``plant.step`` does.
"""

from __future__ import annotations

import numpy as np

from eigenmotion.control.vdm import VDMData, VDMModel, finish_step, kernel_inputs, vdm_step
from eigenmotion.control.vdm_kernel import vdm_rk4
from eigenmotion.errors import InputError
from eigenmotion.robot.tree import njit
from eigenmotion.sim.array_table import ArrayTable, f64, f64_2, f64_3, i64, ints
from eigenmotion.sim.contact_kernel import record_row
from eigenmotion.sim.plant import Plant
from eigenmotion.sim.plant_kernel import environment, physics_substeps, unpack
from eigenmotion.sim.plant_kernel import servo as plant_servo
from eigenmotion.sim.plant_table import plant_table, plant_views
from eigenmotion.sim.raw_step import physics_step


@njit(cache=True)
def advance(q_new, v_new, q, v):
    """Make the new VDM state current by copying ``q_new``, ``v_new`` into ``q``, ``v`` (what
    :func:`~eigenmotion.control.vdm.finish_step` does by swapping the arrays): the arrays a
    compiled control step is given stay the same step after step."""
    for i in range(q.shape[0]):
        q[i] = q_new[i]
    for i in range(v.shape[0]):
        v[i] = v_new[i]


def finish_advanced(vdm: VDMModel, data: VDMData, energy: float) -> None:
    """:func:`~eigenmotion.control.vdm.finish_step` of a step whose compiled call has made the
    new state current (:func:`advance`, unless it diverged).

    Raises:
        DivergenceError: as ``finish_step`` (``data.q`` is then the state before the step).
    """
    if not energy <= vdm.options.max_kinetic_energy:
        finish_step(vdm, data, energy)  # raises
    data.t += vdm.options.dt
    data.kinetic_energy = energy


@njit(cache=True)
def servo_steps(fixed, idata, mdata, mj, q_des, v_des, physics):
    """The plant's control period on the set-points ``q_des``, ``v_des`` (rad, rad/s): the servo
    command (:func:`~eigenmotion.sim.plant_kernel.servo`) and the physics step
    (:func:`~eigenmotion.sim.raw_step.physics_step`), once per physics substep; stops at a step
    whose status is not 0. Returns ``(status, the physics steps done)``; the caller finishes the
    period with :meth:`Plant.after_period <eigenmotion.sim.plant.Plant.after_period>`."""
    substeps, done, status = physics_substeps(idata), 0, 0
    while done < substeps:
        plant_servo(fixed, idata, mdata, mj, q_des, v_des, True)
        status = physics_step(physics, mdata)
        if status == 2:  # (not run)
            break
        done += 1
        if status:
            break
    return status, done


@njit(cache=True)
def _act(model, q, v, dt, inputs, q_out, v_out, a_out, max_energy, servo, sense, physics, adv):
    """(When ``sense[0]``) the plant's wrist wrenches into the step's wrench
    (:func:`~eigenmotion.sim.plant_kernel.environment`), :func:`vdm_rk4`, then (unless it
    diverged) the servo command on its new state (:func:`~eigenmotion.sim.plant_kernel.servo`),
    the physics step (``physics``: :attr:`Plant.physics_inputs
    <eigenmotion.sim.plant.Plant.physics_inputs>`) and, when ``adv``, the new state copied to
    ``q``, ``v`` (:func:`advance`); returns the energy and the physics step's status (2: not
    run) with the physics steps done (:func:`servo_steps`)."""
    fdata, idata, mdata, mj = servo
    fixed = unpack(fdata, idata)
    on, sensordata, share = sense
    if on:
        environment(fixed, idata, mdata, sensordata, mj[0], share, inputs[6])
    energy = vdm_rk4(model, q, v, dt, inputs, q_out, v_out, a_out)
    status, done = 2, 0
    if energy <= max_energy:
        status, done = servo_steps(fixed, idata, mdata, mj, q_out, v_out, physics)
        if adv:
            advance(q_out, v_out, q, v)
    return energy, status, done


@njit(cache=True)
def _act_table(model, q, v, dt, inputs, q_out, v_out, a_out, max_energy, table, share):
    """:func:`_act` sensing, advancing, on the plant's arrays in ``table``
    (:func:`~eigenmotion.sim.plant_table.plant_table`)."""
    servo, sensordata, physics = plant_views(table)
    sense = (True, sensordata, share)
    return _act(
        model, q, v, dt, inputs, q_out, v_out, a_out, max_energy, servo, sense, physics, True
    )


def fused(vdm: VDMModel, plant: Plant) -> bool:
    """Whether :func:`control_step` runs the VDM and the servo command in one compiled call."""
    return (
        vdm.backend == "numba"
        and vdm.options.spring_state == "vdm"
        and (vdm.robot is plant.robot or vdm.nv == plant.robot.nv)
    )


def control_step(
    vdm: VDMModel,
    data: VDMData,
    plant: Plant,
    p_d: np.ndarray,
    v_d: np.ndarray | None,
    wrench: np.ndarray | None = None,
    payload: float | None = None,
) -> np.ndarray | None:
    """Advance the VDM by one period and the plant by one control period on its set-points.

    Args:
        vdm, data: the VDM and its state; plant: the plant it commands.
        p_d, v_d: ``(P, 3)`` target positions (m) and velocities (m/s) of the spring points.
        wrench: ``(K, 6)`` wrist wrenches fed back (N, N·m, world), as ``vdm_step`` takes them;
            ``None``: the plant's :meth:`~eigenmotion.sim.plant.Plant.wrist_wrenches` now
            (with ``payload`` N per hand removed), computed in the same call.
    Returns:
        The wrench fed back.
    Raises:
        DivergenceError: as ``vdm_step`` (before the physics step).
    """
    fuse = fused(vdm, plant)
    sense = wrench is None and fuse and vdm.wrist_sides == plant.sides
    if wrench is None and not sense:
        wrench = plant.wrist_wrenches(payload)
    if not fuse:
        vdm_step(vdm, data, p_d, v_d, wrench)
        plant.step(data.q, data.v)
        return wrench
    share = 0.0
    if sense:
        wrench, share = np.empty((len(plant.sides), 6)), plant.payload_share(payload)
    inputs = kernel_inputs(vdm, data, p_d, v_d, wrench)
    opts = vdm.options
    energy, status, done = _act(
        vdm.kernel_tuple, data.q, data.v, opts.dt, inputs, data._q_new, data._v_new, data.a,
        opts.max_kinetic_energy, plant.servo_inputs, (sense, plant.sensor_data, share),
        plant.physics_inputs, False,
    )  # fmt: skip
    finish_step(vdm, data, energy)
    if status or plant.noisy:
        plant.after_period(status, done, data.q, data.v)
    return wrench


class ControlStep:
    """:func:`control_step` bound to one VDM and plant, with its checks done once: a loop's
    period without the Python that is the same every period (the task's paper mode).

    Args:
        vdm, data: the VDM and its state; plant: the plant it commands.
    """

    def __init__(self, vdm: VDMModel, data: VDMData, plant: Plant) -> None:
        self.vdm, self.data, self.plant = vdm, data, plant
        self._sense = fused(vdm, plant) and vdm.wrist_sides == plant.sides
        self._wrench = np.empty((len(plant.sides), 6))
        self._shape = (vdm.n_points, 3)
        opts = vdm.options
        self._table = plant_table(plant)  # (its arrays in one argument)
        self._fixed = vdm.kernel_tuple, opts.dt, opts.max_kinetic_energy, self._table.table
        self._noisy = plant.noisy
        try:  # whether a payload can be removed (the robot has the palm levers' points)
            self._payload = plant.payload_share(0.0) == 0.0
        except InputError:
            self._payload = False

    def __call__(
        self, p_d: np.ndarray, v_d: np.ndarray | None, payload: float | None = None
    ) -> np.ndarray:
        """``control_step(vdm, data, plant, p_d, v_d, payload=payload)`` with the wrenches
        sensed now: ``p_d``, ``v_d`` C-contiguous float ``(P, 3)`` arrays (m, m/s; ``v_d``
        ``None``: zeros). Returns the wrench fed back ``(K, 6)`` (N, N·m, world), a buffer the
        next call overwrites.

        Raises:
            DivergenceError: as ``vdm_step`` (before the physics step).
        """
        if not self._sense or p_d.shape != self._shape:
            return control_step(self.vdm, self.data, self.plant, p_d, v_d, payload=payload)
        data = self.data
        v_d = data._zero_targets if v_d is None else v_d
        inputs = (p_d, v_d, data.k_p, data.k_d, False, data._fixed, self._wrench)
        model, dt, max_energy, table = self._fixed
        energy, status, done = _act_table(
            model, data.q, data.v, dt, inputs, data._q_new, data._v_new, data.a, max_energy,
            table, self._share(payload),
        )  # fmt: skip
        self._finish(energy, status, done)
        return self._wrench

    def _share(self, payload: float | None) -> float:
        """The payload per hand removed from the sensed wrenches, N, as the compiled call takes
        it (-1: none).

        Raises:
            InputError: as :meth:`Plant.payload_share <eigenmotion.sim.plant.Plant.payload_share>`.
        """
        if payload is None:
            return -1.0
        if self._payload and payload >= 0:  # (what plant.payload_share checks)
            return float(payload)
        return self.plant.payload_share(payload)  # raises

    def _finish(self, energy: float, status: int, done: int) -> None:
        """Close the step the compiled call ran (:func:`finish_advanced`, then the plant's
        :meth:`~eigenmotion.sim.plant.Plant.after_period` where it has work left)."""
        finish_advanced(self.vdm, self.data, energy)
        if status or self._noisy:
            self.plant.after_period(status, done, self.data.q, self.data.v)


#: The rows of :class:`ScheduledStep`'s table: the schedule's targets and velocities
#: ``(N, P, 3)``, the wrench buffer ``(K, 6)``, the plant's qpos addresses of the joints and
#: ``(ball,)``, then the log's columns q, ball position, ball orientation, grip forces, q of the
#: VDM and wrist wrenches.
LAYOUT = "f3 f3 f2 i1 n f2 f2 f2 f2 f2 f3"


@njit(cache=True)
def _scheduled(
    model, q, v, dt, k_p, k_d, fixed, q_out, v_out, a_out, max_energy, plant, loop, k, share, row
):
    """:func:`_act_table` on row ``k`` of the schedule in ``loop`` (:data:`LAYOUT`), then, when
    ``row >= 0`` and the physics step is done, log row ``row`` (the plant's
    :func:`~eigenmotion.sim.contact_kernel.record_row`, the VDM's angles, the wrench); returns
    the energy, the physics step's status, the physics steps done and whether the row was
    logged (0: no, 1: yes, 2: all but the grip forces, an empty window)."""
    wrench = f64_2(loop, 2)
    inputs = (f64_3(loop, 0)[k], f64_3(loop, 1)[k], k_p, k_d, False, fixed, wrench)
    energy, status, done = _act_table(
        model, q, v, dt, inputs, q_out, v_out, a_out, max_energy, plant, share
    )
    logged = 0
    if row >= 0 and status == 0:
        ball_qadr, _, _ = ints(loop, 4)
        full = record_row(
            f64(plant, 3), i64(loop, 3), ball_qadr, f64(plant, 11), f64_2(loop, 5)[row],
            f64_2(loop, 6)[row], f64_2(loop, 7)[row], f64_2(loop, 8)[row],
        )  # fmt: skip
        q_log, wrist = f64_2(loop, 9), f64_3(loop, 10)
        for j in range(q.shape[0]):
            q_log[row, j] = q[j]
        for h in range(wrench.shape[0]):
            for r in range(6):
                wrist[row, h, r] = wrench[h, r]
        logged = 1 if full else 2
    return energy, status, done, logged


class ScheduledStep(ControlStep):
    """:class:`ControlStep` on the rows of a schedule, writing the measured columns of a log
    row in the same compiled call when one is due (the task's paper mode).

    Args:
        vdm, data, plant: as :class:`ControlStep`.
        targets, velocities: ``(N, P, 3)`` the schedule's target positions (m) and velocities
            (m/s) of the spring points.
        log: the task's log buffer (its ``q``, ``ball_position``, ``ball_quat``,
            ``grip_force``, ``q_vdm`` and ``wrist`` columns, ``add_measured`` and ``added``).
    """

    def __init__(self, vdm, data, plant, targets, velocities, log) -> None:
        super().__init__(vdm, data, plant)
        self._targets, self._velocities, self._log = targets, velocities, log
        qadr, ball_qadr = plant.record_inputs
        entries = [
            np.ascontiguousarray(targets), np.ascontiguousarray(velocities), self._wrench,
            np.asarray(qadr, dtype=np.int64), (int(ball_qadr),), log.q, log.ball_position,
            log.ball_quat, log.grip_force, log.q_vdm, log.wrist,
        ]  # fmt: skip
        try:
            self._loop = ArrayTable(entries, LAYOUT)
        except InputError:  # (columns of another type: the Python log)
            self._loop = None
        if not self._sense or np.shape(targets)[1:] != self._shape:
            self._loop = None

    def step(self, k: int, payload: float | None, log_row: bool) -> np.ndarray:
        """``self(targets[k], velocities[k], payload)``, then (``log_row``) the log's
        ``add_measured`` row; returns the wrench fed back (a buffer the next call overwrites).

        Raises:
            DivergenceError: as ``vdm_step`` (before the physics step).
        """
        log, data = self._log, self.data
        if self._loop is None:
            wrench = self(self._targets[k], self._velocities[k], payload)
            if log_row:
                log.add_measured(self.vdm, self.plant, data, wrench)
            return wrench
        model, dt, max_energy, table = self._fixed
        energy, status, done, logged = _scheduled(
            model, data.q, data.v, dt, data.k_p, data.k_d, data._fixed, data._q_new,
            data._v_new, data.a, max_energy, table, self._loop.table, k, self._share(payload),
            log.i if log_row else -1,
        )  # fmt: skip
        self._finish(energy, status, done)
        if logged:
            log.added(self.vdm, self.plant, logged)
        elif log_row:
            log.add_measured(self.vdm, self.plant, data, self._wrench)
        return self._wrench
