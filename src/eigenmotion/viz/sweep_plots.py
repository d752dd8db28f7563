"""Figures of a task sweep: success and grip-force maps over the ball positions (x-y per height),
and the reachability map of the grasp."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure


def _positions(runs: Sequence[dict[str, Any]]) -> np.ndarray:
    return np.array(
        [[r["conditions"][k] for k in ("ball_x", "ball_y", "ball_z")] for r in runs], dtype=float
    ).reshape(-1, 3)


def _mean(values: list[float]) -> float:
    """Mean of the finite values (NaN if none: every run there was refused)."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def plot_maps(runs: Sequence[dict[str, Any]], folder: Path) -> list[Path]:
    """``success_map.png`` (share of successful runs per ball position, one panel per height) and
    ``force_map.png`` (mean grip force, N) in ``folder``; returns the paths."""
    pos = _positions(runs)
    ok = np.array([bool(r["success"]) for r in runs], dtype=float)
    grip = np.array([r.get("grip_force_mean_N") for r in runs], dtype=float)
    keys = [tuple(np.round(p, 4)) for p in pos]
    cells = sorted(set(keys))
    heights = sorted({c[2] for c in cells}) or [0.0]
    paths = []
    for name, values, label, limits in (
        ("success_map.png", ok, "share of successful runs", (0.0, 1.0)),
        ("force_map.png", grip, "mean grip force, N", (4.0, 10.0)),
    ):
        fig = Figure(figsize=(3.2 * len(heights), 3.2), layout="constrained")
        axes = fig.subplots(1, len(heights), squeeze=False)[0]
        for ax, z in zip(axes, heights, strict=True):
            here = [c for c in cells if c[2] == z]
            mean = [_mean([v for k, v in zip(keys, values, strict=True) if k == c]) for c in here]
            xy = np.array([c[:2] for c in here]).reshape(-1, 2)
            art = ax.scatter(xy[:, 1], xy[:, 0], c=mean, s=240, cmap="RdYlGn" if "success" in name else "viridis",
                             vmin=limits[0], vmax=limits[1], edgecolors="k")  # fmt: skip
            ax.set_title(f"z = {z:.2f} m")
            ax.set_xlabel("ball y, m")
            ax.set_ylabel("ball x, m")
            ax.invert_xaxis()
        fig.colorbar(art, ax=list(axes), label=label)
        path = Path(folder) / name
        fig.savefig(path, dpi=100)
        paths.append(path)
    return paths


def plot_reachability(
    reachable: np.ndarray, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, path: Path
) -> Path:
    """Reachability map of the grasp: ``reachable`` ``(len(zs), len(xs), len(ys))`` booleans
    (:func:`eigenmotion.sim.feasibility.check_request` passed), one x-y panel per height."""
    fig = Figure(figsize=(3.2 * len(zs), 3.2), layout="constrained")
    axes = fig.subplots(1, len(zs), squeeze=False)[0]
    for ax, z, grid in zip(axes, zs, reachable, strict=True):
        ax.pcolormesh(ys, xs, grid.astype(float), cmap="RdYlGn", vmin=0, vmax=1, shading="nearest")
        ax.set_title(f"z = {z:.2f} m")
        ax.set_xlabel("ball y, m")
        ax.set_ylabel("ball x, m")
        ax.invert_xaxis()
    fig.suptitle("graspable (green) / refused (red), ball radius 0.15 m")
    fig.savefig(path, dpi=100)
    return Path(path)
