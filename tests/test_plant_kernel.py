"""The plant's compiled per-step kernels against Pinocchio (an independent implementation)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.sim.plant import Plant, PlantParams
from eigenmotion.sim.plant_kernel import servo_command


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    q = np.clip(rest_pose(robot) + 0.4 * rng.standard_normal(robot.nv), robot.q_min, robot.q_max)
    return q, rng.standard_normal(robot.nv), 5.0 * rng.standard_normal(robot.nv)


def _at(plant, q, v, a):
    """Put the plant's measured state (and MuJoCo's joint state) at (q, v, a)."""
    plant._q_meas[:], plant._v_meas[:], plant._a_meas[:] = q, v, a
    plant.data.qpos[plant._qadr] = q
    plant.data.qvel[plant._vadr] = v


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hand_wrenches_match_pinocchio_rnea(robot, seed):
    plant = Plant(robot)
    q, v, a = _state(robot, seed)
    _at(plant, q, v, a)
    pm, pd = robot.pin_model, robot.pin_model.createData()
    for mode, (vel, acc) in {"dynamic": (v, a), "static": (0 * v, 0 * v)}.items():
        pin.rnea(pm, pd, q, vel, acc)
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        expected = []
        for j, f in zip(plant._hand_joint, plant._wrist_frame, strict=True):
            at_wrist = pin.SE3.Identity()
            at_wrist.translation = pd.oMf[f].translation
            expected.append(at_wrist.actInv(pd.oMi[j].act(pd.f[j])).vector)
        np.testing.assert_allclose(plant.hand_wrenches(mode), expected, atol=1e-12)
    assert np.abs(plant.hand_wrenches("dynamic") - plant.hand_wrenches("static")).max() > 0.01
    np.testing.assert_array_equal(plant.hand_wrenches("none"), 0.0)


def test_measured_wrench_is_the_raw_reading_in_world_axes(robot):
    bias = ((0.4, -0.2, 0.3, 0.01, 0.02, -0.03), (-0.1, 0.5, 0.2, 0.0, -0.01, 0.02))
    plant = Plant(robot, PlantParams(sensor_bias=bias))
    plant.reset(rest_pose(robot))
    plant.step(rest_pose(robot))
    q, v, a = _state(robot, 3)
    _at(plant, q, v, a)
    plant.bias[:] = 0.05
    pm, pd = robot.pin_model, robot.pin_model.createData()
    pin.framesForwardKinematics(pm, pd, q)
    raw = plant.raw_wrist_readings() - plant.bias
    expected = [
        np.r_[pd.oMf[f].rotation @ raw[k, :3], pd.oMf[f].rotation @ raw[k, 3:]]
        for k, f in enumerate(plant._wrist_frame)
    ]
    np.testing.assert_allclose(plant.measured_wrenches(), expected, atol=1e-12)
    np.testing.assert_allclose(
        plant.wrist_wrenches(), plant.hand_wrenches() - plant.measured_wrenches(), atol=1e-12
    )


def test_servo_feed_forward_is_velocity_plus_gravity_clipped(robot):
    plant = Plant(robot)
    q, v, _ = _state(robot, 4)
    _at(plant, q, v, 0 * v)
    q_des, v_des = q + 0.01, 2.0 * v
    servo_command(*plant.servo_inputs, q_des, v_des, True)
    gravity = pin.computeGeneralizedGravity(robot.pin_model, robot.pin_model.createData(), q)
    fb = plant.servo_feedback(q, v, q_des)
    ff = plant.k_d * v_des + gravity
    expected = np.clip(ff, -plant.effort_limit - fb, plant.effort_limit - fb)
    np.testing.assert_allclose(plant.data.qfrc_applied[plant._vadr], expected, atol=1e-12)
    np.testing.assert_array_equal(plant.data.ctrl[plant._act], q_des)
    np.testing.assert_array_equal(plant._q_meas, q)
    if np.any(np.isfinite(plant.effort_limit)):  # a huge set-point error saturates
        servo_command(*plant.servo_inputs, q_des + 100.0, v_des, True)
        total = plant.servo_feedback(q, v, q_des + 100.0) + plant.data.qfrc_applied[plant._vadr]
        assert np.all(np.abs(total) <= plant.effort_limit + 1e-9)


def test_palm_levers_and_payload_follow_the_angles(robot):
    plant = Plant(robot)
    names = [f"{s}_{p}" for s in plant.sides for p in ("thumb", "pinky", "wrist")]
    for seed in (5, 6):  # a second state: the kept kinematics must be recomputed
        q, v, a = _state(robot, seed)
        _at(plant, q, v, a)
        pts = point_positions(robot, robot.create_data(), q, names).reshape(-1, 3, 3)
        levers = 0.5 * (pts[:, 0] + pts[:, 1]) - pts[:, 2]
        np.testing.assert_allclose(plant.palm_levers(), levers, atol=1e-12)
        share = 1.5
        held = plant.wrist_wrenches(share) - plant.wrist_wrenches()
        np.testing.assert_allclose(held[:, :3], [[0.0, 0.0, share]] * len(plant.sides))
        np.testing.assert_allclose(held[:, 3:], np.cross(levers, [0.0, 0.0, share]), atol=1e-12)
