"""Tests of the ridge regression of the residual that is linear in the boundary values."""

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.generate.linear_residual import fit_linear_residual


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
