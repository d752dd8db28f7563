"""Target trajectories for the reach -> grasp -> move task (:class:`~eigenmotion.sim.task.TaskTargets`).

* :func:`task_targets`: from robot-scaled demonstrations (eigenmotion + elbow elevation model for
  the reach, the object-frame eigenmotion for the move), the library's default;
* :func:`minimum_jerk_targets`: from minimum-jerk hand paths, a stand-in that needs no data.

Both put the hands on the ball's sides, fingers forward and thumbs up, at the ball of the task
(:class:`~eigenmotion.robot.scene.BallParams`), and rebuild the held hands for the commanded
squeezing radius r_o.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from eigenmotion.errors import InputError
from eigenmotion.generate import (
    HAND_POINT_NAMES,
    EigenMotion,
    ElbowElevationModel,
    HandOffsets,
    ObjectMotionModel,
    hands_from_object,
)
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.eigenmotion import EigenMotionOptions
from eigenmotion.generate.elbow import elbow_elevation_angle, elbow_position
from eigenmotion.generate.hand import wrists_from_hands
from eigenmotion.robot.model import RobotModel, hand_pose, point_positions, rest_pose
from eigenmotion.sim.task import GraspRamp, TaskTargets
from eigenmotion.sim.world import TaskWorld
from eigenmotion.types import HAND_POINTS, POINTS_OF_INTEREST, Trajectory, TrialSet

#: The eight generated points of the paper (NOP = 24): hand triangles and shoulders.
EM_POINTS = tuple(n for n in POINTS_OF_INTEREST if not n.endswith("_elbow"))


def _lengths(robot: RobotModel) -> dict[str, tuple[float, float]]:
    lengths = (robot.link_lengths["upper_arm"], robot.link_lengths["forearm"])
    return {"l": lengths, "r": lengths}


def robot_hand_offsets(robot: RobotModel) -> HandOffsets:
    """The robot's hand points as object-frame offsets (at the grasp the hand frames are the
    object frame: fingers forward, thumbs up)."""
    rows = np.stack([robot.hand_points[p] for p in ("thumb", "middle", "pinky")])
    return HandOffsets(rows.copy(), rows.copy())


def grasp_pose(
    robot: RobotModel, centre: np.ndarray, radius: float
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Hand points around an object at ``centre`` with hand centres ``radius`` from it, plus the
    robot's rest shoulders: ``((8, 3) m, names)``."""
    hands = hands_from_object(
        np.asarray(centre, float), np.zeros(3), radius, robot_hand_offsets(robot)
    )
    shoulders = point_positions(
        robot, robot.create_data(), rest_pose(robot), ["l_shoulder", "r_shoulder"]
    )
    return np.concatenate([hands, shoulders]), (*HAND_POINT_NAMES, "l_shoulder", "r_shoulder")


def task_targets(
    robot: RobotModel,
    reach_trials: TrialSet,
    move_trials: TrialSet,
    world: TaskWorld | None = None,
    clearance: float = 0.05,
    npc: int = EigenMotionOptions.npc,
) -> TaskTargets:
    """Reach and move targets for the task from robot-scaled demonstrations (library defaults).

    Reach: eigenmotion fitted on every reaching trial, from the robot's rest points to the hands
    ``clearance`` off the ball's sides (fingers forward, thumbs up), duration from the learned
    duration model; move: the object-frame eigenmotion of the moving trials from and back to the
    hold pose with the hands rebuilt at the world's squeeze radius r_o. Elbows by the elbow
    elevation model with the robot's link lengths and wrists. ``world`` (default
    :class:`TaskWorld`) is the one the task will simulate: its ball and r_o.
    """
    world = world or TaskWorld()
    ball, squeeze_radius = world.ball, world.squeeze_radius
    rest_q = rest_pose(robot)
    rest = point_positions(robot, robot.create_data(), rest_q, EM_POINTS)
    pre, pre_names = grasp_pose(robot, ball.position, ball.radius + clearance)
    pre = np.array([pre[pre_names.index(n)] for n in EM_POINTS])
    reach = EigenMotion.fit(reach_trials, points=EM_POINTS, npc=npc).generate(rest, pre)
    lengths = _lengths(robot)
    reach = ElbowElevationModel.fit(reach_trials).add_elbows(
        wrists_from_hands(reach, robot.wrist_offset), lengths
    )
    hold, hold_names = grasp_pose(robot, ball.position, squeeze_radius)
    move_model = ObjectMotionModel.fit(move_trials, npc=npc)
    move = move_model.generate(
        hold, hold, hold_names, radius=squeeze_radius, offsets=robot_hand_offsets(robot)
    )
    move = ElbowElevationModel.fit(move_trials).add_elbows(
        wrists_from_hands(move, robot.wrist_offset), lengths
    )
    names = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    return TaskTargets(reach.select(names), move.select(names))


def minimum_jerk_targets(
    robot: RobotModel,
    world: TaskWorld | None = None,
    reach_duration: float = 1.5,
    move_duration: float = 3.0,
    clearance: float = 0.05,
    move_amplitude: tuple[float, float, float] = (0.0, 0.08, 0.10),
    grasp_eea: float = np.deg2rad(25.0),
    bulge: float = 0.04,
    n_frames: int = 101,
    ramp: GraspRamp | None = None,
) -> TaskTargets:
    """Task targets from minimum-jerk hand paths (a stand-in for eigenmotion + EEA).

    Reach: each hand centre moves from its rest position to the ball's side at
    ``radius + clearance`` along a minimum-jerk path bulging ``bulge`` m outward, its orientation
    slerps from the rest orientation to fingers forward / thumb up with the same profile, and the
    hand points follow rigidly; elbows from the link lengths with the elbow elevation angle going
    from its rest value to ``grasp_eea``; shoulders fixed. Move: the ball centre traces the closed
    loop ``(a_x sin 2πs, a_y sin 2πs, a_z (1 − cos 2πs) / 2)`` (s minimum jerk in time, up first)
    with hands rebuilt at the world's squeeze radius r_o and the same elbow angle. ``world``
    (default :class:`TaskWorld`) gives the ball and r_o.
    """
    world = world or TaskWorld()
    ball, squeeze_radius = world.ball, world.squeeze_radius
    names = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    if len(names) != 10 or not robot.hand_points or set(robot.hands) != {"l", "r"}:
        raise InputError("minimum_jerk_targets needs a two-handed robot with the ten points")
    data = robot.create_data()
    q0 = rest_pose(robot)
    rest = dict(zip(robot.point_names, point_positions(robot, data, q0), strict=True))
    l_u, l_f = robot.link_lengths["upper_arm"], robot.link_lengths["forearm"]
    centre = np.asarray(ball.position, dtype=float)
    tau = np.linspace(0.0, 1.0, n_frames)
    b = minimum_jerk_profile(tau)

    def arm_points(side, hand_c, hand_r, eea):
        shoulder = np.broadcast_to(rest[f"{side}_shoulder"], hand_c.shape)
        pts = {
            f"{side}_{p}": hand_c + np.einsum("tij,j->ti", hand_r, robot.hand_points[p])
            for p in HAND_POINTS
        }
        wrist = hand_c + np.einsum("tij,j->ti", hand_r, robot.wrist_offset)
        pts[f"{side}_elbow"] = elbow_position(shoulder, wrist, eea, l_u, l_f, side)
        pts[f"{side}_shoulder"] = shoulder.copy()
        return pts

    reach_pts, move_pts = {}, {}
    s_move = minimum_jerk_profile(tau)
    loop = np.stack(
        [
            move_amplitude[0] * np.sin(2 * np.pi * s_move),
            move_amplitude[1] * np.sin(2 * np.pi * s_move),
            move_amplitude[2] * (1 - np.cos(2 * np.pi * s_move)) / 2,
        ],
        axis=-1,
    )
    for side, sign in (("l", 1.0), ("r", -1.0)):
        rot0, h0 = hand_pose(robot, data, q0, side)
        h1 = centre + [0.0, sign * (ball.radius + clearance), 0.0]
        out = np.array([0.0, sign, 0.0])
        hand_c = h0 + np.outer(b, h1 - h0) + np.outer(4 * b * (1 - b) * bulge, out)
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([rot0, np.eye(3)])))
        hand_r = slerp(b).as_matrix()
        wrist0 = h0 + rot0 @ robot.wrist_offset
        eea0 = float(
            elbow_elevation_angle(rest[f"{side}_shoulder"], rest[f"{side}_elbow"], wrist0, side)
        )
        reach_pts.update(arm_points(side, hand_c, hand_r, eea0 + (grasp_eea - eea0) * b))
        held_c = centre + loop + [0.0, sign * squeeze_radius, 0.0]
        eye = np.broadcast_to(np.eye(3), (n_frames, 3, 3))
        move_pts.update(arm_points(side, held_c, eye, np.full(n_frames, grasp_eea)))
    # Start the reach exactly at the robot's rest points.
    for n in names:
        reach_pts[n] = reach_pts[n] + (rest[n] - reach_pts[n][0]) * (1 - b)[:, None]
    reach = Trajectory(
        np.stack([reach_pts[n] for n in names], axis=1),
        names,
        reach_duration,
        dataset="minimum-jerk reach",
    )
    move = Trajectory(
        np.stack([move_pts[n] for n in names], axis=1),
        names,
        move_duration,
        dataset="minimum-jerk move",
    )
    return TaskTargets(reach, move, ramp or GraspRamp())
