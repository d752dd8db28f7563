"""Tests of large batches computed in chunks of motions."""

import numpy as np

from eigenmotion.generate import ConstraintSpec, EigenMotion
from eigenmotion.generate.chunks import MOTIONS_PER_CHUNK, in_chunks
from eigenmotion.generate.interior_blend import InteriorChoice
from test_coupled import gp_reaches


def test_in_chunks_gathers_the_chunks_results_in_order():
    x = np.arange(23.0).reshape(23, 1)
    calls = []

    def double(a, b):
        calls.append(a.shape[0])
        assert b is None
        return np.concatenate([2.0 * a, a], axis=1)

    np.testing.assert_array_equal(in_chunks(double, (x, None), size=5), np.hstack([2 * x, x]))
    assert calls == [5, 5, 5, 5, 3]
    calls.clear()
    in_chunks(double, (x, None), size=23)
    assert calls == [23]  # a batch that fits is one call


def test_a_batch_larger_than_a_chunk_is_every_motion_generated_alone():
    model = EigenMotion.fit(gp_reaches(0, 40))  # the default: an interior choice, blends, fade
    assert isinstance(model.coupled.local, InteriorChoice)
    v = model.values
    n = 2 * MOTIONS_PER_CHUNK + 17
    rng = np.random.default_rng(3)
    pick = rng.integers(0, v.shape[0], n)
    s = (v[pick, 0] + rng.normal(0, 0.01, (n, 6))).reshape(n, 2, 3)
    g = (v[pick, -1] * rng.uniform(0.6, 1.4, (n, 6))).reshape(n, 2, 3)
    g[::50] += 1.0  # far outside: the prior's motion
    for spec in (ConstraintSpec(), ConstraintSpec(True, True)):
        batch = model.generate_batch(s, g, constraints=spec)
        assert batch.shape == (n, v.shape[1], 2, 3)
        np.testing.assert_array_equal(batch[:, 0], s)
        np.testing.assert_array_equal(batch[:, -1], g)
        for b in range(0, n, 7):
            one = model.generate(s[b], g[b], constraints=spec).positions
            np.testing.assert_allclose(batch[b], one, rtol=0.0, atol=1e-12)
    spec = ConstraintSpec.make(via_times=[0.5])
    via = 0.5 * (s + g)[:, None]
    batch = model.generate_batch(s, g, constraints=spec, via_points=via)
    np.testing.assert_allclose(batch[:, v.shape[1] // 2], via[:, 0], atol=1e-9)
    for b in (0, MOTIONS_PER_CHUNK, n - 1):
        one = model.generate_batch(
            s[b : b + 1], g[b : b + 1], constraints=spec, via_points=via[b : b + 1]
        )
        np.testing.assert_allclose(batch[b], one[0], rtol=0.0, atol=1e-12)
