"""Tests of eigenmotion generation (docs/method.md §4): boundary values, closed form, variants, I/O."""

from __future__ import annotations

import functools
import json
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import solve

from eigenmotion.errors import ConditioningWarning, DataFormatError, InputError
from eigenmotion.generate import (
    EigenMotion,
    EigenMotionOptions,
    explained_variance,
    explained_variance_table,
    minimum_jerk,
)
from eigenmotion.generate.constraints import ConstraintSpec, constraint_rows, correction_basis
from eigenmotion.generate.duration import DurationModel
from eigenmotion.generate.eigenmotion import boundary_blend
from eigenmotion.generate.regression import fit_kernel_ridge
from eigenmotion.types import TrialSet, normalised_time

F = 101
POINTS = (
    "l_thumb",
    "l_middle",
    "l_pinky",
    "l_shoulder",
    "r_thumb",
    "r_middle",
    "r_pinky",
    "r_shoulder",
)


def random_trials(
    seed: int, n: int = 12, points: tuple[str, ...] = POINTS, shared_start: bool = False
) -> TrialSet:
    """Smooth random reaches: minimum-jerk blend plus goal-dependent sine bumps (vanishing at ends)."""
    rng = np.random.default_rng(seed)
    p = len(points)
    tau = normalised_time(F)
    start = rng.normal(0.0, 0.05, (n, p, 3))
    if shared_start:
        start[:] = start[0]
    goal = rng.normal(0.3, 0.15, (n, p, 3))
    bumps = np.stack([np.sin(np.pi * (j + 1) * tau) for j in range(4)], axis=1)  # (f, 4)
    amp = rng.normal(0.0, 0.02, (n, 4, p, 3)) + 0.1 * (goal - 0.3)[:, None]
    pos = minimum_jerk(start, goal, F) + np.einsum("fj,njpc->nfpc", bumps, amp)
    durations = 0.6 + 1.5 * np.linalg.norm(goal - start, axis=-1).mean(axis=1)
    return TrialSet(
        pos, points, durations, goal[:, 0], dataset="random test reaches", synthetic=True
    )


@functools.cache
def model(representation: str, weighting: str, conditioning: str = "none") -> EigenMotion:
    return EigenMotion.fit(
        random_trials(0),
        representation=representation,
        weighting=weighting,
        conditioning=conditioning,
    )


boundary = st.lists(st.floats(-1.0, 1.0), min_size=48, max_size=48).map(
    lambda v: np.array(v).reshape(2, len(POINTS), 3)
)
variants = st.sampled_from(
    [
        ("absolute", "uniform", "none"),
        ("absolute", "eigenvalue", "none"),
        ("residual", "uniform", "kernel"),
        ("residual", "eigenvalue", "none"),
        ("absolute", "uniform", "kernel"),
    ]
)


@settings(max_examples=40, deadline=None)
@given(sg=boundary, variant=variants, v0=st.booleans(), v1=st.booleans())
def test_boundary_values_met_exactly(sg, variant, v0, v1):
    m = model(*variant)
    traj = m.generate(sg[0], sg[1], 1.3, constraints=ConstraintSpec(v0, v1))
    assert traj.positions.shape == (F, len(POINTS), 3)
    np.testing.assert_allclose(traj.positions[0], sg[0], atol=1e-9, rtol=0)
    np.testing.assert_allclose(traj.positions[-1], sg[1], atol=1e-9, rtol=0)
    vel = traj.velocities()
    if v0:
        np.testing.assert_allclose(vel[0], 0.0, atol=1e-9)
    if v1:
        np.testing.assert_allclose(vel[-1], 0.0, atol=1e-9)


@settings(max_examples=20, deadline=None)
@given(sg=boundary, variant=variants, via=st.lists(st.floats(-1, 1), min_size=48, max_size=48))
def test_via_points_and_velocities_met(sg, variant, via):
    m = model(*variant)
    via_points = np.array(via).reshape(2, len(POINTS), 3)
    times = [0.3, 0.65]  # 0.3 is a grid frame, 0.65 as well; values are on the grid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)  # 6 rows > 4 components
        traj = m.generate(
            sg[0],
            sg[1],
            1.0,
            constraints=ConstraintSpec.make(True, True, times),
            via_points=via_points,
        )
    np.testing.assert_allclose(
        traj.positions[[0, 30, 65, -1]], np.stack([sg[0], *via_points, sg[1]]), atol=1e-9
    )
    np.testing.assert_allclose(traj.velocities()[[0, -1]], 0.0, atol=1e-8)


@pytest.mark.parametrize("representation", ["absolute", "residual"])
@pytest.mark.parametrize("weighting", ["uniform", "eigenvalue"])
def test_mean_end_points_give_the_mean(representation, weighting):
    m = model(representation, weighting)
    mean = m.mean_trajectory().reshape(F, len(POINTS), 3)
    traj = m.generate(mean[0], mean[-1], 1.0)
    np.testing.assert_allclose(traj.positions, mean, atol=1e-12)


def test_absolute_closed_form_matches_eq8_and_kkt():
    """Uniform: eq. (8) written out; eigenvalue weighting: the KKT system solved by scipy."""
    rng = np.random.default_rng(3)
    s, g = rng.normal(0, 0.1, (2, len(POINTS), 3))
    for weighting in ("uniform", "eigenvalue"):
        m = model("absolute", weighting)
        out = m.generate(s, g, 1.0).positions.reshape(F, -1)
        for i in range(m.n_parameters):
            a = m.pca.components[i]  # (f, 4)
            c = a[[0, -1]]
            d = np.array([s.reshape(-1)[i], g.reshape(-1)[i]]) - m.pca.mean[[0, -1], i]
            if weighting == "uniform":
                ata_inv = np.linalg.inv(a.T @ a)
                coef = ata_inv @ c.T @ np.linalg.solve(c @ ata_inv @ c.T, d)
            else:
                w = np.diag(1.0 / m.pca.eigenvalues[i])
                kkt = np.block([[w, c.T], [c, np.zeros((2, 2))]])
                coef = solve(kkt, np.concatenate([np.zeros(4), d]))[:4]
            np.testing.assert_allclose(out[:, i], m.pca.mean[:, i] + a @ coef, atol=1e-10)


def test_pca_matches_sample_covariance():
    trials = random_trials(1)
    m = EigenMotion.fit(trials, representation="absolute", conditioning="none")
    values = trials.positions.reshape(len(trials), F, -1)
    for i in (0, 7, 23):
        lam, vec = np.linalg.eigh(np.cov(values[:, :, i], rowvar=False))
        np.testing.assert_allclose(m.pca.eigenvalues[i], lam[::-1][:4], rtol=1e-8)
        overlap = np.abs(vec[:, ::-1][:, :4].T @ m.pca.components[i])
        np.testing.assert_allclose(np.diag(overlap), 1.0, atol=1e-6)
        assert m.explained_variance[i] == pytest.approx(lam[::-1][:4].sum() / lam.sum())
    table = explained_variance_table(trials, npc=4)
    assert table["mean"] == pytest.approx(np.mean(explained_variance(values, 4)))
    assert 0.0 < table["min"] <= table["mean"] <= 1.0


def test_batch_matches_single_calls():
    rng = np.random.default_rng(4)
    starts = rng.normal(0, 0.1, (7, len(POINTS), 3))
    goals = rng.normal(0.3, 0.1, (7, len(POINTS), 3))
    for variant in [("residual", "uniform", "kernel"), ("absolute", "eigenvalue", "none")]:
        m = model(*variant)
        batch = m.generate_batch(starts, goals, constraints=ConstraintSpec(zero_end_velocity=True))
        assert batch.shape == (7, F, len(POINTS), 3)
        for b in range(7):
            single = m.generate(
                starts[b], goals[b], 1.0, constraints=ConstraintSpec(zero_end_velocity=True)
            ).positions
            np.testing.assert_allclose(batch[b], single, atol=1e-12)


def test_shared_start_absolute_warns_but_meets_boundaries():
    trials = random_trials(5, shared_start=True)
    start = trials.positions[0, 0] + 0.05
    goal = trials.positions[3, -1]
    absolute = EigenMotion.fit(trials, options=EigenMotionOptions.paper())
    with pytest.warns(ConditioningWarning, match="share a start"):
        traj = absolute.generate(start, goal, 1.0)
    np.testing.assert_allclose(traj.positions[[0, -1]], [start, goal], atol=1e-9)
    assert np.isfinite(traj.positions).all()
    assert np.abs(traj.positions).max() < 2.0  # no blow-up from huge coefficients
    residual = EigenMotion.fit(trials)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConditioningWarning)
        traj = residual.generate(start, goal, 1.0)
    np.testing.assert_allclose(traj.positions[[0, -1]], [start, goal], atol=1e-9)


def goal_dependent_trials(seed: int, n: int = 30) -> TrialSet:
    """Reaches to targets on a plane whose path shape varies smoothly (non-linearly) with the target."""
    rng = np.random.default_rng(seed)
    p = len(POINTS)
    tau = normalised_time(F)
    target = rng.uniform(-1.0, 1.0, (n, 2))
    start = np.broadcast_to(rng.normal(0.0, 0.05, (p, 3)), (n, p, 3)) + rng.normal(
        0, 0.003, (n, p, 3)
    )
    mix = rng.normal(0.0, 0.2, (2, p, 3))
    goal = 0.3 + np.einsum("nk,kpc->npc", target, mix)
    shape = np.sin(np.pi * tau)[:, None] * np.array([1.0, 0.0]) + np.sin(2 * np.pi * tau)[
        :, None
    ] * np.array([0.0, 1.0])
    amp = 0.05 * np.stack([np.cos(2 * target[:, 0]), np.sin(2 * target[:, 1])], axis=1)  # (n, 2)
    bump = np.einsum("fk,nk->nf", shape, amp)[:, :, None, None] * np.array([0.0, 0.3, 1.0])
    pos = (
        minimum_jerk(start, goal, F)
        + bump
        + rng.normal(0, 0.001, (n, 1, p, 3)) * np.sin(np.pi * tau)[:, None, None]
    )
    return TrialSet(
        pos, POINTS, np.ones(n), goal[:, 0], dataset="goal-dependent test reaches", synthetic=True
    )


def test_goal_conditioning_beats_the_mean_on_held_out_goals():
    """Path shapes depend on the goal: the kernel prior must predict held-out trials better."""
    trials = goal_dependent_trials(6)
    err = {"kernel": [], "none": []}
    for t in range(0, 30, 3):
        train = trials.subset(np.delete(np.arange(30), t))
        truth = trials.positions[t]
        for cond in err:
            m = EigenMotion.fit(train, conditioning=cond)
            y = m.generate(truth[0], truth[-1]).positions
            err[cond].append(np.sqrt(np.mean((y - truth) ** 2)))
    assert np.median(err["kernel"]) < 0.5 * np.median(err["none"])


def test_neighbours_equals_a_model_of_the_nearest_trials():
    trials = random_trials(7, n=20)
    m = EigenMotion.fit(trials, neighbours=8, conditioning="none")
    start, goal = trials.positions[2, 0] + 0.01, trials.positions[2, -1] - 0.02
    d2 = ((trials.positions[:, -1].reshape(20, -1) - goal.reshape(-1)) ** 2).sum(axis=1)
    nearest = np.sort(np.argsort(d2)[:8])
    ref = EigenMotion.fit(trials.subset(nearest), conditioning="none")
    np.testing.assert_allclose(
        m.generate(start, goal, 1.0).positions, ref.generate(start, goal, 1.0).positions, atol=1e-12
    )
    batch = m.generate_batch(np.stack([start, start]), np.stack([goal, trials.positions[9, -1]]))
    np.testing.assert_allclose(batch[0], ref.generate(start, goal, 1.0).positions, atol=1e-12)


def test_duration_model_and_velocity_units():
    trials = random_trials(8, n=20)
    m = EigenMotion.fit(trials)
    start, goal = trials.positions[0, 0], trials.positions[0, -1]
    traj = m.generate(start, goal)
    dist = np.sqrt(np.mean(np.sum((goal - start) ** 2, axis=-1)))
    slope, intercept = np.polyfit(
        np.sqrt(np.mean(np.sum((trials.positions[:, -1] - trials.positions[:, 0]) ** 2, -1), -1)),
        trials.durations,
        1,
    )
    assert traj.duration == pytest.approx(intercept + slope * dist, rel=1e-9)
    np.testing.assert_allclose(
        traj.velocities(),
        np.gradient(traj.positions, 1 / (F - 1), axis=0, edge_order=2) / traj.duration,
    )
    assert m.predict_duration(np.stack([start]), np.stack([goal]))[0] == pytest.approx(
        traj.duration
    )


@given(st.floats(-10.0, 10.0))
def test_duration_model_scalar_equals_array(distance):
    model = DurationModel(0.4, 0.9, 0.5, 2.0)  # clips below and above inside the range drawn
    one = model(distance)
    assert one == model(np.array([distance]))[0]
    assert 0.5 <= one <= 2.0


def test_generic_parameters():
    rng = np.random.default_rng(9)
    tau = normalised_time(F)
    values = rng.normal(0, 1, (10, 1, 5)) + np.sin(np.pi * tau)[None, :, None] * rng.normal(
        1, 0.2, (10, 1, 5)
    )
    m = EigenMotion.fit_parameters(values, np.ones(10), [f"q{i}" for i in range(5)], npc=3)
    s, g = rng.normal(0, 1, (2, 5))
    out = m.generate_parameters(s, g, constraints=ConstraintSpec(zero_start_velocity=True))
    np.testing.assert_allclose(out[[0, -1]], [s, g], atol=1e-12)
    assert m.generate_batch(np.stack([s, s]), np.stack([g, g])).shape == (2, F, 5)
    with pytest.raises(InputError, match="generic parameters"):
        m.generate(s, g)


def test_errors_are_clear():
    trials = random_trials(10, n=5)
    with pytest.raises(InputError, match="only 4 meaningful components, fewer than npc=5"):
        EigenMotion.fit(trials, npc=5)
    with pytest.raises(InputError, match="unknown point"):
        EigenMotion.fit(trials, points=["l_elbow"])
    with pytest.raises(InputError, match="gp_selection must be one of"):
        EigenMotion.fit(trials, gp_selection="smallest")
    with pytest.raises(InputError, match="representation must be one of"):
        EigenMotion.fit(trials, representation="polar")
    with pytest.raises(InputError, match="unknown eigenmotion option"):
        EigenMotion.fit(trials, n_components=3)
    with pytest.raises(InputError, match="neighbours=8 but only 5"):
        EigenMotion.fit(trials, neighbours=8)
    m = EigenMotion.fit(trials, npc=3)
    with pytest.raises(InputError, match=r"start \(m\) must have shape \(8, 3\)"):
        m.generate(np.zeros((3, 3)), np.zeros((8, 3)))
    with pytest.raises(InputError, match=r"starts and goals must be \(B, 8, 3\)"):
        m.generate_batch(np.zeros((2, 3, 3)), np.zeros((2, 3, 3)))
    with pytest.raises(InputError, match="via times must lie strictly inside"):
        ConstraintSpec.make(via_times=[1.0])
    with pytest.raises(InputError, match="via times must be distinct"):
        ConstraintSpec(via_times=(0.5, 0.5))
    with pytest.raises(InputError, match="via_points must be"):
        m.generate(
            np.zeros((8, 3)),
            np.ones((8, 3)),
            constraints=ConstraintSpec.make(via_times=[0.5]),
            via_points=np.zeros((2, 8, 3)),
        )
    with pytest.raises(InputError, match="weighting must be one of"):
        m.generate(np.zeros((8, 3)), np.ones((8, 3)), weighting="heavy")


def test_save_load_round_trip(tmp_path):
    for options in [
        EigenMotionOptions(),
        EigenMotionOptions.paper(neighbours=6),
        EigenMotionOptions(neighbours=6),  # coupled per neighbour set: no top-level GP stored
    ]:
        m = EigenMotion.fit(random_trials(11), options=options)
        path = m.save(tmp_path / "model.npz")
        with np.load(path, allow_pickle=False) as f:
            header = json.loads(str(f["header"]))
        assert header["version"] == 1 and header["point_names"] == list(POINTS)
        loaded = EigenMotion.load(path)
        assert loaded.options == m.options
        s, g = np.full((8, 3), 0.1), np.full((8, 3), 0.4)
        np.testing.assert_array_equal(loaded.generate(s, g).positions, m.generate(s, g).positions)
        assert loaded.generate(s, g).duration == m.generate(s, g).duration
    # a file written before gp_shrinkage existed was fitted with the mean criterion
    m = EigenMotion.fit(random_trials(11), options=EigenMotionOptions(gp_shrinkage="mean"))
    with np.load(m.save(tmp_path / "old.npz"), allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    header = json.loads(str(arrays["header"]))
    del header["options"]["gp_shrinkage"]
    arrays["header"] = np.array(json.dumps(header))
    np.savez(tmp_path / "older.npz", **arrays)
    assert EigenMotion.load(tmp_path / "older.npz").options.gp_shrinkage == "mean"
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(DataFormatError, match=r"bad\.npz"):
        EigenMotion.load(tmp_path / "bad.npz")
    with pytest.raises(DataFormatError, match="no such file"):
        EigenMotion.load(tmp_path / "missing.npz")


def test_residual_representation_vanishes_at_the_ends():
    trials = random_trials(12)
    m = EigenMotion.fit(trials)
    np.testing.assert_allclose(m.pca.components[:, [0, -1]], 0.0, atol=1e-14)
    values = trials.positions.reshape(len(trials), F, -1)
    resid = values - boundary_blend(values[:, 0], values[:, -1], F)
    np.testing.assert_allclose(m.pca.mean, resid.mean(axis=0), atol=1e-14)


def test_constant_parameter_never_uses_arbitrary_components():
    trials = random_trials(13)
    pos = trials.positions.copy()
    pos[:, :, 3] = [0.0, 0.2, 0.4]  # l_shoulder never moves
    trials = TrialSet(pos, trials.point_names, trials.durations)
    absolute = EigenMotion.fit(trials, options=EigenMotionOptions.paper())
    np.testing.assert_array_equal(absolute.pca.components[9:12], 0.0)
    start, goal = pos[0, 0].copy(), pos[0, -1].copy()
    goal[3] += 0.1  # ask the constant shoulder to move
    with pytest.warns(ConditioningWarning, match="l_shoulder"):
        traj = absolute.generate(start, goal, 1.0)
    tau = normalised_time(F)[:, None]
    np.testing.assert_allclose(
        traj.point("l_shoulder"), start[3] + tau * (goal[3] - start[3]), atol=1e-12
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConditioningWarning)
        traj = EigenMotion.fit(trials).generate(start, goal, 1.0)
    np.testing.assert_allclose(
        traj.point("l_shoulder"), minimum_jerk(start[3:4], goal[3:4])[:, 0], atol=1e-12
    )


def test_kernel_ridge_leave_one_out_matches_refits():
    rng = np.random.default_rng(14)
    x = rng.normal(size=(15, 2))
    y = np.sin(x[:, :1]) + 0.1 * rng.normal(size=(15, 3))
    kr = fit_kernel_ridge(x, y)
    kernel = np.exp(-0.5 * ((x[:, None] - x[None]) ** 2).sum(-1) / kr.length_scale**2)
    errs = []
    for i in range(15):
        keep = np.arange(15) != i
        dual = np.linalg.solve(
            kernel[np.ix_(keep, keep)] + kr.ridge * np.eye(14), y[keep] - kr.output_mean
        )
        errs.append(np.sum((kr.output_mean + kernel[i, keep] @ dual - y[i]) ** 2))
    assert kr.loo_error == pytest.approx(np.mean(errs), rel=1e-8)
    np.testing.assert_allclose(kr.predict(x[:3]), kr.output_mean + kernel[:3] @ kr.dual, atol=1e-12)


def test_correction_basis_meets_every_row():
    spec = ConstraintSpec.make(True, True, [0.25, 0.5, 0.873])
    rows = constraint_rows(F, spec)
    np.testing.assert_allclose(rows @ correction_basis(rows), np.eye(spec.n_rows), atol=1e-9)


# ------------------------------------------------------------------------------ real data (ROAG)
def test_roag_explained_variance_of_wrist_trajectories(roag_files, record_property):
    from eigenmotion.io.roag import load_roag_trials

    means = []
    for path in roag_files:
        table = explained_variance_table(load_roag_trials(path), npc=4, points=["r_wrist"])
        means.append(table["mean"])
        print(
            f"ROAG {path.name[:3]}: 4-PC explained variance of wrist x/y/z = "
            f"{table['r_wrist.x']:.4f} {table['r_wrist.y']:.4f} {table['r_wrist.z']:.4f}"
        )
    record_property("roag_wrist_ev4_mean", float(np.mean(means)))
    print(f"ROAG wrist 4-PC explained variance, mean over participants: {np.mean(means):.4f}")
    assert np.mean(means) > 0.99  # the paper's claim holds on these reaches


@pytest.mark.slow
def test_roag_default_beats_minimum_jerk_and_paper_leave_one_target_out(roag_files):
    from eigenmotion.io.roag import load_roag_trials

    trials = load_roag_trials(roag_files[0])
    w = trials.point_names.index("r_wrist")
    err = {"default": [], "paper": [], "MJ": []}
    for t in range(0, 49, 4):
        train = trials.subset(np.delete(np.arange(49), t))
        truth = trials.positions[t]
        out = {
            "default": EigenMotion.fit(train).generate(truth[0], truth[-1]).positions,
            "paper": EigenMotion.fit(train, options=EigenMotionOptions.paper())
            .generate(truth[0], truth[-1])
            .positions,
            "MJ": minimum_jerk(truth[0], truth[-1]),
        }
        for k, y in out.items():
            err[k].append(np.sqrt(np.mean(np.sum((y[:, w] - truth[:, w]) ** 2, axis=-1))))
    med = {k: float(np.median(v)) for k, v in err.items()}
    print("ROAG p01 leave-one-target-out wrist RMS median (13 targets):", med)
    assert med["default"] < med["MJ"] < med["paper"]


def test_boundary_blend_meets_the_ends_exactly_and_checks_shapes():
    rng = np.random.default_rng(8)
    s, g = rng.normal(0, 1, (5, 4)), rng.normal(0, 1, (5, 4))
    blend = boundary_blend(s, g, F)
    np.testing.assert_array_equal(blend[:, 0], s)
    np.testing.assert_array_equal(blend[:, -1], g)
    m = minimum_jerk(np.zeros((1, 3)), np.ones((1, 3)), F)[:, 0, :1]  # the profile, (F, 1)
    np.testing.assert_allclose(blend, (1 - m) * s[:, None] + m * g[:, None], rtol=0, atol=1e-15)
    for bad in [(s[:, None], g[:, None]), (s, g[:1]), (s[0], g[0])]:
        with pytest.raises(InputError, match="starts and goals"):
            boundary_blend(*bad, F)
