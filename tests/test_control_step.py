"""control_step gives the numbers of Plant.wrist_wrenches, vdm_step and Plant.step, bit for
bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from eigenmotion.control.vdm import VDMOptions, make_data, make_vdm, point_states, vdm_step
from eigenmotion.robot.model import rest_pose
from eigenmotion.robot.scene import SceneParams
from eigenmotion.sim.control_step import ControlStep, control_step, fused
from eigenmotion.sim.plant import Plant, PlantParams
from eigenmotion.sim.world import TaskWorld

#: (physics step s, physics steps per control period): the default 2 kHz, 1 kHz and 4 kHz.
RATES = [(5e-4, 2), (1e-3, 1), (2.5e-4, 4)]


def _run(robot, options, stepper, n=150, rate=RATES[0]):
    world = TaskWorld(scene=SceneParams(timestep=rate[0]))
    plant = Plant(robot, PlantParams(ft_noise=0.3, ft_seed=2, substeps=rate[1]), world)
    q0 = rest_pose(robot)
    plant.reset(q0)
    vdm = make_vdm(robot, options=options)
    data = make_data(vdm, q0)
    rest = point_states(vdm, q0, np.zeros(robot.nv))[0][: vdm.n_points]
    rng = np.random.default_rng(0)
    drift = rng.normal(size=rest.shape) * 0.1
    fed = []
    for k in range(n):
        targets = rest + drift * min(k / 100, 1.0)
        fed.append(stepper(vdm, data, plant, targets, drift / 100, 0.5 if k > n // 2 else None))
    state = (data.q, data.v, data.a, plant.data.qpos.copy(), plant.wrist_wrenches(), np.array(fed))
    return state, vdm, plant


def _sensing(vdm, data, plant, targets, velocities, payload):
    return control_step(vdm, data, plant, targets, velocities, payload=payload)


def _given(vdm, data, plant, targets, velocities, payload):
    wrench = plant.wrist_wrenches(payload)
    control_step(vdm, data, plant, targets, velocities, wrench)
    return wrench


def _three_calls(vdm, data, plant, targets, velocities, payload):
    wrench = plant.wrist_wrenches(payload)
    vdm_step(vdm, data, targets, velocities, wrench)
    plant.step(data.q, data.v)
    return wrench


@pytest.mark.parametrize("rate", RATES)
def test_fused_step_is_wrenches_vdm_step_then_plant_step(robot, rate):
    """Bit for bit at every physics rate: the servo command renewed before each physics step
    of the period and one F/T noise draw per physics step, as ``plant.step`` does them."""
    options = VDMOptions(damper="relative")
    reference = _run(robot, options, _three_calls, rate=rate)[0]
    for stepper in (_sensing, _given):
        state, vdm, plant = _run(robot, options, stepper, rate=rate)
        assert plant.params.substeps == rate[1]
        assert fused(vdm, plant)
        for a, b in zip(state, reference, strict=True):
            np.testing.assert_array_equal(a, b)
    assert np.abs(state[0] - rest_pose(robot)).max() > 1e-3  # it moved
    assert np.abs(state[5]).max() > 0.1  # noisy, with the payload removed


def test_bound_control_step_is_the_same(robot):
    """ControlStep (the plant's arrays in one table, the new state copied in the compiled call)
    gives control_step's numbers, noise and payload included."""
    options = VDMOptions(damper="relative")
    reference = _run(robot, options, _three_calls)[0]
    steps = {}

    def bound(vdm, data, plant, targets, velocities, payload):
        step = steps.setdefault(id(data), ControlStep(vdm, data, plant))
        return step(targets, velocities, payload).copy()

    state, _, _ = _run(robot, options, bound)
    for a, b in zip(state, reference, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("rate", RATES[:2])
def test_fused_step_without_the_raw_physics_step(robot, monkeypatch, rate):
    """Where MuJoCo's library cannot be called from the compiled step (``mujoco.mj_step``
    after it, every physics step of the period in Python), the same numbers."""
    from eigenmotion.sim import raw_step

    options = VDMOptions(damper="relative")
    reference = _run(robot, options, _sensing, rate=rate)[0]
    monkeypatch.setattr(raw_step, "mj_step_address", lambda: 0)
    state, _, plant = _run(robot, options, _sensing, rate=rate)
    assert plant.physics_inputs[0] == 0
    for a, b in zip(state, reference, strict=True):
        np.testing.assert_array_equal(a, b)


def test_encoder_springs_fall_back_to_the_two_calls(robot):
    options = VDMOptions(spring_state="encoder")
    vdm = make_vdm(robot, options=options)
    plant = Plant(robot)
    assert not fused(vdm, plant)
    assert fused(make_vdm(robot), Plant(robot, PlantParams(substeps=3)))
    assert fused(make_vdm(robot, options=replace(options, spring_state="vdm")), plant)


def test_scheduled_step_logs_what_the_python_loop_logs(robot, monkeypatch):
    """The paper mode's period with its log row in the compiled call gives the run of
    ControlStep + the Python log row bit for bit, and so does it with the Python
    ``mujoco.mj_step`` (the log then in Python too)."""
    from eigenmotion.sim import control_step as module
    from eigenmotion.sim import raw_step
    from eigenmotion.sim.targets import minimum_jerk_targets
    from eigenmotion.sim.task import TaskParams, run_task

    targets = minimum_jerk_targets(robot)
    params = TaskParams(hold_time=0.2, final_hold_time=0.1)
    init, tabled = module.ScheduledStep.__init__, []

    def watched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        tabled.append(self._loop is not None)

    monkeypatch.setattr(module.ScheduledStep, "__init__", watched)
    compiled = run_task(robot, targets, params)
    assert tabled == [True]

    def python_log(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._loop = None

    monkeypatch.setattr(module.ScheduledStep, "__init__", python_log)
    runs = [run_task(robot, targets, params)]
    monkeypatch.setattr(module.ScheduledStep, "__init__", init)
    monkeypatch.setattr(raw_step, "mj_step_address", lambda: 0)
    runs.append(run_task(robot, targets, params))
    assert compiled.log.grip_force.max() > 1.0  # the ball held
    columns = ("times", "phase", "q", "q_vdm", "wrist", "targets", "ball_position", "ball_quat")
    for other in runs:
        for name in (*columns, "object_target", "grip_force", "points"):
            np.testing.assert_array_equal(getattr(compiled.log, name), getattr(other.log, name))


@pytest.mark.parametrize("mode", ["paper", "closed_loop"])
def test_missed_palm_contacts_finish_the_period_in_python(robot, monkeypatch, mode):
    """With no palm-sensor slots every physics step with a palm contact reports the contacts
    missed (status 1), the first step of a period too: the plant then reads MuJoCo's contact
    arrays and runs the rest of the period in Python (``Plant.after_period``). The task is the
    same bit for bit."""
    from eigenmotion.sim import raw_step
    from eigenmotion.sim.targets import minimum_jerk_targets
    from eigenmotion.sim.task import TaskParams, run_task

    targets = minimum_jerk_targets(robot)
    noisy = PlantParams(ft_noise=0.3, ft_seed=1)  # (one draw per physics step on both paths)
    params = TaskParams(mode=mode, hold_time=0.2, final_hold_time=0.1, plant=noisy)
    reference = run_task(robot, targets, params)
    finish, early = Plant.after_period, []

    def watched(self, status, done, q_des, v_des):
        early.append(status == 1 and done < self.params.substeps)
        finish(self, status, done, q_des, v_des)

    monkeypatch.setattr(Plant, "after_period", watched)
    monkeypatch.setattr(raw_step, "PALM_CONTACT_SLOTS", 0)
    missed = run_task(robot, targets, params)
    assert sum(early) > 100  # periods stopped after their first step
    assert reference.log.grip_force.max() > 1.0  # the ball held
    for name in ("times", "q", "q_vdm", "wrist", "ball_position", "ball_quat", "grip_force"):
        np.testing.assert_array_equal(getattr(missed.log, name), getattr(reference.log, name))
