"""Squared distances: against direct differences, and the leave-one-out form."""

import numpy as np

from eigenmotion.generate.distances import others_sq_distances, sq_distances


def test_sq_distances_match_direct_differences():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(5, 7)), rng.normal(size=(4, 7))
    direct = ((a[:, None] - b[None]) ** 2).sum(-1)
    np.testing.assert_allclose(sq_distances(a, b), direct, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(sq_distances(a, b, (b * b).sum(-1)), sq_distances(a, b))
    np.testing.assert_allclose(sq_distances(a), sq_distances(a, a), rtol=0, atol=0)


def test_equal_inputs_are_zero_not_negative():
    x = np.full((3, 48), 0.3) + np.arange(3)[:, None] * 1e-9
    d = sq_distances(x)
    assert (d >= 0).all()
    assert np.all(np.diag(d) < 1e-12)


def test_others_have_inf_on_the_diagonal():
    x = np.random.default_rng(1).normal(size=(6, 3))
    d = others_sq_distances(x)
    assert np.all(np.isinf(np.diag(d)))
    off = ~np.eye(6, dtype=bool)
    np.testing.assert_array_equal(d[off], sq_distances(x)[off])
    nearest = d.min(axis=1)
    direct = np.array(
        [min(((x[i] - x[j]) ** 2).sum() for j in range(6) if j != i) for i in range(6)]
    )
    np.testing.assert_allclose(nearest, direct, rtol=1e-12)
