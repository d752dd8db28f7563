"""Every numeric entry point refuses bad arguments with one InputError naming the argument.

Generation (EigenMotion fit / generate / generate_batch / predict_duration), the VDM (gains,
options, state, run-time gains), the rollouts (settle, track: durations, targets, reachability)
and the task (ball, world, phase durations, targets out of reach).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from eigenmotion import synthetic
from eigenmotion.control.rollout import settle, track
from eigenmotion.control.vdm import VDMGains, VDMOptions, make_data, make_vdm, set_gains
from eigenmotion.errors import InputError
from eigenmotion.generate import EigenMotion
from eigenmotion.robot.model import rest_pose
from eigenmotion.robot.reach import arm_reach, check_reachable
from eigenmotion.robot.scene import BallParams, SceneParams
from eigenmotion.sim.task import TaskParams, TaskTargets
from eigenmotion.sim.world import TaskWorld
from eigenmotion.types import Trajectory, TrialSet

POINTS = ["l_middle", "l_shoulder", "r_middle", "r_shoulder"]
NOT_NUMBERS = ["abc", None, {"a": 1}]


@pytest.fixture(scope="module")
def trials():
    return synthetic.reaching_trials(seed=0)


@pytest.fixture(scope="module")
def model(trials):
    return EigenMotion.fit(trials, points=POINTS)


@pytest.fixture(scope="module")
def ends(trials):
    return trials.select(POINTS).positions[13, [0, -1]]


def test_fit_refuses_empty_data(trials):
    with pytest.raises(InputError, match="points is empty"):
        EigenMotion.fit(trials, points=[])
    empty = TrialSet(np.zeros((0, 101, 4, 3)), tuple(POINTS), np.zeros(0))
    with pytest.raises(InputError, match="0 trials"):
        EigenMotion.fit(empty)
    with pytest.raises(InputError, match="no parameters"):
        EigenMotion.fit_parameters(np.zeros((6, 10, 0)), np.ones(6))
    with pytest.raises(InputError, match="durations must be finite"):
        EigenMotion.fit_parameters(np.zeros((6, 10, 2)), [1, 1, math.inf, 1, 1, 1])
    with pytest.raises(InputError, match=r"durations\[2\]"):
        EigenMotion.fit_parameters(np.zeros((6, 10, 2)), [1, 1, -1, 1, 1, 1])


@pytest.mark.parametrize("bad", [*NOT_NUMBERS, math.nan, math.inf, 1e300])
def test_generate_refuses_bad_start(model, ends, bad):
    start, goal = ends
    value = np.full_like(start, bad) if isinstance(bad, float) else bad
    with pytest.raises(InputError, match="start"):
        model.generate(value, goal)


@pytest.mark.parametrize("duration", [math.inf, math.nan, 0.0, -1.0, 1e-300, 1e9, "1"])
def test_generate_refuses_bad_durations(model, ends, duration):
    with pytest.raises(InputError, match="duration"):
        model.generate(*ends, duration=duration)


def test_generate_batch_and_durations(model, ends):
    start, goal = ends
    with pytest.raises(InputError, match="empty"):
        model.generate_batch(np.zeros((0, 4, 3)), np.zeros((0, 4, 3)))
    with pytest.raises(InputError, match="starts must be finite"):
        model.generate_batch(start[None] * np.nan, goal[None])
    with pytest.raises(InputError, match=r"starts \(m\): values beyond 100"):
        model.generate_batch(start[None] * 1e200, goal[None])
    for bad in (start * np.nan, "abc"):
        with pytest.raises(InputError, match="start"):
            model.predict_duration(bad, goal)
    t = float(model.predict_duration(start, goal))
    assert 0 < t < 10
    motion = model.generate(start, goal)
    assert np.isfinite(motion.positions).all() and motion.duration == pytest.approx(t)


@pytest.mark.parametrize(
    ("overrides", "name"),
    [
        ({"alpha": 1e9}, "alpha"),
        ({"alpha": -5.0}, "alpha"),
        ({"alpha": 1.0}, "alpha"),
        ({"alpha": math.nan}, "alpha"),
        ({"dt": math.inf}, "dt"),
        ({"dt": 0.0}, "dt"),
        ({"inertia_scale": -1.0}, "inertia_scale"),
        ({"limit_margin": 10.0}, "limit_margin"),
        ({"joint_damping": -1.0}, "joint_damping"),
        ({"joint_damping": {"shoulder": math.nan}}, "joint_damping"),
    ],
)
def test_vdm_options_ranges(overrides, name):
    with pytest.raises(InputError, match=name):
        VDMOptions(**overrides)


def test_vdm_options_bounds_are_exact():
    assert VDMOptions(alpha=0.0).alpha == 0.0  # force feedback off
    assert VDMOptions(alpha=0.999).alpha == 0.999
    assert VDMOptions(dt=0.1).dt == 0.1


@pytest.mark.parametrize("bad", [-150.0, math.nan, math.inf, 1e7, "150"])
def test_vdm_gains_refuse_bad_values(bad):
    with pytest.raises(InputError, match="k_p"):
        VDMGains(k_p=bad)
    with pytest.raises(InputError, match="point_k_d"):
        VDMGains(point_k_d={"l_middle": bad})


def test_vdm_state_and_run_time_gains(robot):
    vdm = make_vdm(robot, ("l_middle", "r_middle"), VDMGains(), VDMOptions())
    q0 = rest_pose(robot)
    with pytest.raises(InputError, match=rf"q0 \(rad\) must have shape \({robot.nv},\)"):
        make_data(vdm, np.zeros(3))
    with pytest.raises(InputError, match="q0"):
        make_data(vdm, q0 * np.nan)
    data = make_data(vdm, q0)
    for k_p in (-150.0, math.nan, [1.0, 2.0, 3.0]):
        with pytest.raises(InputError, match="k_p"):
            set_gains(vdm, data, k_p, 3.0)
    set_gains(vdm, data, [100.0, 50.0], 3.0)
    np.testing.assert_array_equal(data.k_p, [100.0, 50.0])


def test_settle_refuses_bad_durations_and_targets(robot):
    q0 = rest_pose(robot)
    target = {"l_middle": np.array([0.3, 0.2, 0.1])}
    for duration in (-1.0, 0.0, math.inf, math.nan, 1e9):
        with pytest.raises(InputError, match="duration"):
            settle(robot, q0, target, duration=duration)
    with pytest.raises(InputError, match="l_middle"):
        settle(robot, q0, {"l_middle": [math.nan, 0.2, 0.1]}, duration=0.1)
    with pytest.raises(InputError, match="l_middle is unreachable"):
        settle(robot, q0, {"l_middle": np.array([5.0, 0.2, 0.1])}, duration=0.1)


def test_reach_bound_is_generous_but_finite(robot):
    shoulder, reach = arm_reach(robot, "l")
    lengths = robot.link_lengths
    assert reach > lengths["upper_arm"] + lengths["forearm"]
    assert reach < 2 * (lengths["upper_arm"] + lengths["forearm"]) + 1.0
    direction = np.array([1.0, 0.0, 0.0])
    check_reachable(robot, {"l_middle": shoulder + 0.99 * reach * direction})
    with pytest.raises(InputError, match="unreachable"):
        check_reachable(robot, {"l_middle": shoulder + 1.01 * reach * direction})


def test_track_refuses_a_too_short_motion(robot, model, ends):
    motion = model.generate(*ends)
    short = Trajectory(motion.positions, motion.point_names, 1e-6)
    with pytest.raises(InputError, match=r"targets.duration \(s\)"):
        track(robot, rest_pose(robot), short)


def test_ball_world_scene_and_task_parameters():
    for kwargs, name in (
        ({"mass": math.nan}, "mass"),
        ({"mass": -1.0}, "mass"),
        ({"radius": 0.0}, "radius"),
        ({"friction": math.inf}, "friction"),
        ({"position": (0.4, 0.0, math.nan)}, "position"),
    ):
        with pytest.raises(InputError, match=f"ball {name}"):
            BallParams(**kwargs)
    with pytest.raises(InputError, match="timestep"):
        SceneParams(timestep=math.inf)
    for r in (0.0, math.inf, math.nan):
        with pytest.raises(InputError, match="squeeze_radius"):
            TaskWorld(squeeze_radius=r)
    for name in ("hold_time", "final_hold_time", "gain_blend_time", "payload_ramp_time"):
        for bad in (math.inf, math.nan, -1.0):
            with pytest.raises(InputError, match=name):
                TaskParams(**{name: bad})
    with pytest.raises(InputError, match="log_every"):
        TaskParams(log_every=0)


def test_task_targets_refuse_bad_durations(model, ends):
    motion = model.generate(*ends)
    for bad in (1e-6, 5000.0):
        short = Trajectory(motion.positions, motion.point_names, bad)
        with pytest.raises(InputError, match="reach duration"):
            TaskTargets(reach=short, move=motion)
