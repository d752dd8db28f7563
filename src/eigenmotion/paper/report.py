"""Figures (in the spirit of the paper's Figs. 8-11) and the Markdown report of the demo."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.control.vdm import VDMGains
from eigenmotion.evaluate.report import fmt, table, write_text
from eigenmotion.generate.hand import hand_centre
from eigenmotion.paper import experiments as ex
from eigenmotion.sim.task import (
    PHASES,
    TaskCriteria,
    TaskParams,
    TaskResult,
    TaskTargets,
)
from eigenmotion.viz import plots

HAND_METHODS = ("EM", "EM-VDM", "VSDH", "MJ")
ELBOW_METHODS = ("EEA", "EEA-VDM", "VSDH")


def _curves(
    comparison: ex.Comparison, names: tuple[str, ...]
) -> dict[str, tuple[np.ndarray, float]]:
    return {n: comparison.curves[n] for n in ("HM", *names) if n in comparison.curves}


def _log_hand(log_points: np.ndarray, names: tuple[str, ...], side: str) -> np.ndarray:
    return hand_centre(log_points, names, side)


def write_figures(
    folder: Path,
    reaching: ex.ReachingResult,
    moving: ex.MovingResult,
    task: TaskResult,
    targets: TaskTargets,
) -> dict[str, Path]:
    """Every figure of the report, by key; PNGs in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    figs: dict[str, Path] = {}
    figs["fig08_hand"] = plots.axis_curves(
        _curves(reaching.hands, HAND_METHODS),
        folder / "fig08_reaching_left_hand.png",
        "Fig. 8 - left hand while reaching to the centre target (HM = held-out trial)",
    )
    t = reaching.trajectories
    figs["fig08_paths"] = plots.paths_3d(
        {n: [ex.hand_centre(t[n], "l"), ex.hand_centre(t[n], "r")] for n in ("HM", *HAND_METHODS)},
        folder / "fig08_reaching_hand_paths_3d.png",
        "Reaching: both hand centres (robot-scaled)",
        markers={"shoulders (start)": t["HM"].select(["l_shoulder", "r_shoulder"]).positions[0]},
    )
    figs["fig09_elbow"] = plots.axis_curves(
        _curves(reaching.elbows, ELBOW_METHODS),
        folder / "fig09_reaching_left_elbow.png",
        "Fig. 9 - left elbow while reaching",
    )
    figs["fig10_elbow"] = plots.axis_curves(
        _curves(moving.elbows, ELBOW_METHODS),
        folder / "fig10_moving_left_elbow.png",
        "Fig. 10 - left elbow while moving the held ball (HM = mean of the moving trials)",
        velocity=False,
    )
    mt = moving.trajectories
    figs["fig10_paths"] = plots.paths_3d(
        {
            n: [ex.hand_centre(mt[n], "l"), mt[n].point("l_elbow"), ex.hand_centre(mt[n], "r")]
            for n in ("HM", "EEA", "EEA-VDM", "VSDH")
        },
        folder / "fig10_moving_paths_3d.png",
        "Moving: hand centres and left elbow",
    )
    log = task.log
    names = log.point_names
    spans = task.phase_times
    held = ~np.isnan(log.object_target[:, 0])
    figs["fig11_paths"] = plots.paths_3d(
        {
            "ball (simulated)": [log.ball_position],
            "object target": [log.object_target[held]],
            "hands (current)": [_log_hand(log.points, names, s) for s in ("l", "r")],
            "hands (target)": [_log_hand(log.targets, names, s) for s in ("l", "r")],
        },
        folder / "fig11a_task_paths_3d.png",
        "Fig. 11(a) - reach, grasp and move: ball and hand paths",
    )
    cur = {s: _log_hand(log.points, names, s) for s in ("l", "r")}
    tgt = {s: _log_hand(log.targets, names, s) for s in ("l", "r")}
    figs["fig11_targets"] = plots.target_vs_current(
        log.times,
        {
            "left hand x": tgt["l"][:, 0],
            "left hand z": tgt["l"][:, 2],
            "left hand y": tgt["l"][:, 1],
            "right hand y": tgt["r"][:, 1],
        },
        {
            "left hand x": cur["l"][:, 0],
            "left hand z": cur["l"][:, 2],
            "left hand y": cur["l"][:, 1],
            "right hand y": cur["r"][:, 1],
        },
        folder / "fig11b_task_target_vs_current.png",
        "Fig. 11(b)-(d) - target (dashed) and current (solid) hand positions",
        spans=spans,
    )
    force = {
        f"{side} wrist |F|": (log.times, np.linalg.norm(log.wrist[:, k, :3], axis=1))
        for k, side in enumerate(log.wrist_sides)
    }
    figs["fig11_force"] = plots.time_series(
        force,
        folder / "fig11e_wrist_force.png",
        "Fig. 11(e) - wrist force magnitude (environment on the hand)",
        "force (N)",
        spans=spans,
        band=TaskCriteria().grip_force,
    )
    return figs


def _error_rows(
    comparison: ex.Comparison, names: tuple[str, ...], kind: str, unit: float
) -> list[list[Any]]:
    rows = []
    for n in names:
        e = comparison.errors[n]
        axes = getattr(e, f"{kind}_per_axis") * unit
        rows.append([n, *axes.tolist(), getattr(e, kind) * unit])
    return rows


def _ev_rows(ev: dict[str, float], groups: list[tuple[str, list[str]]]) -> list[list[Any]]:
    rows = []
    for label, keys in groups:
        vals = [ev[k] for k in keys if k in ev]
        if vals:
            rows.append([label, 100 * float(np.mean(vals)), 100 * float(np.min(vals))])
    return rows


def _gains(g: VDMGains) -> str:
    text = f"k_p {g.k_p:g} N/m, k_d {g.k_d:g} N·s/m"
    if g.point_k_p:
        per = ", ".join(f"{n} {v:g}" for n, v in sorted(g.point_k_p.items()))
        text += f"; per-point k_p (N/m): {per}"
    return text


def _parameter_lines(params: TaskParams, vsdh_k: float, npc: int) -> list[str]:
    ball, squeeze_radius = params.world.ball, params.world.squeeze_radius
    servo = params.plant.servo
    return [
        f"- PCA: {npc} components per coordinate, 101 frames. Elbow elevation model: response surface "
        "on the hand position and orientation (rotation vector) relative to the shoulder, order "
        "chosen by cross-validation over the training trials.",
        f"- VDM (docs/method.md §7): nominal model = robot inertia x {params.vdm_options.inertia_scale:g}, "
        f"no gravity, RK4 at {1 / params.vdm_options.dt:g} Hz, ten translational springs, damper "
        f"on {'the velocity error' if params.vdm_options.damper == 'relative' else 'the point velocity'}"
        f", α {params.vdm_options.alpha:g}.",
        f"- Reach gains: {_gains(params.reach_gains)}.",
        f"- Hold gains (after a {params.gain_blend_time:g} s blend at grasp onset): "
        f"{_gains(params.hold_gains)}.",
        f"- Grasp: commanded radius r_o ramped to {squeeze_radius:g} m on the {ball.radius:g} m, "
        f"{ball.mass:g} kg ball (friction {ball.friction:g}); hold {params.hold_time:g} s before "
        "and after the move.",
        f"- Plant: MuJoCo at {1 / params.world.scene.timestep:g} Hz, independent PD joint servos "
        f"(k_p {servo.k_p:g} N·m/rad, k_d {servo.k_d:g} N·m·s/rad, gravity feed-forward "
        f"{'on' if servo.gravity_feedforward else 'off'}), wrist F/T with the hand's weight and "
        f"motion removed ({params.plant.ft_compensation} compensation).",
        f"- VSDH: ζ = 0.8, C = C₀, inertia x 0.1, k = {vsdh_k:.1f} N/m from the sweep.",
    ]


def _rel(path: Path, root: Path) -> str:
    return path.relative_to(root).as_posix()


def write_report(
    path: Path,
    metrics: dict[str, Any],
    reaching: ex.ReachingResult,
    moving: ex.MovingResult,
    task: TaskResult,
    figures: dict[str, Path],
    options: Any,
    video_note: str,
    task_params: TaskParams | None = None,
) -> Path:
    """report.md: tables like the paper's Tables I-IV, the task, figures, parameters, wall times."""
    root = path.parent
    fig = {k: _rel(p, root) for k, p in figures.items()}
    m = metrics
    hand_extra = tuple(n for n in reaching.hands.errors if n not in HAND_METHODS)
    elbow_extra = tuple(n for n in reaching.elbows.errors if n not in ELBOW_METHODS)
    ev_groups = [(p, [f"{p}.{a}" for a in "xyz"]) for p in ex.EM_POINTS]
    move_groups = [
        ("object position", ["object.x", "object.y", "object.z"]),
        ("object roll, pitch, yaw", ["object.roll", "object.pitch", "object.yaw"]),
        ("left shoulder", [f"l_shoulder.{a}" for a in "xyz"]),
        ("right shoulder", [f"r_shoulder.{a}" for a in "xyz"]),
    ]
    tm = m["task"]
    crit = TaskCriteria()
    phases = ", ".join(
        f"{p} {a:.2f}-{b:.2f} s" for p, (a, b) in task.phase_times.items() if p in PHASES
    )
    header = ["method", "x", "y", "z", "overall"]
    lines = [
        "# eigenmotion demo: the paper's experiments",
        "",
        f"**Data set: `{m['dataset']}` - SYNTHETIC.** The motions come from the embedded virtual "
        "demonstrator (`eigenmotion.synthetic`), not from a person; they show that the pipeline "
        "works and reproduce the paper's comparisons qualitatively. Human-likeness on real "
        "recordings is measured by `eigenmotion benchmark`.",
        "",
        f"eigenmotion {m['version']}, seed {options.seed}. Protocol (docs/method.md §10.1): the reaching "
        f"model is trained on the 8 corner targets of the 3x3x3 grid (labels "
        f"{', '.join(reaching.train_labels)}) and tested on the centre target "
        f"({reaching.test_label}); every method gets the test trial's start, goal and duration. "
        "Errors are RMS over normalised time (101 frames) of the left hand centre "
        "(thumb + pinky) / 2 or the left elbow against the held-out human-like trial (HM). All "
        "data are scaled to the robot (docs/method.md §3.4).",
        "",
        f"## Table I - variance explained by {m['explained_variance']['npc']} principal "
        "components (%)",
        "",
        table(
            ["trajectory", "mean over x, y, z", "min"],
            _ev_rows(reaching.explained_variance, ev_groups)
            + [
                [
                    "all reaching coordinates",
                    100 * reaching.explained_variance["mean"],
                    100 * reaching.explained_variance["min"],
                ]
            ],
            2,
        ),
        "",
        f"Moving model ({moving.n_trials} trials, 12 object-frame parameters):",
        "",
        table(["parameters", "mean", "min"], _ev_rows(moving.explained_variance, move_groups), 2),
        "",
        "## Table II - hands while reaching (left hand)",
        "",
        "Position RMS (cm):",
        "",
        table(header, _error_rows(reaching.hands, HAND_METHODS + hand_extra, "position", 100), 2),
        "",
        "Velocity RMS (m/s):",
        "",
        table(header, _error_rows(reaching.hands, HAND_METHODS + hand_extra, "velocity", 1), 3),
        "",
        "EM is the paper's closed form (eqs. 1-8, uniform weighting); *EM (library default)* is the "
        "residual representation with kernel-conditioned coefficients. EM-VDM is the VDM following "
        "the EM + EEA targets with the task's reach gains (ideal servo); *EM-VDM (paper gains)* uses "
        f"the paper-sized soft springs (docs/method.md §7.7) (15 N/m). VSDH: springs from start to the final points of HM "
        f"(all ten points), k = {reaching.vsdh_stiffness:.1f} N/m by the 95 %-at-T sweep. MJ: "
        "straight minimum-jerk hand path.",
        "",
        f"![Fig. 8]({fig['fig08_hand']})",
        "",
        f"![Fig. 8, 3-D]({fig['fig08_paths']})",
        "",
        "## Table III - elbows while reaching (left elbow)",
        "",
        "Position RMS (cm):",
        "",
        table(
            header, _error_rows(reaching.elbows, ELBOW_METHODS + elbow_extra, "position", 100), 2
        ),
        "",
        "Velocity RMS (m/s):",
        "",
        table(header, _error_rows(reaching.elbows, ELBOW_METHODS + elbow_extra, "velocity", 1), 3),
        "",
        f"![Fig. 9]({fig['fig09_elbow']})",
        "",
        "## Table IV - elbows while moving the held ball (left elbow)",
        "",
        f"HM is the mean of the {moving.n_trials} moving trials. EEA: object-frame eigenmotion "
        "(12 parameters) from and back to HM's start pose, elbows by the elbow elevation model; "
        "EEA-VDM: the VDM following those targets; VSDH: springs on the hand points and shoulders "
        "following the eigenmotion, no elbow spring (the paper's setting).",
        "",
        "Position RMS (cm):",
        "",
        table(header, _error_rows(moving.elbows, ELBOW_METHODS, "position", 100), 2),
        "",
        f"![Fig. 10]({fig['fig10_elbow']})",
        "",
        f"![Fig. 10, 3-D]({fig['fig10_paths']})",
        "",
        "## The task in MuJoCo (Fig. 11)",
        "",
        "Reach (eigenmotion + elbow elevation targets, library defaults, trained on all 27 "
        "reaches) -> grasp (commanded radius ramped down, minimum jerk) -> hold -> move "
        "(object-frame eigenmotion along the demonstrated closed path) -> hold, on the 15-DOF "
        "robot with stiff joint servos, gravity, contacts and wrist F/T feedback; the ball "
        "(0.30 m, 0.28 kg) is a free body. Phases: " + phases + ".",
        "",
        table(
            ["criterion", "value", "required", "met"],
            [
                ["ball never dropped", not tm["ball_dropped"], "yes", not tm["ball_dropped"]],
                [
                    "mean left-wrist grip, hold + move (N)",
                    tm["grip_force_mean_N"],
                    f"{crit.grip_force[0]:g}-{crit.grip_force[1]:g}",
                    crit.grip_force[0] <= tm["grip_force_mean_N"] <= crit.grip_force[1],
                ],
                [
                    "ball path RMS vs commanded (cm)",
                    100 * tm["ball_path_rms_m"],
                    f"<= {100 * crit.ball_path_rms:g}",
                    tm["ball_path_rms_m"] <= crit.ball_path_rms,
                ],
                [
                    "reach hand tracking RMS (cm)",
                    100 * tm["hand_tracking_rms_m"],
                    f"<= {100 * crit.hand_tracking_rms:g}",
                    tm["hand_tracking_rms_m"] <= crit.hand_tracking_rms,
                ],
            ],
            2,
        ),
        "",
        f"**Task {'succeeded' if tm['success'] else 'FAILED'}.** Minimum grip during hold and "
        f"move {fmt(tm['grip_force_min_N'], 1)} N, maximum {fmt(tm.get('grip_force_max_N'), 1)} N; "
        f"{fmt(tm['sim_time_s'], 2)} s simulated in {fmt(tm['wall_time_s'], 2)} s "
        f"({fmt(tm['sim_time_s'] / tm['wall_time_s'], 1)}x faster than real time). "
        f"Video: {video_note}.",
        "",
        f"![Fig. 11 a]({fig['fig11_paths']})",
        "",
        f"![Fig. 11 b-d]({fig['fig11_targets']})",
        "",
        f"![Fig. 11 e]({fig['fig11_force']})",
        "",
        "## Parameters",
        "",
        *_parameter_lines(
            task_params or TaskParams(),
            reaching.vsdh_stiffness,
            m["explained_variance"]["npc"],
        ),
        "",
        "## Notes",
        "",
        *[f"- {n}" for n in reaching.notes],
        "- Everything above is synthetic: the virtual demonstrator's features (curved paths, "
        "asymmetric speed profiles, target-dependent elbow elevation, trunk motion) were designed "
        "after real reaches; how the methods rank on real people is in `eigenmotion benchmark`.",
        "",
        "## Wall time",
        "",
        table(["step", "s"], [[k, v] for k, v in m["wall_time_s"].items()], 1),
        "",
    ]
    return write_text(path, "\n".join(lines))
