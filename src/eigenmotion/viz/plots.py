"""Figures in the spirit of Shin & Kim's Figs. 8-11: 3-D paths and per-axis curves on normalised time.

Every function takes data and a path, writes a PNG (through a temporary file, then renamed) and
returns the path. Figures are drawn without pyplot (no global state, no display needed). Styles follow the paper: EM red solid, EM-VDM magenta dotted, VSDH blue dashed,
human motion (HM) black dash-dot; extra methods get their own colours.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from eigenmotion.types import time_derivative

STYLES: dict[str, dict[str, object]] = {
    "HM": {"color": "black", "linestyle": "-.", "linewidth": 2.0},
    "EM": {"color": "red", "linestyle": "-", "linewidth": 1.8},
    "EEA": {"color": "red", "linestyle": "-", "linewidth": 1.8},
    "EM-VDM": {"color": "magenta", "linestyle": ":", "linewidth": 2.2},
    "EEA-VDM": {"color": "magenta", "linestyle": ":", "linewidth": 2.2},
    "VSDH": {"color": "blue", "linestyle": "--", "linewidth": 1.6},
    "MJ": {"color": "green", "linestyle": (0, (5, 1, 1, 1)), "linewidth": 1.4},
    "DMP": {"color": "orange", "linestyle": "-", "linewidth": 1.2},
    "ProMP": {"color": "purple", "linestyle": "-", "linewidth": 1.2},
}
AXES = ("x", "y", "z")


def style(name: str) -> dict[str, object]:
    """Line style of a method; unknown names get a default grey line."""
    for key, value in STYLES.items():
        if name == key or name.startswith(f"{key} "):
            return dict(value)
    return {"color": "0.4", "linestyle": "-", "linewidth": 1.2}


def save(fig: Figure, path: str | Path) -> Path:
    """Save a figure atomically (temporary name, then rename) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    os.replace(tmp, path)
    return path


def axis_curves(
    curves: Mapping[str, tuple[np.ndarray, float]],
    path: str | Path,
    title: str,
    velocity: bool = True,
) -> Path:
    """Per-axis position (and velocity) of one point against normalised time.

    Args:
        curves: method name -> ``((f, 3) positions in m, duration in s)``.
        path: output PNG.
        title: figure title (e.g. ``"Left hand, reaching"``).
        velocity: add a row of velocities (m/s).
    """
    rows = 2 if velocity else 1
    fig = Figure(figsize=(12, 3.2 * rows))
    axes = fig.subplots(rows, 3, squeeze=False, sharex=True)
    for name, (pos, duration) in curves.items():
        tau = np.linspace(0.0, 1.0, pos.shape[0])
        vel = time_derivative(pos, duration, axis=0)
        for k in range(3):
            axes[0, k].plot(tau, pos[:, k], label=name, **style(name))
            if velocity:
                axes[1, k].plot(tau, vel[:, k], label=name, **style(name))
    for k, ax in enumerate(axes[0]):
        ax.set_ylabel(f"{AXES[k]} position (m)")
    if velocity:
        for k, ax in enumerate(axes[1]):
            ax.set_ylabel(f"{AXES[k]} velocity (m/s)")
    for ax in axes[-1]:
        ax.set_xlabel("normalised time")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


def equal_axes_3d(ax: object, points: np.ndarray) -> None:
    """Equal scales on a 3-D axes around ``points`` ``(n, 3)`` m, with labelled axes."""
    centre, half = points.mean(axis=0), max(np.ptp(points, axis=0).max() / 2, 0.05)
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
        setter(c - half, c + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")


def paths_3d(
    paths: Mapping[str, Sequence[np.ndarray]],
    path: str | Path,
    title: str,
    markers: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """3-D paths of several methods, each possibly several curves (e.g. hand and elbow).

    Args:
        paths: method name -> list of ``(T, 3)`` curves, m.
        path: output PNG.
        title: figure title.
        markers: label -> ``(k, 3)`` points to mark (e.g. targets, shoulders).
    """
    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    every = []
    for name, curves in paths.items():
        for i, c in enumerate(curves):
            ax.plot(c[:, 0], c[:, 1], c[:, 2], label=name if i == 0 else None, **style(name))
            every.append(c)
    for label, pts in (markers or {}).items():
        pts = np.atleast_2d(pts)
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=25, label=label)
        every.append(pts)
    equal_axes_3d(ax, np.concatenate(every))
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(title)
    return save(fig, path)


def shade_phases(
    ax: object, spans: Mapping[str, tuple[float, float]] | None, fontsize: int = 8
) -> None:
    """Shade each phase ``name -> (start, end)`` s on a time axis and label it at the top."""
    colours = mpl.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, (start, end)) in enumerate((spans or {}).items()):
        ax.axvspan(start, end, color=colours[i % len(colours)], alpha=0.08)
        ax.text(
            (start + end) / 2,
            1.0,
            name,
            transform=ax.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=fontsize,
        )


def time_series(
    series: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: str | Path,
    title: str,
    ylabel: str,
    spans: Mapping[str, tuple[float, float]] | None = None,
    band: tuple[float, float] | None = None,
) -> Path:
    """Signals against real time, with optional shaded phases and a target band.

    Args:
        series: label -> ``(times (T,) s, values (T,))``.
        spans: phase name -> ``(start, end)`` s, drawn as shaded regions.
        band: ``(low, high)`` drawn as a horizontal band (e.g. the 7 ± 2 N grip window).
    """
    fig = Figure(figsize=(10, 3.5))
    ax = fig.subplots()
    shade_phases(ax, spans, fontsize=8)
    if band is not None:
        ax.axhspan(*band, color="green", alpha=0.1, label=f"{band[0]:g}-{band[1]:g}")
    for name, (t, v) in series.items():
        ax.plot(t, v, label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title, pad=14)
    return save(fig, path)


def target_vs_current(
    times: np.ndarray,
    target: Mapping[str, np.ndarray],
    current: Mapping[str, np.ndarray],
    path: str | Path,
    title: str,
    spans: Mapping[str, tuple[float, float]] | None = None,
) -> Path:
    """Fig. 11 (b)-(d): target (dashed) against current (solid) coordinates over time.

    Args:
        times: ``(T,)`` s.
        target, current: label (e.g. ``"left hand x"``) -> ``(T,)`` m; the same labels in both.
    """
    labels = list(target)
    fig = Figure(figsize=(10, 2.2 * len(labels)))
    axes = fig.subplots(len(labels), 1, sharex=True, squeeze=False)
    for ax, label in zip(axes[:, 0], labels, strict=True):
        shade_phases(ax, spans, fontsize=7)
        ax.plot(times, target[label], "--", color="red", label="target")
        ax.plot(times, current[label], "-", color="black", label="current")
        ax.set_ylabel(f"{label} (m)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)
