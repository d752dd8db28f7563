"""Tests of the per-motion choice of the blend weights from the nearby trials' leave-one-out errors."""

from dataclasses import replace

import numpy as np
import pytest

from eigenmotion.errors import DataFormatError, InputError
from eigenmotion.generate import EigenMotion, minimum_jerk
from eigenmotion.generate.local_blend import (
    LocalChoice,
    fit_local_choice,
    group_errors,
    locality_weights,
)
from eigenmotion.generate.mean_blend import weight_grid
from test_coupled import F, gp_reaches


def _two_regions(n: int = 40, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inputs on a line; candidate 0 (the GP) predicts the left half, candidate 1 the right."""
    rng = np.random.default_rng(seed)
    x = np.linspace(-1.0, 1.0, n)[:, None]
    grid = np.array([[0.0], [1.0]])
    small, big = rng.normal(0, 0.01, (n, 5, 2)), rng.normal(0, 0.1, (n, 5, 2))
    left = x[:, 0] < 0
    cand = np.stack(
        [np.where(left[:, None, None], small, big), np.where(left[:, None, None], big, small)]
    )
    return x, cand, grid


def test_the_local_choice_follows_the_region_that_each_model_predicts():
    x, cand, grid = _two_regions()
    local, nested = fit_local_choice(x, cand, grid, scale=2.0 / 39)
    assert np.isfinite(local.locality)  # a global choice cannot fit both halves
    w = local.weights(np.array([[-0.8], [0.8]]))
    np.testing.assert_array_equal(w[:, 0], [[0.0, 0.0], [1.0, 1.0]])
    # the nested errors are the small ones nearly everywhere (each trial judged from the others)
    assert np.mean(np.abs(nested) < 0.05) > 0.9
    assert nested.shape == cand.shape[1:]


def test_without_a_regional_difference_the_global_choice_is_kept():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(30, 2))
    good, bad = rng.normal(0, 0.01, (30, 4, 3)), rng.normal(0, 0.1, (30, 4, 3))
    local, nested = fit_local_choice(x, np.stack([bad, good]), np.array([[0.0], [1.0]]), 0.5)
    assert local.locality == np.inf
    np.testing.assert_array_equal(nested, good)
    np.testing.assert_array_equal(local.weights(x[:3] + 10.0), 1.0)


def test_group_errors_and_locality_weights():
    rng = np.random.default_rng(2)
    cand = rng.normal(size=(3, 5, 4, 6))
    e = group_errors(cand, 3)
    assert e.shape == (5, 3, 2)
    assert e[1, 2, 1] == pytest.approx(np.linalg.norm(cand[2, 1, :, 3:]))
    d2 = np.array([[4.0, 1.0, np.inf]])
    np.testing.assert_allclose(locality_weights(d2, 1.0), [[np.exp(-1.5), 1.0, 0.0]])
    np.testing.assert_array_equal(locality_weights(d2, np.inf), [[1.0, 1.0, 0.0]])
    with pytest.raises(InputError):
        fit_local_choice(np.zeros((4, 1)), cand, np.zeros((3, 1)), 1.0)


def test_the_choice_is_deterministic_and_ties_keep_the_gp():
    x, cand, grid = _two_regions()
    a, _ = fit_local_choice(x, cand, grid, 2.0 / 39)
    b, _ = fit_local_choice(x, cand.copy(), grid, 2.0 / 39)
    q = np.linspace(-1, 1, 7)[:, None]
    np.testing.assert_array_equal(a.weights(q), b.weights(q))
    tie = LocalChoice(x, np.ones((40, 2, 1)), grid, 2, 0.1)
    np.testing.assert_array_equal(tie.weights(q), 0.0)


def assert_ends_and_prior(model: EigenMotion) -> np.ndarray:
    """``model`` meets a training-like start and goal exactly, gives minimum jerk 1 m outside
    every goal, and the same motion alone and in a batch; returns that motion."""
    train = gp_reaches(1, 40)
    start, goal = train.positions[0, 0], train.positions[0, -1]
    out = model.generate(start, goal).positions
    np.testing.assert_array_equal(out[[0, -1]], np.stack([start, goal]))
    far_goal = goal + np.array([1.0, 0.0, 0.0])  # 1 m outside every goal
    far = model.generate(start, far_goal).positions
    assert np.all(np.isfinite(far))
    np.testing.assert_allclose(far, minimum_jerk(start, far_goal, F), atol=1e-3)
    batch = model.generate_batch(np.stack([start, start]), np.stack([goal, far_goal]))
    np.testing.assert_allclose(batch[0], out, atol=1e-12)
    return out


@pytest.mark.parametrize("blend", ["kernel", "kernel+linear"])
def test_a_local_blend_model_meets_its_ends_and_gives_the_prior_far_away(blend):
    model = EigenMotion.fit(gp_reaches(0, 40), blend=blend, blend_choice="local")
    out = assert_ends_and_prior(model)
    again = EigenMotion.fit(gp_reaches(0, 40), blend=blend, blend_choice="local")
    start, goal = gp_reaches(1, 40).positions[0, [0, -1]]
    np.testing.assert_array_equal(again.generate(start, goal).positions, out)


def test_a_local_blend_model_survives_save_and_load(tmp_path):
    base = EigenMotion.fit(gp_reaches(0, 40), blend="kernel", blend_choice="local")
    # force a local choice (the GP reaches have no regional difference)
    v = base.values
    inputs = np.concatenate([v[:, 0], v[:, -1]], axis=1)
    rng = np.random.default_rng(4)
    local = LocalChoice(inputs, rng.uniform(size=(40, 5, 6)), np.asarray(weight_grid(1)), 1, 0.05)
    coupled = replace(base.coupled, local=local, kernel_weights=(1.0,) * 6)
    model = replace(base, coupled=coupled, _cache={})
    assert model.prior is not None  # the kernel regression is kept for the local choice
    loaded = EigenMotion.load(model.save(tmp_path / "local.npz"))
    assert loaded.coupled.local is not None and loaded.coupled.local.locality == 0.05
    s, g = v[2, 0].reshape(2, 3), v[2, -1].reshape(2, 3) + 0.01
    np.testing.assert_array_equal(loaded.generate(s, g).positions, model.generate(s, g).positions)
    with np.load(tmp_path / "local.npz", allow_pickle=False) as z:
        arrays = dict(z)
    arrays["coupled_local_grid"] = -arrays["coupled_local_grid"]
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(DataFormatError, match="coupled_local"):
        EigenMotion.load(tmp_path / "bad.npz")
