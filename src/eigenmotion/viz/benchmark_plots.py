"""Figures of the human-likeness benchmark: error summaries per method, and single test trials.

Like :mod:`eigenmotion.viz.plots`, every function takes data and a path, writes a PNG atomically
and returns the path; no pyplot state.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from eigenmotion.types import time_derivative
from eigenmotion.viz.plots import AXES, equal_axes_3d, save, style

#: Styles of the method variants that :data:`eigenmotion.viz.plots.STYLES` does not know.
VARIANT_STYLES: dict[str, dict[str, object]] = {
    "EM-knn8": {"color": "darkred", "linestyle": "--", "linewidth": 1.4},
    "EM-paper-uniform": {"color": "salmon", "linestyle": ":", "linewidth": 1.2},
    "EM-paper-eigenvalue": {"color": "tomato", "linestyle": "-.", "linewidth": 1.2},
    "EM-paper-knn8": {"color": "lightcoral", "linestyle": "--", "linewidth": 1.2},
    "VSDH-no-elbow": {"color": "cornflowerblue", "linestyle": ":", "linewidth": 1.4},
    "DMP-nearest": {"color": "darkorange", "linestyle": "--", "linewidth": 1.2},
    "ProMP-knn8": {"color": "mediumpurple", "linestyle": "--", "linewidth": 1.2},
}


def method_style(name: str) -> dict[str, object]:
    """Line style of a benchmark method (HM = the held-out human motion)."""
    return dict(VARIANT_STYLES[name]) if name in VARIANT_STYLES else style(name)


def summary_bars(
    medians: Mapping[str, Mapping[str, float]],
    means: Mapping[str, Mapping[str, float]],
    path: str | Path,
    title: str,
    labels: Mapping[str, str] | None = None,
    scale: float = 100.0,
    unit: str = "cm",
) -> Path:
    """Grouped bars: per measure a group, per method a bar at the median, a dot at the mean.

    Args:
        medians: measure -> method -> median error (SI units).
        means: the same with means.
        labels: measure -> axis label (default the measure key).
        scale, unit: values are multiplied by ``scale`` and labelled ``unit``.
    """
    measures = list(medians)
    methods = list(dict.fromkeys(m for meas in measures for m in medians[meas]))
    fig = Figure(figsize=(min(12.0, max(6.0, 0.5 * len(methods) * len(measures))), 4.5))
    ax = fig.subplots()
    width = 0.8 / max(len(methods), 1)
    for j, method in enumerate(methods):
        x = np.arange(len(measures)) + (j - (len(methods) - 1) / 2) * width
        med = np.array([medians[m].get(method, np.nan) for m in measures]) * scale
        mean = np.array([means[m].get(method, np.nan) for m in measures]) * scale
        st = method_style(method)
        ax.bar(x, med, width * 0.9, color=st["color"], alpha=0.85, label=method)
        ax.plot(x, mean, "o", color="black", markersize=3)
    ax.set_xticks(np.arange(len(measures)))
    ax.set_xticklabels([(labels or {}).get(m, m) for m in measures])
    ax.set_ylabel(f"median error ({unit}); dots: mean")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=min(len(methods), 5), loc="upper left")
    ax.set_title(title)
    fig.tight_layout()
    return save(fig, path)


def trial_curves(
    truth: Mapping[str, np.ndarray],
    methods: Mapping[str, Mapping[str, np.ndarray]],
    duration: float,
    path: str | Path,
    title: str,
    show: Sequence[str] | None = None,
) -> Path:
    """One held-out trial: wrist position, wrist velocity and elbow position per axis against
    normalised time, the human motion (HM) and every method.

    Args:
        truth: ``"wrist"``, ``"elbow"`` -> ``(f, 3)`` m of the human trial.
        methods: method -> ``"wrist"``, ``"elbow"`` -> ``(f, 3)`` m.
        duration: the trial's duration, s (velocities).
        show: methods to draw (default all).
    """
    curves = {"HM": truth, **{m: methods[m] for m in (show or methods) if m in methods}}
    fig = Figure(figsize=(12, 8.4))
    axes = fig.subplots(3, 3, sharex=True)
    for name, c in curves.items():
        st = method_style(name)
        tau = np.linspace(0.0, 1.0, c["wrist"].shape[0])
        vel = time_derivative(c["wrist"], duration, axis=0)
        for k in range(3):
            axes[0, k].plot(tau, c["wrist"][:, k], label=name, **st)
            axes[1, k].plot(tau, vel[:, k], label=name, **st)
            axes[2, k].plot(tau, c["elbow"][:, k], label=name, **st)
    for k in range(3):
        axes[0, k].set_ylabel(f"wrist {AXES[k]} (m)")
        axes[1, k].set_ylabel(f"wrist {AXES[k]} velocity (m/s)")
        axes[2, k].set_ylabel(f"elbow {AXES[k]} (m)")
        axes[2, k].set_xlabel("normalised time")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


def trial_paths(
    truth: Mapping[str, np.ndarray],
    methods: Mapping[str, Mapping[str, np.ndarray]],
    path: str | Path,
    title: str,
    show: Sequence[str] | None = None,
) -> Path:
    """3-D wrist and elbow paths of one held-out trial (human and methods), shoulders marked."""
    curves = {"HM": truth, **{m: methods[m] for m in (show or methods) if m in methods}}
    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    pts = []
    for name, c in curves.items():
        st = method_style(name)
        for i, point in enumerate(("wrist", "elbow")):
            line = c[point]
            ax.plot(line[:, 0], line[:, 1], line[:, 2], label=name if i == 0 else None, **st)
            pts.append(line)
    sh = truth["shoulder"][[0, -1]]
    ax.scatter(sh[:, 0], sh[:, 1], sh[:, 2], s=30, color="black", marker="s", label="shoulder")
    pts.append(sh)
    equal_axes_3d(ax, np.concatenate(pts))
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(title)
    return save(fig, path)
