"""The sweep SPEC, its runs and the ``eigenmotion sweep`` verb."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from eigenmotion.cli import main
from eigenmotion.errors import InputError
from eigenmotion.executor import run_jobs
from eigenmotion.sim.sweep import conditions, parse_spec, read_spec, run_condition

SPEC = """
[sweep]
zip = false
targets = "eigenmotion"
mode = "closed_loop"
ball_x = [0.3, 0.45, 0.6]
ball_mass = [0.14, 0.56]
placement_error = [[0.0, 0.0, 0.0], [0.03, -0.03, 0.0]]
perception_noise = [0.005]
ft_noise = [0.5]
seeds = [0, 1]
"""


def test_product_and_defaults():
    spec = parse_spec(SPEC)
    runs = conditions(spec)
    assert len(runs) == 3 * 2 * 2 * 2
    assert {r["ball_radius"] for r in runs} == {0.15}  # not given: the default
    assert runs[0]["placement_error"] == [0.0, 0.0, 0.0]
    assert runs[-1]["placement_error"] == [0.03, -0.03, 0.0]
    assert {r["seed"] for r in runs} == {0, 1}


def test_zip_and_scalars():
    spec = parse_spec("[sweep]\nzip = true\nball_x = [0.3, 0.4]\nball_z = [0.1, 0.3]\nseeds = 4\n")
    runs = conditions(spec)
    assert [(r["ball_x"], r["ball_z"], r["seed"]) for r in runs] == [(0.3, 0.1, 4), (0.4, 0.3, 4)]


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[sweep]\nball_colour = [1]\n", "ball_colour"),
        ("[sweep]\nball_mass = 'heavy'\n", "ball_mass"),
        ("[sweep]\nball_mass = []\n", "ball_mass"),
        ("[sweep]\nball_mass = [-0.2]\n", "ball_mass"),
        ("[sweep]\nball_radius = [2.0]\n", "ball_radius"),
        ("[sweep]\nplacement_error = [[0.0, 0.1]]\n", "placement_error"),
        ("[sweep]\nseeds = [1.5]\n", "seeds"),
        ("[sweep]\nmode = 'open'\n", "mode"),
        ("[sweep]\nzip = true\nball_x = [0.3, 0.4]\nseeds = [1, 2, 3]\n", "zip"),
    ],
)
def test_bad_spec_names_the_key(text, key):
    with pytest.raises(InputError, match=key) as info:
        parse_spec(text)
    assert "\n" not in str(info.value)


def test_cli_bad_spec_exits_2_and_writes_nothing(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text("[sweep]\nball_mass = [0.0]\n")
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ball_mass" in err[0]
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def _draw(seed: int) -> list[float]:
    return np.random.default_rng(seed).normal(size=3).tolist()


def test_executors_keep_order_and_results():
    items = list(range(6))
    one = run_jobs(_draw, items, "process", 1)
    assert run_jobs(_draw, items, "process", 2) == one
    assert one == [_draw(i) for i in items]


def test_ray_matches_processes():
    pytest.importorskip("ray", reason="Ray not installed (pip install 'eigenmotion[cluster]')")
    from eigenmotion.generate.baselines import minimum_jerk_profile  # importable by workers

    items = [np.linspace(0.0, 1.0, 7) ** (k + 1) for k in range(4)]
    ray_out = run_jobs(minimum_jerk_profile, items, "ray", 2)
    for a, b in zip(ray_out, run_jobs(minimum_jerk_profile, items, "process", 1), strict=True):
        np.testing.assert_array_equal(a, b)


def test_executor_options_are_checked():
    with pytest.raises(InputError, match="executor"):
        run_jobs(_draw, [1], "threads")
    with pytest.raises(InputError, match="address"):
        run_jobs(_draw, [1], "process", address="1.2.3.4:6379")


def test_unreachable_run_is_reported_not_simulated():
    cond = conditions(parse_spec("[sweep]\nball_x = 1.2\n"))[0]
    row = run_condition(cond)
    assert row["success"] is False and row["failure"].startswith("unreachable")


@pytest.mark.slow
def test_sweep_identical_on_1_and_2_processes(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(
        "[sweep]\nzip = true\nball_mass = [0.2, 0.4]\nft_noise = [0.5, 0.5]\nseeds = [0, 1]\n"
        "perception_noise = 0.005\n"
    )
    results = []
    for jobs in (1, 2):
        out = tmp_path / f"o{jobs}"
        assert main(["sweep", str(spec), "--out", str(out), "--jobs", str(jobs)]) == 0
        doc = json.loads((out / "sweep.json").read_text())
        assert (out / "sweep.csv").exists() and (out / "figures" / "success_map.png").exists()
        for run in doc["runs"]:
            run.pop("wall_s")
        results.append(doc)
    assert results[0] == results[1]
    assert results[0]["summary"]["n"] == 2


@pytest.mark.parametrize(
    "path", sorted((Path(__file__).parents[1] / "examples").glob("sweep_*.toml")), ids=str
)
def test_example_specs_stay_inside_the_goal_ranges(path):
    """The README's sweeps: valid SPECs whose conditions lie in the ranges the goals state."""
    runs = conditions(read_spec(path))
    assert runs
    for c in runs:
        assert 0.25 <= c["ball_x"] <= 0.60 and abs(c["ball_y"]) <= 0.14
        assert 0.10 <= c["ball_z"] <= 0.40 and 0.14 <= c["ball_mass"] <= 0.56
        assert 0.12 <= c["ball_radius"] <= 0.18 and 0.5 <= c["palm_friction"] <= 1.0
        assert max(abs(e) for e in c["placement_error"]) <= 0.03 and c["ft_noise"] <= 0.7


@pytest.mark.slow
def test_a_ball_beside_the_shoulder_is_held_with_the_grasp_pitched():
    """A condition of the goal ranges that dropped the ball with the fingers forward (the right
    wrist at its roll limit at the top of the move, docs/method.md §6.6)."""
    spec = parse_spec(
        "[sweep]\nball_x = 0.262\nball_y = 0.063\nball_z = 0.283\nball_mass = 0.527\n"
        "ball_radius = 0.121\npalm_friction = 0.762\n"
        "placement_error = [[-0.023, 0.023, -0.002]]\nperception_noise = 0.005\n"
        "ft_noise = 0.31\nseeds = 1024\n"
    )
    row = run_condition(conditions(spec)[0])
    assert row["success"], row
    assert 6.0 <= row["grip_force_mean_N"] <= 8.0 and row["grip_force_min_N"] >= 4.0
