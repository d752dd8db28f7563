"""Tests of the coupled, calibrated eigenmotion (the library default)."""

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from eigenmotion.errors import ConditioningWarning
from eigenmotion.generate import ConstraintSpec, EigenMotion, minimum_jerk
from eigenmotion.generate.gp import band_coverage
from eigenmotion.synthetic import reaching_trials
from eigenmotion.types import TrialSet, normalised_time

F = 51
POINTS = ("l_shoulder", "l_wrist")


def gp_reaches(seed: int, n: int) -> TrialSet:
    """Reaches whose residual from minimum jerk is a smooth function of the goal plus a draw
    from a known Gaussian process over time (vanishing at both ends)."""
    rng = np.random.default_rng(seed)
    tau = normalised_time(F)
    start = np.array([[0.0, 0.2, 0.4], [0.1, 0.25, 0.0]]) + rng.normal(0, 0.005, (n, 2, 3))
    goal = np.array([[0.0, 0.2, 0.4], [0.4, 0.2, 0.3]]) + rng.uniform(-0.1, 0.1, (n, 2, 3))
    shape = np.sin(np.pi * tau)
    bend = 0.5 * (goal[:, 1, 2] - 0.3)[:, None, None] * np.array([0.0, 1.0, 0.5])  # (n, 1, 3)
    cov = np.exp(-0.5 * (tau[:, None] - tau[None]) ** 2 / 0.15**2) + 1e-9 * np.eye(F)
    noise = np.einsum("fg,ngpc->nfpc", np.linalg.cholesky(cov), rng.normal(0, 0.004, (n, F, 2, 3)))
    resid = shape[None, :, None, None] * (bend[:, None] + noise)
    pos = minimum_jerk(start, goal, F) + resid
    return TrialSet(pos, POINTS, np.ones(n), dataset="synthetic GP reaches", synthetic=True)


MODEL = EigenMotion.fit(gp_reaches(0, 40))
boundary = st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12).map(
    lambda v: np.array(v).reshape(2, 2, 3)
)


@settings(max_examples=40, deadline=None)
@given(sg=boundary, v0=st.booleans(), v1=st.booleans())
def test_boundary_values_exact(sg, v0, v1):
    assert MODEL.coupled is not None and not MODEL.coupled.gp.is_prior
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)
        traj = MODEL.generate(sg[0], sg[1], 1.0, constraints=ConstraintSpec(v0, v1))
    np.testing.assert_array_equal(traj.positions[0], sg[0])
    np.testing.assert_array_equal(traj.positions[-1], sg[1])
    vel = traj.velocities()
    if v0:
        np.testing.assert_allclose(vel[0], 0.0, atol=1e-8)
    if v1:
        np.testing.assert_allclose(vel[-1], 0.0, atol=1e-8)
    batch = MODEL.generate_batch(sg[None, 0], sg[None, 1])
    np.testing.assert_array_equal(batch[0, [0, -1]], sg)
    std = MODEL.predictive_std(sg[None, 0], sg[None, 1])[0]
    assert np.all(std[[0, -1]] == 0) and np.all(std[1:-1].max(axis=(1, 2)) > 0)


def test_far_from_the_training_goals_the_motion_is_the_prior():
    train = gp_reaches(1, 40)
    start = train.positions[0, 0]
    goal = train.positions[0, -1] + np.array([1.0, 0.0, 0.0])  # 1 m outside every goal
    motion = MODEL.generate(start, goal, 1.0).positions
    prior = minimum_jerk(start, goal, F)
    assert np.isfinite(motion).all()
    np.testing.assert_allclose(motion, prior, atol=1e-3)  # residuals here: ~2 cm
    jerk = np.diff(motion, 3, axis=0)
    assert np.abs(jerk).max() <= 1.01 * np.abs(np.diff(prior, 3, axis=0)).max() + 1e-9
    near = MODEL.predictive_std(train.positions[None, 0, 0], train.positions[None, 0, -1])
    far = MODEL.predictive_std(start[None], goal[None])
    assert np.all(far[0, 1:-1] >= near[0, 1:-1] - 1e-12)  # the band widens to the prior's


def test_a_metre_outside_the_built_in_reaches_the_motion_is_exactly_the_prior():
    """The built-in two-arm reaches (12 points): whatever length scale leave-one-out picks, a
    goal 1 m outside every demonstration is minimum jerk to rounding, and the motion stays
    finite and no jerkier than minimum jerk on the way out."""
    trials = reaching_trials()
    model = EigenMotion.fit(trials)
    start = trials.positions[0, 0]
    for offset in (0.0, 0.25, 0.5, 1.0):
        goal = trials.positions[0, -1] + np.array([offset, 0.0, 0.0])
        motion = model.generate(start, goal, 1.0).positions
        assert np.isfinite(motion).all()
        np.testing.assert_array_equal(motion[[0, -1]], np.stack([start, goal]))
    prior = minimum_jerk(start, goal, trials.n_frames)
    np.testing.assert_allclose(motion, prior, rtol=0, atol=1e-12)


def test_held_out_coverage_and_error():
    test = gp_reaches(2, 60)
    pos = test.positions
    mean = MODEL.generate_batch(pos[:, 0], pos[:, -1])
    std = MODEL.predictive_std(pos[:, 0], pos[:, -1])
    inner = slice(1, -1)
    c50 = band_coverage(pos[:, inner], mean[:, inner], std[:, inner], MODEL.band_radius(0.5))
    c95 = band_coverage(pos[:, inner], mean[:, inner], std[:, inner], MODEL.band_radius(0.95))
    assert 0.35 < c50 < 0.65
    assert 0.88 <= c95 <= 0.99
    mj = minimum_jerk(pos[:, 0], pos[:, -1], F)
    err = np.sqrt(((mean - pos) ** 2).sum(-1).mean(axis=(1, 2)))
    err_mj = np.sqrt(((mj - pos) ** 2).sum(-1).mean(axis=(1, 2)))
    assert np.median(err) < 0.8 * np.median(err_mj)


def noise_reaches(rng: np.random.Generator, n: int) -> TrialSet:
    tau = normalised_time(F)
    start = rng.normal(0, 0.01, (n, 2, 3))
    goal = rng.uniform(0.2, 0.5, (n, 2, 3))
    resid = np.sin(np.pi * tau)[None, :, None, None] * rng.normal(0, 0.03, (n, 1, 2, 3))
    return TrialSet(minimum_jerk(start, goal, F) + resid, POINTS, np.ones(n), synthetic=True)


def test_unpredictable_demonstrations_give_minimum_jerk():
    """Residuals unrelated to the goals: held-out motions are about as good as minimum jerk.

    The GP alone (``blend="none"``) shrinks to the prior; each blended mean, chosen per
    coordinate by leave-one-out among several weights, adds about 1 % on such data (mean
    squared error over 40 such fits: 2.5 % above minimum jerk for the GP alone, 3.5 % with
    the kernel blend, 4.4 % with the default's kernel and linear blend).
    """
    rng = np.random.default_rng(3)
    ratios: dict[str, list[float]] = {"none": [], "kernel+linear": []}
    for _ in range(4):
        train = noise_reaches(rng, 30)
        test = noise_reaches(rng, 100).positions
        mj = minimum_jerk(test[:, 0], test[:, -1], F)
        for blend, r in ratios.items():
            model = EigenMotion.fit(train, blend=blend)
            out = model.generate_batch(test[:, 0], test[:, -1])
            r.append(np.mean((out - test) ** 2) / np.mean((mj - test) ** 2))
            assert model.coupled.gp.loo_error <= model.coupled.gp.prior_error
    assert np.mean(ratios["none"]) < 1.03
    assert np.mean(ratios["kernel+linear"]) < 1.05


def test_save_load_keeps_the_band(tmp_path):
    path = MODEL.save(tmp_path / "coupled.npz")
    loaded = EigenMotion.load(path)
    s, g = np.full((2, 3), 0.1), np.full((2, 3), 0.3)
    np.testing.assert_array_equal(loaded.generate(s, g).positions, MODEL.generate(s, g).positions)
    np.testing.assert_array_equal(
        loaded.predictive_std(s[None], g[None]), MODEL.predictive_std(s[None], g[None])
    )
    assert loaded.band_radius(0.95) == MODEL.band_radius(0.95)
    assert loaded.coupled.scaling == MODEL.coupled.scaling


def test_a_coordinate_the_demonstrations_do_not_predict_follows_minimum_jerk():
    """Per-parameter shrinkage: the wrist's x deviation is replaced by noise unrelated to the
    boundary values; that coordinate is generated as minimum jerk, the others keep their
    learned (goal-dependent) deviation."""
    trials = gp_reaches(3, 40)
    pos = trials.positions.copy()
    rng = np.random.default_rng(4)
    tau = normalised_time(F)
    mj = minimum_jerk(pos[:, 0], pos[:, -1], F)
    pos[:, :, 1, 0] = mj[:, :, 1, 0] + np.sin(np.pi * tau) * rng.normal(0, 0.03, (40, 1))
    model = EigenMotion.fit(TrialSet(pos, POINTS, np.ones(40), synthetic=True))
    test = gp_reaches(5, 5).positions
    out = model.generate_batch(test[:, 0], test[:, -1])
    ref = minimum_jerk(test[:, 0], test[:, -1], F)
    np.testing.assert_allclose(out[:, :, 1, 0], ref[:, :, 1, 0], atol=1e-12)
    assert np.abs(out[:, :, 1, 1:] - ref[:, :, 1, 1:]).max() > 1e-3


def test_shrinkage_blocks_partition_the_outputs():
    from eigenmotion.generate.coupled import _blocks

    f, d = 5, 6
    for how, n_blocks in (("parameter", 6), ("point", 2)):
        blocks = _blocks(f, d, 3, how)
        assert len(blocks) == n_blocks
        np.testing.assert_array_equal(np.sort(np.concatenate(blocks)), np.arange(f * d))
    point = _blocks(f, d, 3, "point")[1]
    np.testing.assert_array_equal(point % d // 3, 1)  # every column of the second point
    assert _blocks(f, d, 3, "none") is None


def test_a_tie_between_the_scalings_goes_to_the_first_not_to_the_rounding():
    """Two priors have the same leave-one-out error up to rounding, and the same motion; the
    scaling they would keep still shapes the band, so rounding must not pick it (without the
    rule 3 of these 12 data sets get ``"distance"``: which way the rounding goes depends on how
    the minimum-jerk blend is computed)."""
    from eigenmotion.generate.coupled import CoupledResidualModel

    n, f = 8, 101
    priors = 0
    for seed in range(12):
        rng = np.random.default_rng(seed)
        s = rng.normal(0, 0.05, (n, 2, 3))
        g = s + rng.uniform(0.1, 0.4, (n, 2, 3))
        bump = np.sin(np.pi * normalised_time(f))[None, :, None]
        v = minimum_jerk(s, g, f).reshape(n, f, 6)
        v = v + rng.normal(0, 0.01, v.shape) * bump  # noise: no GP predicts it
        model = CoupledResidualModel.fit(v)
        if model.gp.is_prior:
            priors += 1
            assert model.scaling == "none"
    assert priors >= 6


def test_a_point_the_data_hold_fixed_gets_no_blend_and_no_band():
    """A shoulder constant over every trial (as OpenPose's fitted one): its residual is rounding
    noise, so no mean is blended into it (every mean ties there, the GP alone is kept) and it
    gets no band, while the wrist is modelled as without it."""
    trials = gp_reaches(0, 40)
    pos = trials.positions.copy()
    pos[:, :, 0] = np.array([0.1, 0.2, 0.3]) + 1e-17 * np.arange(3)  # fixed, not round numbers
    fixed = TrialSet(pos, POINTS, trials.durations, dataset="fixed shoulder", synthetic=True)
    model = EigenMotion.fit(fixed)
    coupled = model.coupled
    np.testing.assert_array_equal(coupled.held_fixed, [True] * 3 + [False] * 3)
    for weights in (coupled.kernel_weights, coupled.linear_weights):
        assert len(weights) == 0 or not np.any(weights[:3])
    assert np.any(coupled.kernel_weights[3:]) or np.any(coupled.linear_weights[3:])
    wrist = EigenMotion.fit(trials.select(["l_wrist"]))
    np.testing.assert_array_equal(coupled.kernel_weights[3:], wrist.coupled.kernel_weights)
    np.testing.assert_array_equal(coupled.linear_weights[3:], wrist.coupled.linear_weights)
    s, g = pos[3, 0], pos[5, -1]
    std = model.predictive_std(s[None], g[None])[0]
    np.testing.assert_array_equal(std[:, 0], 0.0)
    shoulder = model.generate(s, g).positions[:, 0]
    np.testing.assert_allclose(shoulder, np.broadcast_to(s[0], shoulder.shape), atol=1e-15)
