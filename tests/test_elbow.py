"""Tests of the elbow elevation angle (METHOD §6): geometry, degenerate cases, response surface."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import InputError
from eigenmotion.generate import (
    ElbowElevationModel,
    elbow_elevation_angle,
    elbow_position,
)
from eigenmotion.generate.elbow import MIRROR, circle_frame, response_surface_features
from eigenmotion.types import Trajectory, TrialSet

LU, LF = 0.28, 0.25

vec = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=200, deadline=None)
@given(
    shoulder=vec,
    direction=vec,
    frac=st.floats(0.2, 0.97),
    angle=st.floats(-3.1, 3.1),
    side=st.sampled_from(["l", "r"]),
)
def test_angle_elbow_angle_round_trip_and_link_lengths(shoulder, direction, frac, angle, side):
    if np.linalg.norm(direction) < 1e-3:
        direction = np.array([0.3, 0.1, -1.0])
    lo, hi = abs(LU - LF) + 1e-3, LU + LF - 1e-3
    wrist = shoulder + (lo + frac * (hi - lo)) * direction / np.linalg.norm(direction)
    elbow = elbow_position(shoulder, wrist, angle, LU, LF, side)
    assert np.linalg.norm(elbow - shoulder) == pytest.approx(LU, abs=1e-9)
    assert np.linalg.norm(wrist - elbow) == pytest.approx(LF, abs=1e-9)
    assert elbow_elevation_angle(shoulder, elbow, wrist, side) == pytest.approx(angle, abs=1e-9)


def test_zero_is_lowest_and_positive_is_outward_for_both_arms():
    shoulder = np.zeros(3)
    wrist = np.array([0.4, 0.0, 0.0])  # arm straight forward
    for side, outward in (("l", 1.0), ("r", -1.0)):
        low = elbow_position(shoulder, wrist, 0.0, LU, LF, side)
        assert low[2] < 0 and abs(low[1]) < 1e-12
        out = elbow_position(shoulder, wrist, np.pi / 2, LU, LF, side)
        assert np.sign(out[1]) == outward and abs(out[2]) < 1e-12


@settings(max_examples=50, deadline=None)
@given(shoulder=vec, elbow=vec, wrist=vec)
def test_mirrored_right_arm_has_the_left_arm_angle(shoulder, elbow, wrist):
    right = elbow_elevation_angle(shoulder, elbow, wrist, "r")
    left = elbow_elevation_angle(shoulder * MIRROR, elbow * MIRROR, wrist * MIRROR, "l")
    assert np.isfinite(right)
    assert np.cos(right - left) == pytest.approx(1.0, abs=1e-9)


def test_degenerate_geometry_never_nan():
    s = np.zeros(3)
    below = np.array([0.0, 0.0, -0.45])
    cases = [
        (below, "wrist straight below"),
        (np.array([0.0, 0.0, 0.45]), "wrist straight above"),
        (np.array([2.0, 0.5, 0.0]), "out of reach"),
        (np.zeros(3), "wrist at the shoulder"),
        (np.array([0.0, 0.0, -0.01]), "closer than |lu - lf|"),
    ]
    for wrist, what in cases:
        for side in ("l", "r"):
            n, u, w, _ = circle_frame(s, wrist, side)
            assert np.isfinite(np.concatenate([n, u, w])).all(), what
            elbow = elbow_position(s, wrist, 0.7, LU, LF, side)
            assert np.isfinite(elbow).all(), what
            assert np.linalg.norm(elbow - s) == pytest.approx(LU, abs=1e-9), what
            assert np.isfinite(elbow_elevation_angle(s, elbow, wrist, side)), what
    # straight below: the fallback reference g' = (-1, 0, 0) puts angle 0 behind the arm
    elbow = elbow_position(s, below, 0.0, LU, LF, "l")
    assert elbow[0] < 0
    # out of reach: the elbow lies on the line to the wrist, 1 mm short of full stretch
    far = np.array([2.0, 0.5, 0.0])
    elbow = elbow_position(s, far, 0.3, LU, LF, "r")
    n = far / np.linalg.norm(far)
    assert np.linalg.norm(np.cross(elbow, n)) < 0.02
    with pytest.raises(InputError, match="link lengths"):
        elbow_position(s, far, 0.0, 0.0, LF, "l")
    with pytest.raises(InputError, match="side"):
        elbow_elevation_angle(s, s, far, "x")


def synthetic_arms(seed: int, n: int = 12, f: int = 41, hands: bool = False) -> TrialSet:
    """Both arms; the true EEA is a known quadratic of the (mirrored) wrist position."""
    rng = np.random.default_rng(seed)
    names = ["l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist"]
    pos = np.zeros((n, f, 6, 3))
    tau = np.linspace(0, 1, f)[:, None]
    for side, k, y0 in (("l", 0, 0.2), ("r", 3, -0.2)):
        shoulder = np.array([0.0, y0, 0.4])
        start = shoulder + np.array([0.0, 0.0, -0.45])
        goals = shoulder + rng.uniform([0.2, -0.2, -0.3], [0.45, 0.2, 0.1], (n, 3))
        wrist = start + (goals - start)[:, None] * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
        rel = (wrist - shoulder) * (MIRROR if side == "r" else 1.0)
        angle = 0.3 + 1.2 * rel[..., 0] - 0.8 * rel[..., 1] ** 2 + 0.5 * rel[..., 0] * rel[..., 2]
        pos[:, :, k] = shoulder
        pos[:, :, k + 1] = elbow_position(shoulder, wrist, angle, LU, LF, side)
        pos[:, :, k + 2] = wrist
    return TrialSet(pos, names, np.ones(n), dataset="synthetic arms", synthetic=True)


def test_response_surface_recovers_a_quadratic_and_rebuilds_elbows():
    trials = synthetic_arms(0)
    m = ElbowElevationModel.fit(trials, order=2)
    assert m.sides == ("l", "r") and m.end_point == "wrist" and not m.orientation
    assert m.fit_rms_deg < 1e-6 and m.fit_r2 > 0.999999
    assert m.link_lengths["l"] == pytest.approx((LU, LF), abs=1e-9)
    test = synthetic_arms(1, n=3)
    assert np.abs(m.angle_errors(test)).max() < 1e-8
    traj = Trajectory(
        test.positions[0][:, [0, 2, 3, 5]], ("l_shoulder", "l_wrist", "r_shoulder", "r_wrist"), 1.0
    )
    with_elbows = m.add_elbows(traj)
    np.testing.assert_allclose(with_elbows.point("l_elbow"), test.point("l_elbow")[0], atol=1e-8)
    np.testing.assert_allclose(with_elbows.point("r_elbow"), test.point("r_elbow")[0], atol=1e-8)
    assert len(response_surface_features(np.zeros((1, 3)), 2)[0]) == 10
    assert len(response_surface_features(np.zeros((1, 6)), 2)[0]) == 28


def test_hand_triangle_data_uses_orientation():
    trials = synthetic_arms(2)
    # add a rigid hand triangle around each wrist: centre = wrist, fingers forward
    extra, names = [], list(trials.point_names)
    for side in ("l", "r"):
        w = trials.point(f"{side}_wrist")
        extra += [w + [0, 0, 0.04], w + [0.06, 0, 0], w - [0, 0, 0.04]]
        names += [f"{side}_thumb", f"{side}_middle", f"{side}_pinky"]
    pos = np.concatenate([trials.positions, np.stack(extra, axis=2)], axis=2)
    ten = TrialSet(pos, names, trials.durations).select(
        [n for n in names if not n.endswith("wrist")]
    )
    m = ElbowElevationModel.fit(ten)
    assert m.end_point == "hand" and m.orientation
    assert m.fit_rms_deg < 0.5
    with pytest.raises(InputError, match="orientation=True"):
        ElbowElevationModel.fit(trials, orientation=True)
    with pytest.raises(InputError, match="elbow model needs"):
        ElbowElevationModel.fit(trials.select(["l_shoulder", "l_wrist"]))


@pytest.mark.slow
def test_roag_held_out_elbow_elevation_error(roag_files, record_property):
    files = roag_files
    from eigenmotion.io.roag import load_roag_trials

    deg, elbow_cm, fit_deg = [], [], []
    for path in files[:2]:
        trials = load_roag_trials(path)
        for t in range(49):
            m = ElbowElevationModel.fit(trials.subset(np.delete(np.arange(49), t)))
            test = trials.subset([t])
            deg.append(np.degrees(np.sqrt(np.mean(m.angle_errors(test) ** 2))))
            elbow = m.elbows(test.positions[0], test.point_names, "r")
            elbow_cm.append(
                100 * np.sqrt(np.mean(np.sum((elbow - test.point("r_elbow")[0]) ** 2, -1)))
            )
            fit_deg.append(m.fit_rms_deg)
    med = float(np.median(deg))
    record_property("roag_eea_heldout_median_deg", med)
    print(
        f"ROAG p01-p02 leave-one-target-out ({len(deg)} tests): EEA error RMS median {med:.2f} deg "
        f"(mean {np.mean(deg):.2f}), elbow position RMS median {np.median(elbow_cm):.2f} cm, "
        f"training fit RMS {np.mean(fit_deg):.2f} deg; Kim et al. (TBME 2012) report < 5 deg "
        "for swivel-angle prediction"
    )
    assert 3.0 < med < 15.0  # what is true here: well above Kim et al.'s < 5 deg
    assert np.median(elbow_cm) < 6.0
