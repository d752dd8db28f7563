"""Speed of eigenmotion generation next to movement_primitives' ProMP, on the same data.

Models: the paper's closed form, the library default (the coupled, calibrated GP of all
coordinates' residuals, blended with a kernel and a linear regression), the coupled GP blended
with the kernel regression only (``blend="kernel"``, the default until the linear blend) and
per-coordinate kernel ridge (``conditioning="kernel"``).

Data: 27 smooth random two-arm reaches (path bumps partly predicted by the goal) of 8 points (thumb, middle, pinky, shoulder x 2) = 24
scalar parameters, f = 101 frames (seeded). Timings are the best of 5 repeats of many calls
(wall clock, this machine is shared: compare ratios). A batch's first call in a process also
pays for the first writes into its new 190 MB result, which on some machines costs more than the
computation (``..._first_s``).

The speed-up of the default over ProMP is also printed from rounds that time both back to back
(median, min and max of the rounds' ratios), so a change of the shared machine's load between
the two timings does not bias it.

Run: ``.venv/bin/python benchmarks/bench_generate.py`` — prints ``name: value`` lines.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from eigenmotion.generate import (
    ConstraintSpec,
    EigenMotion,
    EigenMotionOptions,
    ProMPBaseline,
    minimum_jerk,
)
from eigenmotion.types import TrialSet, normalised_time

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
N_TRIALS, N_FRAMES, BATCH = 27, 101, 10_000


def reaches(rng: np.random.Generator, n: int) -> TrialSet:
    tau = normalised_time(N_FRAMES)
    start = rng.normal(0.0, 0.05, (n, len(POINTS), 3))
    goal = rng.normal(0.3, 0.15, (n, len(POINTS), 3))
    bumps = np.stack([np.sin(np.pi * (j + 1) * tau) for j in range(4)], axis=1)
    amp = rng.normal(0.0, 0.02, (n, 4, len(POINTS), 3)) + 0.1 * (goal - 0.3)[:, None]
    pos = minimum_jerk(start, goal, N_FRAMES) + np.einsum("fj,njpc->nfpc", bumps, amp)
    return TrialSet(pos, POINTS, 0.8 + rng.random(n), dataset="benchmark reaches", synthetic=True)


def per_call_us(fn: Callable[[], object], calls: int) -> float:
    fn()
    best = np.inf
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t) / calls)
    return best * 1e6


def interleaved_ratios(
    slow: Callable[[], object], fast: Callable[[], object], rounds: int = 7
) -> np.ndarray:
    """``slow`` / ``fast`` per-call time in each of ``rounds`` rounds that time both back to back
    (a change of the machine's load between the two timings shows as spread, not as bias)."""
    return np.array([per_call_us(slow, 20) / per_call_us(fast, 2000) for _ in range(rounds)])


def seconds(fn: Callable[[], object], repeats: int = 3) -> tuple[float, float]:
    """(first call, best of the following calls), s."""
    t = time.perf_counter()
    fn()
    first = time.perf_counter() - t
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return first, best


def main() -> None:
    rng = np.random.default_rng(0)
    trials = reaches(rng, N_TRIALS)
    s, g = trials.positions[0, 0] + 0.01, trials.positions[1, -1]
    s_flat, g_flat = s.reshape(-1), g.reshape(-1)
    print(f"parameters: {3 * len(POINTS)}")
    print(f"frames: {N_FRAMES}")
    print(f"training_trials: {N_TRIALS}")

    paper = EigenMotion.fit(trials, options=EigenMotionOptions.paper())
    default = EigenMotion.fit(trials)  # coupled, calibrated GP of all coordinates
    kernel = EigenMotion.fit(trials, conditioning="kernel")  # per-coordinate kernel ridge
    kernel_blend = EigenMotion.fit(trials, blend="kernel")
    t = time.perf_counter()
    EigenMotion.fit(trials)
    print(f"em_default_fit_ms: {1e3 * (time.perf_counter() - t):.1f}")
    print(f"em_default_shrinkage: {default.coupled.gp.shrinkage:.2f}")
    choice = type(default.coupled.local).__name__ if default.coupled.local else "global"
    print(f"em_default_blend_choice: {choice}")
    em = {
        "em_paper_generate_us": lambda: paper.generate(s, g, 1.0),
        "em_paper_generate_parameters_us": lambda: paper.generate_parameters(s_flat, g_flat),
        "em_default_generate_us": lambda: default.generate(s, g, 1.0),
        "em_default_generate_parameters_us": lambda: default.generate_parameters(s_flat, g_flat),
        "em_default_zero_velocity_generate_us": lambda: default.generate(
            s, g, 1.0, constraints=ConstraintSpec(True, True)
        ),
        "em_default_band_us": lambda: default.predictive_std(s[None], g[None]),
        "em_kernel_blend_generate_us": lambda: kernel_blend.generate(s, g, 1.0),
        "em_kernel_generate_us": lambda: kernel.generate(s, g, 1.0),
    }
    timing = {name: per_call_us(fn, 3000) for name, fn in em.items()}

    promp = ProMPBaseline.fit(trials)
    tau = normalised_time(N_FRAMES)

    def condition() -> object:
        c = promp.promp.condition_position(s_flat, t=0.0, t_max=1.0)
        return c.condition_position(g_flat, t=1.0, t_max=1.0)

    timing["promp_24d_condition_us"] = per_call_us(condition, 30)
    timing["promp_24d_condition_and_mean_us"] = per_call_us(
        lambda: condition().mean_trajectory(tau), 30
    )
    promp3 = ProMPBaseline.fit(trials, points=["l_middle"])
    timing["promp_3d_condition_us"] = per_call_us(
        lambda: promp3.promp.condition_position(s[1], t=0.0, t_max=1.0).condition_position(
            g[1], t=1.0, t_max=1.0
        ),
        300,
    )
    for name, value in timing.items():
        print(f"{name}: {value:.1f}")
    base = timing["promp_24d_condition_us"]
    print(
        f"speedup_em_paper_generate_vs_promp_24d_condition: {base / timing['em_paper_generate_us']:.0f}"
    )
    print(
        f"speedup_em_default_generate_vs_promp_24d_condition: {base / timing['em_default_generate_us']:.0f}"
    )
    ratios = interleaved_ratios(condition, em["em_default_generate_us"])
    print(
        "speedup_em_default_generate_vs_promp_24d_condition_interleaved: "
        f"median {np.median(ratios):.1f}, min {ratios.min():.1f}, max {ratios.max():.1f} "
        f"({len(ratios)} rounds)"
    )
    print(
        "speedup_em_default_generate_and_band_vs_promp_24d_condition: "
        f"{base / (timing['em_default_generate_us'] + timing['em_default_band_us']):.0f}"
    )
    print(
        "speedup_em_paper_generate_vs_promp_3d_condition: "
        f"{timing['promp_3d_condition_us'] / timing['em_paper_generate_us']:.1f}"
    )

    starts = rng.normal(0.0, 0.05, (BATCH, len(POINTS), 3))
    goals = rng.normal(0.3, 0.15, (BATCH, len(POINTS), 3))
    for name, model in (("paper", paper), ("default", default), ("kernel", kernel)):
        first, best = seconds(lambda m=model: m.generate_batch(starts, goals))
        print(f"em_{name}_batch_{BATCH}_first_s: {first:.3f}")
        print(f"em_{name}_batch_{BATCH}_s: {best:.3f}")
    _, best = seconds(lambda: default.predictive_std(starts, goals))
    print(f"em_default_band_batch_{BATCH}_s: {best:.3f}")
    knn = EigenMotion.fit(trials, neighbours=8, conditioning="none")
    first, _ = seconds(lambda: knn.generate_batch(starts[:1000], goals[:1000]), repeats=0)
    print(f"em_knn8_batch_1000_first_s: {first:.3f}")


if __name__ == "__main__":
    main()
