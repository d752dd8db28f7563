"""Trajectory export: npz / csv / ROS 2 mcap round trips, and a generated motion replayed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.export import (
    JointTrajectory,
    read_csv,
    read_mcap,
    read_npz,
    write_all,
    write_npz,
)
from eigenmotion.robot.model import point_positions


def _trajectory(seed: int = 0, n: int = 3, big_t: int = 50) -> JointTrajectory:
    rng = np.random.default_rng(seed)
    t = np.arange(big_t) / 100.0
    q = np.cumsum(rng.normal(0.0, 0.01, (big_t, n)), axis=0)
    points = rng.normal(size=(big_t, 2, 3))
    return JointTrajectory.from_samples(t, q, [f"joint_{i}" for i in range(n)], points, ["a", "b"])


def test_round_trips_of_every_format(tmp_path):
    traj = _trajectory()
    files = write_all(traj, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "trajectory.csv",
        "trajectory.mcap",
        "trajectory.npz",
    ]
    back = read_npz(files["npz"])
    assert back.joint_names == traj.joint_names and back.point_names == traj.point_names
    np.testing.assert_array_equal(back.q, traj.q)
    np.testing.assert_array_equal(back.qd, traj.qd)
    np.testing.assert_array_equal(back.points, traj.points)
    assert back.fps == pytest.approx(100.0)
    names, t, q = read_csv(files["csv"])
    assert names == traj.joint_names
    np.testing.assert_array_equal(q, traj.q)  # repr() round-trips floats exactly
    np.testing.assert_array_equal(t, traj.t)
    names, t, q, qd = read_mcap(files["mcap"])
    assert names == traj.joint_names
    np.testing.assert_array_equal(q, traj.q)
    np.testing.assert_array_equal(qd, traj.qd)
    np.testing.assert_allclose(t, traj.t, atol=1e-9)  # nanosecond durations


def test_npz_has_no_pickled_objects(tmp_path):
    path = write_npz(_trajectory(), tmp_path / "x.npz")
    with np.load(path, allow_pickle=False) as z:
        assert z["joint_names"].dtype.kind == "U" and z["point_names"].dtype.kind == "U"
        assert z["t"].shape == (50,) and z["q"].shape == (50, 3) and z["points"].shape == (50, 2, 3)


def test_velocity_is_the_derivative_of_the_angles():
    t = np.linspace(0.0, 1.0, 201)
    q = np.stack([np.sin(2 * t), t**2], axis=1)
    traj = JointTrajectory.from_samples(t, q, ["a", "b"], np.zeros((201, 0, 3)), [])
    np.testing.assert_allclose(
        traj.qd[1:-1], np.stack([2 * np.cos(2 * t), 2 * t], 1)[1:-1], atol=1e-4
    )


def test_bad_trajectories():
    with pytest.raises(InputError, match="increase"):
        JointTrajectory.from_samples(
            np.array([0.0, 0.0]), np.zeros((2, 1)), ["a"], np.zeros((2, 0, 3)), []
        )
    with pytest.raises(InputError, match="q and qd"):
        JointTrajectory(
            np.zeros(2), np.zeros((2, 2)), np.zeros((2, 2)), ("a",), np.zeros((2, 0, 3)), (), 1.0
        )


@pytest.mark.slow
def test_generated_reach_replays_onto_its_targets(tmp_path, robot):
    """``eigenmotion generate --goal``: q within limits, and forward kinematics of q(t) puts the
    hands where the targets are; every file holds the same joints and angles."""
    from eigenmotion.cli import main

    rest = dict(
        zip(
            robot.point_names,
            point_positions(robot, robot.create_data(), robot.q_rest),
            strict=True,
        )
    )
    goal = {n: (rest[n] + [0.25, 0.0, 0.25]).tolist() for n in ("l_thumb", "l_middle", "l_pinky")}
    (tmp_path / "goal.json").write_text(json.dumps(goal))
    out = tmp_path / "out"
    assert main(["generate", "--goal", str(tmp_path / "goal.json"), "--out", str(out)]) == 0
    traj = read_npz(out / "trajectory.npz")
    assert traj.joint_names == robot.joint_names
    assert np.all(traj.q >= robot.q_min - 1e-9) and np.all(traj.q <= robot.q_max + 1e-9)
    data = robot.create_data()
    hands = [traj.point_names.index(n) for n in ("l_thumb", "l_middle", "l_pinky")]
    fk = np.array(
        [point_positions(robot, data, q, ["l_thumb", "l_middle", "l_pinky"]) for q in traj.q]
    )
    err = np.linalg.norm(fk - traj.points[:, hands], axis=-1)
    assert err.max() < 0.03 and np.sqrt(np.mean(err**2)) < 0.01
    np.testing.assert_allclose(
        fk[-1], np.array([goal[n] for n in ("l_thumb", "l_middle", "l_pinky")]), atol=0.02
    )
    names, _, q_csv = read_csv(out / "trajectory.csv")
    names_mcap, _, q_mcap, _ = read_mcap(out / "trajectory.mcap")
    assert names == names_mcap == traj.joint_names
    np.testing.assert_array_equal(q_csv, traj.q)
    np.testing.assert_array_equal(q_mcap, traj.q)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["task"] == "reach" and summary["samples"] == len(traj.t)


def test_task_log_resampled_at_fps():
    from types import SimpleNamespace

    times = np.arange(1, 101) * 0.005
    q = np.stack([times, 2 * times], axis=1)
    targets = np.repeat(times[:, None, None], 3, axis=2)[:, :, :] * np.ones((1, 1, 3))
    log = SimpleNamespace(times=times, q=q, targets=targets, point_names=("a",))
    from eigenmotion.export import from_task_log

    traj = from_task_log(log, ["j0", "j1"], fps=50.0)
    np.testing.assert_allclose(np.diff(traj.t), 0.02)
    np.testing.assert_allclose(traj.q[:, 1], 2 * (traj.t + 0.005), atol=1e-12)
    np.testing.assert_allclose(traj.qd, [[1.0, 2.0]] * len(traj.t), atol=1e-9)
    assert traj.fps == pytest.approx(50.0)
