"""The embedded synthetic data set: shape, determinism, rigid segments, boundary poses, labelling."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion import synthetic as syn
from eigenmotion.types import POINTS_OF_INTEREST


@pytest.fixture(scope="module")
def reach() -> list:
    return syn.reaching_recordings(seed=0)


@pytest.fixture(scope="module")
def move() -> list:
    return syn.moving_recordings(seed=0)


def test_shapes_and_rate(reach: list, move: list) -> None:
    assert len(reach) == 27 and len(move) == 20
    for rec in reach + move:
        assert rec.frame_rate == 120.0
        assert set(POINTS_OF_INTEREST) <= set(rec.point_names)
        assert {"l_wrist", "r_wrist"} <= set(rec.point_names)
        assert rec.positions.shape[1:] == (12, 3) and rec.n_samples > 60
        assert np.isfinite(rec.positions).all()
    trials = syn.reaching_trials(seed=0)
    assert trials.positions.shape == (27, 101, 12, 3)
    assert syn.moving_trials(seed=0).positions.shape == (20, 101, 12, 3)


def test_everything_is_labelled_synthetic(reach: list, move: list) -> None:
    for rec in reach + move:
        assert rec.synthetic and "synthetic" in rec.dataset and "synthetic" in rec.source
    for ts in (syn.reaching_trials(0), syn.moving_trials(0)):
        assert ts.synthetic and "synthetic" in ts.dataset


def test_deterministic_by_seed() -> None:
    a, b = syn.reaching_recordings(seed=5), syn.reaching_recordings(seed=5)
    c = syn.reaching_recordings(seed=6)
    assert all(np.array_equal(x.positions, y.positions) for x, y in zip(a, b, strict=True))
    assert not all(
        x.positions.shape == y.positions.shape and np.allclose(x.positions, y.positions)
        for x, y in zip(a, c, strict=True)
    )


def test_segment_lengths_constant_to_a_millimetre(reach: list, move: list) -> None:
    demo = syn.Demonstrator()
    for rec in reach + move:
        for s in "lr":
            p = {
                k: rec.point(f"{s}_{k}")
                for k in ("shoulder", "elbow", "wrist", "thumb", "pinky", "middle")
            }
            for a, b, length in [
                ("shoulder", "elbow", demo.upper_arm),
                ("elbow", "wrist", demo.forearm),
                ("thumb", "pinky", 2 * demo.hand_half_width),
                ("wrist", "middle", None),
            ]:
                d = np.linalg.norm(p[a] - p[b], axis=1)
                assert np.ptp(d) < 1e-3, (rec.source, s, a, b)
                if length is not None:
                    assert abs(d.mean() - length) < 1e-3
        width = np.linalg.norm(rec.point("l_shoulder") - rec.point("r_shoulder"), axis=1)
        assert np.ptp(width) < 1e-9


def test_reach_boundary_poses(reach: list) -> None:
    demo = syn.Demonstrator()
    for rec in reach:
        label = int(rec.labels[0])
        ball = rec.targets[label]
        for s, sign in (("l", 1), ("r", -1)):
            sh, wr = rec.point(f"{s}_shoulder"), rec.point(f"{s}_wrist")
            # start: arm hanging, wrist about a reach below the shoulder
            assert wr[0, 2] < sh[0, 2] - 0.45
            assert np.linalg.norm(wr[0, :2] - sh[0, :2]) < 0.12
            # end: hand centre on the ball's side, at the ball radius
            hand = 0.5 * (rec.point(f"{s}_thumb")[-1] + rec.point(f"{s}_pinky")[-1])
            assert np.allclose(hand, ball + sign * np.array([0, demo.ball_radius, 0]), atol=0.015)
            # at rest and at the goal the motion has stopped
            v = np.diff(rec.point(f"{s}_middle"), axis=0) * rec.frame_rate
            assert np.linalg.norm(v[0]) < 0.02 and np.linalg.norm(v[-1]) < 0.02
        # thumbs above pinkies at the grasp (both hands)
        assert rec.point("l_thumb")[-1, 2] > rec.point("l_pinky")[-1, 2]
        assert rec.point("r_thumb")[-1, 2] > rec.point("r_pinky")[-1, 2]


def test_reaches_are_not_straight_minimum_jerk(reach: list) -> None:
    """Curved paths, asymmetric speed, target-dependent elbow, trunk motion, left/right variability."""
    curv, peak, eea_end, trunk, lr = [], [], [], [], []
    for rec in reach:
        h = rec.point("l_wrist")
        chord = h[-1] - h[0]
        dev = np.linalg.norm(np.cross(h - h[0], chord), axis=1) / np.linalg.norm(chord)
        curv.append(dev.max() / np.linalg.norm(chord))
        speed = np.linalg.norm(np.diff(h, axis=0), axis=1)
        peak.append(np.argmax(speed) / speed.size)
        el, sh = rec.point("l_elbow")[-1], rec.point("l_shoulder")[-1]
        eea_end.append(el[2] - sh[2])
        trunk.append(np.linalg.norm(rec.point("l_shoulder")[-1] - rec.point("l_shoulder")[0]))
        lr.append(
            np.argmax(speed)
            - np.argmax(np.linalg.norm(np.diff(rec.point("r_middle"), axis=0), axis=1))
        )
    assert np.median(curv) > 0.05  # visibly curved (real ROAG wrists: 0.09-0.16)
    assert np.median(peak) < 0.47  # peak speed before mid-movement
    assert np.ptp(eea_end) > 0.1  # elbow height depends on the target
    assert max(trunk) > 0.05 and min(trunk) < max(trunk) / 2  # trunk moves, more for far targets
    assert np.std(lr) > 0  # left and right arms differ


def test_moving_is_a_closed_path_from_the_hold_pose(move: list) -> None:
    demo = syn.Demonstrator()
    for rec in move:
        for name in rec.point_names:
            p = rec.point(name)
            assert np.linalg.norm(p[-1] - p[0]) < 1e-9
        hl = 0.5 * (rec.point("l_thumb") + rec.point("l_pinky"))
        hr = 0.5 * (rec.point("r_thumb") + rec.point("r_pinky"))
        assert np.allclose(np.linalg.norm(hl - hr, axis=1), 2 * demo.ball_radius, atol=1e-9)
        centre = 0.5 * (hl + hr)
        assert np.ptp(centre[:, 1]) > 0.15 and np.ptp(centre[:, 2]) > 0.1


def test_grid_labels() -> None:
    grid = syn.grid_targets()
    assert grid.shape == (27, 3)
    assert np.allclose(grid[syn.CENTRE_LABEL - 1], syn.Demonstrator().grid_centre)
    corners = grid[np.array(syn.CORNER_LABELS) - 1]
    assert len(np.unique(corners, axis=0)) == 8
    assert np.allclose(corners.mean(axis=0), grid.mean(axis=0))
