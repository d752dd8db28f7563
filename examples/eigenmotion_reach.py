"""Generate a human-like reach with eigenmotion and rebuild the elbow with the EEA model.

Uses a real ROAG participant if the shared data is present (one target held out), else a few
synthetic reaches built here. Prints the wrist / elbow error of eigenmotion (default and the
paper's plain form) and of minimum jerk against the held-out reach; ``--plot FILE`` draws it.

Run: ``.venv/bin/python examples/eigenmotion_reach.py [--target 25] [--plot reach.png]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from eigenmotion.generate import (
    EigenMotion,
    EigenMotionOptions,
    ElbowElevationModel,
    elbow_position,
    minimum_jerk_trajectory,
)
from eigenmotion.types import Trajectory, TrialSet, normalised_time

ROAG = Path(__file__).resolve().parents[2] / "shared/data/mocap/roag-imperial-mtl"
ARM = ("r_shoulder", "r_elbow", "r_wrist")


def synthetic_reaches(n: int = 25, seed: int = 0) -> TrialSet:
    """Right-arm reaches from a hanging arm to targets on a board, with curved, goal-dependent paths."""
    rng = np.random.default_rng(seed)
    tau = normalised_time(101)[:, None]
    blend = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    shoulder = np.array([0.0, -0.2, 0.4])
    pos = np.zeros((n, 101, 3, 3))
    for i in range(n):
        rest = shoulder + [0.02, -0.03, -0.47] + rng.normal(0, 0.01, 3)
        goal = shoulder + [rng.uniform(0.4, 0.5), rng.uniform(-0.3, 0.2), rng.uniform(-0.3, 0.25)]
        lift = np.sin(np.pi * tau) * np.array([0.0, -0.05, 0.08]) * (1 + goal[2] - shoulder[2])
        wrist = rest + (goal - rest) * blend + lift
        angle = 0.2 + 0.8 * (wrist[:, 2] - shoulder[2])
        sway = rng.normal(0, 0.005, 3)  # posture differs a little from trial to trial
        lean = shoulder + sway + 0.08 * (goal - shoulder) * blend  # the trunk leans to the goal
        pos[i, :, 0] = lean
        pos[i, :, 1] = elbow_position(lean, wrist, angle, 0.28, 0.26, "r")
        pos[i, :, 2] = wrist
    return TrialSet(pos, ARM, np.full(n, 1.1), dataset="synthetic example reaches", synthetic=True)


def load() -> TrialSet:
    files = sorted(ROAG.glob("p01_h_complete_data.csv"))
    if files:
        from eigenmotion.io.roag import load_roag_trials

        return load_roag_trials(files[0])
    return synthetic_reaches()


def rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=-1))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", type=int, default=12, help="index of the held-out trial")
    parser.add_argument("--plot", type=Path, help="write a figure of the reach to this file")
    args = parser.parse_args()

    trials = load()
    test = args.target % len(trials)
    train = trials.subset(np.delete(np.arange(len(trials)), test))
    truth = trials.trial(test)
    print(
        f"data: {trials.dataset} ({len(train)} training trials, testing trial {trials.labels[test]})"
    )

    # Hands (here: the wrist) and shoulders come from eigenmotion; elbows from the EEA model.
    points = ["r_shoulder", "r_wrist"]
    start, goal = truth.select(points).positions[[0, -1]]
    eea = ElbowElevationModel.fit(train)
    methods: dict[str, Trajectory] = {
        "EM (default)": EigenMotion.fit(train, points=points).generate(start, goal),
        "EM (paper)": EigenMotion.fit(
            train, points=points, options=EigenMotionOptions.paper()
        ).generate(start, goal),
        "minimum jerk": minimum_jerk_trajectory(start, goal, truth.duration, points),
    }
    for name, traj in methods.items():
        with_elbow = eea.add_elbows(traj)
        print(
            f"{name:13s} wrist RMS {100 * rms(traj.point('r_wrist'), truth.point('r_wrist')):5.1f} cm"
            f"  elbow RMS {100 * rms(with_elbow.point('r_elbow'), truth.point('r_elbow')):5.1f} cm"
            f"  duration {traj.duration:.2f} s (true {truth.duration:.2f} s)"
        )
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=(12, 3.5), sharex=True)
        for k, axis in enumerate("xyz"):
            axes[k].plot(truth.tau, truth.point("r_wrist")[:, k], "k-.", label="human")
            for name, traj in methods.items():
                axes[k].plot(traj.tau, traj.point("r_wrist")[:, k], label=name)
            axes[k].set(title=f"wrist {axis}", xlabel="normalised time", ylabel="m")
        axes[0].legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"figure: {args.plot}")


if __name__ == "__main__":
    main()
