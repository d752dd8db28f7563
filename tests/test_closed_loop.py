"""The task in closed-loop mode: a placement error recovered with the grip regulated."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from eigenmotion import synthetic
from eigenmotion.prepare import robot_scaled
from eigenmotion.sim.observation import PerceptionParams
from eigenmotion.sim.targets import task_targets
from eigenmotion.sim.task import TaskParams, TaskTargets, run_task
from eigenmotion.sim.world import TaskWorld


@pytest.mark.slow
def test_placement_error_is_recovered(robot):
    planned = TaskWorld().for_robot(robot)  # the ball placed from the robot's reach
    plan = planned.ball
    true = replace(plan, position=(plan.position[0] + 0.03, 0.03, plan.position[2] - 0.03))
    reach = robot_scaled(robot, synthetic.reaching_trials(seed=0))
    move = robot_scaled(robot, synthetic.moving_trials(seed=0))
    t = task_targets(robot, reach, move, planned)
    params = TaskParams(
        mode="closed_loop",
        world=TaskWorld(ball=true),
        perception=PerceptionParams(noise=0.005, seed=0),
    )
    result = run_task(robot, TaskTargets(t.reach, t.move, t.grasp, plan), params)
    m = result.metrics
    assert m["success"], (m, result.report)
    assert m["n_replans"] >= 1 and result.report["replans_s"][0] < result.phase_times["reach"][1]
    assert 6.0 <= m["grip_force_mean_N"] <= 8.0
    assert result.report["phases"]["move"]["ft_normal_mean_N"] == pytest.approx(7.0, abs=1.0)
    assert result.report["payload_estimate_N"] == pytest.approx(true.mass * 9.81, abs=1.0)


def test_fed_wrench_keeps_the_normal_and_moves_the_rest():
    import numpy as np

    from eigenmotion.sim.closed_loop import _fed_wrench

    rng = np.random.default_rng(0)
    wrench, levers = rng.normal(size=(2, 6)), rng.normal(size=(2, 3))
    u = np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(_fed_wrench(wrench, u, levers, 0.0, 1.0), wrench)  # identity
    hybrid = _fed_wrench(wrench, u, levers, 2.0, 0.0)
    np.testing.assert_allclose(hybrid[:, [0, 2]], 0.0, atol=1e-15)  # only the normal force
    np.testing.assert_allclose(hybrid[:, 1], wrench[:, 1])
    lifted = _fed_wrench(wrench, u, levers, 2.0, 1.0)  # + the payload share, at the palm
    np.testing.assert_allclose(lifted[:, 2], wrench[:, 2] + 2.0)
    np.testing.assert_allclose(lifted[:, 3:], wrench[:, 3:] + np.cross(levers, [0.0, 0.0, 2.0]))


def test_palm_gains_set_only_the_middle_fingers():
    from eigenmotion.sim.closed_loop import _palm_gains
    from eigenmotion.sim.task import grasp_hold_gains

    base = grasp_hold_gains()
    assert _palm_gains(base, 0.0) is base
    palm = _palm_gains(base, 30.0)
    assert palm.point_k_p["l_middle"] == palm.point_k_p["r_middle"] == 30.0
    assert {k: v for k, v in palm.point_k_p.items() if "middle" not in k} == {
        k: v for k, v in base.point_k_p.items() if "middle" not in k
    }


def test_step_kernels_match_the_numpy_formulas():
    import numpy as np

    from eigenmotion.sim.closed_loop_kernel import fed_wrench, held_targets

    rng = np.random.default_rng(1)
    base, offset = rng.normal(size=(10, 3)), rng.normal(size=4)
    follow = np.array([0, 1, 2, 3, 4, 5, 6, 7])
    hands = np.array([[0, 1, 2, 6], [3, 4, 5, 7]])
    on_surface = np.array([False, True, False, True])
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    out = np.empty_like(base)
    held_targets(base, follow, offset, hands, on_surface, u, 0.02, -0.01, out)
    expected = base.copy()
    expected[follow] += offset[:3]
    step = np.where(on_surface[:, None], -0.01 * u, 0.02 * u)
    expected[hands[0]] += step
    expected[hands[1]] -= step
    np.testing.assert_array_equal(out, expected)
    for tangential in (0.0, 0.3, 1.0):
        wrench, levers = rng.normal(size=(2, 6)), rng.normal(size=(2, 3))
        f = wrench[:, :3]
        along = f @ u
        force = (1.0 - tangential) * along[:, None] * u + tangential * f
        force[:, 2] += tangential * 1.5
        reference = wrench.copy()
        reference[:, :3] = force
        reference[:, 3:] += np.cross(levers, force - f)
        fed = np.empty((2, 6))
        fed_wrench(wrench, along, u, levers, 1.5, tangential, 1.0, fed)
        np.testing.assert_array_equal(fed, reference)


def test_fused_and_split_control_steps_give_the_same_run(robot, monkeypatch):
    """The closed loop's one compiled period (grip, targets, fed wrench, VDM, servo, physics
    step and log row) gives the run of its split form (the period up to the VDM, then
    ``control_step``, the log in Python) bit for bit, and so does the fused period with the
    Python ``mujoco.mj_step`` (the log then in Python too)."""
    import numpy as np

    from eigenmotion.sim import closed_loop, raw_step
    from eigenmotion.sim.targets import minimum_jerk_targets

    targets = minimum_jerk_targets(robot)
    params = TaskParams(mode="closed_loop", hold_time=0.2, final_hold_time=0.1)
    init, logging = closed_loop._ControlStep.__init__, []

    def watched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        logging.append(self.logs)

    monkeypatch.setattr(closed_loop._ControlStep, "__init__", watched)
    fused = run_task(robot, targets, params)
    assert logging == [True]

    def split(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._fused = False

    monkeypatch.setattr(closed_loop._ControlStep, "__init__", split)
    runs = [run_task(robot, targets, params)]
    monkeypatch.setattr(closed_loop._ControlStep, "__init__", init)
    monkeypatch.setattr(raw_step, "mj_step_address", lambda: 0)
    runs.append(run_task(robot, targets, params))
    assert fused.metrics["contact_time_s"] > 0  # the grip closed and held
    columns = ("times", "phase", "q", "q_vdm", "wrist", "targets", "ball_position", "ball_quat")
    for other in runs:
        for name in (*columns, "object_target", "grip_force", "points"):
            np.testing.assert_array_equal(getattr(fused.log, name), getattr(other.log, name))
        for name, values in fused.log.signals.items():
            np.testing.assert_array_equal(values, other.log.signals[name])
        for name in ("contact_time_s", "slip_events_s", "move_delay_s", "payload_estimate_N"):
            assert fused.report[name] == other.report[name]


def test_fed_wrench_scales_the_torsion_about_the_grip_axis():
    """The moment about u at the palm centre is fed back scaled by ``torsion``; the force and
    the rest of the moment are those of the whole-torsion wrench."""
    from eigenmotion.sim.closed_loop import _fed_wrench

    rng = np.random.default_rng(4)
    wrench = rng.normal(size=(2, 6))
    u = np.array([0.1, 0.98, -0.05])
    u /= np.linalg.norm(u)
    levers = rng.normal(scale=0.1, size=(2, 3))
    whole = _fed_wrench(wrench, u, levers, 1.5, 1.0, torsion=1.0)
    half = _fed_wrench(wrench, u, levers, 1.5, 1.0, torsion=0.5)
    none = _fed_wrench(wrench, u, levers, 1.5, 1.0, torsion=0.0)
    np.testing.assert_array_equal(half[:, :3], whole[:, :3])
    for k in range(2):
        at_palm = wrench[k, 3:] - np.cross(levers[k], wrench[k, :3])
        about = at_palm @ u
        np.testing.assert_allclose(whole[k, 3:] - half[k, 3:], 0.5 * about * u, atol=1e-12)
        np.testing.assert_allclose(whole[k, 3:] - none[k, 3:], about * u, atol=1e-12)
        assert abs(about) > 1e-3  # the draw has a torsion to scale


def test_grip_feedback_shares_are_checked():
    from eigenmotion.errors import InputError
    from eigenmotion.sim.grip import GripParams

    with pytest.raises(InputError, match="torsion_feedback"):
        GripParams(torsion_feedback=1.5)
    with pytest.raises(InputError, match="tangential_feedback"):
        GripParams(tangential_feedback=-0.1)
