"""The whole reach -> grasp -> hold -> move -> hold task in MuJoCo, with its success criteria."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.control.vdm import VDMGains, VDMOptions
from eigenmotion.errors import InputError
from eigenmotion.generate.hand import wrists_from_hands
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.robot.scene import BallParams, placed
from eigenmotion.sim.targets import minimum_jerk_targets
from eigenmotion.sim.task import (
    PHASES,
    GraspRamp,
    TaskCriteria,
    TaskParams,
    TaskTargets,
    evaluate_task,
    grasp_hold_gains,
    grasp_targets,
    paper_task_params,
    run_task,
    stiff_task_params,
)
from eigenmotion.sim.world import SQUEEZE_RADIUS, STIFF_SQUEEZE_RADIUS, TaskWorld
from eigenmotion.types import HAND_POINTS, Trajectory


@pytest.fixture(scope="module")
def result(robot):
    return run_task(robot, minimum_jerk_targets(robot))


@pytest.mark.slow
def test_task_succeeds(result):
    m = result.metrics
    assert m["success"], m
    assert not m["ball_dropped"]
    assert 5.0 <= m["grip_force_mean_N"] <= 9.0
    assert m["ball_path_rms_m"] <= 0.03
    assert m["hand_tracking_rms_m"] <= 0.02
    assert m["sim_time_s"] == pytest.approx(6.5)
    assert m["wall_time_s"] > 0


def _held_radius(targets: TaskTargets) -> float:
    """Half the distance between the hand centres (T + Pk) / 2 at the start of the move, m."""
    names = list(targets.move.point_names)
    pos = targets.move.positions[0]
    hand = {
        s: 0.5 * (pos[names.index(f"{s}_thumb")] + pos[names.index(f"{s}_pinky")]) for s in "lr"
    }
    return float(np.linalg.norm(hand["l"] - hand["r"]) / 2)


@pytest.mark.slow
def test_default_is_the_papers_squeeze(robot, result):
    """The default commands the paper's r_o = 0.05 m: hands 0.10 m inside the 0.15 m ball, and
    the grip comes from that penetration through α F_FT (docs/method.md §8)."""
    targets = minimum_jerk_targets(robot)
    names = list(targets.move.point_names)
    assert _held_radius(targets) == pytest.approx(0.05)
    assert _held_radius(
        minimum_jerk_targets(robot, world=TaskWorld(squeeze_radius=0.07))
    ) == pytest.approx(0.07)
    gains = TaskParams().hold_gains
    k_p, _ = gains.spring_gains(names)
    stiffness = {n: k for n, k in zip(names, k_p, strict=True)}
    # The paper-sized 45 N/m per hand, centred on the hand centre (thumb and pinky, no middle finger).
    assert stiffness["l_thumb"] + stiffness["l_middle"] + stiffness["l_pinky"] == pytest.approx(
        45.0
    )
    assert stiffness["l_thumb"] == stiffness["l_pinky"] and stiffness["l_middle"] == 0.0
    assert TaskParams().vdm_options.alpha == pytest.approx(0.6)
    # The criteria hold with margin against the 7 ± 2 N.
    m = result.metrics
    assert 6.0 <= m["grip_force_mean_N"] <= 8.0
    assert m["grip_force_min_N"] > 3.0  # the palms never let go while holding


@pytest.mark.slow
def test_method_uniform_gains_twist_the_hands(robot):
    """The paper-sized uniform 15 N/m on all three hand points at r_o = 0.05 m: the stiffness centre sits
    2 cm ahead of the palm contact and the hands twist; only the contacts' torsional friction keeps
    the ball from sliding between them (without it: the measured reason for
    :func:`grasp_hold_gains`, whose springs centred on the contact hold either way)."""
    targets = minimum_jerk_targets(robot, world=TaskWorld(squeeze_radius=0.05))
    frictionless = TaskWorld(ball=BallParams(torsional_friction=0.0))
    uniform = run_task(robot, targets, paper_task_params()).metrics
    twisted = run_task(robot, targets, paper_task_params(world=frictionless)).metrics
    centred = run_task(
        robot, targets, TaskParams(hold_gains=grasp_hold_gains(), world=frictionless)
    ).metrics
    assert 5.0 <= twisted["grip_force_mean_N"] <= 9.0  # the squeeze itself is right
    assert twisted["ball_path_rms_m"] > 0.03 and not twisted["success"]
    assert uniform["success"], uniform
    assert centred["success"] and centred["ball_path_rms_m"] < 0.5 * twisted["ball_path_rms_m"]


@pytest.mark.slow
def test_stiff_alternative_succeeds(robot):
    params = stiff_task_params()
    assert params.world.squeeze_radius == STIFF_SQUEEZE_RADIUS
    targets = minimum_jerk_targets(robot, world=params.world)
    m = run_task(robot, targets, params).metrics
    assert m["success"], m
    assert m["ball_path_rms_m"] < 0.03


@pytest.mark.slow
def test_task_log_is_consistent(robot, result):
    log = result.log
    n = len(log.times)
    assert log.targets.shape == (n, 10, 3) and log.q.shape == (n, robot.nv)
    assert log.wrist.shape == (n, 2, 6) and log.palm_contact.shape == (n, 2)
    assert set(np.unique(log.phase)) == set(range(len(PHASES)))
    assert np.all(np.diff(log.times) > 0)
    # The logged current points are the forward kinematics of the logged joint angles.
    k = n // 2
    np.testing.assert_allclose(
        log.points[k],
        point_positions(robot, robot.create_data(), log.q[k], log.point_names),
        atol=1e-12,
    )
    # Phases in order and of the scheduled lengths.
    for name, (start, end) in result.phase_times.items():
        times = log.times[log.mask(name)]
        assert start < times.min() and times.max() <= end + 1e-9
    # No contact during the reach, both palms on the ball while it is held.
    assert not log.palm_contact[log.mask("reach")].any()
    assert log.palm_contact[log.mask("move")].all(axis=1).mean() > 0.98
    # The left hand feels the ball push it to the left (+y) while squeezing.
    held = log.mask("hold")
    assert np.all(log.wrist[held, 0, 1] > 2.0) and np.all(log.wrist[held, 1, 1] < -2.0)
    # The ball went up with the hands and came back onto the stand.
    assert log.ball_position[log.mask("move"), 2].max() > placed(robot)[0].position[2] + 0.07
    np.testing.assert_allclose(log.ball_position[-1], placed(robot)[0].position, atol=0.03)


@pytest.mark.slow
def test_criteria_fail_when_violated(result):
    strict = TaskCriteria(grip_force=(20.0, 30.0))
    assert not evaluate_task(result.log, strict)["success"]
    assert not evaluate_task(result.log, TaskCriteria(ball_path_rms=1e-4))["success"]
    assert not evaluate_task(result.log, TaskCriteria(hand_tracking_rms=1e-5))["success"]


@pytest.mark.slow
def test_dropping_the_ball_is_detected(robot):
    targets = minimum_jerk_targets(
        robot, world=TaskWorld(squeeze_radius=0.2)
    )  # hands never close on the ball
    params = TaskParams(hold_time=0.2, final_hold_time=0.1)
    short = TaskTargets(
        targets.reach,
        Trajectory(targets.move.positions, targets.move.point_names, 1.0),
        GraspRamp(0.5),
    )
    metrics = run_task(robot, short, params).metrics
    assert metrics["ball_dropped"] and not metrics["success"]


def test_grasp_ramp_meets_both_ends(robot):
    targets = minimum_jerk_targets(robot)
    names = targets.reach.point_names
    end, start = targets.reach.positions[-1], targets.move.positions[0]
    ramp = grasp_targets(end, start, names, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(ramp[0], end, atol=1e-12)
    np.testing.assert_allclose(ramp[-1], start, atol=1e-12)

    # Half way the hand separation is half way between the two radii.
    def hand(side):
        return 0.5 * (ramp[1, names.index(f"{side}_thumb")] + ramp[1, names.index(f"{side}_pinky")])

    r0 = BallParams().radius + 0.05
    np.testing.assert_allclose(
        np.linalg.norm(hand("l") - hand("r")) / 2, 0.5 * (r0 + SQUEEZE_RADIUS), atol=1e-9
    )


def test_bad_targets(robot):
    targets = minimum_jerk_targets(robot)
    other = targets.move.select(targets.move.point_names[:5])
    with pytest.raises(InputError, match="same points"):
        TaskTargets(targets.reach, other)
    with pytest.raises(InputError, match="ramp"):
        TaskTargets(targets.reach, targets.move, GraspRamp(0.0))


@pytest.mark.slow
def test_task_with_generated_targets(robot):
    """Eigenmotion + EEA reach and object-frame eigenmotion move from the robot-scaled synthetic
    demonstrations (the generation module), run through the same task."""
    from eigenmotion import synthetic
    from eigenmotion.generate import (
        EigenMotion,
        ElbowElevationModel,
        HandOffsets,
        ObjectMotionModel,
    )
    from eigenmotion.prepare import ArmDimensions, scale_to_robot
    from eigenmotion.types import POINTS_OF_INTEREST

    dims = ArmDimensions(
        robot.link_lengths["upper_arm"],
        robot.link_lengths["forearm"],
        robot.link_lengths["shoulder_width"],
        np.array([0.0, 0.0, 0.40]),
    )
    lengths = {s: (dims.upper_arm, dims.forearm) for s in ("l", "r")}
    reach_set = scale_to_robot(synthetic.reaching_trials(seed=0), dims)
    move_set = scale_to_robot(synthetic.moving_trials(seed=0), dims)
    hands = [n for n in POINTS_OF_INTEREST if not n.endswith("elbow")]
    guide = minimum_jerk_targets(robot)  # only for the pre-grasp and post-grasp poses
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), hands)
    pre = guide.reach.select(hands).positions[-1]
    reach = EigenMotion.fit(reach_set, points=hands).generate(rest, pre, duration=1.5)
    reach = ElbowElevationModel.fit(reach_set).add_elbows(
        wrists_from_hands(reach, robot.wrist_offsets), lengths
    )
    post = guide.move.select(hands).positions[0]
    move = ObjectMotionModel.fit(move_set).generate(
        post, post, hands, radius=SQUEEZE_RADIUS, offsets=HandOffsets.robot(), duration=3.6
    )
    move = ElbowElevationModel.fit(move_set).add_elbows(
        wrists_from_hands(move, robot.wrist_offsets), lengths
    )
    targets = TaskTargets(reach.select(POINTS_OF_INTEREST), move.select(POINTS_OF_INTEREST))
    metrics = run_task(robot, targets).metrics
    assert metrics["success"], metrics


@pytest.mark.slow
def test_payload_compensation_removes_the_sag(robot):
    """Without removing the held ball's weight from the fed-back wrenches the soft hold springs
    let it sag (docs/method.md §7 feeds the whole F/T reading back); with it the ball sits higher and
    follows its path closer."""
    targets = minimum_jerk_targets(robot)
    off = run_task(robot, targets, TaskParams(payload_compensation=False))
    on = run_task(robot, targets, TaskParams(payload_compensation=True))
    move_off, move_on = off.log.mask("move"), on.log.mask("move")
    sag_off = np.mean(off.log.object_target[move_off, 2] - off.log.ball_position[move_off, 2])
    sag_on = np.mean(on.log.object_target[move_on, 2] - on.log.ball_position[move_on, 2])
    assert sag_off > 0.005 and abs(sag_on) < 0.7 * sag_off
    assert on.metrics["ball_path_rms_m"] < off.metrics["ball_path_rms_m"]
    assert on.metrics["success"]


def _short_reach(robot, params):
    """Reach-phase hand points ``(N, 6, 3)`` of a short task run with ``params``."""
    targets = minimum_jerk_targets(robot, reach_duration=0.4, move_duration=0.1, n_frames=21)
    short = dict(hold_time=0.02, final_hold_time=0.02, tare_steps=5, log_every=1)
    log = run_task(robot, targets, TaskParams(**short, **params)).log
    hands = [i for i, n in enumerate(log.point_names) if n.split("_", 1)[-1] in HAND_POINTS]
    return log.points[log.mask("reach")][:, hands]


def test_reach_uses_the_model_level_settings(robot):
    """The VDM of the reach is built with the task's model-level settings (here C₀): a reach run
    with heavy joint damping lags the default reach, and the reach springs are in use from the
    first step (the reach gains alone decide k_p and k_d)."""
    default = _short_reach(robot, {})
    options = VDMOptions(damper="relative", joint_damping=2.0)
    damped = _short_reach(robot, {"vdm_options": options})
    assert np.abs(damped - default).max() > 5e-3
    soft = _short_reach(robot, {"reach_gains": VDMGains.paper()})
    assert np.abs(soft - default).max() > 5e-3


def test_task_world_checks_the_squeeze_radius():
    with pytest.raises(InputError, match=r"squeeze_radius \(m\) must be in \(0, 5\]"):
        TaskWorld(squeeze_radius=0.0)
