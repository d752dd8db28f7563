"""Tests of the blend weights chosen on the interior training trials for goals inside the
demonstrations' goals (docs/method.md §4.4)."""

from dataclasses import replace

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.generate import ConstraintSpec, EigenMotion, EigenMotionOptions
from eigenmotion.generate.interior_blend import (
    DEPTH_SHARE,
    InteriorChoice,
    fit_interior_choice,
    goal_axes,
    goal_spacing,
    hull_depth,
    hull_facets,
    interior_trials,
)
from eigenmotion.generate.mean_blend import weight_grid
from test_coupled import gp_reaches
from test_local_blend import assert_ends_and_prior


def _grid(n: int, seed: int = 0) -> np.ndarray:
    """Goals ``(n², 3)`` on an ``n x n`` vertical grid of 10 cm spacing, with 1 mm noise off the
    plane."""
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.arange(n) * 0.1, np.arange(n) * 0.1, indexing="ij")
    g = np.stack([np.full(n * n, 0.4), u.ravel(), v.ravel()], axis=1)
    return g + rng.normal(0, 0.001, g.shape) * np.array([1.0, 0.0, 0.0])


def _edges(n: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return ((i == 0) | (j == 0) | (i == n - 1) | (j == n - 1)).ravel()


def test_goal_axes_keep_the_directions_that_span_the_goals():
    _, axes = goal_axes(_grid(5))
    assert axes.shape == (2, 3)  # the grid's plane, not its 1 mm of depth
    np.testing.assert_allclose(np.abs(axes[:, 0]), 0.0, atol=1e-2)
    line = np.outer(np.linspace(0, 1, 9), [1.0, 2.0, 2.0])
    _, axes = goal_axes(line)
    np.testing.assert_allclose(np.abs(axes), [[1 / 3, 2 / 3, 2 / 3]], atol=1e-12)
    assert goal_axes(np.ones((6, 3)))[1].shape == (0, 3)


def test_hull_depth_is_the_distance_from_the_nearest_facet():
    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [0.2, 0.1]])
    facets = hull_facets(square)
    assert facets is not None
    depth = hull_depth(facets, np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.0], [3.0, 0.0]]))
    np.testing.assert_allclose(depth, [1.0, 0.0, 0.5, -2.0], atol=1e-12)
    line = hull_facets(np.array([[0.0], [2.0], [0.5]]))
    assert line is not None
    np.testing.assert_allclose(hull_depth(line, np.array([[0.5], [1.5], [-1.0]])), [0.5, 0.5, -1])
    assert hull_facets(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])) is None  # collinear
    assert hull_facets(np.zeros((2, 2))) is None  # too few points
    assert hull_facets(np.ones((4, 1))) is None


def test_the_interior_trials_are_those_inside_the_others_goals():
    centre, axes = goal_axes(_grid(6))
    z = (_grid(6) - centre) @ axes.T
    inner = interior_trials(z, 0.05)  # half the spacing
    np.testing.assert_array_equal(inner, ~_edges(6))  # an edge goal left out is extrapolated
    assert interior_trials(z, 0.15).sum() == 4  # only the central 2x2 lie 0.2 deep
    assert not interior_trials(z, 0.25).any()


def _two_situations(n: int = 7, seed: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three candidates: the GP, half of the kernel regression, all of it. The GP predicts the
    edge trials best and the kernel regression the interior ones; all trials together choose
    the half blend."""
    rng = np.random.default_rng(seed)
    goals = _grid(n, seed)
    edge = _edges(n)[:, None, None]
    e = {s: rng.normal(0, s, (n * n, 5, 3)) for s in (0.001, 0.01, 0.02, 0.2)}
    cand = np.stack(
        [
            np.where(edge, e[0.01], e[0.2]),
            np.where(edge, e[0.02], e[0.02]),
            np.where(edge, e[0.2], e[0.001]),
        ]
    )
    return goals, cand, np.array([[0.0], [0.5], [1.0]])


def test_a_goal_inside_gets_the_interior_trials_choice():
    goals, cand, grid = _two_situations()
    choice, errors = fit_interior_choice(goals, cand, grid)
    assert isinstance(choice, InteriorChoice)
    centre_goal, corner_goal, far_goal = goals[24], goals[0], goals[24] + [0.0, 1.0, 0.0]
    x = np.stack([centre_goal, corner_goal, far_goal])
    np.testing.assert_array_equal(choice.inside(x), [True, False, False])
    np.testing.assert_array_equal(choice.weights(x)[:, 0], [[1.0] * 3, [0.5] * 3, [0.5] * 3])
    # the inputs may be [start, goal]: the goal is their last columns
    np.testing.assert_array_equal(choice.inside(np.concatenate([x * 0, x], axis=1)), [1, 0, 0])
    edge = _edges(7)
    np.testing.assert_array_equal(errors[edge], cand[1][edge])  # all trials' choice on the edge
    np.testing.assert_array_equal(errors[~edge], cand[2][~edge])


def test_the_interior_trials_do_not_bring_in_a_mean_all_trials_reject():
    goals, cand, grid = _two_situations()
    gp_wins = cand.copy()
    gp_wins[1:, _edges(7)] *= 10.0  # all trials now choose the GP alone
    # although the interior trials prefer the kernel regression
    assert fit_interior_choice(goals, gp_wins, grid) is None


def test_a_coordinate_all_trials_give_the_gp_keeps_it_while_the_others_change():
    goals, cand, grid = _two_situations()
    mixed = cand.copy()
    mixed[1:, _edges(7), :, 0] *= 10.0  # coordinate 0: all trials choose the GP alone
    made = fit_interior_choice(goals, mixed, grid)
    assert made is not None
    np.testing.assert_array_equal(made[0].choices[:, 0], [[0.0, 0.5, 0.5], [0.0, 1.0, 1.0]])


def test_the_weights_change_smoothly_across_the_margin():
    goals, cand, grid = _two_situations()
    made = fit_interior_choice(goals, cand, grid)
    assert made is not None
    choice = made[0]
    # from the left edge (u = 0) towards the centre, in steps of 1 mm
    path = goals[3] + np.linspace(0.0, 0.3, 301)[:, None] * np.array([0.0, 1.0, 0.0])
    w = choice.weights(path)[:, 0, 0]
    depth = choice.depth(path)
    np.testing.assert_array_equal(w[depth <= choice.min_depth], 0.5)
    np.testing.assert_array_equal(w[depth >= 2 * choice.min_depth], 1.0)
    assert np.abs(np.diff(w)).max() < 0.05  # no jump
    assert np.all(np.diff(w) >= -1e-12)


def test_repetitions_of_one_target_do_not_shrink_the_spacing():
    rng = np.random.default_rng(5)
    centre, axes = goal_axes(_grid(5))
    z = (_grid(5) - centre) @ axes.T
    reps = np.repeat(z, 3, axis=0) + rng.normal(0, 0.002, (75, 2))  # 3 reaches per target
    assert goal_spacing(reps) == pytest.approx(0.1, rel=0.1)  # the grid's, not the scatter's
    assert goal_spacing(np.zeros((4, 2))) == np.inf
    inner = interior_trials(reps, DEPTH_SHARE * goal_spacing(reps))
    np.testing.assert_array_equal(inner, np.repeat(~_edges(5), 3))


def test_without_interior_trials_or_a_difference_there_is_no_interior_choice():
    goals, cand, grid = _two_situations(3)  # a 3x3 block: its centre alone is interior
    assert fit_interior_choice(goals, cand, grid) is None
    goals, cand, grid = _two_situations()
    same = np.stack([cand[1] + 1.0, cand[1], cand[1] + 1.0])  # the half blend is best inside too
    assert fit_interior_choice(goals, same, grid) is None
    assert fit_interior_choice(np.ones_like(goals), cand, grid) is None  # one goal
    with pytest.raises(InputError):
        fit_interior_choice(goals[:-1], cand, grid)


def test_with_few_exterior_trials_all_trials_choose():
    goals, cand, grid = _two_situations(6)  # 20 of 36 trials on the edge
    assert fit_interior_choice(goals, cand, grid) is not None
    rng = np.random.default_rng(3)
    extra = np.concatenate([np.full((60, 1), 0.4), rng.uniform(0.12, 0.38, (60, 2))], axis=1)
    dense = np.concatenate([goals, extra])  # 20 of 96 on the edge: under a quarter
    more = np.concatenate([cand, cand[:, 7:8].repeat(60, axis=1)], axis=1)
    assert fit_interior_choice(dense, more, grid) is None


def test_the_grouped_choice_picks_one_weight_per_point():
    goals, cand, grid = _two_situations()
    made = fit_interior_choice(goals, cand, grid, group_size=3)
    assert made is not None
    choice = made[0]
    assert choice.choices.shape == (2, 1, 3)
    np.testing.assert_array_equal(choice.choices[:, 0], [[0.5] * 3, [1.0] * 3])


def test_the_default_is_the_interior_choice_and_keeps_ends_and_the_prior():
    assert EigenMotionOptions().blend_choice == "interior"
    model = EigenMotion.fit(gp_reaches(0, 40))
    assert isinstance(model.coupled.local, InteriorChoice)
    assert_ends_and_prior(model)


def _with_interior_choice(model: EigenMotion) -> EigenMotion:
    """``model`` with an interior choice that blends the kernel regression inside only."""
    v = model.values
    goals = v[:, -1]
    centre, axes = goal_axes(goals)
    z = (goals - centre) @ axes.T
    facets = hull_facets(z)
    assert facets is not None
    d = goals.shape[1]
    choices = np.zeros((2, 1, d))
    choices[1] = 1.0
    local = InteriorChoice(choices, centre, axes, facets, 0.0)
    coupled = replace(model.coupled, local=local, kernel_weights=(1.0,) * d)
    return replace(model, coupled=coupled, _cache={})


def test_an_interior_choice_changes_only_motions_inside_and_survives_save_and_load(tmp_path):
    base = EigenMotion.fit(gp_reaches(0, 40), blend="kernel", blend_choice="global")
    model = _with_interior_choice(base)
    v = base.values
    inside_goal = v[:, -1].mean(axis=0)
    s = v[2, 0].reshape(2, 3)
    g_in, g_out = inside_goal.reshape(2, 3), (v[:, -1].max(axis=0) + 0.02).reshape(2, 3)
    gp_only = replace(base, coupled=replace(base.coupled, kernel_weights=(), local=None), _cache={})
    np.testing.assert_allclose(
        model.generate(s, g_out).positions, gp_only.generate(s, g_out).positions, atol=1e-12
    )
    assert np.abs(model.generate(s, g_in).positions - gp_only.generate(s, g_in).positions).max() > 0
    loaded = EigenMotion.load(model.save(tmp_path / "interior.npz"))
    assert isinstance(loaded.coupled.local, InteriorChoice)
    for g in (g_in, g_out):
        np.testing.assert_array_equal(
            loaded.generate(s, g).positions, model.generate(s, g).positions
        )
    with np.load(tmp_path / "interior.npz", allow_pickle=False) as z:
        arrays = dict(z)
    bad = dict(arrays, coupled_interior_choices=-arrays["coupled_interior_choices"])
    np.savez(tmp_path / "bad.npz", **bad)
    with pytest.raises(DataFormatError, match="coupled_interior"):
        EigenMotion.load(tmp_path / "bad.npz")
    choices = arrays["coupled_interior_choices"]
    for i, bad in enumerate(
        [
            dict(arrays, coupled_interior_facets=arrays["coupled_interior_facets"][:, :1]),
            dict(arrays, coupled_interior_choices=np.concatenate([choices, choices], axis=1)),
            dict(arrays, coupled_interior_choices=np.concatenate([choices] * 3, axis=1)),
        ]
    ):
        np.savez(tmp_path / f"bad{i}.npz", **bad)
        with pytest.raises(DataFormatError, match="coupled_interior"):
            EigenMotion.load(tmp_path / f"bad{i}.npz")


def test_weight_grid_order_is_what_the_ties_rely_on():
    assert weight_grid(1)[0] == (0.0,)  # the first candidate is the GP alone


def test_on_real_reaches_the_grid_interior_gets_its_own_weights(roag_files, tmp_path):
    from eigenmotion.io.roag import load_roag_trials

    trials = load_roag_trials(roag_files[-1])
    pts = ("r_shoulder", "r_wrist")
    labels = np.asarray(trials.labels)
    train = trials.subset(np.flatnonzero(labels != "25"))  # the grid's centre left out
    model = EigenMotion.fit(train, points=pts)
    flat = EigenMotion.fit(train, points=pts, blend_choice="global")
    choice = model.coupled.local
    assert isinstance(choice, InteriorChoice)
    idx = [trials.point_names.index(p) for p in pts]
    test = {lab: trials.positions[np.flatnonzero(labels == lab)[0]][:, idx] for lab in ("25", "1")}
    x = np.stack([np.concatenate([t[0].ravel(), t[-1].ravel()]) for t in test.values()])
    np.testing.assert_array_equal(choice.inside(x), [True, False])  # the centre, a corner
    centre = model.generate(test["25"][0], test["25"][-1]).positions
    np.testing.assert_array_equal(centre[[0, -1]], test["25"][[0, -1]])
    assert np.abs(centre - flat.generate(test["25"][0], test["25"][-1]).positions).max() > 1e-4
    corner = model.generate(test["1"][0], test["1"][-1]).positions
    np.testing.assert_allclose(
        corner, flat.generate(test["1"][0], test["1"][-1]).positions, atol=1e-9
    )
    loaded = EigenMotion.load(model.save(tmp_path / "roag.npz"))
    np.testing.assert_array_equal(loaded.generate(test["25"][0], test["25"][-1]).positions, centre)


@pytest.mark.parametrize("condition_on", ["boundary", "goal"])
def test_the_two_plans_give_the_per_motion_weights_motion(condition_on):
    """The blend is linear in its weights: generating inside and outside goals from the two
    sides' plans (and mixing them on the margin) is the motion of the per-motion weights."""
    from eigenmotion.generate.eigenmotion_options import boundary_features
    from eigenmotion.generate.mean_blend import BlendPlan, blend_into

    model = EigenMotion.fit(gp_reaches(0, 40), condition_on=condition_on)
    coupled = model.coupled
    assert isinstance(coupled.local, InteriorChoice)
    plan = model._blend_plan(model.options.weighting)
    assert plan.sides is not None
    v = model.values
    inputs = boundary_features(v[:, 0], v[:, -1], condition_on)
    kernel = model._linear(model.options.weighting, ConstraintSpec()) if model.prior else None
    per_motion = BlendPlan.make(replace(coupled, local=None), kernel, inputs)
    rng = np.random.default_rng(6)
    s = v[:30, 0] + rng.normal(0, 0.01, (30, 6))
    g = v[:30, -1] * rng.uniform(0.7, 1.3, (30, 6))  # inside, outside and on the margin
    r = coupled.local.ramp(boundary_features(s, g, condition_on))
    assert (r == 0).any() and (r == 1).any() and ((r > 0) & (r < 1)).any()
    gp = coupled.mean(s, g)
    got = blend_into(gp.copy(), s, g, coupled, plan, condition_on)
    ref = blend_into(gp.copy(), s, g, coupled, per_motion, condition_on)
    np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-12)
    one = blend_into(gp[:1].copy(), s[:1], g[:1], coupled, plan, condition_on)
    np.testing.assert_allclose(one, got[:1], rtol=0.0, atol=1e-12)
