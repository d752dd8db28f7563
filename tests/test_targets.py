"""Task targets: eigenmotion targets from demonstrations and minimum-jerk targets, around the
task's ball."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion import synthetic
from eigenmotion.errors import InputError
from eigenmotion.generate.rotations import rpy_to_rotation
from eigenmotion.prepare import robot_scaled
from eigenmotion.robot.model import point_positions, rest_pose
from eigenmotion.robot.scene import BallParams, placed
from eigenmotion.sim.targets import (
    EM_POINTS,
    GRASP_PITCHES,
    fit_task_models,
    grasp_pose,
    grasp_shoulders,
    minimum_jerk_targets,
    task_targets,
)
from eigenmotion.sim.task import object_centre
from eigenmotion.sim.world import TaskWorld

#: A ball that is not the default one: 4 cm further forward, 3 cm higher, smaller.
BALL = BallParams(radius=0.12, position=(0.44, 0.0, 0.23))


def _hand_centres(positions: np.ndarray, names) -> np.ndarray:
    names = list(names)
    return np.stack(
        [
            0.5 * (positions[names.index(f"{s}_thumb")] + positions[names.index(f"{s}_pinky")])
            for s in "lr"
        ]
    )


def test_grasp_pose_puts_the_hand_centres_radius_off_the_centre(robot) -> None:
    centre = np.array(BALL.position)
    pose, names = grasp_pose(robot, centre, 0.2)
    hands = _hand_centres(pose, names)
    np.testing.assert_allclose(hands.mean(axis=0), centre, atol=1e-12)
    np.testing.assert_allclose(hands[0] - hands[1], [0.0, 0.4, 0.0], atol=1e-12)
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), ["l_shoulder"])[0]
    np.testing.assert_allclose(pose[names.index("l_shoulder")], rest)


@pytest.mark.parametrize("pitch", [-0.5, 0.3])
def test_grasp_pose_pitch_turns_the_hands_about_the_grip_axis(robot, pitch: float) -> None:
    centre = np.array(BALL.position)
    flat, names = grasp_pose(robot, centre, 0.2)
    turned, _ = grasp_pose(robot, centre, 0.2, pitch=pitch)
    np.testing.assert_allclose(_hand_centres(turned, names), _hand_centres(flat, names), atol=1e-12)
    turn = rpy_to_rotation(np.array([0.0, pitch, 0.0]))
    for side in "lr":
        mid = 0.5 * (flat[names.index(f"{side}_thumb")] + flat[names.index(f"{side}_pinky")])
        for point in ("thumb", "middle", "pinky"):
            i = names.index(f"{side}_{point}")
            np.testing.assert_allclose(turned[i] - mid, turn @ (flat[i] - mid), atol=1e-12)
        # negative pitch tilts the fingers up, positive down
        i = names.index(f"{side}_middle")
        assert np.sign(turned[i, 2] - flat[i, 2]) == -np.sign(pitch)
    # the shoulders are those of the grasp posture at that pitch
    np.testing.assert_allclose(turned[-2:], grasp_shoulders(robot, centre, 0.2, pitch))


@pytest.mark.parametrize("ball", [BallParams(), BALL])
def test_task_targets_follow_the_ball(robot, ball: BallParams) -> None:
    reach = robot_scaled(robot, synthetic.reaching_trials(0, n_frames=31))
    move = robot_scaled(robot, synthetic.moving_trials(0, n_frames=31))
    world = TaskWorld(ball=ball, squeeze_radius=0.06)
    targets = task_targets(robot, reach, move, world=world, clearance=0.05, npc=3)
    ball = world.for_robot(robot).ball  # the default ball is placed from the robot's reach
    names = targets.reach.point_names
    generated = list(EM_POINTS)  # hands and shoulders; the elbows come from the elbow model
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), generated)
    np.testing.assert_allclose(targets.reach.select(generated).positions[0], rest, atol=1e-9)
    # Every point, the modelled elbows too, starts at the robot's rest point.
    all_rest = point_positions(robot, robot.create_data(), rest_pose(robot), names)
    np.testing.assert_allclose(targets.reach.positions[0], all_rest, atol=1e-9)
    end = _hand_centres(targets.reach.positions[-1], names)
    np.testing.assert_allclose(end.mean(axis=0), ball.position, atol=1e-9)
    assert np.linalg.norm(end[0] - end[1]) / 2 == pytest.approx(ball.radius + 0.05)
    held = _hand_centres(targets.move.positions[0], names)
    np.testing.assert_allclose(held.mean(axis=0), ball.position, atol=1e-9)
    assert np.linalg.norm(held[0] - held[1]) / 2 == pytest.approx(0.06)


def test_minimum_jerk_targets_geometry(robot):
    targets = minimum_jerk_targets(robot)
    names = targets.reach.point_names
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), names)
    np.testing.assert_allclose(targets.reach.positions[0], rest, atol=1e-12)
    np.testing.assert_allclose(targets.move.positions[0], targets.move.positions[-1], atol=1e-12)
    centre = np.array(placed(robot)[0].position)
    np.testing.assert_allclose(object_centre(targets.move.positions[0], names), centre, atol=1e-12)
    # Elbows at link lengths from the shoulders and from the wrists.
    l_u = robot.link_lengths["upper_arm"]
    for traj in (targets.reach, targets.move):
        s = traj.point("l_shoulder")
        e = traj.point("l_elbow")
        np.testing.assert_allclose(np.linalg.norm(e - s, axis=1), l_u, atol=1e-9)


def test_minimum_jerk_targets_follow_the_ball(robot) -> None:
    targets = minimum_jerk_targets(robot, world=TaskWorld(ball=BALL))
    names = targets.move.point_names
    np.testing.assert_allclose(
        object_centre(targets.move.positions[0], names), BALL.position, atol=1e-12
    )
    end = _hand_centres(targets.reach.positions[-1], names)
    assert np.linalg.norm(end[0] - end[1]) / 2 == pytest.approx(BALL.radius + 0.05)


def test_prefitted_task_models_give_the_same_targets(robot) -> None:
    reach = robot_scaled(robot, synthetic.reaching_trials(0, n_frames=31))
    move = robot_scaled(robot, synthetic.moving_trials(0, n_frames=31))
    world = TaskWorld(ball=BALL, squeeze_radius=0.06)
    models = fit_task_models(reach, move, npc=3)
    fresh = task_targets(robot, reach, move, world=world, npc=3)
    reused = task_targets(robot, reach, move, world=world, models=models)
    for a, b in ((fresh.reach, reused.reach), (fresh.move, reused.move)):
        np.testing.assert_array_equal(a.positions, b.positions)
        assert a.duration == b.duration and a.point_names == b.point_names


#: A ball close to the chest and beside the right shoulder: the elbow model's left elbow puts the
#: wrist against its limits there (docs/method.md §6.6).
NEAR_BODY = BallParams(radius=0.18, position=(0.22, -0.17, 0.37))


@pytest.fixture(scope="module")
def models(robot):
    reach = robot_scaled(robot, synthetic.reaching_trials(seed=0))
    move = robot_scaled(robot, synthetic.moving_trials(seed=0))
    return reach, move, fit_task_models(reach, move)


def _targets(robot, models, ball, search=None, pitches=GRASP_PITCHES):
    reach, move, fitted = models
    return task_targets(
        robot,
        reach,
        move,
        TaskWorld(ball=ball),
        models=fitted,
        elbow_search=search,
        grasp_pitches=pitches,
    )


def test_feasible_elbows_move_an_infeasible_elbow_to_a_feasible_one(robot, models) -> None:
    from eigenmotion.robot.arm_posture import ElbowSearch, feasible_elbow
    from eigenmotion.sim.feasibility import grasp_posture

    plain = _targets(robot, models, NEAR_BODY, ElbowSearch(enabled=False))
    moved = _targets(robot, models, NEAR_BODY, pitches=(0.0,))
    posture = grasp_posture(robot, NEAR_BODY.position, NEAR_BODY.radius)
    hand = np.stack([moved.reach.point(f"l_{p}")[-1] for p in ("thumb", "middle", "pinky")])
    for targets, feasible in ((moved, True), (plain, False)):
        elbow = targets.reach.point("l_elbow")[-1]
        found = feasible_elbow(robot, posture, "l", hand, elbow)
        assert found is not None
        assert bool(np.linalg.norm(found.elbow - elbow) < 0.03) is feasible
    # only the elbows change; the reach still starts at the rest pose; links keep their length
    others = [i for i, n in enumerate(moved.reach.point_names) if not n.endswith("_elbow")]
    np.testing.assert_array_equal(
        moved.reach.positions[:, others], plain.reach.positions[:, others]
    )
    np.testing.assert_array_equal(moved.move.positions[:, others], plain.move.positions[:, others])
    np.testing.assert_allclose(moved.reach.positions[0], plain.reach.positions[0], atol=1e-12)
    end = moved.reach.positions[-1]
    names = list(moved.reach.point_names)
    upper = np.linalg.norm(end[names.index("l_elbow")] - end[names.index("l_shoulder")])
    assert upper == pytest.approx(robot.link_lengths["upper_arm"], abs=1e-9)


def test_feasible_elbows_keep_a_feasible_elbow(robot, models) -> None:
    from eigenmotion.robot.arm_posture import ElbowSearch

    ball = BallParams(radius=0.15, position=(0.40, 0.0, 0.25))
    plain = _targets(robot, models, ball, ElbowSearch(enabled=False))
    moved = _targets(robot, models, ball)
    assert moved.grasp_pitch == 0.0  # every searched frame has a posture: fingers forward
    for name in ("l_elbow", "r_elbow"):
        assert np.abs(moved.reach.point(name) - plain.reach.point(name)).max() < 0.01


#: A small ball close to the chest beside the left shoulder: fingers forward, the move takes the
#: hands where the arms have no posture 15° inside their limits (docs/method.md §6.6).
BESIDE_LEFT = BallParams(radius=0.121, position=(0.262, 0.063, 0.283))


def test_task_targets_pitch_the_grasp_where_fingers_forward_leave_frames_unmet(
    robot, models
) -> None:
    flat = _targets(robot, models, BESIDE_LEFT, pitches=(0.0,))
    chosen = _targets(robot, models, BESIDE_LEFT)
    assert flat.grasp_pitch == 0.0
    assert chosen.grasp_pitch == pytest.approx(np.deg2rad(-30.0))
    # the fingers point up at the grasp; the hand centres stay where they were
    names = list(chosen.reach.point_names)
    end, flat_end = chosen.reach.positions[-1], flat.reach.positions[-1]
    for side in "lr":
        i = names.index(f"{side}_middle")
        assert end[i, 2] > flat_end[i, 2] + 0.02
    np.testing.assert_allclose(_hand_centres(end, names), _hand_centres(flat_end, names), atol=1e-9)
    # the chosen pitch leaves fewer searched frames without a feasible posture
    from eigenmotion.sim.targets import _targets_at_pitch

    world = TaskWorld(ball=BESIDE_LEFT).for_robot(robot)

    def unmet(pitch: float) -> int:
        return _targets_at_pitch(robot, world, 0.05, models[2], None, None, pitch)[1]

    assert unmet(chosen.grasp_pitch) < unmet(0.0)


@pytest.mark.parametrize("pitches", [(), (0.0, 2.0), (float("nan"),)])
def test_task_targets_refuse_bad_pitches(robot, models, pitches) -> None:
    with pytest.raises(InputError, match="grasp_pitches"):
        _targets(robot, models, BALL, pitches=pitches)
