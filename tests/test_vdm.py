"""VDM controller (eqs. 9-12, docs/method.md §7): statics, energy, RK4 accuracy, limits, force feedback."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from eigenmotion.control.vdm import (
    VDMGains,
    VDMOptions,
    blend_gains,
    kinetic_energy,
    limit_torque,
    make_data,
    make_vdm,
    point_states,
    set_gains,
    vdm_dynamics,
    vdm_step,
)
from eigenmotion.errors import DivergenceError, InputError
from eigenmotion.robot.arm import build_arm_model
from eigenmotion.robot.loader import default_robot
from eigenmotion.robot.mjcf import ArmParams
from eigenmotion.robot.model import point_positions, rest_pose


def _current(model, q):
    pos, _ = point_states(model, q, np.zeros(model.nv))
    return pos[: model.n_points]


def _random_state(robot, rng, margin=0.1):
    q = rng.uniform(robot.q_min + margin, robot.q_max - margin)
    return q, rng.normal(size=robot.nv)


@pytest.mark.parametrize("damper", ["current", "relative"])
@pytest.mark.parametrize("torque", [1.0, 0.0, 0.3])
def test_backends_agree(robot, damper, torque):
    opts = {"damper": damper, "wrist_moment_feedback": torque}
    fast = make_vdm(robot, options=VDMOptions(backend="numba", **opts))
    ref = make_vdm(robot, options=VDMOptions(backend="pinocchio", **opts))
    rng = np.random.default_rng(5)
    for _ in range(4):
        q, v = _random_state(robot, rng, margin=0.0)  # include the limit margins
        p_d = _current(fast, q) + rng.normal(scale=0.05, size=(fast.n_points, 3))
        v_d = rng.normal(size=p_d.shape)
        wrench = rng.normal(size=(2, 6))
        d_fast, d_ref = make_data(fast, q, v), make_data(ref, q, v)
        a_fast, e_fast = vdm_dynamics(fast, d_fast, q, v, p_d, v_d, wrench)
        a_ref, e_ref = vdm_dynamics(ref, d_ref, q, v, p_d, v_d, wrench)
        np.testing.assert_allclose(a_fast, a_ref, atol=1e-10 * max(1.0, np.abs(a_ref).max()))
        np.testing.assert_allclose(e_fast, e_ref, rtol=1e-12)
        vdm_step(fast, d_fast, p_d, v_d, wrench)
        vdm_step(ref, d_ref, p_d, v_d, wrench)
        np.testing.assert_allclose(d_fast.q, d_ref.q, atol=1e-12)
        np.testing.assert_allclose(d_fast.v, d_ref.v, atol=1e-10)
        np.testing.assert_allclose(d_fast.a, d_ref.a, atol=1e-9 * max(1.0, np.abs(d_ref.a).max()))


def test_one_point_pulled_converges_to_target(robot):
    model = make_vdm(robot, ["l_middle"])
    q0 = rest_pose(robot)
    data = make_data(model, q0)
    target = _current(model, q0) + [[0.05, -0.02, 0.04]]
    for _ in range(8000):  # the waist moves too: redundant, slow null-space settling
        vdm_step(model, data, target)
    np.testing.assert_allclose(_current(model, data.q), target, atol=1e-3)
    assert np.abs(data.v).max() < 1e-2


def test_springs_and_dampers_only_remove_energy(robot):
    model = make_vdm(robot)
    q0 = rest_pose(robot)
    data = make_data(model, q0)
    rng = np.random.default_rng(2)
    target = _current(model, q0) + rng.normal(scale=0.03, size=(model.n_points, 3))
    k_p = data.k_p[:, None]

    def energy():
        p = _current(model, data.q)
        return kinetic_energy(model, data.q, data.v) + 0.5 * np.sum(k_p * (target - p) ** 2)

    def dissipation():  # power of C₀ and the point dampers, W
        _, vel = point_states(model, data.q, data.v)
        return data.v @ (model.joint_damping * data.v) + np.sum(
            data.k_d[:, None] * vel[: model.n_points] ** 2
        )

    energies, powers = [energy()], [dissipation()]
    for _ in range(600):
        vdm_step(model, data, target)
        energies.append(energy())
        powers.append(dissipation())
    energies = np.array(energies)
    assert np.all(np.diff(energies) <= 1e-9 * energies[0])
    # Energy balance: what was lost is what the dampers dissipated (trapezoid in time).
    dissipated = np.trapezoid(powers, dx=model.options.dt)
    assert energies[0] - energies[-1] > 0.2 * energies[0]
    np.testing.assert_allclose(energies[0] - energies[-1], dissipated, rtol=1e-3)


def test_rk4_matches_a_fine_reference_solution(robot):
    model = make_vdm(robot, gains=VDMGains.paper(), options=VDMOptions(damper="relative"))
    rng = np.random.default_rng(4)
    # Away from the joint limits: τ_v has a kink at the margin, where no fixed-step method keeps
    # its order.
    q0, v0 = _random_state(robot, rng, margin=0.35)
    v0 *= 0.3
    p_d = _current(model, q0) + rng.normal(scale=0.05, size=(model.n_points, 3))
    v_d = rng.normal(scale=0.1, size=p_d.shape)
    wrench = np.hstack([rng.normal(size=(2, 3)), rng.normal(scale=0.02, size=(2, 3))])
    data = make_data(model, q0, v0)
    nv = model.nv

    def rhs(_t, x):
        a, _ = vdm_dynamics(model, data, x[:nv], x[nv:], p_d, v_d, wrench)
        return np.concatenate([x[nv:], a])

    ref = solve_ivp(
        rhs, (0.0, 0.1), np.concatenate([q0, v0]), method="DOP853", rtol=1e-12, atol=1e-12
    )
    for _ in range(100):
        vdm_step(model, data, p_d, v_d, wrench)
    assert np.all(np.abs(limit_torque(model, ref.y[:nv, -1], ref.y[nv:, -1])) == 0)
    np.testing.assert_allclose(data.q, ref.y[:nv, -1], atol=1e-8)
    np.testing.assert_allclose(data.v, ref.y[nv:, -1], atol=1e-6)


def test_limit_torque_pushes_back(robot):
    gains = VDMOptions()
    model = make_vdm(robot, gains=VDMGains(k_p=0.0, k_d=0.0), options=gains)
    elbow = robot.joint_names.index("l_elbow_pitch")
    margin = gains.limit_margin
    for q_e, sign in ((robot.q_max[elbow] - 0.5 * margin, -1), (robot.q_min[elbow] + 0.01, 1)):
        q = rest_pose(robot)
        q[elbow] = q_e
        tau = limit_torque(model, q, np.zeros(robot.nv))
        assert np.sign(tau[elbow]) == sign
        assert np.count_nonzero(tau) == 1
        data = make_data(model, q)
        a, _ = vdm_dynamics(model, data, q, np.zeros(robot.nv), np.zeros((10, 3)))
        assert np.sign(a[elbow]) == sign
    q = rest_pose(robot)
    q[elbow] = robot.q_max[elbow] - margin / 2
    expected = -gains.limit_stiffness * (margin / 2)
    np.testing.assert_allclose(limit_torque(model, q, np.zeros(robot.nv))[elbow], expected)
    # Damping inside the margin opposes the motion.
    v = np.zeros(robot.nv)
    v[elbow] = 1.0
    np.testing.assert_allclose(limit_torque(model, q, v)[elbow], expected - gains.limit_damping)


def _hold_with_wrist_force(robot, alpha, force, torque_feedback=1.0, steps=1500):
    model = make_vdm(
        robot,
        gains=VDMGains.paper(),
        options=VDMOptions(alpha=alpha, wrist_moment_feedback=torque_feedback),
    )
    q0 = rest_pose(robot)
    data = make_data(model, q0)
    target = _current(model, q0)
    wrench = np.zeros((2, 6))
    wrench[0] = force
    for _ in range(steps):
        vdm_step(model, data, target, None, wrench)
    rd = robot.create_data()
    wrist = point_positions(robot, rd, data.q, ["l_wrist"])[0]
    return wrist - point_positions(robot, rd, q0, ["l_wrist"])[0]


def test_wrist_force_moves_the_hand_its_way(robot):
    push = np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    small = _hold_with_wrist_force(robot, 0.3, push)
    large = _hold_with_wrist_force(robot, 0.6, push)
    assert small[0] > 0.005
    assert large[0] > 1.2 * small[0]
    np.testing.assert_allclose(_hold_with_wrist_force(robot, 0.0, push), 0.0, atol=1e-9)
    down = _hold_with_wrist_force(robot, 0.6, np.array([0.0, 0.0, -2.0, 0, 0, 0]))
    assert down[2] < -0.005


def test_wrist_moment_feedback_option(robot):
    twist = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.3])
    with_moment = _hold_with_wrist_force(robot, 0.6, twist, 1.0, steps=500)
    half = _hold_with_wrist_force(robot, 0.6, twist, 0.5, steps=500)
    without = _hold_with_wrist_force(robot, 0.6, twist, 0.0, steps=500)
    assert np.linalg.norm(with_moment) > 1e-3
    assert np.linalg.norm(half) > 1e-3
    assert np.linalg.norm(half - with_moment) > 1e-3
    np.testing.assert_allclose(without, 0.0, atol=1e-12)


def test_relative_damper_reduces_tracking_lag(robot):
    lags = {}
    for damper in ("current", "relative"):
        model = make_vdm(robot, gains=VDMGains.paper(), options=VDMOptions(damper=damper))
        q0 = rest_pose(robot)
        data = make_data(model, q0)
        start = _current(model, q0)
        velocity = np.zeros_like(start)
        velocity[:3] = [0.1, 0.0, 0.05]  # the left hand points move together
        for k in range(800):
            vdm_step(model, data, start + velocity * (k * 1e-3), velocity)
        lags[damper] = np.linalg.norm(_current(model, data.q)[1] - (start[1] + velocity[1] * 0.8))
    assert lags["relative"] < 0.5 * lags["current"]


def test_encoder_spring_state(robot):
    q0 = rest_pose(robot)
    vdm = make_vdm(robot)
    enc = make_vdm(robot, options=VDMOptions(spring_state="encoder"))
    target = _current(vdm, q0) + 0.02
    d_vdm, d_enc = make_data(vdm, q0), make_data(enc, q0)
    for _ in range(50):
        vdm_step(vdm, d_vdm, target)
        vdm_step(enc, d_enc, target, q_enc=d_enc.q, v_enc=d_enc.v)
    # Encoders equal to the VDM state: nearly the same motion (forces held over each step).
    np.testing.assert_allclose(d_enc.q, d_vdm.q, atol=1e-3)
    assert np.abs(d_enc.q - d_vdm.q).max() > 0  # but not the same ODE
    # Encoders lagging behind: the springs see the encoder points, so the VDM pulls harder.
    d_lag = make_data(enc, q0)
    for _ in range(50):
        vdm_step(enc, d_lag, target, q_enc=q0, v_enc=np.zeros(robot.nv))
    assert np.linalg.norm(d_lag.q - q0) > np.linalg.norm(d_enc.q - q0)
    with pytest.raises(InputError, match="q_enc"):
        vdm_step(enc, d_lag, target)


def test_divergence_guard(robot):
    model = make_vdm(robot)
    q0 = rest_pose(robot)
    target = _current(model, q0)
    data = make_data(model, q0)
    data.v[3] = np.nan
    with pytest.raises(DivergenceError, match=r"t = 0\.0010 s: non-finite"):
        vdm_step(model, data, target)
    data = make_data(model, q0, np.full(robot.nv, 200.0))
    with pytest.raises(DivergenceError, match=r"kinetic energy .* exceeds max_kinetic_energy"):
        vdm_step(model, data, target)
    # A time step far too long for the joint-limit springs blows up and is caught.
    stiff = make_vdm(robot, gains=VDMGains(k_p=5e4, k_d=0.0), options=VDMOptions(dt=0.02))
    data = make_data(stiff, q0)
    with pytest.raises(DivergenceError):
        for _ in range(200):
            vdm_step(stiff, data, target + 0.1)


def test_point_subsets_and_shapes(robot):
    model = make_vdm(robot, ["l_middle", "r_middle"])
    data = make_data(model, rest_pose(robot))
    target = _current(model, rest_pose(robot)) + [0.0, 0.0, 0.05]
    for _ in range(1000):
        vdm_step(model, data, target)
    np.testing.assert_allclose(_current(model, data.q)[:, 2], target[:, 2], atol=5e-3)
    with pytest.raises(InputError, match=r"\(2, 3\)"):
        vdm_step(model, data, np.zeros((10, 3)))
    with pytest.raises(InputError, match="l_knee"):
        make_vdm(robot, ["l_knee"])
    with pytest.raises(InputError, match="damper"):
        VDMOptions(damper="both")


def test_fixed_base_point_is_ignored():
    arm = build_arm_model(ArmParams(0.3, 0.25, "r"))
    model = make_vdm(arm, ["r_shoulder", "r_elbow", "r_wrist"])
    q0 = rest_pose(arm)
    data = make_data(model, q0)
    target = _current(model, q0)
    target[0] += [1.0, 1.0, 1.0]  # a spring on the fixed shoulder point acts on nothing
    a, _ = vdm_dynamics(model, data, q0, np.zeros(arm.nv), target)
    np.testing.assert_allclose(a, 0.0, atol=1e-12)


def test_gain_changes_and_blend(robot):
    stiff, soft = (
        VDMGains(k_p=100.0, k_d=10.0),
        VDMGains(k_p=15.0, k_d=2.0, point_k_p={"l_elbow": 5.0}),
    )
    names = ("l_middle", "l_elbow")
    np.testing.assert_array_equal(blend_gains(stiff, soft, names, 0.0)[0], [100.0, 100.0])
    np.testing.assert_array_equal(blend_gains(stiff, soft, names, 1.0)[0], [15.0, 5.0])
    np.testing.assert_array_equal(blend_gains(stiff, soft, names, 7.0)[1], [2.0, 2.0])
    mid = blend_gains(stiff, soft, names, 0.5)[0]
    np.testing.assert_allclose(mid, [57.5, 52.5])
    model = make_vdm(robot, names)
    data = make_data(model, rest_pose(robot))
    set_gains(model, data, [1.0, 2.0], 0.5)
    np.testing.assert_array_equal(data.k_p, [1.0, 2.0])
    np.testing.assert_array_equal(data.k_d, [0.5, 0.5])


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_rest_at_the_targets_is_an_equilibrium(seed):
    robot = default_robot()
    model = make_vdm(robot, options=VDMOptions(damper="relative"))
    rng = np.random.default_rng(seed)
    margin = VDMOptions().limit_margin + 1e-3
    q = rng.uniform(robot.q_min + margin, robot.q_max - margin)
    data = make_data(model, q)
    a, energy = vdm_dynamics(model, data, q, np.zeros(robot.nv), _current(model, q))
    np.testing.assert_allclose(a, 0.0, atol=1e-9)
    assert energy == 0.0


def test_joint_damping_patterns_override_the_robot_config(robot):
    """Exact joint names first, then the first matching glob pattern; unmatched joints keep the
    robot config's ``[joints.vdm_damping]``."""
    names = robot.joint_names
    d = VDMOptions(joint_damping={"*_pitch": 1.0, "l_wrist_pitch": 2.0}).damping_vector(robot)
    assert d[names.index("l_wrist_pitch")] == 2.0
    assert d[names.index("r_wrist_pitch")] == d[names.index("l_shoulder_pitch")] == 1.0
    assert d[names.index("waist")] == robot.vdm_damping[names.index("waist")]
    np.testing.assert_array_equal(VDMOptions().damping_vector(robot), robot.vdm_damping)


def test_model_level_settings_reach_the_kernel(robot):
    """α, C₀ and the joint-limit spring come from the options; the gains hold only springs."""
    options = VDMOptions(alpha=0.3, joint_damping=0.2, limit_stiffness=7.0, damper="relative")
    model = make_vdm(robot, gains=VDMGains.stiff(), options=options)
    k = model.kernel
    assert (k.alpha, k.limit_stiffness, k.relative) == (0.3, 7.0, 1.0)
    np.testing.assert_array_equal(k.damping, np.full(robot.nv, 0.2))
    data = make_data(model, rest_pose(robot))
    np.testing.assert_array_equal(data.k_p, np.full(model.n_points, 150.0))
    np.testing.assert_array_equal(data.k_d, np.full(model.n_points, 6.0))
