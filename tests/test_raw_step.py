"""The compiled physics step: MuJoCo's C ``mj_step`` gives ``mujoco.mj_step``'s states bit for
bit, the palm contact sensors the contact arrays' palm forces, and without the library the plant
takes the Python step."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from eigenmotion.robot.ik import palms_on_ball
from eigenmotion.robot.scene import (
    PALM_CONTACT_SLOTS,
    build_scene,
    palm_contact_sensor_name,
    placed,
)
from eigenmotion.sim import raw_step
from eigenmotion.sim.plant import Plant, PlantParams


def _python_step(monkeypatch) -> None:
    monkeypatch.setattr(raw_step, "mj_step_address", lambda: 0)


@pytest.mark.parametrize("cone", ["elliptic", "pyramidal"])
def test_raw_step_is_mujoco_mj_step(robot, cone, monkeypatch):
    if raw_step.mj_step_address() == 0:
        pytest.skip("MuJoCo's library is not loadable here: the plant takes mujoco.mj_step")
    ball, _ = placed(robot)
    centre = np.array(ball.position)
    q_pre, _ = palms_on_ball(robot, centre, ball.radius + 0.01)
    q_in, _ = palms_on_ball(robot, centre, ball.radius - 0.03, q_pre)
    params = PlantParams(friction_cone=cone, ft_noise=0.2, ft_seed=3)
    raw = Plant(robot, params)
    _python_step(monkeypatch)
    python = Plant(robot, params)
    assert raw.physics_inputs[0] != 0 and python.physics_inputs[0] == 0
    touching = 0
    for plant in (raw, python):
        plant.reset(q_pre)
    for k in range(300):
        s = min(k / 150, 1.0)
        q = q_pre + (q_in - q_pre) * s * s * (3 - 2 * s)
        for plant in (raw, python):
            plant.step(q)
        for name in ("qpos", "qvel", "qacc", "sensordata", "efc_force"):
            np.testing.assert_array_equal(getattr(raw.data, name), getattr(python.data, name))
        np.testing.assert_array_equal(raw.wrist_wrenches(), python.wrist_wrenches())
        # the sensed palm forces of this step are the contact arrays' (python: from them)
        np.testing.assert_array_equal(raw._grip, python._grip)
        np.testing.assert_array_equal(raw._grip[2:4], raw.palm_normal_forces())
        touching += bool(np.all(raw._grip[2:4] > 0))
        if k % 50 == 49:
            np.testing.assert_array_equal(
                raw.mean_palm_normal_forces(), python.mean_palm_normal_forces()
            )
    assert touching > 100  # both palms pressed the ball for most of the run


def test_the_library_not_found_gives_the_python_step(tmp_path):
    assert raw_step.library_path(tmp_path) is None
    assert raw_step._address(None) == 0
    fake = tmp_path / "libmujoco.so.0"
    fake.write_text("not a library")
    assert raw_step.library_path(tmp_path) == fake
    assert raw_step._address(fake) == 0  # not loadable (and not the loaded one)


def test_an_unavailable_raw_step_does_nothing(robot, monkeypatch):
    _python_step(monkeypatch)
    plant = Plant(robot)
    plant.reset(plant.encoders()[0])
    t = plant.data.time
    assert raw_step.physics_step(plant.physics_inputs, plant._buffer) == 2
    assert plant.data.time == t
    plant.physics_step()  # the Python step
    assert plant.data.time == pytest.approx(t + plant.model.opt.timestep)


def test_the_scene_has_a_palm_contact_sensor_per_hand(robot):
    model = build_scene(robot)
    for side in robot.hands:
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, palm_contact_sensor_name(side))
        assert i >= 0
        assert model.sensor_type[i] == mujoco.mjtSensor.mjSENS_CONTACT
        assert model.sensor_dim[i] == 4 * PALM_CONTACT_SLOTS
        palm = model.geom(model.sensor_refid[i]).name
        assert {model.geom(model.sensor_objid[i]).name, palm} == {"ball_geom", palm}
