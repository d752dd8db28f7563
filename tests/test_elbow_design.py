"""Tests of the polynomial design with trial-wise cross-validation behind the elbow signal."""

import numpy as np
import pytest

from eigenmotion.generate.elbow import response_surface_features
from eigenmotion.generate.elbow_design import PolynomialDesign, decay, design_features


def test_decay_recovers_a_shared_profile_exactly():
    rng = np.random.default_rng(0)
    g = np.exp(-3 * np.linspace(0, 1, 11))
    a = rng.normal(size=(7, 1, 2))
    np.testing.assert_allclose(decay(a * g[None, :, None]), g / g[0], rtol=1e-12)
    np.testing.assert_array_equal(decay(np.zeros((3, 5))), np.zeros(5))


def test_cross_validation_is_out_of_fold_and_exact_on_polynomials():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(10, 6, 2))
    y = np.stack([1 + x[..., 0] * x[..., 1], x[..., 0] ** 2 - x[..., 1]], axis=-1)
    design = PolynomialDesign(x, 2)
    folds = np.arange(10) % 5
    plain, corrected = design.cv_predictions(y, folds, 0.0, circular=False)
    np.testing.assert_allclose(plain, y, atol=1e-9)  # a quadratic is fitted exactly
    np.testing.assert_allclose(corrected, y, atol=1e-9)
    noisy = y + rng.normal(0, 0.1, y.shape)
    p1, c1 = design.cv_predictions(noisy, folds, 1e-3, circular=False)
    changed = noisy.copy()
    changed[folds == 2] += 5.0  # a fold's own outputs never enter its predictions
    p2, _ = design.cv_predictions(changed, folds, 1e-3, circular=False)
    np.testing.assert_allclose(p1[folds == 2], p2[folds == 2], atol=1e-12)
    assert not np.allclose(p1[folds != 2], p2[folds != 2])
    # the start correction makes the first frame exact
    np.testing.assert_allclose(c1[:, 0], noisy[:, 0], atol=1e-12)
    small = PolynomialDesign(x[:2], 2)  # one 6-frame motion per fold: too few for 6 monomials
    assert small.cv_predictions(noisy[:2], np.arange(2), 0.0, circular=False) is None
    assert small.cv_predictions(noisy[:2], np.arange(2), 1e-3, circular=False) is not None


def test_design_features_linear_columns():
    """Trailing regressors marked linear appear once, as they are, after the response surface
    of the others; with none marked the design is the plain response surface."""
    x = np.random.default_rng(0).normal(size=(7, 5))
    plain = design_features(x, 2)
    np.testing.assert_array_equal(plain, response_surface_features(x, 2))
    mixed = design_features(x, 2, 2)
    surface = response_surface_features(x[:, :3], 2)
    assert mixed.shape == (7, surface.shape[1] + 2)
    np.testing.assert_array_equal(mixed[:, : surface.shape[1]], surface)
    np.testing.assert_array_equal(mixed[:, -2:], x[:, 3:])
    with pytest.raises(ValueError, match="n_linear"):
        design_features(x, 2, 5)
