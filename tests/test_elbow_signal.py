"""Tests of the elbow elevation angle as a signal over the motion."""

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.generate import ElbowElevationModel, elbow_position, minimum_jerk
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.generate.elbow_signal import ElbowSignalModel
from eigenmotion.types import TrialSet, normalised_time

F = 41
NAMES = ("r_shoulder", "r_elbow", "r_wrist")


def goal_dependent_arms(seed: int, n: int) -> tuple[TrialSet, np.ndarray]:
    """Right-arm reaches whose elbow angle on the way depends on the goal, not only on the hand's
    current position; a per-trial start offset decays over the motion. Returns trials, angles."""
    rng = np.random.default_rng(seed)
    tau = normalised_time(F)
    shoulder = np.array([0.0, -0.2, 0.4])
    start = shoulder + np.array([0.05, -0.05, -0.45]) + rng.normal(0, 0.01, (n, 3))
    goal = shoulder + np.stack(
        [rng.uniform(0.25, 0.4, n), rng.uniform(-0.2, 0.2, n), rng.uniform(-0.15, 0.15, n)], 1
    )
    wrist = minimum_jerk(start[:, None], goal[:, None], F)[:, :, 0]
    offset = rng.normal(0, 0.15, n)
    angle = (
        0.3
        + 2.0 * (goal[:, 1:2] - shoulder[1]) * np.sin(np.pi * tau)
        + offset[:, None] * np.exp(-5 * tau)
    )
    sh = np.broadcast_to(shoulder, wrist.shape)
    elbow = elbow_position(sh, wrist, angle, 0.3, 0.28, "r")
    pos = np.stack([sh, elbow, wrist], axis=2)
    return TrialSet(pos, NAMES, np.ones(n), dataset="synthetic arms", synthetic=True), angle


def test_goal_dependence_and_start_offset_are_learned():
    train, _ = goal_dependent_arms(0, 40)
    test, angle = goal_dependent_arms(1, 20)
    model = ElbowSignalModel.fit(train)
    assert model.form != "paper" and model.start_correction
    new = np.sqrt(np.mean(model.angle_errors(test) ** 2))
    paper = np.sqrt(np.mean(model.paper.angle_errors(test) ** 2))
    assert new < 0.5 * paper
    err = model.angle_errors(test)[0]
    np.testing.assert_allclose(err[:, 0], 0.0, atol=1e-9)  # the start angle is known
    elbows = model.elbows(test.positions, test.point_names, "r", angle[:, 0])
    np.testing.assert_allclose(
        np.linalg.norm(elbows - test.positions[:, :, 0], axis=-1), 0.3, atol=1e-9
    )


def test_selection_uses_only_the_training_trials():
    """The model, its cross-validation scores and its predictions depend on the training
    trials alone: changing every other trial changes nothing."""
    trials, _ = goal_dependent_arms(2, 30)
    train = np.arange(0, 30, 2)
    a = ElbowSignalModel.fit(trials.subset(train))
    pos = trials.positions.copy()
    pos[1::2] += np.random.default_rng(3).normal(0, 0.05, pos[1::2].shape)
    changed = TrialSet(pos, NAMES, np.ones(30), synthetic=True)
    b = ElbowSignalModel.fit(changed.subset(train))
    assert a.cv_rms_deg == b.cv_rms_deg and (a.form, a.order, a.ridge) == (b.form, b.order, b.ridge)
    np.testing.assert_array_equal(a.coefficients, b.coefficients)
    # folds are whole trials: the chosen candidate's score is an out-of-trial error
    assert a.cv_rms_deg[a.key] == pytest.approx(min(a.cv_rms_deg.values()), rel=1e-9)


def test_paper_form_only_and_errors():
    trials, _ = goal_dependent_arms(4, 20)
    paper = ElbowElevationModel.fit(trials)
    model = ElbowSignalModel.fit(trials, forms=["paper"], paper=paper)
    assert model.form == "paper" and model.paper is paper
    with pytest.raises(InputError, match="unknown elbow form"):
        ElbowSignalModel.fit(trials, forms=["spline"])
    with pytest.raises(InputError, match="motions"):
        model.predict_angle(trials.positions[0, 0], NAMES, "r")


def hanging_start_arms(seed: int, n: int) -> TrialSet:
    """Right-arm reaches from a nearly straight hanging arm (wrist within 1 cm of straight below
    the shoulder, where the EEA is singular) whose elbow points back, down and out (a direction
    the arm never points along), further out for goals further out."""
    rng = np.random.default_rng(seed)
    shoulder = np.array([0.0, -0.2, 0.4])
    start = shoulder + np.array([0.0, 0.0, -0.55]) + rng.normal(0, 0.005, (n, 3))
    goal = shoulder + np.stack(
        [rng.uniform(0.3, 0.45, n), rng.uniform(-0.25, 0.1, n), rng.uniform(-0.2, 0.1, n)], 1
    )
    wrist = minimum_jerk(start[:, None], goal[:, None], F)[:, :, 0]
    sh = np.broadcast_to(shoulder, wrist.shape)
    back = np.array([-0.5, -0.3, -1.0]) + (goal[:, None] - shoulder)[..., 1:2] * np.array(
        [0.0, 1.0, 0.0]
    )
    v = wrist - sh
    nrm = v / np.linalg.norm(v, axis=-1, keepdims=True)
    e = back - (back * nrm).sum(-1, keepdims=True) * nrm  # elbow direction off the arm axis
    e /= np.linalg.norm(e, axis=-1, keepdims=True)
    d = np.linalg.norm(v, axis=-1)
    lu, lf = 0.3, 0.28
    a = (lu**2 - lf**2 + d**2) / (2 * d)
    elbow = sh + a[..., None] * nrm + np.sqrt(np.maximum(lu**2 - a**2, 0))[..., None] * e
    pos = np.stack([sh, elbow, wrist], axis=2)
    return TrialSet(pos, NAMES, np.ones(n), dataset="hanging arms", synthetic=True)


def test_direction_target_is_smooth_where_the_angle_is_singular():
    """From a hanging arm the angle swings with millimetres of hand motion; the elbow's direction
    does not, so its regression predicts the angle far better, and the start angle stays exact."""
    train, test = hanging_start_arms(5, 40), hanging_start_arms(6, 20)
    angle_model = ElbowSignalModel.fit(train, targets=["angle"])
    model = ElbowSignalModel.fit(train)
    assert model.target == "direction" and angle_model.target == "angle"
    err = model.angle_errors(test)[0]
    np.testing.assert_allclose(err[:, 0], 0.0, atol=1e-9)
    rms_dir = np.sqrt(np.mean(err**2))
    assert rms_dir < 0.5 * np.sqrt(np.mean(angle_model.angle_errors(test) ** 2))
    assert np.degrees(rms_dir) < 1.5  # about 0.7 degrees against 6.7 for the angle target
    both = ElbowSignalModel.fit(train, targets=["angle", "direction"])
    assert both.target == "direction"  # chosen by cross-validation when both are offered
    with pytest.raises(InputError, match="targets"):
        ElbowSignalModel.fit(train, targets=["swivel"])


def leaning_arms(seed: int, n: int) -> TrialSet:
    """Right-arm reaches during which the trunk leans by a per-trial amount that the hand's path
    relative to the shoulder does not show, and the elbow rises with the lean."""
    rng = np.random.default_rng(seed)
    m = minimum_jerk_profile(normalised_time(F))  # (F,) 0 -> 1
    shoulder0 = np.array([0.0, -0.2, 0.4])
    lean = rng.uniform(0.0, 0.25, n)
    direction = np.array([0.6, 0.0, -0.8])
    sh = shoulder0 + (lean[:, None] * m[None])[..., None] * direction  # (n, F, 3)
    start = np.array([0.05, -0.05, -0.45]) + rng.normal(0, 0.01, (n, 3))
    goal = np.stack([rng.uniform(0.3, 0.4, n), rng.uniform(-0.1, 0.1, n), np.zeros(n)], 1)
    rel = minimum_jerk(start[:, None], goal[:, None], F)[:, :, 0]
    wrist = sh + rel
    angle = 0.3 + 3.0 * lean[:, None] * m[None] + 0.5 * goal[:, 1:2] * m[None]
    elbow = elbow_position(sh, wrist, angle, 0.3, 0.28, "r")
    pos = np.stack([sh, elbow, wrist], axis=2)
    return TrialSet(pos, NAMES, np.ones(n), dataset="leaning arms", synthetic=True)


def test_trunk_motion_predicts_the_elbow():
    """Where the trunk's lean moves the elbow, only the trunk forms see it: cross-validation
    picks one, and it predicts held-out reaches far better than the hand-only forms."""
    train, test = leaning_arms(7, 40), leaning_arms(8, 20)
    hand_only = ElbowSignalModel.fit(train, forms=["paper", "path", "velocity"])
    model = ElbowSignalModel.fit(train)
    assert model.form in ("trunk", "trunk-linear")
    rms = np.sqrt(np.mean(model.angle_errors(test) ** 2))
    assert rms < 0.3 * np.sqrt(np.mean(hand_only.angle_errors(test) ** 2))
    np.testing.assert_allclose(model.angle_errors(test)[0][:, 0], 0.0, atol=1e-9)
    # a still trunk gives the trunk regressors nothing to add: the hand-only form is kept
    still, _ = goal_dependent_arms(9, 30)
    assert ElbowSignalModel.fit(still).form not in ("trunk", "trunk-linear")
    trunk_only = ElbowSignalModel.fit(still, forms=["trunk"])
    velocity = ElbowSignalModel.fit(still, forms=["velocity"])
    check, _ = goal_dependent_arms(10, 10)
    np.testing.assert_allclose(
        trunk_only.angle_errors(check), velocity.angle_errors(check), atol=1e-6
    )
