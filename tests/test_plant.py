"""MuJoCo plant: joint servos, wrist F/T compensation, pressing the ball."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.control.vdm import VDMGains, make_data, make_vdm, point_states, vdm_step
from eigenmotion.errors import InputError
from eigenmotion.robot.ik import palms_on_ball
from eigenmotion.robot.model import rest_pose
from eigenmotion.robot.scene import BallParams, SceneParams, placed
from eigenmotion.sim.plant import Plant, PlantParams, ServoGains, started_plant
from eigenmotion.sim.world import TaskWorld


def test_servo_tracks_a_set_point(robot):
    plant = Plant(robot)
    q0 = rest_pose(robot)
    plant.reset(q0)
    goal = q0 + np.deg2rad(10.0) * np.sign(np.random.default_rng(0).normal(size=robot.nv))
    goal = np.clip(goal, robot.q_min, robot.q_max)
    for _ in range(1500):
        plant.step(goal, np.zeros(robot.nv))
    q, v = plant.encoders()
    np.testing.assert_allclose(q, goal, atol=1e-4)
    np.testing.assert_allclose(v, 0.0, atol=1e-3)
    # Without gravity feed-forward the stiff servo sags a little under gravity.
    sag = Plant(robot, PlantParams(servo=ServoGains(gravity_feedforward=False)))
    sag.reset(goal)
    for _ in range(1500):
        sag.step(goal, np.zeros(robot.nv))
    error = np.abs(sag.encoders()[0] - goal).max()
    assert 1e-3 < error < 0.05


def _wave(robot, plant, steps):
    q0 = rest_pose(robot)
    for k in range(steps):
        t = k * plant.dt
        q = q0 + 0.3 * np.sin(2 * np.pi * t)
        v = np.full(robot.nv, 0.3 * 2 * np.pi * np.cos(2 * np.pi * t))
        plant.step(np.clip(q, robot.q_min, robot.q_max), v)


def test_free_hand_reads_no_force_after_compensation(robot):
    plant = Plant(robot)
    plant.reset(rest_pose(robot))
    for _ in range(100):
        plant.step(rest_pose(robot), np.zeros(robot.nv))
    raw = plant.measured_wrenches()
    np.testing.assert_allclose(raw[:, 2], 0.7 * 9.81, rtol=1e-6)  # the forearm holds the hand
    np.testing.assert_allclose(plant.wrist_wrenches(), 0.0, atol=1e-9)
    _wave(robot, plant, 700)
    dynamic = np.abs(plant.wrist_wrenches()).max()
    static = np.abs(plant.hand_wrenches("static") - plant.measured_wrenches()).max()
    assert dynamic < 1e-6
    assert static > 0.1  # the hand's inertia matters when it moves


def test_tare_removes_a_sensor_bias(robot):
    bias = ((0.4, -0.2, 0.3, 0.01, 0.02, -0.03), (-0.1, 0.5, 0.2, 0.0, -0.01, 0.02))
    plant = Plant(robot, PlantParams(sensor_bias=bias))
    plant.reset(rest_pose(robot))
    plant.step(rest_pose(robot), np.zeros(robot.nv))
    assert np.abs(plant.wrist_wrenches()).max() > 0.1
    estimate = plant.tare(20)
    np.testing.assert_allclose(estimate, bias, atol=1e-9)
    _wave(robot, plant, 300)
    np.testing.assert_allclose(plant.wrist_wrenches(), 0.0, atol=1e-6)


def test_pressing_the_ball_gives_the_contact_force(robot):
    ball, _ = placed(robot)
    centre = np.array(ball.position)
    q_pre, err = palms_on_ball(robot, centre, ball.radius + 0.01)
    assert err < 1e-6
    # one physics step per control period, so that the per-period readings below are all of
    # the steps the grip metric's windows average
    plant = Plant(robot, PlantParams(substeps=1), TaskWorld(scene=SceneParams(timestep=1e-3)))
    plant.reset(q_pre)
    vdm = make_vdm(robot, gains=VDMGains.paper())  # soft springs, hands 10 cm inside the ball
    data = make_data(vdm, q_pre)
    q_in, _ = palms_on_ball(robot, centre, 0.05, q_pre)  # hands commanded inside the ball
    target, _ = point_states(vdm, q_in, np.zeros(robot.nv))
    target = target[: vdm.n_points]
    start, _ = point_states(vdm, q_pre, np.zeros(robot.nv))
    start = start[: vdm.n_points]
    forces, contacts, normals, means = [], [], [], []
    for k in range(2000):
        s = min(k / 1000, 1.0)
        wrench = plant.wrist_wrenches()
        vdm_step(vdm, data, start + (target - start) * s * s * (3 - 2 * s), None, wrench)
        plant.step(data.q, data.v)
        if k >= 1500:
            forces.append(plant.wrist_wrenches()[:, :3])
            contacts.append([plant.contact_force_on_hand(s) for s in ("l", "r")])
            normals.append(plant.palm_normal_forces())
        if k >= 1499 and (k - 1499) % 5 == 0:
            means.append(plant.mean_palm_normal_forces())
    forces, contacts = np.array(forces), np.array(contacts)
    # The grip metric's window means are the means of the per-step contact solution.
    normals = np.array(normals)
    np.testing.assert_allclose(
        np.array(means[1:]), normals[: 5 * (len(means) - 1)].reshape(-1, 5, 2).mean(axis=1)
    )
    assert normals.min() > 2.0
    # The ball pushes the left hand to the left (+y) and the right hand to the right (-y).
    assert forces[:, 0, 1].mean() > 2.0
    assert forces[:, 1, 1].mean() < -2.0
    # The wrist F/T (hand weight and dynamics removed) equals the palm contact force.
    np.testing.assert_allclose(forces, contacts, atol=0.05)
    assert plant.ball_contact_sides() == {"l", "r"}
    position, _ = plant.ball_pose()
    np.testing.assert_allclose(position, centre, atol=0.02)


def test_bad_options(robot):
    with pytest.raises(InputError, match="ft_compensation"):
        PlantParams(ft_compensation="magic")
    with pytest.raises(InputError, match="substeps"):
        PlantParams(substeps=0)


def test_two_kilohertz_physics_by_default(robot):
    plant = Plant(robot)
    assert plant.model.opt.timestep == pytest.approx(5e-4)
    assert plant.params.substeps == 2
    assert plant.dt == pytest.approx(1e-3)
    plant.reset(rest_pose(robot))
    for _ in range(100):
        plant.step(rest_pose(robot), np.zeros(robot.nv))
    assert plant.time == pytest.approx(0.1)
    np.testing.assert_allclose(plant.wrist_wrenches(), 0.0, atol=1e-9)


def test_plant_simulates_the_world_ball(robot):
    import mujoco

    world = TaskWorld(ball=BallParams(mass=0.5, position=(0.42, 0.01, 0.22)))
    plant = Plant(robot, world=world)
    assert plant.model.body_mass[plant.ball_body] == pytest.approx(0.5)
    plant.reset(rest_pose(robot))
    np.testing.assert_allclose(plant.ball_pose()[0], world.ball.position, atol=1e-9)
    assert mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, "stand") >= 0


@pytest.mark.parametrize("cone", ["elliptic", "pyramidal"])
def test_palm_normal_forces_are_those_of_mj_contact_force(robot, cone):
    """The compiled palm forces (MuJoCo's contact arrays) equal the first component of
    ``mj_contactForce`` summed over each palm's contacts with the ball, step by step."""
    import mujoco

    ball, _ = placed(robot)
    centre = np.array(ball.position)
    q_pre, _ = palms_on_ball(robot, centre, ball.radius + 0.01)
    q_in, _ = palms_on_ball(robot, centre, ball.radius - 0.03, q_pre)
    plant = Plant(robot, PlantParams(friction_cone=cone))
    plant.reset(q_pre)
    m, d = plant.model, plant.data
    result, touching = np.zeros(6), 0
    for k in range(400):
        s = min(k / 200, 1.0)
        plant.step(q_pre + (q_in - q_pre) * s * s * (3 - 2 * s))
        expected = np.zeros(2)
        for i in range(d.ncon):
            geoms = {int(d.contact[i].geom1), int(d.contact[i].geom2)}
            for j, side in enumerate(plant.sides):
                if geoms == {plant.palm_geoms[side], plant.ball_geom}:
                    mujoco.mj_contactForce(m, d, i, result)
                    expected[j] += result[0]
        np.testing.assert_array_equal(plant.palm_normal_forces(), expected)
        touching += bool(np.all(expected > 0))
    assert touching > 100  # both palms pressed the ball for most of the run


def test_after_period_runs_the_rest_of_the_period(robot):
    """A period whose compiled call stopped after its first physics step, finished by
    after_period, is plant.step's period: states, F/T noise and the grip window."""
    from eigenmotion.sim.plant_kernel import servo_command
    from eigenmotion.sim.raw_step import physics_step

    q0 = rest_pose(robot)
    q_des, v_des = q0 + 0.05, np.full(robot.nv, 0.1)
    plants = [Plant(robot, PlantParams(ft_noise=0.5, ft_seed=3)) for _ in range(2)]
    for plant in plants:
        plant.reset(q0)
    plants[0].step(q_des, v_des)
    late = plants[1]
    fixed = late.servo_inputs
    servo_command(fixed[0], fixed[1], fixed[2], fixed[3], q_des, v_des, True)
    status = physics_step(late.physics_inputs, fixed[2])  # (2: not run, as servo_steps reports)
    late.after_period(status, 0 if status == 2 else 1, q_des, v_des)
    assert late.time == pytest.approx(plants[0].time) and late.time == pytest.approx(1e-3)
    np.testing.assert_array_equal(late.data.qpos, plants[0].data.qpos)
    np.testing.assert_array_equal(late.data.qvel, plants[0].data.qvel)
    np.testing.assert_array_equal(late.wrist_wrenches(), plants[0].wrist_wrenches())
    np.testing.assert_array_equal(
        late.mean_palm_normal_forces(), plants[0].mean_palm_normal_forces()
    )


def test_a_physics_rate_off_the_control_period_is_refused(robot):
    world = TaskWorld(scene=SceneParams(timestep=1e-3))  # 1 ms × the default 2 substeps
    with pytest.raises(InputError, match=r"control period 0.002 s .*substeps 2"):
        started_plant(robot, PlantParams(), world, rest_pose(robot), 1, 1e-3)
