"""Tests of the shared-kernel GP: calibration, shrinkage to the prior, coverage."""

import numpy as np
import pytest
from scipy.stats import chi2

from eigenmotion.errors import InputError
from eigenmotion.generate.distances import sq_distances
from eigenmotion.generate.gp import (
    _kernel,
    band_coverage,
    degrees_of_freedom,
    fit_shared_gp,
    simplest_within_se,
)


def rbf(t: np.ndarray, ell: float) -> np.ndarray:
    return np.exp(-0.5 * (t[:, None] - t[None]) ** 2 / ell**2)


def test_coverage_of_draws_from_a_known_gaussian_process():
    """Curves drawn from a known GP lie inside its Gaussian bands at the nominal rate."""
    rng = np.random.default_rng(0)
    tau = np.linspace(0, 1, 60)
    cov = rbf(tau, 0.1) + 1e-9 * np.eye(60)
    chol = np.linalg.cholesky(cov)
    mean = np.stack([np.sin(3 * tau), tau, tau**2], axis=1)  # (f, 3)
    std = np.array([0.5, 1.0, 2.0]) * np.sqrt(np.diag(cov))[:, None]
    draws = (
        mean
        + np.einsum("fg,ngc->nfc", chol, rng.normal(size=(1500, 60, 3)))
        * std
        / np.sqrt(np.diag(cov))[:, None]
    )
    for level in (0.5, 0.95):
        radius = np.sqrt(chi2.ppf(level, 3))
        got = band_coverage(
            draws, np.broadcast_to(mean, draws.shape), np.broadcast_to(std, draws.shape), radius
        )
        assert got == pytest.approx(level, abs=0.01)


def test_coverage_counts_points_and_skips_exact_ones():
    truth = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [5.0, 5.0, 5.0]])
    std = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    assert band_coverage(truth, np.zeros_like(truth), std, 2.0) == pytest.approx(2 / 3)
    assert np.isnan(band_coverage(truth[3:], np.zeros((1, 3)), std[3:], 2.0))


def gp_data(rng: np.random.Generator, n: int, m: int = 3, noise: float = 0.05):
    """Outputs drawn from a GP over 2-D inputs (shared kernel) plus noise."""
    x = rng.uniform(-1, 1, (n, 2))
    d2 = ((x[:, None] - x[None]) ** 2).sum(-1)
    k = np.exp(-0.5 * d2 / 0.5**2) + 1e-9 * np.eye(n)
    f = np.linalg.cholesky(k) @ rng.normal(size=(n, m))
    return x, f + noise * rng.normal(size=(n, m))


def test_fitted_bands_are_calibrated_on_held_out_draws():
    rng = np.random.default_rng(1)
    inside = {0.5: [], 0.95: []}
    for _ in range(6):
        x, y = gp_data(rng, 160)
        train, test = slice(0, 120), slice(120, None)
        gp = fit_shared_gp({"x": x[train]}, y[train], [[0, 1, 2]])
        assert gp.shrinkage > 0.5 and gp.loo_error < 0.5 * gp.prior_error
        mean, std = gp.mean(x[test]), gp.std(x[test])
        for level in inside:
            inside[level].append(band_coverage(y[test], mean, std, gp.radius(level)))
    assert 0.4 < np.mean(inside[0.5]) < 0.6
    assert 0.9 <= np.mean(inside[0.95]) <= 0.99


@pytest.mark.parametrize("learned", [True, False])
def test_an_output_held_fixed_gets_no_band_and_no_part_in_the_calibration(learned):
    """Three outputs of rounding noise only (the residual of a point that does not move, as
    OpenPose's fitted shoulder): their band is 0 and the band radii are those of the other
    outputs alone, for a learned model and for the prior (outputs the inputs do not predict)."""
    rng = np.random.default_rng(2)
    x, y = gp_data(rng, 120)
    if not learned:
        y = rng.normal(size=y.shape)
    fixed = rng.normal(0, 1e-16, y.shape)
    alone = fit_shared_gp({"x": x}, y, [[0, 1, 2]])
    gp = fit_shared_gp({"x": x}, np.concatenate([y, fixed], axis=1), [[0, 1, 2], [3, 4, 5]])
    assert gp.is_prior == alone.is_prior == (not learned)
    np.testing.assert_array_equal(gp.output_scale[3:], 0.0)
    np.testing.assert_array_equal(gp.std(x[:5])[:, 3:], 0.0)
    np.testing.assert_allclose(gp.radii, alone.radii, rtol=1e-9)
    np.testing.assert_allclose(gp.std(x[:5])[:, :3], alone.std(x[:5]), rtol=1e-9)


def test_a_point_with_one_coordinate_held_fixed_is_calibrated_on_the_other_two():
    """Planar data (z constant, as from a 2-D recording): each point's band is calibrated on
    its x and y, as the coverage counts them; a small but real variance keeps its band."""
    rng = np.random.default_rng(4)
    x, y = gp_data(rng, 120, m=2)
    planar = np.concatenate([y, rng.normal(0, 1e-16, (120, 1))], axis=1)
    alone = fit_shared_gp({"x": x}, y, [[0, 1]])
    gp = fit_shared_gp({"x": x}, planar, [[0, 1, 2]])
    assert gp.output_scale[2] == 0.0 and np.all(gp.radii > 0)
    np.testing.assert_allclose(gp.radii, alone.radii, rtol=1e-9)
    small = np.concatenate([y, 1e-6 * rng.normal(size=(120, 1))], axis=1)
    assert fit_shared_gp({"x": x}, small, [[0, 1, 2]]).output_scale[2] > 0


def test_unpredictable_outputs_give_the_prior():
    """Outputs independent of the inputs: the model is the prior (almost always), and never
    much worse than it on new data."""
    ratios, priors = [], 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        x = rng.uniform(-1, 1, (40, 2))
        y = rng.normal(size=(40, 6))
        gp = fit_shared_gp({"x": x}, y, [[0, 1, 2], [3, 4, 5]])
        assert gp.loo_error <= gp.prior_error
        priors += gp.is_prior
        x_new, y_new = rng.uniform(-1, 1, (400, 2)), rng.normal(size=(400, 6))
        ratios.append(np.mean((y_new - gp.mean(x_new)) ** 2) / np.mean(y_new**2))
        np.testing.assert_allclose(gp.mean(np.array([[50.0, 50.0]])), 0.0, atol=1e-12)
    assert priors >= 4
    assert np.mean(ratios) < 1.03


def test_degrees_of_freedom_is_the_trace_of_the_smoother():
    """Against the explicit smoother matrix: ``K(K + λI)⁻¹``, and with the training mean
    ``11ᵀ/N + K(K + λI)⁻¹(I - 11ᵀ/N)``."""
    rng = np.random.default_rng(3)
    for n, noise in ((5, 1e-3), (12, 0.1), (30, 10.0)):
        x = rng.normal(size=(n, 2))
        k = _kernel(sq_distances(x), 0.7, 2.0, 0.5)
        eigval, eigvec = np.linalg.eigh(k)
        eigval = np.maximum(eigval, 0.0)
        smoother = k @ np.linalg.inv(k + noise * np.eye(n))
        centre = np.full((n, n), 1.0 / n)
        with_mean = centre + smoother @ (np.eye(n) - centre)
        assert degrees_of_freedom(eigval, eigvec, noise, False) == pytest.approx(
            np.trace(smoother), rel=1e-9
        )
        assert degrees_of_freedom(eigval, eigvec, noise, True) == pytest.approx(
            np.trace(with_mean), rel=1e-9
        )


def test_simplest_within_one_standard_error():
    rng = np.random.default_rng(4)
    best = 1.0 + 0.3 * rng.normal(size=20)
    near = best + 0.05 * rng.normal(size=20) + 0.001  # within noise of the best
    worse = best + 0.5  # clearly worse, simplest of all
    errors = np.stack([best, near, worse])
    assert simplest_within_se(errors, np.array([10.0, 3.0, 1.0])) == 1
    assert simplest_within_se(errors, np.array([3.0, 10.0, 1.0])) == 0  # best is simplest
    assert simplest_within_se(errors[[0, 2]], np.array([10.0, 1.0])) == 0  # nothing near
    ties = np.stack([best, best + 0.0])
    assert simplest_within_se(ties, np.array([2.0, 2.0])) == 0
    broken = np.stack([best, np.full(20, np.nan), near])
    assert simplest_within_se(broken, np.array([10.0, 0.0, 3.0])) == 2  # NaN never kept


def test_one_se_selection_is_near_the_best_and_simpler():
    """``selection="one-se"``: LOO error at least the best candidate's, within one standard
    error of it (paired per trial), and no more degrees of freedom than the best's."""

    def dof(gp):
        k = _kernel(
            sq_distances(gp.inputs), gp.length_scale, gp.broad_length_scale, gp.broad_weight
        )
        eigval, eigvec = np.linalg.eigh(k)
        centred = bool(np.any(gp.output_mean != 0))
        df = degrees_of_freedom(np.maximum(eigval, 0.0), eigvec, gp.noise, centred)
        return gp.shrinkage * gp.rank * df

    simpler = 0
    for seed in range(5):
        rng = np.random.default_rng(seed)
        x, y = gp_data(rng, 10, noise=0.3)
        fits = {s: fit_shared_gp({"x": x}, y, [[0, 1, 2]], selection=s) for s in ("best", "one-se")}
        best, one_se = fits["best"], fits["one-se"]
        if best.is_prior or one_se.is_prior:
            continue
        assert one_se.loo_error >= best.loo_error - 1e-12
        diff = np.linalg.norm(one_se.loo_residuals, axis=1) - np.linalg.norm(
            best.loo_residuals, axis=1
        )
        assert diff.mean() <= diff.std(ddof=1) / np.sqrt(len(diff)) + 1e-12
        assert dof(one_se) <= dof(best) + 1e-9
        simpler += dof(one_se) < dof(best) - 1e-9
    assert simpler >= 1


def test_errors():
    with pytest.raises(InputError, match="selection"):
        fit_shared_gp({"x": np.zeros((4, 1))}, np.zeros((4, 3)), [[0]], selection="smallest")
    with pytest.raises(InputError, match="N >= 3"):
        fit_shared_gp({"x": np.zeros((2, 1))}, np.zeros((2, 3)), [[0]])
    gp = fit_shared_gp({"x": np.arange(5.0)[:, None]}, np.arange(15.0).reshape(5, 3), [[0, 1, 2]])
    with pytest.raises(InputError, match="band level"):
        gp.radius(0.999)


@pytest.mark.parametrize("criterion", ["mean", "median"])
def test_block_shrinkage_sends_unpredictable_outputs_to_the_prior(criterion):
    """Outputs 0-2 follow the inputs, outputs 3-5 are noise independent of them: with one block
    per output set the noise block gets β = 0 (the prior, zero mean) and the other keeps its
    learned mean, by either criterion (the median alone would keep β = 0.2 of the noise);
    without blocks both share one β."""
    rng = np.random.default_rng(7)
    x, y = gp_data(rng, 60)
    noise = rng.normal(0, 1.0, (60, 3))
    outputs = np.concatenate([y, noise], axis=1)
    groups = [[0, 1, 2], [3, 4, 5]]
    gp = fit_shared_gp({"x": x}, outputs, groups, blocks=groups, block_criterion=criterion)
    query = rng.uniform(-1, 1, (20, 2))
    mean = gp.mean(query)
    np.testing.assert_array_equal(gp.dual[:, 3:], 0.0)
    np.testing.assert_array_equal(mean[:, 3:], 0.0)
    assert gp.shrinkage > 0.5 and np.abs(mean[:, :3]).max() > 0.1
    shared = fit_shared_gp({"x": x}, outputs, groups)
    assert np.abs(shared.mean(query)[:, 3:]).max() > 0  # one β: the noise block follows too
    # all blocks unpredictable: the prior itself
    prior = fit_shared_gp({"x": x}, rng.normal(size=(60, 6)), groups, blocks=groups)
    assert prior.is_prior


def test_block_shrinkage_factor_is_the_least_squares_choice():
    """A block whose LOO predictions are exactly half the outputs gets β = 1 if it is kept and the
    per-block choice minimises its LOO error over the grid of factors."""
    from eigenmotion.generate.gp import SHRINKAGES, block_shrinkage

    rng = np.random.default_rng(8)
    y = rng.normal(size=(30, 4))
    loo = np.concatenate([y[:, :2], rng.normal(size=(30, 2))], axis=1)
    betas = block_shrinkage(y, loo, np.ones(30), [[0, 1], [2, 3]], 0.5)
    np.testing.assert_array_equal(betas, [1.0, 1.0, 0.0, 0.0])
    half = block_shrinkage(y, 2 * y, np.ones(30), [[0, 1, 2, 3]], 0.0)
    np.testing.assert_allclose(half, 0.5)
    assert 0.5 in SHRINKAGES
    # columns outside every block keep the default
    np.testing.assert_array_equal(block_shrinkage(y, loo, np.ones(30), [[0]], 0.3)[1:], 0.3)


def test_the_median_criterion_keeps_what_most_trials_gain():
    """A block predicted exactly but for 6 of 30 trials, which its prediction overshoots by 4
    times their outputs (the trials a leave-one-out prediction extrapolates to): the mean of the
    error norms shrinks the block, the median keeps all of it."""
    from eigenmotion.generate.gp import block_shrinkage

    rng = np.random.default_rng(9)
    y = rng.normal(size=(30, 2))
    loo = y.copy()
    loo[:6] *= 5.0
    w = np.ones(30)
    mean = block_shrinkage(y, loo, w, [[0, 1]], 0.0, "mean")[0]
    assert 0.0 < mean < 0.9
    assert block_shrinkage(y, loo, w, [[0, 1]], 0.0, "median")[0] == 1.0
    with pytest.raises(InputError, match="block_criterion"):
        fit_shared_gp({"x": np.zeros((4, 1))}, np.zeros((4, 3)), [[0]], block_criterion="mode")


def test_small_sample_tail_is_heavier_and_tends_to_chi():
    from scipy.stats import chi

    from eigenmotion.generate.gp import error_norm_ppf

    for level in (0.9, 0.95, 0.99):
        assert error_norm_ppf(level, 3, 8) > chi.ppf(level, 3)
        assert error_norm_ppf(level, 3, 100000) == pytest.approx(chi.ppf(level, 3), rel=1e-3)
