"""The task in closed-loop mode: targets re-aimed at the observed ball, contact from the F/T, the
squeeze regulated to a set-point, slip detected and answered, the payload estimated.

The phases and targets are those of :func:`eigenmotion.sim.task.run_task`; what changes:

* reach: the ball is observed (:class:`~eigenmotion.sim.observation.BallObserver`) and the
  remaining motion re-targeted when the estimate moves (:class:`~eigenmotion.sim.replan.Retarget`),
  up to 100 times a second; the correction is kept for the rest of the task;
* grasp ramp: the object frame moves as planned but the commanded radius comes from the
  :class:`~eigenmotion.sim.grip.GripController` (close until contact, then PI on the measured
  normal force), and so for the rest of the task;
* hold: starts once the grip is within 1 N of its set-point (the end of the squeeze ramp, at
  most ``max_wait`` s later than planned), and the move likewise;
* move: slowed after a slip event; the payload compensation uses the F/T estimate.

Each hand's thumb and pinky points move along the right-to-left unit vector u of the commanded
hand centres by ± (r − r_k), where r_k is the planned radius of that step; its middle finger and
elbow by ± (max(r, R) − r_k) with R the observed ball radius: they follow the hand to the ball's
surface but not into it, so their springs (``GripParams.palm_stiffness`` on the middle fingers)
hold the palm's orientation and the arm's posture instead of adding to the squeeze. (Pushing the
elbows in with the hands twisted the arms into their upper-arm-yaw and wrist limits near the body.)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from eigenmotion.control.gain_blend import GainBlend
from eigenmotion.control.vdm import (
    VDMGains,
    make_data,
    make_vdm,
)
from eigenmotion.errors import DivergenceError, InputError
from eigenmotion.robot.model import RobotModel, rest_pose
from eigenmotion.sim.array_table import ArrayTable
from eigenmotion.sim.closed_loop_kernel import (
    LAYOUT,
    LOG_LAYOUT,
    closed_loop_control,
    closed_loop_table,
    fed_wrench,
)
from eigenmotion.sim.control_step import control_step, finish_advanced, fused
from eigenmotion.sim.grip import GripController
from eigenmotion.sim.observation import BallObserver
from eigenmotion.sim.plant import started_plant
from eigenmotion.sim.plant_table import plant_table
from eigenmotion.sim.replan import Retarget


class TaskKit(NamedTuple):
    """What the loop uses of :mod:`eigenmotion.sim.task` (passed in by ``run_task``, which owns
    the phases, the schedule, the log and the criteria): ``phases`` (names, in order),
    ``schedule(targets, params, dt)``, ``log_buffer(n, p, nv, k)`` and
    ``evaluate(log, criteria, ball)``."""

    phases: tuple[str, ...]
    schedule: Callable[..., Any]
    log_buffer: Callable[..., Any]
    evaluate: Callable[..., dict]


_LEVER_EVERY = 10
_NO_ROW = (-1, 0, False)  # (no log row in this control period)
_SIGNALS = ("radius_m", "ft_normal_N", "set_point_N", "payload_N")


def _hand_geometry(targets: np.ndarray, names: tuple[str, ...]):
    """Unit right-to-left vectors ``(N, 3)`` and radii ``(N,)`` of the commanded hand centres,
    the indices of each side's hand points (thumb, middle, pinky, then the elbow, which moves
    with the hand when the radius changes) and of the points that follow the ball."""
    idx = {n: i for i, n in enumerate(names)}
    needed = [f"{s}_{p}" for s in "lr" for p in ("thumb", "middle", "pinky")]
    missing = [n for n in needed if n not in idx]
    if missing:
        raise InputError(f"closed-loop mode needs the hand points; missing {missing}")
    centre = {
        s: 0.5 * (targets[:, idx[f"{s}_thumb"]] + targets[:, idx[f"{s}_pinky"]]) for s in "lr"
    }
    span = centre["l"] - centre["r"]
    radius = 0.5 * np.linalg.norm(span, axis=-1)
    u = span / (2 * radius[:, None])
    arm = [p for p in ("thumb", "middle", "pinky", "elbow") if f"l_{p}" in idx and f"r_{p}" in idx]
    hands = {s: np.array([idx[f"{s}_{p}"] for p in arm]) for s in "lr"}
    follow = np.array([i for n, i in idx.items() if not n.endswith("_shoulder")])
    return u, radius, hands, follow


def _phase_report(log, bounds: dict[str, tuple[float, float]], phases) -> dict[str, dict]:
    out = {}
    for name in phases:
        mask = log.mask(name)
        grip = log.grip_force[mask]
        out[name] = {
            "start_s": bounds[name][0],
            "end_s": bounds[name][1],
            "grip_force_mean_N": float(grip.mean()) if grip.size else float("nan"),
            "ft_normal_mean_N": float(np.nanmean(log.signals["ft_normal_N"][mask]))
            if mask.any()
            else float("nan"),
        }
    return out


def run_closed_loop(robot: RobotModel, targets, params, kit: TaskKit):
    """Simulate the task in closed-loop mode (see the module docstring).

    Args:
        robot: the robot; targets: :class:`~eigenmotion.sim.task.TaskTargets`;
        params: :class:`~eigenmotion.sim.task.TaskParams`; kit: the task's parts.
    Returns:
        ``(log, metrics, phase_times, report)`` for :class:`~eigenmotion.sim.task.TaskResult`.
    """
    phases = kit.phases
    _REACH, _GRASP, _HOLD, _MOVE = (phases.index(p) for p in ("reach", "grasp", "hold", "move"))
    names = targets.reach.point_names
    q0 = rest_pose(robot)
    plant = started_plant(
        robot, params.plant, params.world, q0, params.tare_steps, params.vdm_options.dt
    )
    if set(plant.sides) != {"l", "r"}:
        raise InputError("closed-loop mode needs a two-handed robot with wrist F/T sensors")
    dt = plant.dt
    sched = kit.schedule(targets, params, dt)
    u, r_plan, hands, follow = _hand_geometry(sched.targets, names)
    n = len(sched.phase)
    start = {name: round(b[0] / dt) for name, b in sched.bounds.items()}
    true_ball = params.world.ball
    plan_ball = targets.ball or true_ball
    pre = sched.targets[start["grasp"] - 1]
    plan_centre = 0.5 * (
        pre[hands["l"][[0, 2]]].mean(axis=0) + pre[hands["r"][[0, 2]]].mean(axis=0)
    )
    observer = BallObserver(params.perception, dt)
    retarget = Retarget(
        params.replan, np.r_[plan_centre, plan_ball.radius], sched.bounds["reach"][1]
    )
    hold = _palm_gains(params.grip.hold(), params.grip.palm_stiffness)
    hand_k = hold.spring_gains(names)[0][hands["l"][[0, 2]]].sum()
    alpha = params.vdm_options.alpha
    if not hand_k > 0 or not alpha > 0:
        raise InputError("closed-loop mode needs hold gains with hand springs and alpha > 0")
    grip = GripController(params.grip, true_ball.radius, dt, alpha / hand_k)
    # the middle fingers (and the elbows) stay at the ball's surface: they hold the palm's
    # orientation and the arm's posture without adding to the squeeze
    on_surface = np.array([False, True, False, True])[: len(hands["l"])]
    hand_rows = np.array([hands["l"], hands["r"]], dtype=np.int64)
    vdm = make_vdm(robot, names, params.reach_gains, params.vdm_options)
    data = make_data(vdm, plant.encoders()[0])
    slow = min(params.grip.slow_rate, 1.0)
    n_max = (
        n
        + 2 * round(params.max_wait / dt)
        + int(np.ceil((1 / slow - 1) * (start["final_hold"] - start["move"])))
    )
    log = kit.log_buffer(n_max // params.log_every + 1, len(names), robot.nv, 2)
    signals = {k: np.full(n_max // params.log_every + 1, np.nan) for k in _SIGNALS}
    phase_start = {phases[0]: 0.0}
    failure = None
    # the hold waits for the squeeze to reach its set-point, and so does the move
    waits = {start["hold"] - 1: 0.0, start["move"] - 1: 0.0}
    index, step, t = 0.0, 0, 0.0
    blend_end = sched.bounds["grasp"][0] + params.gain_blend_time
    lift, hold_time = params.grip.lift, max(params.hold_time, dt)
    phase_of, r_of = sched.phase.tolist(), r_plan.tolist()  # Python scalars per step
    control = _ControlStep(
        vdm, data, plant, grip, (sched, u, r_plan), (follow, hand_rows, on_surface),
        (log, [signals[k] for k in _SIGNALS]),
    )  # fmt: skip
    compensate, started = bool(params.payload_compensation), False
    last_phase, max_wait, log_every = -1, params.max_wait, params.log_every
    blend = GainBlend(params.reach_gains, hold, names)
    wall = time.perf_counter()
    try:
        while index < n:
            k = int(index)
            phase = phase_of[k]
            step += 1
            t = step * dt
            if phase != last_phase:  # a new phase starts
                phase_start.setdefault(phases[phase], t - dt)
                last_phase = phase
            if phase == _REACH and (step - 1) % observer.every == 0:  # a camera report
                estimate = observer.update(step - 1, plant.ball_pose()[0])
                if estimate is not None:
                    retarget.update(t, np.r_[estimate, true_ball.radius])
            elif phase == _GRASP and t - dt < blend_end:
                s = (t - sched.bounds["grasp"][0]) / max(params.gain_blend_time, dt)
                blend.apply(data, s)
            offset, dz = retarget.offset(t), 0.0  # + the lift dz (m) from the hold on
            if phase >= _HOLD:
                s_lift = min((t - phase_start[phases[_HOLD]]) / hold_time, 1.0)
                dz = lift * s_lift**2 * (3 - 2 * s_lift)
            grip_on = phase != _REACH
            if grip_on and not started:
                grip.start(r_of[k] + offset[3])
                started = True
            # wrist wrenches, grip period, targets, fed wrench, VDM step, servo, physics step
            # (and the log row when it is due)
            row = (log.i, phase, phase >= _HOLD) if step % log_every == 0 else _NO_ROW
            radius, rate, sync, logged = control(
                (k, t, offset, dz, grip_on, phase <= _MOVE, phase == _MOVE,
                 step % _LEVER_EVERY == 0, compensate), row,
            )  # fmt: skip
            if sync:
                grip.sync(t)
            if k in waits and waits[k] < max_wait and not _settled(grip):
                waits[k] += dt
            else:
                index += rate
            if logged:
                log.added(vdm, plant, logged)
            elif row is not _NO_ROW:
                i = log.i
                if phase >= _HOLD:
                    offset = offset.copy()
                    offset[2] += dz
                obj = sched.object_target[k] + offset[:3]
                log.add(vdm, plant, data, t, phase, control.target, obj, control.fed)
                signals["radius_m"][i] = radius
                signals["ft_normal_N"][i] = grip.force()
                signals["set_point_N"][i] = grip.set_point
                signals["payload_N"][i] = grip.payload
    except DivergenceError:
        failure = "diverged"
    task_log = log.finish(names, plant.sides)  # (its derived columns are part of the run)
    wall = time.perf_counter() - wall
    task_log.signals.update({k: v[: log.i] for k, v in signals.items()})
    bounds = _bounds(phase_start, t, phases)
    metrics = kit.evaluate(task_log, params.success_criteria(), true_ball)
    if failure is not None:
        metrics.update(success=False, failure=failure)
    sim_time = step * dt
    metrics.update(sim_time_s=sim_time, wall_time_s=wall, realtime_factor=sim_time / wall)
    report = {
        "phases": _phase_report(task_log, bounds, phases),
        "contact_time_s": grip.events.contact_time,
        "contact_force_N": grip.force(),
        "slip_events_s": list(grip.events.slip_times),
        "replans_s": list(retarget.times),
        "payload_estimate_N": grip.payload,
        "payload_true_N": true_ball.mass * 9.81,
        "move_delay_s": sum(waits.values()),
        "grasp_pitch_rad": targets.grasp_pitch,
        "failure": metrics["failure"],
    }
    metrics.update(
        n_replans=len(retarget.times),
        n_slip_events=len(grip.events.slip_times),
        contact_time_s=grip.events.contact_time,
    )
    return task_log, metrics, bounds, report


def _palm_gains(gains: VDMGains, stiffness: float) -> VDMGains:
    """``gains`` with the middle-finger springs set to ``stiffness`` N/m (unchanged if 0)."""
    if stiffness <= 0:
        return gains
    point_k_p = {**gains.point_k_p, **{f"{s}_middle": stiffness for s in "lr"}}
    return replace(gains, point_k_p=point_k_p)


class _ControlStep:
    """One control period of the closed loop, physics step and log row included, in one
    compiled call (:func:`~eigenmotion.sim.closed_loop_kernel.closed_loop_table`, its fixed
    arrays passed as two address tables; where the VDM and the servo do not run fused,
    :func:`~eigenmotion.sim.closed_loop_kernel.closed_loop_control` then
    :func:`~eigenmotion.sim.control_step.control_step`, and the loop logs in Python); the
    period's commanded points, velocities and fed wrench stay in :attr:`target`,
    :attr:`velocity`, :attr:`fed`."""

    def __init__(self, vdm, data, plant, grip: GripController, plan, geometry, log) -> None:
        sched, u, r_plan = plan
        p = sched.targets.shape[1]
        self.vdm, self.data, self.plant = vdm, data, plant
        self.target, self.velocity = np.empty((p, 3)), np.empty((p, 3))
        self.wrench, self.fed = np.empty((2, 6)), np.empty((2, 6))
        plant.palm_levers()  # (raises if the robot lacks the points of the palm levers)
        levers = np.full((2, 3), np.nan)  # at 100 Hz once holding; NaN: not yet computed
        self._out = (self.target, self.velocity, self.wrench, self.fed, levers)
        self._plant = (*plant.servo_inputs, plant.sensor_data)
        self._grip = (grip.settings, grip.state)
        self._plan = (sched.targets, sched.velocities, np.ascontiguousarray(u), r_plan)
        feedback = (float(grip.params.tangential_feedback), float(grip.params.torsion_feedback))
        self._geometry = (*geometry, float(grip.r_surface), *feedback)
        self._fused = fused(vdm, plant) and vdm.wrist_sides == plant.sides
        self._args = (self._plant, self._grip, self._plan, self._geometry)
        loop = [
            *self._grip, *[np.ascontiguousarray(a) for a in self._plan],
            *[np.ascontiguousarray(a, dtype=np.int64) for a in geometry],
            np.array(self._geometry[3:], dtype=float), *self._out,
        ]  # fmt: skip
        log, signals = log
        qadr, ball_qadr = plant.record_inputs
        columns = [
            np.ascontiguousarray(sched.object_target), log.times, log.phase, log.targets, log.q,
            log.q_vdm, log.wrist, log.ball_position, log.ball_quat, log.object_target,
            log.grip_force, np.asarray(qadr, dtype=np.int64), (int(ball_qadr),), *signals,
        ]  # fmt: skip
        try:  # the log's rows written in the compiled call
            table = ArrayTable(loop + columns, f"{LAYOUT} {LOG_LAYOUT}")
            self.logs = True
        except InputError:  # (columns of another type: the loop logs in Python)
            table, self.logs = ArrayTable(loop, LAYOUT), False
        self._tables = plant_table(plant), table  # (they keep the arrays)
        self._table_args = tuple(t.table for t in self._tables)
        opts = vdm.options
        self._vdm = vdm.kernel_tuple, opts.dt, opts.max_kinetic_energy
        self._noisy = plant.noisy
        self._key, self._state = (None, None, None), ()  # (the state tuple's arrays)

    def __call__(self, step: tuple, row: tuple = _NO_ROW) -> tuple[float, float, bool, int]:
        """Run the period ``step`` (as ``closed_loop_control`` takes it) and, when ``row = (i,
        phase, holding)`` has ``i >= 0`` and :attr:`logs`, write log row ``i``; returns the
        commanded radius (m), the motion rate, whether the grip has events to record
        (``GripController.sync``) and whether the row was written (0: no, 1: yes, 2: all but
        its grip forces).

        Raises:
            DivergenceError: the VDM diverged (before the physics step).
        """
        vdm, data, plant = self.vdm, self.data, self.plant
        if not self._fused:
            radius, rate = closed_loop_control(*self._args, step, self._out)
            control_step(vdm, data, plant, self.target, self.velocity, self.fed)
            return radius, rate, step[4], 0
        key = self._key
        if data.k_p is not key[0] or data.k_d is not key[1] or data.q is not key[2]:
            model, dt, max_energy = self._vdm  # (new gains: blended)
            self._key = data.k_p, data.k_d, data.q
            self._state = (
                model, data.q, data.v, dt, data.k_p, data.k_d, data._fixed, data._q_new,
                data._v_new, data.a, max_energy,
            )  # fmt: skip
        if not self.logs:
            row = _NO_ROW
        energy, radius, rate, status, done, sync, logged = closed_loop_table(
            *self._table_args, step, self._state, row
        )
        finish_advanced(vdm, data, energy)
        if status or self._noisy:
            plant.after_period(status, done, data.q, data.v)
        return radius, rate, sync, logged


def _fed_wrench(
    wrench: np.ndarray,
    u: np.ndarray,
    levers: np.ndarray,
    share: float,
    tangential: float,
    torsion: float = 1.0,
) -> np.ndarray:
    """The wrench ``(2, 6)`` fed back to the VDM while holding: each hand's normal force along
    ±u plus ``tangential`` × (the rest of the force + the estimated payload ``share`` N upward),
    the measured moment (about the wrist point) changed by lever × (the force added or removed,
    taken to act at the palm centre) and its torsion (the moment about u at the palm centre)
    scaled by ``torsion``. (The loop runs it inside ``closed_loop_control``.)"""
    out = np.empty((2, 6))
    fed_wrench(wrench, wrench[:, :3] @ u, u, levers, share, tangential, torsion, out)
    return out


def _settled(grip: GripController) -> bool:
    return grip.contact and abs(grip.force() - grip.set_point) < 1.0


def _bounds(
    phase_start: dict[str, float], t_end: float, phases: tuple[str, ...]
) -> dict[str, tuple[float, float]]:
    out, names = {}, [p for p in phases if p in phase_start]
    for a, b in zip(names, [*names[1:], None], strict=True):
        out[a] = (phase_start[a], phase_start[b] if b else t_end)
    for p in phases:
        out.setdefault(p, (t_end, t_end))
    return out
