"""Target trajectories for the reach -> grasp -> move task (:class:`~eigenmotion.sim.task.TaskTargets`).

* :func:`task_targets`: from robot-scaled demonstrations (eigenmotion + elbow elevation model for
  the reach, the object-frame eigenmotion for the move), the library's default;
* :func:`minimum_jerk_targets`: from minimum-jerk hand paths, a stand-in that needs no data.

Both put the hands on the ball's sides, fingers forward and thumbs up (:func:`task_targets` may
pitch them about the grip axis where the arms cannot reach that grasp), at the ball of the task
(:class:`~eigenmotion.robot.scene.BallParams`), and rebuild the held hands for the commanded
squeezing radius r_o.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline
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
from eigenmotion.generate.elbow import elbow_elevation_angle, elbow_position, wrap
from eigenmotion.generate.hand import wrists_from_hands
from eigenmotion.robot.arm_posture import ElbowSearch, feasible_elbow
from eigenmotion.robot.model import RobotModel, hand_pose, point_positions, rest_pose
from eigenmotion.sim.feasibility import grasp_posture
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
    left, right = (
        np.stack([robot.hand_offsets[s][p] for p in ("thumb", "middle", "pinky")]) for s in "lr"
    )
    return HandOffsets(left, right)


def grasp_shoulders(
    robot: RobotModel, centre: np.ndarray, radius: float, pitch: float = 0.0
) -> np.ndarray:
    """The shoulders ``(2, 3)`` m (left, right) of the :func:`grasp_posture` for a ball of
    ``radius`` at ``centre`` (hands at ``pitch`` rad): the shoulder targets of the whole grasp,
    hold and move."""
    return _shoulders(robot, grasp_posture(robot, centre, radius, pitch))


def _shoulders(robot: RobotModel, posture: np.ndarray) -> np.ndarray:
    return point_positions(robot, robot.create_data(), posture, ["l_shoulder", "r_shoulder"])


def grasp_pose(
    robot: RobotModel,
    centre: np.ndarray,
    radius: float,
    shoulders: np.ndarray | None = None,
    pitch: float = 0.0,
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Hand points around an object at ``centre`` with hand centres ``radius`` from it, plus the
    ``shoulders`` ``(2, 3)`` (default :func:`grasp_shoulders` for a ball of ``radius``):
    ``((8, 3) m, names)``. ``pitch`` (rad) turns both hands about the grip axis (the line
    through the hand centres; 0: fingers forward and thumbs up, negative: fingers tilted up)."""
    hands = hands_from_object(
        np.asarray(centre, float), np.array([0.0, pitch, 0.0]), radius, robot_hand_offsets(robot)
    )
    if shoulders is None:
        shoulders = grasp_shoulders(robot, centre, radius, pitch)
    return np.concatenate([hands, shoulders]), (*HAND_POINT_NAMES, "l_shoulder", "r_shoulder")


class TaskModels(NamedTuple):
    """The models :func:`task_targets` fits on robot-scaled demonstrations: the reach's
    eigenmotion of the eight points and its elbow elevation model, the move's object-frame
    eigenmotion and its elbow elevation model."""

    reach: EigenMotion
    reach_elbow: ElbowElevationModel
    move: ObjectMotionModel
    move_elbow: ElbowElevationModel


def fit_task_models(
    reach_trials: TrialSet,
    move_trials: TrialSet,
    npc: int = EigenMotionOptions.npc,
    reach: EigenMotion | None = None,
) -> TaskModels:
    """Fit the :class:`TaskModels` once (``npc`` principal components; ``reach``: an eigenmotion
    of the eight points to use instead of fitting one)."""
    return TaskModels(
        reach or EigenMotion.fit(reach_trials, points=EM_POINTS, npc=npc),
        ElbowElevationModel.fit(reach_trials),
        ObjectMotionModel.fit(move_trials, npc=npc),
        ElbowElevationModel.fit(move_trials),
    )


#: The hands' pitches about the grip axis that :func:`task_targets` tries, rad, in order of
#: preference: fingers forward (the paper's grasp), then tilted 30° up.
GRASP_PITCHES = (0.0, np.deg2rad(-30.0))


def task_targets(
    robot: RobotModel,
    reach_trials: TrialSet,
    move_trials: TrialSet,
    world: TaskWorld | None = None,
    clearance: float = 0.05,
    npc: int = EigenMotionOptions.npc,
    reach_model: EigenMotion | None = None,
    models: TaskModels | None = None,
    elbow_search: ElbowSearch | None = None,
    grasp_pitches: Sequence[float] = GRASP_PITCHES,
) -> TaskTargets:
    """Reach and move targets for the task from robot-scaled demonstrations (library defaults).

    Reach: eigenmotion fitted on every reaching trial, from the robot's rest points to the hands
    ``clearance`` off the ball's sides (fingers forward, thumbs up), duration from the learned
    duration model (or ``reach_model``, an eigenmotion of the same eight points); move: the
    object-frame eigenmotion of the moving trials from and back to the hold pose with the hands
    rebuilt at the world's squeeze radius r_o. Elbows by the elbow elevation model with the
    robot's link lengths and wrists (during the move: of the hands at the ball's surface).
    ``world`` (default :class:`TaskWorld`, completed for the robot) is the one the task will
    simulate: its ball and r_o. ``models``: the four models already fitted on these trials
    (:func:`fit_task_models`, for many tasks on the same data); ``reach_model`` replaces its reach.
    The elbow angles are then moved to where the robot's joint limits allow them
    (:func:`feasible_elbows`, ``elbow_search``).

    A ball is held the same whatever the hands' turn about the grip axis, so the targets are
    made for each of ``grasp_pitches`` (rad, :func:`grasp_pose`) in turn until every searched
    frame has a posture inside the joint-limit margin; of those made, the first with the fewest
    frames without one is returned (docs/method.md §6.6).
    """
    pitches = [float(p) for p in grasp_pitches]
    if not pitches or not all(abs(p) < np.pi / 2 for p in pitches):
        raise InputError(
            f"grasp_pitches must be one or more angles in (-π/2, π/2) rad, got {pitches}"
        )
    world = (world or TaskWorld()).for_robot(robot)
    models = models or fit_task_models(reach_trials, move_trials, npc, reach_model)
    setting = (robot, world, clearance, models, reach_model, elbow_search)
    plans = []
    for pitch in pitches:
        plans.append(_targets_at_pitch(*setting, pitch))
        if plans[-1][1] == 0:
            break
    return min(plans, key=lambda plan: plan[1])[0]


def _targets_at_pitch(
    robot: RobotModel,
    world: TaskWorld,
    clearance: float,
    models: TaskModels,
    reach_model: EigenMotion | None,
    elbow_search: ElbowSearch | None,
    pitch: float,
) -> tuple[TaskTargets, int]:
    """:func:`task_targets` for the hands at ``pitch`` rad and its number of searched frames
    without a feasible posture."""
    ball, squeeze_radius = world.ball, world.squeeze_radius
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), EM_POINTS)
    posture = grasp_posture(robot, ball.position, ball.radius, pitch)
    shoulders = _shoulders(robot, posture)
    pre, pre_names = grasp_pose(robot, ball.position, ball.radius + clearance, shoulders, pitch)
    pre = np.array([pre[pre_names.index(n)] for n in EM_POINTS])
    reach = (reach_model or models.reach).generate(rest, pre)
    lengths = _lengths(robot)
    reach = models.reach_elbow.add_elbows(wrists_from_hands(reach, robot.wrist_offsets), lengths)
    move_model, elbow_model = models.move, models.move_elbow

    def held(radius: float) -> Trajectory:
        hold, hold_names = grasp_pose(robot, ball.position, radius, shoulders, pitch)
        move = move_model.generate(
            hold, hold, hold_names, radius=radius, offsets=robot_hand_offsets(robot)
        )
        return elbow_model.add_elbows(wrists_from_hands(move, robot.wrist_offsets), lengths)

    # Hands commanded at r_o; elbows from the hands at the ball's surface, where the squeezing
    # hands really are (elbows built for hands at r_o pull the arms inwards: on a small robot,
    # e.g. G1, they twist the hands off the ball).
    move = held(squeeze_radius)
    reach, at_surface, unmet = feasible_elbows(
        robot, reach, held(ball.radius), posture, elbow_search
    )
    elbows = [n for n in move.point_names if n.endswith("_elbow")]
    move = move.with_points(elbows, np.stack([at_surface.point(n) for n in elbows], axis=1))
    names = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    reach = _start_at_rest(robot, reach.select(names))
    return TaskTargets(reach, move.select(names), grasp_pitch=pitch), unmet


#: Largest change of the elbow-angle correction between two searched frames of the held motion,
#: rad: a larger one is a switch to another branch of the arm's postures and is left out.
MAX_CORRECTION_STEP = np.deg2rad(40.0)


class FeasibleMotions(NamedTuple):
    """What :func:`feasible_elbows` returns: the reach and held motions with their elbows
    corrected and ``unmet``, the number of searched frames (both arms) without a posture."""

    reach: Trajectory
    held: Trajectory
    unmet: int


def feasible_elbows(
    robot: RobotModel,
    reach: Trajectory,
    held: Trajectory,
    posture: np.ndarray,
    search: ElbowSearch | None = None,
    samples: int = 11,
) -> FeasibleMotions:
    """Reach and held motion with each arm's elbow elevation angle moved to postures the joint
    limits allow (docs/method.md §6.6), and the number of searched frames left without one.

    At the reach's end the angle becomes that of :func:`feasible_elbow` for the pre-grasp hand
    in the grasp ``posture``, blended in over the reach with the minimum-jerk profile. The held
    motion's angles are shifted by one constant to start where the reach ended, then corrected at
    ``samples`` evenly spaced frames (:func:`_corrections`) joined by a cubic spline with zero
    slope at both ends. Where no posture meets the hand the angle is kept. Elbows are rebuilt
    on each arm's circle with the robot's link lengths.

    Args:
        reach, held: motions with the shoulders, wrists, hand triangles and elbows of both arms
            (``held``: the hands on the object's surface).
        posture: ``(nq,)`` grasp posture, rad (its waist is held).
        samples: frames of the held motion searched.
    """
    if search is not None and not search.enabled:
        return FeasibleMotions(reach, held, 0)
    blend = minimum_jerk_profile(np.linspace(0.0, 1.0, reach.n_frames))
    frames = np.unique(np.linspace(0, held.n_frames - 1, max(samples, 2)).round().astype(int))
    sides = [s for s in robot.arms if s != "waist"]
    reach_elbows, held_elbows, unmet = [], [], 0
    for side in sides:
        lengths = _lengths(robot)[side]
        angle = _elbow_angle(reach, side)
        end = _corrections(
            robot, posture, side, reach, angle, [reach.n_frames - 1], lengths, search
        )
        angle = angle + (end[0] if np.isfinite(end[0]) else 0.0) * blend
        unmet += int(np.isnan(end).sum())
        reach_elbows.append(_elbows(reach, side, angle, lengths))
        held_angle = _elbow_angle(held, side)
        held_angle = held_angle + wrap(angle[-1] - held_angle[0])  # start where the reach ended
        found = _corrections(robot, posture, side, held, held_angle, frames, lengths, search)
        unmet += int(np.isnan(found).sum())
        held_angle = held_angle + _spline(found, frames, held.n_frames)
        held_elbows.append(_elbows(held, side, held_angle, lengths))
    names = [f"{s}_elbow" for s in sides]
    return FeasibleMotions(
        reach.with_points(names, np.stack(reach_elbows, axis=1)),
        held.with_points(names, np.stack(held_elbows, axis=1)),
        unmet,
    )


def _elbow_angle(motion: Trajectory, side: str) -> np.ndarray:
    """EEA ``(N,)`` rad of ``side`` over ``motion``."""
    sh, el, wr = (motion.point(f"{side}_{p}") for p in ("shoulder", "elbow", "wrist"))
    return elbow_elevation_angle(sh, el, wr, side)


def _elbows(
    motion: Trajectory, side: str, angle: np.ndarray, lengths: tuple[float, float]
) -> np.ndarray:
    """Elbows ``(N, 3)`` m of ``side`` at EEA ``angle`` on the arm circles of ``motion``."""
    sh, wr = motion.point(f"{side}_shoulder"), motion.point(f"{side}_wrist")
    return elbow_position(sh, wr, angle, *lengths, side)


def _corrections(
    robot: RobotModel,
    posture: np.ndarray,
    side: str,
    motion: Trajectory,
    angle: np.ndarray,
    frames: Sequence[int],
    lengths: tuple[float, float],
    search: ElbowSearch | None,
) -> np.ndarray:
    """Feasible minus wanted elbow angle ``(len(frames),)`` rad at ``frames`` of ``motion``, each
    search starting from the posture found before, unwrapped along the frames; NaN where no
    posture meets the hand or the correction would jump by more than
    :data:`MAX_CORRECTION_STEP` from the last one kept."""
    sh, wr = motion.point(f"{side}_shoulder"), motion.point(f"{side}_wrist")
    hands = np.stack([motion.point(f"{side}_{p}") for p in HAND_POINTS], axis=1)
    wanted = _elbows(motion, side, angle, lengths)
    out, q, last = np.full(len(frames), np.nan), posture, None
    for i, k in enumerate(frames):
        found = feasible_elbow(robot, q, side, hands[k], wanted[k], search)
        if found is None:
            continue
        change = float(wrap(elbow_elevation_angle(sh[k], found.elbow, wr[k], side) - angle[k]))
        if last is not None:
            if abs(wrap(change - last)) > MAX_CORRECTION_STEP:
                continue  # another swivel branch: the elbow would swing round to follow it
            change = last + float(wrap(change - last))
        out[i] = last = change
        q = found.q
    return out


def _spline(correction: np.ndarray, frames: np.ndarray, n_frames: int) -> np.ndarray:
    """The correction ``(n_frames,)`` rad from its values at ``frames`` joined by a clamped cubic
    spline (samples without a value left out; none: no correction)."""
    ok = np.isfinite(correction)
    if ok.sum() == 0:
        return np.zeros(n_frames)
    if ok.sum() == 1:
        return np.full(n_frames, correction[ok][0])
    spline = CubicSpline(np.asarray(frames)[ok], correction[ok], bc_type="clamped")
    return spline(np.clip(np.arange(n_frames), frames[ok][0], frames[ok][-1]))


def _start_at_rest(robot: RobotModel, reach: Trajectory) -> Trajectory:
    """``reach`` with each point's offset from the robot's rest point at the first frame faded
    out over the reach (minimum-jerk weight): the elbow model's start elbows need not be the
    robot's, and a jump there would kick the VDM."""
    rest = point_positions(robot, robot.create_data(), rest_pose(robot), reach.point_names)
    fade = 1.0 - minimum_jerk_profile(np.linspace(0.0, 1.0, reach.n_frames))
    positions = reach.positions + fade[:, None, None] * (rest - reach.positions[0])[None]
    return Trajectory(positions, reach.point_names, reach.duration, dataset=reach.dataset)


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
    from its rest value to ``grasp_eea``; shoulders from rest to those of the
    :func:`grasp_posture` with the same profile. Move: the ball centre traces the closed
    loop ``(a_x sin 2πs, a_y sin 2πs, a_z (1 − cos 2πs) / 2)`` (s minimum jerk in time, up first)
    with hands rebuilt at the world's squeeze radius r_o and the same elbow angle. ``world``
    (default :class:`TaskWorld`, completed for the robot) gives the ball and r_o.
    """
    world = (world or TaskWorld()).for_robot(robot)
    ball, squeeze_radius = world.ball, world.squeeze_radius
    names = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    if len(names) != 10 or set(robot.hand_offsets) != {"l", "r"}:
        raise InputError("minimum_jerk_targets needs a two-handed robot with the ten points")
    data = robot.create_data()
    q0 = rest_pose(robot)
    rest = dict(zip(robot.point_names, point_positions(robot, data, q0), strict=True))
    l_u, l_f = robot.link_lengths["upper_arm"], robot.link_lengths["forearm"]
    centre = np.asarray(ball.position, dtype=float)
    tau = np.linspace(0.0, 1.0, n_frames)
    b = minimum_jerk_profile(tau)

    lean = dict(zip(("l", "r"), grasp_shoulders(robot, centre, ball.radius), strict=True))

    def arm_points(side, hand_c, hand_r, eea, shoulder):
        pts = {
            f"{side}_{p}": hand_c + np.einsum("tij,j->ti", hand_r, robot.hand_offsets[side][p])
            for p in HAND_POINTS
        }
        wrist = hand_c + np.einsum("tij,j->ti", hand_r, robot.wrist_offsets[side])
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
        wrist0 = h0 + rot0 @ robot.wrist_offsets[side]
        eea0 = float(
            elbow_elevation_angle(rest[f"{side}_shoulder"], rest[f"{side}_elbow"], wrist0, side)
        )
        shoulder = rest[f"{side}_shoulder"] + np.outer(b, lean[side] - rest[f"{side}_shoulder"])
        reach_pts.update(arm_points(side, hand_c, hand_r, eea0 + (grasp_eea - eea0) * b, shoulder))
        held_c = centre + loop + [0.0, sign * squeeze_radius, 0.0]
        eye = np.broadcast_to(np.eye(3), (n_frames, 3, 3))
        still = np.broadcast_to(lean[side], held_c.shape)
        move_pts.update(arm_points(side, held_c, eye, np.full(n_frames, grasp_eea), still))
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
