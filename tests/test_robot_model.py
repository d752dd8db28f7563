"""Robot model: MJCF asset, Pinocchio vs MuJoCo, Jacobians, compiled tree kernels, scene."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.ik import palms_on_ball
from eigenmotion.robot.loader import load_robot
from eigenmotion.robot.mjcf import ArmParams, upper_body_mjcf
from eigenmotion.robot.model import (
    ASSETS,
    DEFAULT_CONFIG,
    hand_pose,
    point_jacobians,
    point_positions,
    rest_pose,
)
from eigenmotion.robot.scene import BallParams, build_scene, placed
from eigenmotion.robot.tree import (
    extract_tree,
    tree_inverse_dynamics,
    tree_kinematics,
    tree_mass_matrix,
)
from eigenmotion.types import POINTS_OF_INTEREST


@pytest.fixture(scope="module")
def mj(robot):
    model = mujoco.MjModel.from_xml_path(robot.description)
    return model, mujoco.MjData(model)


def _random_q(robot, rng):
    return rng.uniform(robot.q_min, robot.q_max)


def test_asset_is_the_generated_mjcf():
    assert (ASSETS / "upper_body.xml").read_text() == upper_body_mjcf()


def test_structure(robot):
    assert robot.nq == robot.nv == 15
    assert robot.joint_names[0] == "waist"
    assert set(POINTS_OF_INTEREST) <= set(robot.point_names)
    assert {"l_wrist", "r_wrist"} <= set(robot.point_names)
    assert set(robot.hands) == {"l", "r"}
    np.testing.assert_allclose(robot.link_lengths["upper_arm"], 0.25)
    q = rest_pose(robot)
    assert np.all(q >= robot.q_min) and np.all(q <= robot.q_max)


def test_pinocchio_and_mujoco_agree(robot, mj):
    model, data = mj
    pm = robot.pin_model
    pd = pm.createData()
    rng = np.random.default_rng(7)
    site_names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, i) for i in range(model.nsite)]
    for _ in range(5):
        q = _random_q(robot, rng)
        v = rng.normal(size=robot.nv)
        data.qpos[:] = q
        data.qvel[:] = v
        mujoco.mj_forward(model, data)
        m_mj = np.zeros((robot.nv, robot.nv))
        mujoco.mj_fullM(model, data, m_mj)  # MuJoCo 4: MjData.qM is gone
        m_pin = pin.crba(pm, pd, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        np.testing.assert_allclose(m_pin, m_mj, atol=1e-9)
        np.testing.assert_allclose(pin.nonLinearEffects(pm, pd, q, v), data.qfrc_bias, atol=1e-9)
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        for i, name in enumerate(site_names):
            fid = pm.getFrameId(name)
            np.testing.assert_allclose(pd.oMf[fid].translation, data.site_xpos[i], atol=1e-9)
            np.testing.assert_allclose(
                pd.oMf[fid].rotation, data.site_xmat[i].reshape(3, 3), atol=1e-9
            )
            jp, jr = np.zeros((3, robot.nv)), np.zeros((3, robot.nv))
            mujoco.mj_jacSite(model, data, jp, jr, i)
            jac = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(jac[:3], jp, atol=1e-9)
            np.testing.assert_allclose(jac[3:], jr, atol=1e-9)


def test_point_jacobians_match_finite_differences(robot):
    data = robot.create_data()
    rng = np.random.default_rng(3)
    q = _random_q(robot, rng)
    jac = point_jacobians(robot, data, q)
    h = 1e-6
    fd = np.empty_like(jac)
    for i in range(robot.nv):
        dq = np.zeros(robot.nv)
        dq[i] = h
        fd[:, :, i] = (
            point_positions(robot, data, q + dq) - point_positions(robot, data, q - dq)
        ) / (2 * h)
    np.testing.assert_allclose(jac, fd, atol=1e-8)


def test_compiled_tree_matches_pinocchio(robot):
    pm = robot.pin_model
    pd = pm.createData()
    tree = extract_tree(pm)
    rng = np.random.default_rng(11)
    for _ in range(5):
        q, v, a = _random_q(robot, rng), rng.normal(size=15), rng.normal(size=15)
        m_pin = pin.crba(pm, pd, q)
        np.testing.assert_allclose(
            tree_mass_matrix(tree, q), np.triu(m_pin) + np.triu(m_pin, 1).T, atol=1e-10
        )
        np.testing.assert_allclose(
            tree_inverse_dynamics(tree, q, v, a), pin.rnea(pm, pd, q, v, a), atol=1e-10
        )
        rot, pos, _, vel = tree_kinematics(tree, q, v)
        pin.forwardKinematics(pm, pd, q, v)
        for i in range(15):
            np.testing.assert_allclose(pos[i], pd.oMi[i + 1].translation, atol=1e-12)
            np.testing.assert_allclose(rot[i], pd.oMi[i + 1].rotation, atol=1e-12)
            world = pd.oMi[i + 1].act(pd.v[i + 1])  # spatial velocity at the world origin
            np.testing.assert_allclose(vel[i, :3], world.angular, atol=1e-10)
            np.testing.assert_allclose(vel[i, 3:], world.linear, atol=1e-10)
        # External forces: a world force at a point on the left hand equals -Jᵀ F in the torques.
        fid = pm.getFrameId("l_middle")
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        point = pd.oMf[fid].translation
        force = rng.normal(size=3)
        fext = np.zeros((15, 6))
        joint = pm.frames[fid].parentJoint - 1
        fext[joint, :3] = np.cross(point, force)
        fext[joint, 3:] = force
        jac = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        np.testing.assert_allclose(
            tree_inverse_dynamics(tree, q, v, a, fext),
            pin.rnea(pm, pd, q, v, a) - jac.T @ force,
            atol=1e-10,
        )


def test_scaled_gravity_free_tree(robot):
    tree = extract_tree(robot.pin_model, inertia_scale=0.1, gravity=False)
    full = extract_tree(robot.pin_model)
    q = rest_pose(robot)
    np.testing.assert_allclose(
        tree_mass_matrix(tree, q), 0.1 * tree_mass_matrix(full, q), atol=1e-12
    )
    np.testing.assert_allclose(
        tree_inverse_dynamics(tree, q, np.zeros(15), np.zeros(15)), 0.0, atol=1e-12
    )


def test_rest_pose_is_symmetric_with_hands_below_shoulders(robot):
    data = robot.create_data()
    q = rest_pose(robot)
    pts = dict(zip(robot.point_names, point_positions(robot, data, q), strict=True))
    for part in ("thumb", "middle", "pinky", "elbow", "shoulder", "wrist"):
        left, right = pts[f"l_{part}"], pts[f"r_{part}"]
        np.testing.assert_allclose(left * [1, -1, 1], right, atol=1e-12)
    assert pts["l_middle"][2] < pts["l_elbow"][2] < pts["l_shoulder"][2]
    np.testing.assert_allclose(pts["l_shoulder"], [0, 0.21, 0.40], atol=1e-12)
    # Hand points match the hand geometry of the point map.
    rot, centre = hand_pose(robot, data, q, "l")
    np.testing.assert_allclose(
        pts["l_middle"], centre + rot @ robot.hand_points["middle"], atol=1e-12
    )
    np.testing.assert_allclose(pts["l_wrist"], centre + rot @ robot.wrist_offsets["l"], atol=1e-12)
    np.testing.assert_allclose((pts["l_thumb"] + pts["l_pinky"]) / 2, centre, atol=1e-12)


def test_arms_reach_the_ball_with_palms_on_its_sides(robot):
    ball = np.array(placed(robot)[0].position)
    q, err = palms_on_ball(robot, ball, placed(robot)[0].radius)
    assert err < 1e-6
    data = robot.create_data()
    for side, sign in (("l", 1.0), ("r", -1.0)):
        rot, _ = hand_pose(robot, data, q, side)
        palm_normal = robot.hands[side].palm_side * rot[:, 1]
        # The left palm faces -y, the right +y: both face the ball.
        np.testing.assert_allclose(palm_normal, [0, -sign, 0], atol=1e-6)


def test_scene_has_a_free_ball_stand_and_cameras(robot):
    model = build_scene(robot)
    ball = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "ball")
    joint = model.body_jntadr[ball]
    assert model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE
    np.testing.assert_allclose(model.body_mass[ball], 0.28)
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ball_geom")
    np.testing.assert_allclose(model.geom_size[geom, 0], 0.15)
    assert model.nu == robot.nv
    for side in ("l", "r"):
        hand = robot.hands[side]
        for sensor in (hand.force_sensor, hand.torque_sensor):
            assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, sensor) >= 0
    for cam in ("front", "three_quarter"):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, cam) >= 0
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == (640, 480)
    # The ball rests on the stand (not welded): after 0.5 s it has not moved and touches it.
    data = mujoco.MjData(model)
    data.qpos[: robot.nq] = rest_pose(robot)
    data.ctrl[:] = rest_pose(robot)
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    adr = model.jnt_qposadr[joint]
    np.testing.assert_allclose(data.qpos[adr : adr + 3], placed(robot)[0].position, atol=2e-3)
    assert data.ncon >= 3
    # ... and it is free: a push moves it.
    data.xfrc_applied[ball, :3] = [0.0, 0.0, 10.0]
    for _ in range(round(0.1 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert data.qpos[adr + 2] > placed(robot)[0].position[2] + 0.05


def _config_copy(tmp_path, edit=lambda text: text, name="robot.toml"):
    """The built-in config, pointing at the built-in description, edited by ``edit``."""
    text = DEFAULT_CONFIG.read_text().replace(
        'description = "upper_body.xml"', f'description = "{ASSETS / "upper_body.xml"}"'
    )
    path = tmp_path / name
    path.write_text(edit(text))
    return path


def test_offset_point_spec(tmp_path, robot):
    path = _config_copy(
        tmp_path,
        lambda t: t.replace(
            'l_middle = "l_middle"',
            'l_middle = { frame = "l_hand_link", translation = [0.0, 0.0, -0.15] }',
        ),
    )
    other = load_robot(path)
    q = _random_q(robot, np.random.default_rng(0))
    np.testing.assert_allclose(
        point_positions(other, other.create_data(), q, ["l_middle"]),
        point_positions(robot, robot.create_data(), q, ["l_middle"]),
        atol=1e-12,
    )


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (('l_elbow = "l_elbow"', 'l_elbow = "no_such_site"'), r"points\.l_elbow.*no_such_site"),
        (
            ('"l_forearm_yaw", ', '"l_forarm_yaw", '),
            r"joints\.left_arm.*unknown joint 'l_forarm_yaw'",
        ),
        (('l_thumb = "l_thumb"', 'l_thumb = "r_thumb"'), r"points\.l_thumb.*right arm"),
        (('frame = "l_hand"', 'frame = "r_hand"'), r"hands\.l\.frame.*right arm"),
        (
            ("[joints.locked]", "[joints.locked]\nl_knee = 0.0"),
            r"joints\.locked\.l_knee.*matches no joint",
        ),
        (("[joints.locked]", "[joints.locked]\nwaist = 0.0"), r"joints\.locked\.waist.*active"),
        (
            ('"*_elbow_pitch" = 0.3491', '"*_elbow_pitch" = 3.0'),
            r"joints\.rest.*elbow_pitch.*limits",
        ),
        (('"*" = 0.01', '"*" = -0.01'), r"joints\.armature.*>= 0"),
        (
            ('palm_geom = "l_palm"', 'palm_geom = "l_palm"\ncolour = 1'),
            r"hands\.l\.colour.*unknown key",
        ),
        (('description = "', 'description = "nothing/'), r"description.*does not exist"),
        (('name = "', 'name = = "'), r"not valid TOML"),
    ],
)
def test_bad_configs_name_the_key(tmp_path, edit, match):
    path = _config_copy(tmp_path, lambda t: t.replace(*edit, 1))
    with pytest.raises(InputError, match=match):
        load_robot(path)


def test_missing_config_and_package(tmp_path):
    with pytest.raises(InputError, match=r"missing\.toml.*cannot read"):
        load_robot(tmp_path / "missing.toml")
    path = _config_copy(
        tmp_path,
        lambda t: t.replace(
            f'description = "{ASSETS / "upper_body.xml"}"',
            'description = "package://no-such-package/robot.urdf"',
        ),
    )
    with pytest.raises(
        InputError, match=r"description.*package 'no-such-package' is not installed"
    ):
        load_robot(path)


def test_unknown_point_subset(robot):
    with pytest.raises(InputError, match="l_knee"):
        point_positions(robot, robot.create_data(), rest_pose(robot), ["l_knee"])


@settings(max_examples=15, deadline=None)
@given(
    l_upper=st.floats(0.2, 0.4),
    l_fore=st.floats(0.18, 0.35),
    side=st.sampled_from("lr"),
    n_dof=st.sampled_from([4, 7]),
    seed=st.integers(0, 2**16),
)
def test_arm_model_segment_lengths(l_upper, l_fore, side, n_dof, seed):
    arm = build_arm_model(ArmParams(l_upper, l_fore, side, n_dof))
    assert arm.point_names == (f"{side}_shoulder", f"{side}_elbow", f"{side}_wrist")
    assert arm.nv == n_dof
    q = _random_q(arm, np.random.default_rng(seed))
    s, e, w = point_positions(arm, arm.create_data(), q)
    np.testing.assert_allclose(s, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(e - s), l_upper, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(w - e), l_fore, rtol=1e-12)


def test_arm_model_bad_arguments():
    with pytest.raises(InputError, match="side"):
        build_arm_model(ArmParams(0.3, 0.25, side="x"))
    with pytest.raises(InputError, match="lengths"):
        build_arm_model(ArmParams(-0.3, 0.25))


_URDF = """<robot name="two_link">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 -0.15"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0 0 -0.12"/><mass value="1.0"/>
    <inertia ixx="0.005" iyy="0.005" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="1" effort="10" velocity="5"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 -1 0"/><limit lower="0" upper="2.5" effort="10"
    velocity="5"/></joint>
</robot>
"""


def test_urdf_robot_with_offset_points(tmp_path):
    (tmp_path / "arm.urdf").write_text(_URDF)
    (tmp_path / "arm.toml").write_text(
        """description = "arm.urdf"
[joints]
right_arm = ["shoulder", "elbow"]
rest = { elbow = 0.5 }
[points]
r_elbow = "fore"
r_wrist = { frame = "fore", translation = [0, 0, -0.25] }
"""
    )
    arm = load_robot(tmp_path / "arm.toml")
    assert arm.joint_names == ("shoulder", "elbow") and not arm.mjcf_text
    np.testing.assert_allclose(arm.q_rest, [0.0, 0.5])
    np.testing.assert_allclose(arm.effort_limit, [10.0, 10.0])
    assert arm.link_lengths == {"forearm": pytest.approx(0.25)}  # measured: no shoulder point
    elbow, wrist = point_positions(arm, arm.create_data(), np.array([0.0, np.pi / 2]))
    np.testing.assert_allclose(elbow, [0, 0, -0.3], atol=1e-12)
    np.testing.assert_allclose(wrist, [0.25, 0, -0.3], atol=1e-12)  # elbow flexed forward


def test_ball_contacts_use_its_friction_with_torsion(robot):
    """The ball geom outranks the palms (MuJoCo priority), so its sliding friction and its contact
    dimension are used: condim 4 keeps the torsional friction (``BallParams.torsional_friction``)."""
    ball = BallParams(friction=0.6, torsional_friction=0.02)
    model = build_scene(robot, ball)
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ball_geom")
    assert model.geom_condim[geom] == 4
    np.testing.assert_allclose(model.geom_friction[geom, :2], [0.6, 0.02])
    palms = [g for g in range(model.ngeom) if g != geom and model.geom_condim[g] == 4]
    assert palms and all(model.geom_priority[geom] > model.geom_priority[g] for g in palms)
    with pytest.raises(InputError, match="torsional friction"):
        BallParams(torsional_friction=-0.1)
