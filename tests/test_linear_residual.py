"""Tests of the ridge regression of the residual that is linear in the boundary values."""

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.generate.linear_residual import (
    FactoredLinear,
    fit_linear_residual,
    smoothed_boundaries,
)


def test_the_linear_regression_is_least_squares_and_its_loo_exact():
    """Without a ridge the fit is ordinary least squares; its closed-form leave-one-out errors
    equal refitting without each trial; an exactly linear relation is predicted exactly."""
    rng = np.random.default_rng(5)
    x = rng.normal(size=(12, 3))
    y = np.c_[x @ [1.0, -2.0, 0.5] + 3.0, rng.normal(size=12)]
    model, loo = fit_linear_residual(x, y, ridges=(0.0,))
    ref = np.linalg.lstsq(np.c_[np.ones(12), x], y, rcond=None)[0]
    np.testing.assert_allclose(model.predict(x), np.c_[np.ones(12), x] @ ref, atol=1e-10)
    for i in range(12):
        keep = np.arange(12) != i
        sub, _ = fit_linear_residual(x[keep], y[keep], ridges=(0.0,))
        np.testing.assert_allclose(loo[i], y[i] - sub.predict(x[i : i + 1])[0], atol=1e-9)
    np.testing.assert_allclose(loo[:, 0], 0.0, atol=1e-9)
    far = x[:1] + 10.0
    np.testing.assert_allclose(model.predict(far)[0, 0], far[0] @ [1.0, -2.0, 0.5] + 3.0)


def test_a_larger_ridge_is_chosen_for_outputs_unrelated_to_the_inputs():
    rng = np.random.default_rng(6)
    x = rng.normal(size=(15, 6))
    model, loo = fit_linear_residual(x, rng.normal(size=(15, 4)))
    assert model.ridge == max((1e-3, 1e-2, 1e-1, 1.0))
    assert np.isfinite(loo).all()
    with pytest.raises(InputError):
        fit_linear_residual(x[:2], np.zeros((2, 1)))


def test_an_input_constant_up_to_rounding_gives_no_trend():
    """Inputs that differ between the trials only by rounding (a closed path's start and goal,
    the same in every demonstration) carry no trend: away from them the prediction stays the
    training mean instead of a rounding error standardised into a slope."""
    rng = np.random.default_rng(8)
    x = np.c_[np.full(20, 0.4) + rng.normal(scale=1e-16, size=20), rng.normal(size=20)]
    y = np.c_[3.0 * x[:, 1], rng.normal(size=20)]
    model, loo = fit_linear_residual(x, y)
    assert model.scale[0] == 1.0 and model.scale[1] == pytest.approx(x[:, 1].std())
    moved = np.c_[x[:, 0] + 0.2, x[:, 1]]  # 0.2 off in the constant input
    np.testing.assert_allclose(model.predict(moved), model.predict(x), atol=1e-9)
    assert np.isfinite(loo).all()
    constant = np.full((20, 2), 0.4) + rng.normal(scale=1e-16, size=(20, 2))
    model, _ = fit_linear_residual(constant, y)
    np.testing.assert_allclose(model.predict(constant[:1] + 1.0)[0], y.mean(axis=0), atol=1e-9)


def test_fitted_on_other_inputs_the_loo_is_each_trial_from_the_others_coefficients():
    """With ``fit_inputs`` the coefficients come from those inputs, and each trial's
    leave-one-out error is its output minus the other trials' fit read at its ``inputs``."""
    rng = np.random.default_rng(7)
    x = rng.normal(size=(14, 3))
    x_fit = x + rng.normal(0, 0.1, x.shape)
    y = rng.normal(size=(14, 2)) + x[:, :1]
    model, loo = fit_linear_residual(x, y, ridges=(0.0,), fit_inputs=x_fit)
    ref, _ = fit_linear_residual(x_fit, y, ridges=(0.0,))
    np.testing.assert_allclose(model.predict(x), ref.predict(x), atol=1e-10)
    for i in range(14):
        keep = np.arange(14) != i
        sub, _ = fit_linear_residual(x_fit[keep], y[keep], ridges=(0.0,))
        np.testing.assert_allclose(loo[i], y[i] - sub.predict(x[i : i + 1])[0], atol=1e-9)
    with pytest.raises(InputError):
        fit_linear_residual(x, y, fit_inputs=x_fit[:, :2])


def test_a_ridge_per_block_is_each_blocks_own_best():
    """Outputs interleaved in two blocks: the related block gets a small ridge, the unrelated
    one the largest, and each block's fit and errors are those of its own ridge alone."""
    rng = np.random.default_rng(8)
    x = rng.normal(size=(20, 4))
    related = x @ rng.normal(size=(4, 3))
    y = np.empty((20, 6))
    y[:, 0::2], y[:, 1::2] = related, rng.normal(size=(20, 3))
    model, loo = fit_linear_residual(x, y, blocks=2)
    assert model.ridge == 1.0
    for cols in (slice(0, None, 2), slice(1, None, 2)):
        alone = [fit_linear_residual(x, y[:, cols], ridges=(r,)) for r in (1e-3, 1e-2, 1e-1, 1.0)]
        best = min(alone, key=lambda m: np.linalg.norm(m[1], axis=1).mean())
        np.testing.assert_allclose(model.predict(x)[:, cols], best[0].predict(x), atol=1e-10)
        np.testing.assert_allclose(loo[:, cols], best[1], atol=1e-10)
    with pytest.raises(InputError):
        fit_linear_residual(x, y, blocks=4)


def test_smoothed_boundaries_of_a_smooth_motion_are_its_ends_and_ignore_end_frame_noise():
    tau = np.linspace(0.0, 1.0, 101)
    smooth = np.stack([np.c_[0.3 * tau, 0.1 + 0.2 * tau**2, np.full(101, 0.5)]] * 2)  # (2, f, 3)
    ends = smoothed_boundaries(smooth)
    np.testing.assert_allclose(ends, np.c_[smooth[:, 0], smooth[:, -1]], atol=5e-3)
    noisy = smooth.copy()
    noisy[:, 0] += 0.05  # a 5 cm glitch on the first frame
    moved = smoothed_boundaries(noisy) - ends
    assert np.abs(moved).max() < 0.05 and np.abs(moved[:, 3:]).max() < 1e-3
    np.testing.assert_array_equal(smoothed_boundaries(smooth), ends)  # deterministic


@pytest.mark.parametrize("blocks", [1, 3])
def test_the_factored_prediction_is_the_weighted_matrix_product(blocks):
    """``(x G + o) Vᵀ`` times the factor equals ``[1, (x - c)/s] (B ⊙ w)`` within 1e-12, near
    and far (10 spreads) from the training inputs, with one ridge (rank: the number of trials)
    and one per block."""
    rng = np.random.default_rng(11)
    n, q, f, d = 6, 8, 7, 3  # more inputs than trials, as start and goal of 8 points are
    x = rng.normal(0.3, 0.05, (n, q))
    y = rng.normal(size=(n, f * d))
    model, _ = fit_linear_residual(x, y, blocks=blocks)
    w = np.array([0.5, 0.0, 1.0])
    fast = FactoredLinear.make(model, w, f)
    assert fast.basis.shape[0] == n if blocks == 1 else n <= fast.basis.shape[0] <= q + 1
    queries = np.concatenate([x, x + rng.normal(0.0, 0.5, (n, q))])  # the second half far away
    factor = rng.uniform(0.0, 1.0, 2 * n)
    ref = (model.predict(queries).reshape(-1, f, d) * w) * factor[:, None, None]
    got = fast.predict(queries, factor)
    assert got.shape == (2 * n, f, d)
    np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(got[..., 1], 0.0)  # weight 0: nothing
    m = fast.ends[:, 1]
    np.testing.assert_array_equal(fast.ends[[0, -1]], [[1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(fast.ends[:, 0], 1.0 - m, atol=0.0)
