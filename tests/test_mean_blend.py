"""Tests of the leave-one-out blend of the coupled GP's and the kernel regression's means."""

import json
from dataclasses import replace

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.generate import EigenMotion, minimum_jerk
from eigenmotion.generate.eigenmotion_options import (
    blend_profile,
    boundary_blend,
    boundary_features,
)
from eigenmotion.generate.linear_residual import fit_linear_residual
from eigenmotion.generate.mean_blend import (
    BLEND_WEIGHTS,
    blend_errors,
    blend_into,
    choose_blend,
    fade_to_prior,
    kernel_loo,
    kernel_trust,
    movement_size,
    reach_fade,
    reach_scale,
    spacing,
    spread,
    weight_grid,
)
from eigenmotion.generate.pca import fit_pca
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge
from eigenmotion.types import TrialSet
from test_coupled import F, gp_reaches


def test_choose_blend_picks_the_model_that_predicts_the_held_out_trials():
    rng = np.random.default_rng(0)
    good, bad = rng.normal(0, 0.01, (30, 5, 6)), rng.normal(0, 0.05, (30, 5, 6))
    ones = np.ones(30)
    np.testing.assert_array_equal(choose_blend(bad, [good], ones), 1.0)  # the regression wins
    np.testing.assert_array_equal(choose_blend(good, [bad], ones), 0.0)  # the GP does
    np.testing.assert_array_equal(choose_blend(good, [-good], ones), 0.5)  # errors cancel
    np.testing.assert_array_equal(choose_blend(good, [good], ones), 0.0)  # a tie keeps the GP
    # a trust of 0 (every trial far from the others) leaves the GP alone
    np.testing.assert_array_equal(choose_blend(bad, [good], np.zeros(30)), 0.0)
    # each coordinate on its own: the regression only where it predicts that coordinate
    mixed = good.copy()
    mixed[..., 2] = bad[..., 2]
    np.testing.assert_array_equal(choose_blend(bad, [mixed], ones), [[1, 1, 0, 1, 1, 1]])
    # two candidates: each coordinate takes the one that predicts it
    both = choose_blend(bad, [mixed, bad], ones)
    np.testing.assert_array_equal(both, [[1, 1, 0, 1, 1, 1], [0] * 6])
    assert weight_grid(2)[0] == (0.0, 0.0) and all(sum(w) <= 1 for w in weight_grid(2))
    assert set(BLEND_WEIGHTS) >= {0.0, 1.0}


def test_blend_errors_boundary_values_exact():
    rng = np.random.default_rng(1)
    e_gp, e_k, t = rng.normal(size=(7, 4, 3)), rng.normal(size=(7, 4, 3)), rng.uniform(size=7)
    np.testing.assert_array_equal(blend_errors(e_gp, [e_k], t, np.zeros(1)), e_gp)
    np.testing.assert_allclose(blend_errors(e_gp, [e_k], np.ones(7), np.ones(1)), e_k, atol=1e-15)
    mid = blend_errors(e_gp, [e_k], t, np.full(1, 0.5))
    np.testing.assert_allclose(mid, e_gp + (0.5 * t)[:, None, None] * (e_k - e_gp), atol=1e-15)
    per = blend_errors(e_gp, [e_k], np.ones(7), np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_array_equal(per[..., [0, 2]], e_gp[..., [0, 2]])
    np.testing.assert_allclose(per[..., 1], e_k[..., 1], atol=1e-15)


def test_kernel_loo_with_an_infinite_ridge_is_the_mean_of_the_other_trials():
    """A ridge so large that the regression returns its mean: each trial is predicted by the
    mean of the others exactly (all components kept, so the PCA reconstructs every trial)."""
    rng = np.random.default_rng(2)
    n, f, d = 9, 12, 2
    data = rng.normal(size=(n, f, d))
    data[:, [0, -1]] = 0.0
    pca = fit_pca(data, n - 1)
    x = rng.normal(size=(n, 3))
    scores = pca.scores.reshape(n, -1)
    prior = KernelRidge(x, np.zeros_like(scores), scores.mean(axis=0), 1.0, 1e12, 0.0)
    errors, trust = kernel_loo(data, pca, prior, spacing(x))
    others = (data.sum(axis=0)[None] - data) / (n - 1)
    np.testing.assert_allclose(errors, data - others, atol=1e-8)
    assert trust.shape == (n,) and np.all((trust > 0) & (trust < 1))


def test_kernel_trust_is_one_on_the_training_inputs_and_zero_far_away():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(20, 4))
    h = spacing(x)
    nearest = np.sort(np.linalg.norm(x[:, None] - x[None], axis=-1), axis=1)[:, 1]
    assert h == pytest.approx(nearest.max())
    np.testing.assert_allclose(kernel_trust(x, x, h), 1.0)
    assert kernel_trust(x, x[:1] + 1e3, h).max() == 0.0
    # at the spacing from a lone training input the trust is exp(-1/2)
    one = np.zeros((1, 4))
    assert kernel_trust(one, one + [h, 0, 0, 0], h)[0] == pytest.approx(np.exp(-0.5))


def test_reach_fade_is_one_within_the_spacing_zero_from_twice_it_and_smooth():
    h = 0.4
    d = np.linspace(0.0, 3.0 * h, 3001)
    w = reach_fade(d**2, h)
    assert np.all(w[d <= h] == 1.0) and np.all(w[d >= 2 * h] == 0.0)
    assert np.all(np.diff(w) <= 0.0)  # never grows away from the demonstrations
    # C1 at both joins: the slope is 0 there (finite differences)
    slope = np.gradient(w, d)
    assert abs(slope[np.searchsorted(d, h)]) < 1e-2 and abs(slope[np.searchsorted(d, 2 * h)]) < 1e-2
    assert reach_fade(np.array([(1.5 * h) ** 2]), h)[0] == pytest.approx(0.5)


def test_reach_scale_is_the_spacing_or_a_fifth_of_the_movement():
    rng = np.random.default_rng(4)
    start, goal = np.zeros(3), np.array([0.3, 0.1, 0.2])
    for scatter in (0.1, 0.002):  # demonstrations spread out, then repetitions of one reach
        s, g = start + rng.normal(0, scatter, (12, 3)), goal + rng.normal(0, scatter, (12, 3))
        v = minimum_jerk(s[:, None], g[:, None], F)[:, :, 0]
        x = np.concatenate([s, g], axis=1)
        size = np.median(np.linalg.norm(g - s, axis=1))
        assert movement_size(v) == pytest.approx(size)
        assert reach_scale(x, v) == pytest.approx(max(spacing(x), 0.2 * size))
    assert reach_scale(x, v) == pytest.approx(0.2 * size) and spacing(x) < 0.2 * size
    closed = np.repeat(v[:1, :1], 12, axis=0)[:, [0] * F]  # start = goal, all trials alike
    closed[:, -1] += rng.normal(0, 1e-15, (12, 3))  # up to rounding, as their inputs
    rounding = 0.4 + rng.normal(0, 1e-16, (12, 6))
    assert 0 < movement_size(closed) < 1e-14 and reach_scale(rounding, closed) == 1.0


def test_repetitions_of_one_reach_keep_their_shape_near_them_and_the_prior_far_away(tmp_path):
    """Ten repetitions of one reach (2 mm apart) with an 8 cm arc: a goal 3 cm away is still
    that reach with its arc, not minimum jerk; a goal 1 m away is minimum jerk; ends exact. The
    scale is the model's own: saved and loaded it is the same; a file written before it was
    stored gets the spacing alone (the arc is gone 3 cm away, as it was then)."""
    rng = np.random.default_rng(0)
    start, goal = np.zeros(3), np.array([0.3, 0.1, 0.2])
    s, g = start + rng.normal(0, 0.002, (10, 3)), goal + rng.normal(0, 0.002, (10, 3))
    arc = np.sin(np.pi * np.linspace(0.0, 1.0, F))[:, None] * np.array([0.0, 0.0, 0.08])
    pos = minimum_jerk(s[:, None], g[:, None], F)[:, :, 0] + arc
    model = EigenMotion.fit(TrialSet(pos[:, :, None], ("r_wrist",), np.ones(10)))
    for moved, want in ((0.03, 0.08), (1.0, 0.0)):
        g_new = goal + [moved, 0.0, 0.0]
        out = model.generate(start[None], g_new[None]).positions[:, 0]
        np.testing.assert_array_equal(out[[0, -1]], np.stack([start, g_new]))
        lift = out - minimum_jerk(start[None], g_new[None], F)[:, 0]
        assert lift[F // 2, 2] == pytest.approx(want, abs=0.01)
    assert model.coupled.reach_scale == pytest.approx(0.2 * np.linalg.norm(goal), rel=0.02)
    near = (start[None], (goal + [0.03, 0.0, 0.0])[None])
    path = model.save(tmp_path / "m.npz")
    np.testing.assert_array_equal(
        EigenMotion.load(path).generate(*near).positions, model.generate(*near).positions
    )
    with np.load(path, allow_pickle=False) as z:
        arrays = dict(z)
    header = json.loads(str(arrays["header"]))
    del header["coupled"]["reach_scale"]
    arrays["header"] = np.array(json.dumps(header))
    np.savez(tmp_path / "old.npz", **arrays)
    old = EigenMotion.load(tmp_path / "old.npz").generate(*near).positions[:, 0]
    assert abs(old - minimum_jerk(*near, F)[:, 0])[F // 2, 2] < 1e-9


def test_the_spread_trust_is_never_narrower_than_the_reach_scale():
    """Repetitions of one reach whose end drifts a little: the linear trend is blended in, and
    with ``linear_trust="spread"`` it is trusted at least as far as the kernel regression."""
    rng = np.random.default_rng(0)
    s = rng.normal(0, 0.002, (10, 3))
    g = np.array([0.3, 0.1, 0.2]) + rng.normal(0, 0.002, (10, 3))
    drift = rng.normal(0, 0.002, (10, 1, 3)) * np.linspace(0.0, 1.0, F)[None, :, None]
    pos = minimum_jerk(s[:, None], g[:, None], F)[:, :, 0] + drift
    coupled = EigenMotion.fit(
        TrialSet(pos[:, :, None], ("r_wrist",), np.ones(10)), **SPREAD
    ).coupled
    assert any(coupled.linear_weights) and coupled.trust_scale == coupled.reach_scale
    assert coupled.linear_trust_scale == pytest.approx(coupled.trust_scale)
    assert spread(np.concatenate([s, g], axis=1)) < coupled.trust_scale / 10


def test_fade_to_prior_leaves_the_training_boundaries_and_replaces_far_motions():
    model = EigenMotion.fit(gp_reaches(0, 40))
    plan = model._blend_plan("uniform")
    v = model.values
    assert plan.reach == pytest.approx(
        reach_scale(boundary_features(v[:, 0], v[:, -1], "boundary"), v)
    )
    s = np.concatenate([v[:5, 0], v[:1, 0]])
    g = np.concatenate([v[:5, -1], v[:1, -1] + 3 * plan.reach])  # the last: far outside
    rng = np.random.default_rng(0)
    out = boundary_blend(s, g, F) + rng.normal(0, 0.01, (6, F, v.shape[2]))
    faded = fade_to_prior(out.copy(), s, g, plan, "boundary")
    np.testing.assert_array_equal(faded[:5], out[:5])  # on a demonstration: unchanged
    np.testing.assert_allclose(faded[5], boundary_blend(s[5:], g[5:], F)[0], atol=1e-15)


def _forced_blend(weight: float) -> EigenMotion:
    """The default model of the GP reaches with the kernel regression's mean blended in at
    ``weight`` (whatever leave-one-out chose), band re-calibrated as the fit does."""
    model = EigenMotion.fit(gp_reaches(0, 40))
    v = model.values
    data = v - boundary_blend(v[:, 0], v[:, -1], v.shape[1])
    kernel = fit_kernel_ridge(
        boundary_features(v[:, 0], v[:, -1], "boundary"), model.pca.scores.reshape(len(v), -1)
    )
    h = reach_scale(kernel.inputs, v)
    k_err, trust = kernel_loo(data, model.pca, kernel, h)
    weights = np.full(v.shape[2], weight)
    errors = blend_errors(model.coupled.loo_errors(v), [k_err], trust, weights)
    coupled = model.coupled.blended(weights, errors, v, trust_scale=h)
    return replace(model, coupled=coupled, prior=kernel, _cache={})


def test_a_blended_model_keeps_exact_ends_and_the_prior_far_away():
    model = _forced_blend(1.0)
    assert model.coupled.kernel_weights == (1.0,) * 6
    train = gp_reaches(1, 40)
    start = train.positions[0, 0]
    goal = train.positions[0, -1] + np.array([1.0, 0.0, 0.0])  # 1 m outside every goal
    far = model.generate(start, goal, 1.0).positions
    np.testing.assert_array_equal(far[[0, -1]], np.stack([start, goal]))
    np.testing.assert_allclose(far, minimum_jerk(start, goal, F), atol=1e-3)
    # on a training boundary the trust is 1: the motion is the kernel regression's
    s, g = model.values[3, 0].reshape(2, 3), model.values[3, -1].reshape(2, 3)
    kernel = EigenMotion.fit(gp_reaches(0, 40), conditioning="kernel")
    np.testing.assert_allclose(
        model.generate(s, g).positions, kernel.generate(s, g).positions, atol=1e-12
    )
    batch = model.generate_batch(np.stack([s, start]), np.stack([g, goal]))
    np.testing.assert_allclose(batch[1], far, atol=1e-12)
    assert np.all(model.predictive_std(s[None], g[None])[0, 1:-1] > 0)


def test_a_blended_model_survives_save_and_load(tmp_path):
    model = _forced_blend(0.5)
    loaded = EigenMotion.load(model.save(tmp_path / "blend.npz"))
    assert loaded.coupled.kernel_weights == (0.5,) * 6
    s, g = np.full((2, 3), 0.1), np.full((2, 3), 0.3)
    np.testing.assert_array_equal(loaded.generate(s, g).positions, model.generate(s, g).positions)
    with pytest.raises(InputError):
        loaded.coupled.loo_errors(loaded.values)  # not saved


@pytest.mark.parametrize("weights", [[2.0] * 6, [0.5] * 5, "half"])
def test_a_corrupt_blend_weight_is_a_data_format_error(tmp_path, weights):
    path = _forced_blend(0.5).save(tmp_path / "blend.npz")
    with np.load(path, allow_pickle=False) as z:
        arrays = dict(z)
    header = json.loads(str(arrays["header"]))
    header["coupled"]["kernel_weights"] = weights
    arrays["header"] = np.array(json.dumps(header))
    np.savez(path, **arrays)
    with pytest.raises(DataFormatError, match="kernel_weights"):
        EigenMotion.load(path)


def test_a_model_with_the_linear_regression_saves_and_meets_its_ends(tmp_path):
    model = EigenMotion.fit(gp_reaches(0, 40), blend="kernel+linear")
    v = model.values
    weights = np.full(v.shape[2], 0.5)
    lin, lin_err = fit_linear_residual(
        boundary_features(v[:, 0], v[:, -1], "boundary"),
        (v - boundary_blend(v[:, 0], v[:, -1], v.shape[1])).reshape(len(v), -1),
    )
    errors = blend_errors(
        model.coupled.loo_errors(v), [lin_err.reshape(v.shape)], np.ones(len(v)), weights[None]
    )
    coupled = model.coupled.blended(np.zeros(6), errors, v, 3, 0.1, lin, weights)
    forced = replace(model, coupled=coupled, prior=None, _cache={})
    s, g = np.full((2, 3), 0.1), np.full((2, 3), 0.3)
    out = forced.generate(s, g).positions
    np.testing.assert_array_equal(out[[0, -1]], np.stack([s, g]))
    far_g = g + [1.0, 0.0, 0.0]
    np.testing.assert_allclose(
        forced.generate(s, far_g).positions, minimum_jerk(s, far_g, F), atol=1e-3
    )
    loaded = EigenMotion.load(forced.save(tmp_path / "linear.npz"))
    assert loaded.coupled.linear_weights == (0.5,) * 6
    np.testing.assert_array_equal(loaded.generate(s, g).positions, out)


def test_choose_blend_per_point_gives_one_weight_to_its_three_coordinates():
    rng = np.random.default_rng(9)
    good, bad = rng.normal(0, 0.01, (30, 5, 6)), rng.normal(0, 0.05, (30, 5, 6))
    mixed = good.copy()
    mixed[..., 2] = -bad[..., 2]  # x, y of the first point predicted; z: errors cancel at 0.5
    per_coord = choose_blend(bad, [mixed], np.ones(30))
    per_point = choose_blend(bad, [mixed], np.ones(30), group_size=3)
    np.testing.assert_array_equal(per_coord, [[1, 1, 0.5, 1, 1, 1]])
    assert np.all(per_point[0, :3] == per_point[0, 0]) and per_point[0, 0] in (0.5, 0.75, 1.0)
    np.testing.assert_array_equal(per_point[:, 3:], 1.0)


def test_blend_errors_with_one_trust_per_model_and_the_spread():
    rng = np.random.default_rng(10)
    e_gp, e_a, e_b = (rng.normal(size=(6, 4, 2)) for _ in range(3))
    t = rng.uniform(size=(6, 2))
    w = np.array([[0.25, 0.5], [0.5, 0.25]])
    out = blend_errors(e_gp, [e_a, e_b], t, w)
    g_a, g_b = t[:, :1, None] * w[0], t[:, 1:, None] * w[1]
    np.testing.assert_allclose(out, (1 - g_a - g_b) * e_gp + g_a * e_a + g_b * e_b, atol=1e-14)
    shared = blend_errors(e_gp, [e_a, e_b], t[:, 0], w)
    np.testing.assert_allclose(shared, blend_errors(e_gp, [e_a, e_b], t[:, [0, 0]], w))
    x = rng.normal(size=(50, 3))
    assert spread(x) == pytest.approx(np.sqrt(((x - x.mean(0)) ** 2).sum(1).mean()))
    assert spread(x) > spacing(x) / 2 and spread(x + 5.0) == pytest.approx(spread(x))


SPREAD = {"blend": "kernel+linear", "linear_trust": "spread"}


def test_the_linear_blend_over_the_spread_keeps_exact_ends_and_the_prior_a_metre_away():
    """Kernel and linear regressions blended in, the linear one trusted over the
    demonstrations' spread: the ends are exact and 1 m outside the motion is minimum jerk."""
    model = EigenMotion.fit(gp_reaches(0, 40), **SPREAD)
    assert model.coupled.linear_weights and model.coupled.linear_trust_scale > 0
    train = gp_reaches(1, 40)
    start, goal = train.positions[0, 0], train.positions[0, -1]
    for g in (goal, goal + np.array([1.0, 0.0, 0.0])):
        out = model.generate(start, g).positions
        np.testing.assert_array_equal(out[[0, -1]], np.stack([start, g]))
        assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out, minimum_jerk(start, g, F), atol=1e-3)
    again = EigenMotion.fit(gp_reaches(0, 40), **SPREAD).generate(start, goal).positions
    np.testing.assert_array_equal(again, model.generate(start, goal).positions)


@pytest.mark.parametrize(
    "options",
    [
        SPREAD,
        {**SPREAD, "blend_group": "point"},
        {**SPREAD, "linear_ridge": "parameter"},
        {**SPREAD, "linear_inputs": "smoothed"},
        {"blend": "kernel+linear", "condition_on": "goal"},
    ],
)
def test_every_linear_blend_option_meets_its_ends_saves_and_matches_a_batch(tmp_path, options):
    model = EigenMotion.fit(gp_reaches(0, 40), **options)
    train = gp_reaches(1, 40)
    s, g = train.positions[:3, 0], train.positions[:3, -1]
    batch = model.generate_batch(s, g)
    np.testing.assert_array_equal(batch[:, [0, -1]], np.stack([s, g], axis=1))
    one = model.generate(s[1], g[1]).positions
    np.testing.assert_allclose(one, batch[1], atol=1e-12)
    loaded = EigenMotion.load(model.save(tmp_path / "m.npz"))
    np.testing.assert_array_equal(loaded.generate_batch(s, g), batch)


@pytest.mark.parametrize(
    "options",
    [
        {**SPREAD, "blend_choice": "global"},
        {**SPREAD, "linear_ridge": "parameter", "blend_choice": "global"},
        {"blend": "kernel+linear", "condition_on": "goal", "blend_choice": "global"},
        {**SPREAD, "blend_choice": "local"},
    ],
)
def test_the_fast_linear_blend_is_the_reference_formula(options):
    """The generated mean is ``gp + kernel term + t γ (b + r(x) - gp)``, ``b`` the boundary
    blend and ``r`` the regression's prediction ``[1, (x - c)/s] B`` (times the local choice's
    weight): the factored form of :class:`BlendPlan` gives it within 1e-12, for a batch with
    goals near and a metre away from the demonstrations."""
    model = EigenMotion.fit(gp_reaches(0, 40), **options)
    coupled, cond = model.coupled, model.options.condition_on
    assert coupled.linear is not None
    train = gp_reaches(1, 40)
    rng = np.random.default_rng(3)
    s = train.positions[:8, 0].reshape(8, -1)
    g = (
        train.positions[:8, -1].reshape(8, -1)
        + rng.normal(0.0, 0.3, (8, 6)) * (np.arange(8) > 4)[:, None]
    )
    plan = replace(model._blend_plan(model.options.weighting), reach=np.inf)  # no fade here
    gp = coupled.mean(s, g)
    ref = blend_into(gp.copy(), s, g, coupled, replace(plan, linear=None), cond)  # kernel only
    x = boundary_features(s, g, cond)
    t_lin = plan.trust(x)[1][:, None, None]
    w = np.asarray(coupled.linear_weights)
    if coupled.local is not None:
        w = (w > 0) * coupled.local.weights(x)[:, -1][:, None]
    m = blend_profile(F)[None, :, None]
    blend = s[:, None] + m * (g - s)[:, None]
    r = coupled.linear.predict(x).reshape(gp.shape)
    ref += t_lin * w * (blend + r - gp)
    got = blend_into(gp.copy(), s, g, coupled, plan, cond)
    np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-12)
    assert (
        np.abs(got - blend_into(gp.copy(), s, g, coupled, replace(plan, linear=None), cond)).max()
        > 1e-6
    )
