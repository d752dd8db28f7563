"""Robot configs: patterns, locking, generated variants (URDF / MJCF, renamed, scaled, rotated
joint frames, asymmetric hands), Pinocchio against MuJoCo, the task on them, shipped configs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from eigenmotion.control.vdm import VDMGains, VDMOptions, make_vdm
from eigenmotion.errors import InputError
from eigenmotion.robot.check import check_robot
from eigenmotion.robot.config import lookup, read_config
from eigenmotion.robot.loader import load_robot
from eigenmotion.robot.model import ASSETS, point_positions, rest_pose
from eigenmotion.robot.scene import SceneParams
from eigenmotion.sim.plant import Plant
from eigenmotion.sim.targets import minimum_jerk_targets
from eigenmotion.sim.task import run_task
from eigenmotion.sim.world import TaskWorld
from robot_variants import Variant, rename, write_variant

G1 = ASSETS / "g1.toml"
HAS_ERD = importlib.util.find_spec("cmeel") is not None and any(
    (Path(p) / "cmeel.prefix/share/example-robot-data").is_dir() for p in __import__("sys").path
)


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    root = tmp_path_factory.mktemp("variants")
    return {
        "urdf": load_robot(write_variant(root / "urdf", Variant("urdf", 1.2, 3, True))),
        "mjcf": load_robot(write_variant(root / "mjcf", Variant("mjcf", 0.9, 5, True))),
    }


def test_lookup_exact_name_then_first_pattern():
    table = {"*_wrist_*": 1.0, "l_wrist_roll": 2.0, "*": 3.0}
    assert lookup(table, "l_wrist_roll") == 2.0
    assert lookup(table, "r_wrist_roll") == 1.0
    assert lookup(table, "waist") == 3.0
    assert lookup({"a*": 1.0}, "b") is None


def test_builtin_config_is_one_config_among_others(robot):
    cfg = read_config(ASSETS / "upper_body.toml")
    assert cfg.description == ASSETS / "upper_body.xml"
    assert robot.config.path == str(ASSETS / "upper_body.toml")
    # Patterns resolved per joint: the wrist joints get the wrist damping, the waist its own.
    damping = dict(zip(robot.joint_names, robot.vdm_damping, strict=True))
    assert damping["l_wrist_roll"] == 0.005 and damping["waist"] == 0.05
    assert damping["r_upper_arm_yaw"] == 0.03
    assert dict(zip(robot.joint_names, robot.armature, strict=True))["waist"] == 0.05
    np.testing.assert_allclose(robot.servo_kp, 400.0)
    assert robot.placement.ball_position == pytest.approx((0.40, 0.0, 0.20), abs=1e-12)
    assert robot.placement.floor_height == pytest.approx(-0.95, abs=1e-12)


def test_vdm_damping_follows_the_config_and_overrides(robot):
    vdm = make_vdm(robot)
    np.testing.assert_array_equal(vdm.joint_damping, robot.vdm_damping)
    vdm = make_vdm(robot, options=VDMOptions(joint_damping={"*_elbow_*": 0.2}))
    i = robot.joint_names.index("l_elbow_pitch")
    assert vdm.joint_damping[i] == 0.2
    assert vdm.joint_damping[0] == robot.vdm_damping[0]


@pytest.mark.parametrize("kind", ["urdf", "mjcf"])
def test_variants_agree_with_mujoco_and_pass_the_check(variants, kind):
    robot = variants[kind]
    assert robot.joint_names[0] == rename("waist") and set(robot.locked) == {
        "LeftFingerJ",
        "RightFingerJ",
        "HeadSlideJ",
    }
    result = check_robot(robot)
    assert result.problems == []
    # Joint axes are no longer x/y/z (rotated joint frames).
    kinds = {robot.pin_model.joints[i].shortname() for i in range(1, robot.pin_model.njoints)}
    assert "JointModelRevoluteUnaligned" in kinds


def test_variant_kinematics_equal_the_builtin_robot_scaled(variants, robot):
    """Same robot, other names, axes and scale: the points are the built-in's times the scale."""
    q = rest_pose(robot) + np.random.default_rng(1).uniform(-0.3, 0.3, robot.nv)
    names = ["l_elbow", "l_wrist", "r_elbow", "r_shoulder", "l_thumb"]
    ref = point_positions(robot, robot.create_data(), q, names)
    for kind, scale in (("urdf", 1.2), ("mjcf", 0.9)):
        v = variants[kind]
        np.testing.assert_allclose(
            point_positions(v, v.create_data(), q, names), scale * ref, atol=1e-9
        )


def test_asymmetric_hands_get_their_own_offsets(variants, robot):
    v = variants["urdf"]
    np.testing.assert_allclose(
        v.hand_offsets["l"]["thumb"], 1.2 * robot.hand_offsets["l"]["thumb"], atol=1e-9
    )
    assert not np.allclose(v.hand_offsets["r"]["thumb"], v.hand_offsets["l"]["thumb"])
    assert not np.allclose(v.wrist_offsets["r"], v.wrist_offsets["l"] * [1, -1, 1])


def test_locked_joints_are_welded_in_mujoco_at_their_value(variants):
    robot = variants["mjcf"]
    plant = Plant(robot, world=TaskWorld(scene=SceneParams(meshes=False)))
    names = {plant.model.joint(i).name for i in range(plant.model.njnt)}
    assert "HeadSlideJ" not in names and "LeftFingerJ" not in names
    assert plant.model.nu == robot.nv


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["urdf", "mjcf"])
def test_task_succeeds_on_generated_variants(variants, kind):
    robot = variants[kind]
    metrics = run_task(robot, minimum_jerk_targets(robot)).metrics
    assert metrics["success"], metrics


def test_effort_limits_bound_the_whole_servo_command(tmp_path):
    """A URDF robot whose wrist effort limit is low: feedback + feed-forward never exceed it."""
    path = write_variant(tmp_path, Variant("urdf"))
    text = path.read_text().replace(
        "[joints.vdm_damping]", '[joints.effort]\n"*" = 3.0\n[joints.vdm_damping]'
    )
    path.write_text(text)
    robot = load_robot(path)
    np.testing.assert_allclose(robot.effort_limit, 3.0)
    plant = Plant(robot, world=TaskWorld(scene=SceneParams(meshes=False)))
    q0 = rest_pose(robot)
    plant.reset(q0, np.array([100.0, 0.0, 0.0]))
    commands, physics_step = [], plant.physics_step

    def watched() -> None:  # the command of every physics step, each substep of a period
        physics_step()
        commands.append(float(np.abs(plant.joint_command()).max()))

    plant.physics_step = watched
    for k in range(300):  # a fast commanded swing of every joint
        s = np.sin(0.02 * k)
        plant.step(q0 + 0.4 * s, np.full(robot.nv, 8.0 * np.cos(0.02 * k)))
    assert len(commands) == 300 * plant.params.substeps
    assert 2.5 < max(commands) <= 3.0 + 1e-9


def test_bad_joint_configs(tmp_path):
    path = write_variant(tmp_path, Variant("urdf"))
    text = path.read_text()

    def load(edit):
        path.write_text(text.replace(*edit))
        return load_robot(path)

    with pytest.raises(InputError, match=r"joints\.waist: joint 'HeadSlideJ' is prismatic"):
        load(('waist = ["WaistJ"]', 'waist = ["WaistJ", "HeadSlideJ"]'))
    with pytest.raises(
        InputError, match=r"joints\.locked\.HeadSlideJ: joint 'HeadSlideJ' locked at 0\.2"
    ):
        load(("HeadSlideJ = 0.02", "HeadSlideJ = 0.2"))
    urdf = path.parent / "variant.urdf"
    urdf.write_text(urdf.read_text().replace('upper="0.8"', 'upper="0.1"'))
    with pytest.raises(
        InputError, match=r"joints\.left_arm: joint 'LeftFingerJ' has a range of 5\.7 deg"
    ):
        load(('"LeftWristRollJ"]', '"LeftWristRollJ", "LeftFingerJ"]'))


@pytest.mark.skipif(not HAS_ERD, reason="example-robot-data is not installed (eigenmotion[robots])")
def test_g1_config_loads_and_passes_the_check():
    robot = load_robot(G1)
    assert robot.nv == 15 and len(robot.locked) == 28
    assert check_robot(robot).problems == []
    assert robot.effort_limit.min() == 5.0  # wrist pitch / yaw, from the URDF


@pytest.mark.slow
@pytest.mark.skipif(not HAS_ERD, reason="example-robot-data is not installed (eigenmotion[robots])")
def test_g1_task_succeeds_with_minimum_jerk_targets():
    robot = load_robot(G1)
    metrics = run_task(robot, minimum_jerk_targets(robot)).metrics
    assert metrics["success"], metrics


def test_model_frames_match_mujoco_sites(robot):
    """The scene's sites sit where Pinocchio puts the frames (built-in robot, random pose)."""
    from eigenmotion.robot.mjspec import site_name

    plant = Plant(robot)
    q = rest_pose(robot) + 0.2
    plant.reset(q)
    pd = robot.pin_model.createData()
    pin.framesForwardKinematics(robot.pin_model, pd, q)
    for f in robot.point_frame_ids:
        sid = mujoco.mj_name2id(
            plant.model, mujoco.mjtObj.mjOBJ_SITE, site_name(robot.pin_model.frames[f].name)
        )
        np.testing.assert_allclose(plant.data.site_xpos[sid], pd.oMf[f].translation, atol=1e-12)


@pytest.mark.skipif(not HAS_ERD, reason="example-robot-data is not installed (eigenmotion[robots])")
def test_g1_scene_resolves_package_meshes():
    from eigenmotion.robot.scene import build_scene

    model = build_scene(load_robot(G1))
    assert model.nmesh > 20  # the STL visuals found through package://example-robot-data
    assert model.nu == 15


@pytest.mark.slow
@pytest.mark.skipif(not HAS_ERD, reason="example-robot-data is not installed (eigenmotion[robots])")
def test_g1_task_succeeds_with_eigenmotion_targets():
    from eigenmotion.motion import MotionRequest, generate_motion

    robot = load_robot(G1)
    traj, metrics = generate_motion(robot, MotionRequest(simulate=True))
    assert metrics["success"], metrics
    assert traj.joint_names == robot.joint_names
    assert np.all(traj.q >= robot.q_min - 1e-3) and np.all(traj.q <= robot.q_max + 1e-3)


def test_divergence_names_the_joint(robot):
    from eigenmotion.control.vdm import make_data, vdm_step
    from eigenmotion.errors import DivergenceError

    vdm = make_vdm(robot, gains=VDMGains(k_p=1e6, k_d=0.0))
    data = make_data(vdm, rest_pose(robot))
    targets = point_positions(robot, robot.create_data(), rest_pose(robot), vdm.point_names) + 0.3
    with pytest.raises(DivergenceError, match=r"joint '\w+' \(q = .* range \["):
        for _ in range(200):
            vdm_step(vdm, data, targets)


def test_free_floating_mjcf_root_is_locked_at_the_origin(tmp_path):
    """A humanoid MJCF with a free root joint (as MuJoCo models have): locked, and both
    simulators agree."""
    config = write_variant(tmp_path, Variant("mjcf", 1.0, 2, False))
    xml = tmp_path / "variant.xml"
    xml.write_text(
        xml.read_text().replace(
            '<body name="BaseMount">',
            '<body name="BaseMount" pos="0.1 0 1.0"><freejoint name="root"/>',
        )
    )
    robot = load_robot(config)
    assert robot.nv == 15 and "root" not in robot.locked
    assert check_robot(robot).problems == []


def test_massless_links_between_joints(tmp_path):
    (tmp_path / "arm.urdf").write_text(
        """<robot name="t"><link name="base"/><link name="dummy"/>
  <link name="upper"><inertial><origin xyz="0 0 -0.15"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="dummy"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="1" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="dummy"/><child link="upper"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="1" effort="10" velocity="5"/></joint>
</robot>"""
    )
    (tmp_path / "arm.toml").write_text(
        """description = "arm.urdf"
[joints]
right_arm = ["j1", "j2"]
rest = { j1 = -0.5, j2 = -0.5 }
armature = { "*" = 0.01 }
[points]
r_elbow = "upper"
r_wrist = { frame = "upper", translation = [0, 0, -0.3] }
[scene]
ball_position = [0.3, 0, 0]
floor_height = -1
"""
    )
    assert check_robot(load_robot(tmp_path / "arm.toml")).problems == []
