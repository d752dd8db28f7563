"""Writing the human-likeness benchmark: ``benchmark.json``, ``benchmark.md`` and figures.

:func:`write_report` is the last step of :func:`~.runner.run_benchmark`, which writes into a
folder under a temporary name and renames it when complete
(:class:`~eigenmotion.evaluate.report.ResultDir`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from eigenmotion.benchmark.data import ArmTrials, arm_lengths
from eigenmotion.benchmark.measure import MEASURES, SplitResult, run_split
from eigenmotion.benchmark.methods import BASELINES, make_methods
from eigenmotion.benchmark.options import BenchmarkOptions, Progress
from eigenmotion.benchmark.protocols import PROTOCOL_DESCRIPTIONS, Split
from eigenmotion.benchmark.summary import (
    HEADLINE,
    by_grid,
    method_descriptions,
    pick_figure_tests,
    results_table,
    summarise,
)
from eigenmotion.evaluate.report import fmt, table, write_json, write_text
from eigenmotion.viz.scene_data import PATHS_FILE, save_benchmark_paths

#: Methods drawn in the single-trial figures (the paper variants would crowd them).
FIGURE_METHODS = ("EM", "EM-knn8", "MJ", "VSDH", "DMP", "ProMP")
VSDH_NOTE = (
    "VSDH on a person's arm: a fixed-base 4-DOF arm (3 shoulder joints and the elbow) with the "
    "participant's median segment lengths and no joint limits, started in the held-out trial's "
    "start posture (inverse kinematics of its start elbow and wrist) and pulled by springs to "
    "the rigid arm's best fit of its final elbow and wrist (docs/method.md §9.4 gives VSDH the final "
    "elbow; VSDH-no-elbow has the wrist spring only). The arm runs in the shoulder frame; its "
    "base follows the minimum-jerk path between the known start and end shoulders (people lean "
    "and squat, a fixed base cannot), and the human points' offsets from the rigid arm at start "
    "and goal are blended in with the same profile. Stiffness: a 1-D sweep so the wrist covers "
    "95 % of its distance at the held-out duration; ζ = 0.8, C = C₀, RK4 at 1 kHz."
)
MEASURE_LABELS = {
    "wrist_position_rms_m": "wrist position",
    "wrist_path_rms_m": "wrist path (timing left out)",
    "wrist_velocity_rms_mps": "wrist velocity",
    "elbow_position_rms_m": "elbow position",
    "elbow_eea_position_rms_m": "elbow (EEA on the method's wrist)",
    "shoulder_position_rms_m": "shoulder position",
    "wrist_end_error_m": "wrist end error",
}


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in text).strip("_")


def draw_figures(
    arms: Sequence[ArmTrials],
    results: Sequence[SplitResult],
    summary: Mapping[str, Any],
    methods: Sequence[str],
    folder: Path,
) -> dict[str, dict[str, Any]]:
    """Summary bars per protocol, and the median and worst held-out trial (by EM's wrist error,
    or the first method's) re-run and drawn. Returns protocol -> figure entries (paths relative
    to ``folder``'s parent)."""
    from eigenmotion.viz.benchmark_plots import summary_bars, trial_curves, trial_paths

    folder.mkdir(parents=True, exist_ok=True)
    by_name = {a.name: a for a in arms}
    rank_by = "EM" if "EM" in methods else methods[0]
    shown = [m for m in FIGURE_METHODS if m in methods] or list(methods)
    out: dict[str, dict[str, Any]] = {}
    for protocol, block in summary["protocols"].items():
        entry: dict[str, Any] = {}
        meds = {
            meas: {m: block["methods"][m][meas]["median"] for m in methods} for meas in HEADLINE
        }
        means = {meas: {m: block["methods"][m][meas]["mean"] for m in methods} for meas in HEADLINE}
        p = summary_bars(
            meds,
            means,
            folder / f"{_slug(protocol)}_summary.png",
            f"{protocol}: {block['n_tests']} tests (real human data)",
            MEASURE_LABELS,
        )
        entry["summary"] = f"{folder.name}/{p.name}"
        picks = pick_figure_tests(results, protocol, rank_by)
        for kind, res in picks.items():
            arm = by_name[res.arm]
            split = Split(protocol, np.asarray(res.train), res.test)
            _, curves = run_split(arm, split, make_methods(shown), arm_lengths(arm), True)
            assert curves is not None
            err = res.measures[rank_by]["wrist_position_rms_m"]
            title = (
                f"{protocol}, {kind} test by {rank_by} wrist error ({100 * err:.1f} cm): "
                f"{res.arm}, target {res.label}"
            )
            stem = f"{_slug(protocol)}_{kind}"
            c = trial_curves(
                curves.truth,
                curves.methods,
                curves.duration,
                folder / f"{stem}_curves.png",
                title,
                shown,
            )
            q = trial_paths(
                curves.truth, curves.methods, folder / f"{stem}_paths.png", title, shown
            )
            entry[kind] = {
                "arm": res.arm,
                "label": res.label,
                "wrist_position_rms_m": err,
                "curves": f"{folder.name}/{c.name}",
                "paths": f"{folder.name}/{q.name}",
            }
        out[protocol] = entry
    return out


# --- Markdown ----------------------------------------------------------------------------------


def _cm(x: float | None) -> str:
    return fmt(None if x is None else 100.0 * x, 1)


def _cell(block: Mapping[str, Any], scale: float = 100.0, digits: int = 1) -> str:
    med, mean = block.get("median"), block.get("mean")
    if med is None or mean is None:
        return "-"
    return f"{fmt(scale * med, digits)} ({fmt(scale * mean, digits)})"


def _protocol_table(block: Mapping[str, Any], methods: Sequence[str]) -> str:
    header = [
        "method",
        "wrist pos. cm",
        "wrist path cm",
        "wrist vel. m/s",
        "elbow pos. cm",
        "elbow via EEA cm",
        "shoulder cm",
        "wrist end cm",
        "failed",
    ]
    rows = []
    for m in methods:
        b = block["methods"][m]
        rows.append(
            [
                f"**{m}**" if m == "EM" else m,
                _cell(b["wrist_position_rms_m"]),
                _cell(b["wrist_path_rms_m"]),
                _cell(b["wrist_velocity_rms_mps"], 1.0, 3),
                _cell(b["elbow_position_rms_m"]),
                _cell(b["elbow_eea_position_rms_m"]),
                _cell(b["shoulder_position_rms_m"]),
                _cell(b["wrist_end_error_m"]),
                block["failures"].get(m, 0),
            ]
        )
    return table(header, rows)


def _verdicts(summary: Mapping[str, Any]) -> list[str]:
    """One line per protocol where EM does not beat every baseline, naming who beats it."""
    lines = []
    for protocol, block in summary["protocols"].items():
        comp = block.get("em_vs_baselines")
        if not comp:
            continue
        for meas in HEADLINE:
            for b, c in comp[meas].items():
                if not c["wins_median"]:
                    lines.append(
                        f"- **{protocol}**, {MEASURE_LABELS[meas]}: {b} "
                        f"{_cm(c['baseline_median'])} cm against EM's "
                        f"{_cm(c['method_median'])} cm (EM better in "
                        f"{100 * c['win_rate']:.0f} % of the tests, paired)."
                    )
    return lines


def _vsdh_elbow_note(summary: Mapping[str, Any]) -> list[str]:
    """Where VSDH's elbow beats EM's: how much of it comes from the final elbow it is given."""
    out = []
    for protocol, block in summary["protocols"].items():
        comp = block.get("em_vs_baselines", {}).get("elbow_position_rms_m", {})
        if "VSDH" not in comp or comp["VSDH"]["wins_median"]:
            continue
        line = (
            f"- {protocol}: VSDH is given the held-out trial's final elbow as a spring target "
            "(docs/method.md §9.4), the other methods are not"
        )
        free = block["methods"].get("VSDH-no-elbow", {}).get("elbow_position_rms_m")
        if free is not None:
            line += f"; without it (VSDH-no-elbow) its elbow error is {_cm(free['median'])} cm"
        out.append(line + ".")
    return ["About VSDH's elbow:", "", *out, ""] if out else []


def _headline_table(summary: Mapping[str, Any], methods: Sequence[str]) -> str:
    rows = []
    baselines = [b for b in BASELINES if b in methods]
    for protocol, block in summary["protocols"].items():
        row: list[Any] = [protocol, block["n_tests"]]
        for meas in HEADLINE:
            em = block["methods"].get("EM", {}).get(meas, {}).get("median")
            best = min(
                baselines,
                key=lambda b: block["methods"][b][meas]["median"] or float("inf"),
                default=None,
            )
            row.append(_cm(em))
            row.append(
                "-" if best is None else f"{_cm(block['methods'][best][meas]['median'])} ({best})"
            )
        comp = block.get("em_vs_baselines")
        row.append("-" if comp is None else ("yes" if comp["beats_every_baseline"] else "**no**"))
        rows.append(row)
    return table(
        [
            "protocol",
            "tests",
            "EM wrist cm",
            "best baseline wrist cm",
            "EM elbow cm",
            "best baseline elbow cm",
            "EM below every baseline",
        ],
        rows,
    )


def _p_value(p: float | None) -> str:
    return "-" if p is None or not np.isfinite(p) else f"{p:.2g}"


def _margin_table(summary: Mapping[str, Any]) -> str:
    """Per protocol and headline measure: EM against its closest baseline, paired."""
    rows = []
    for protocol, block in summary["protocols"].items():
        comp = block.get("em_vs_baselines")
        if not comp:
            continue
        for meas in HEADLINE:
            if not comp[meas]:
                continue
            b, c = min(comp[meas].items(), key=lambda kv: kv[1]["baseline_median"])
            rows.append(
                [
                    protocol,
                    MEASURE_LABELS[meas],
                    b,
                    _cm(c["method_median"]),
                    _cm(c["baseline_median"]),
                    _cm(c["median_difference"]),
                    f"{100 * c['win_rate']:.0f} %",
                    _p_value(c["wilcoxon_p"]),
                ]
            )
    return table(
        [
            "protocol",
            "measure",
            "closest baseline",
            "EM cm",
            "baseline cm",
            "paired median diff. cm",
            "EM better in",
            "Wilcoxon p",
        ],
        rows,
    )


def _participant_losses(summary: Mapping[str, Any]) -> list[str]:
    """Participant x protocol cells where EM is not below every baseline (medians), each loss
    with its paired comparison (how many tests EM is lower in, Wilcoxon p) so a loss within the
    test-to-test noise reads as one."""
    lines = []
    for arm, block in summary["participants"].items():
        for protocol, p in block["protocols"].items():
            comp = p.get("em_vs_baselines")
            if not comp or comp["beats_every_baseline"]:
                continue
            losses = [
                f"{b} on {MEASURE_LABELS[meas]} ({_cm(c['baseline_median'])} vs "
                f"{_cm(c['method_median'])} cm; EM lower in "
                f"{round(c['win_rate'] * c['n'])} of {c['n']} tests, Wilcoxon p "
                f"{_p_value(c['wilcoxon_p'])})"
                for meas in HEADLINE
                for b, c in comp[meas].items()
                if not c["wins_median"]
            ]
            lines.append(f"- {arm}, {protocol} ({p['n_tests']} tests): " + "; ".join(losses))
    return lines


def _participant_table(
    summary: Mapping[str, Any], protocol: str, methods: Sequence[str], meas: str
) -> str:
    rows = []
    for arm, block in summary["participants"].items():
        p = block["protocols"].get(protocol)
        if p is None:
            continue
        rows.append([arm, p["n_tests"], *(_cm(p["methods"][m][meas]["median"]) for m in methods)])
    return table(["participant", "tests", *methods], rows)


def _eea_lines(block: Mapping[str, Any]) -> list[str]:
    """The paper's response surface next to the elbow model used (its own row)."""
    paper = block.get("eea_paper_angle_error_deg")
    if not paper or not paper.get("n"):
        return []
    rows = [
        [
            "elbow signal model (form by CV on the training trials, start elbow known)",
            f"{fmt(block['eea_angle_error_deg']['median'], 1)} "
            f"({fmt(block['eea_angle_error_deg']['mean'], 1)})",
            _cell(block["eea_elbow_position_rms_m"]),
        ],
        [
            "paper's response surface (METHOD §6)",
            f"{fmt(paper['median'], 1)} ({fmt(paper['mean'], 1)})",
            _cell(block["eea_paper_elbow_position_rms_m"]),
        ],
    ]
    forms = ", ".join(f"{k} {v}" for k, v in block.get("eea_forms", {}).items())
    return [
        table(["elbow model, true shoulder and wrist", "angle error °", "elbow cm"], rows),
        "",
        f"Forms chosen (form/order/start correction: tests): {forms}.",
        "",
    ]


def _calibration_lines(block: Mapping[str, Any], methods: Sequence[str]) -> list[str]:
    """Share of held-out wrist frames inside each banded method's 50 % and 95 % bands."""
    out = []
    for m in methods:
        c50 = block["methods"][m].get("wrist_band50_coverage", {})
        c95 = block["methods"][m].get("wrist_band95_coverage", {})
        if c50.get("n") and c95.get("n"):
            out.append(
                f"Calibration of {m}: {fmt(100 * c50['mean'], 1)} % of the held-out wrist frames "
                f"inside its 50 % band, {fmt(100 * c95['mean'], 1)} % inside its 95 % band "
                f"({c95['n']} tests)."
            )
    return [*out, ""] if out else []


def markdown(doc: Mapping[str, Any]) -> str:
    """``benchmark.md`` from the ``benchmark.json`` document."""
    methods = list(doc["methods"])
    summary = doc
    real = doc["real_human_data"]
    lines = [
        "# Human-likeness benchmark on real recordings",
        "",
        (
            "**This is real human motion** (recorded people, not the synthetic demonstrator): "
            if real
            else "**WARNING: synthetic data, not a recording**: "
        )
        + ", ".join(doc["datasets"])
        + f" (format `{doc['format']}`, {len(doc['arms'])} arm(s) of "
        f"{len({a['participant'] for a in doc['arms'].values()})} participant(s), "
        f"{len(doc['sources'])} file(s)).",
        "",
        f"Wall time {doc['wall_time_s']:.0f} s; {doc['n_frames']} frames per trial on "
        "normalised time. Every method gets the same training trials and the held-out trial's "
        "start, goal and duration; nothing is tuned on the held-out trials.",
        "",
    ]
    notes = sorted({n for a in doc["arms"].values() for n in a["notes"]})
    if notes:
        lines += ["Caveats of the data:", "", *(f"- {n}" for n in notes), ""]
    lines += [
        "Errors are RMS over normalised time of the Euclidean distance to the held-out human "
        "trial per test ('wrist path': to the human's path, whatever the timing); tables give "
        "the **median (mean)** over tests. Elbows: the elbow model (fitted on the training "
        "trials) on each method's wrist and shoulder paths; VSDH's elbow column is its own "
        "simulated elbow, and 'elbow via EEA' the elbow model on its wrist path.",
        "",
        "## EM against the baselines",
        "",
        _headline_table(summary, methods),
        "",
    ]
    verdicts = _verdicts(summary)
    if verdicts:
        lines += [
            "Where EM (the library default) is not below a baseline (medians):",
            "",
            *verdicts,
            "",
            *_vsdh_elbow_note(summary),
        ]
    elif "EM" in methods:
        lines += [
            "EM is below every baseline on the median wrist and elbow error in every protocol.",
            "",
        ]
    if any(b.get("em_vs_baselines") for b in summary["protocols"].values()):
        lines += [
            "EM against its closest baseline, paired over the same tests (difference = EM - "
            "baseline; 'EM better in' = share of tests where EM's error is lower):",
            "",
            _margin_table(summary),
            "",
        ]
    if len(summary["participants"]) > 1:
        losses = _participant_losses(summary)
        n_cells = sum(len(b["protocols"]) for b in summary["participants"].values())
        lines += [
            f"Per participant: EM is below every baseline in {n_cells - len(losses)} of "
            f"{n_cells} participant x protocol cells" + (", not in:" if losses else "."),
            "",
            *losses,
            "",
        ]
    for protocol, block in summary["protocols"].items():
        lines += [
            f"## {protocol}",
            "",
            f"{PROTOCOL_DESCRIPTIONS.get(protocol, protocol)}. **{block['n_tests']} tests** over "
            f"{block['n_participants']} participant(s); the held-out wrists move "
            f"{_cm(block['held_out']['wrist_distance_m']['median'])} cm from start to goal in "
            f"{fmt(block['held_out']['duration_s']['median'], 2)} s (medians).",
            "",
            _protocol_table(block, methods),
            "",
            f"Elbow elevation angle error with the true shoulder and wrist: median "
            f"{fmt(block['eea_angle_error_deg']['median'], 1)}°, mean "
            f"{fmt(block['eea_angle_error_deg']['mean'], 1)}° (the elbow this gives is "
            f"{_cm(block['eea_elbow_position_rms_m']['median'])} cm off, median: the floor of "
            "every EEA elbow error).",
            "",
            *_eea_lines(block),
            *_calibration_lines(block, methods),
        ]
        if block.get("conditioning_warnings"):
            w = ", ".join(f"{m} {n}" for m, n in block["conditioning_warnings"].items() if n)
            lines += [f"Ill-conditioned boundary systems (regularised + blended): {w}.", ""]
        figs = doc.get("figures", {}).get(protocol, {})
        if "summary" in figs:
            lines += [f"![{protocol} summary]({figs['summary']})", ""]
        for kind in ("median", "worst"):
            if kind in figs:
                f = figs[kind]
                lines += [
                    f"{kind.capitalize()} test by EM's wrist error: {f['arm']}, target "
                    f"{f['label']} ({_cm(f['wrist_position_rms_m'])} cm).",
                    "",
                    f"![{protocol} {kind} curves]({f['curves']})",
                    f"![{protocol} {kind} paths]({f['paths']})",
                    "",
                ]
    grid = doc.get("by_grid", {}).get("leave-one-target-out")
    if grid:
        shown = [m for m in ("EM", *BASELINES[:4]) if m in methods]
        lines += [
            "## Where on the grid (leave-one-target-out, median wrist position error, cm)",
            "",
            "Row 0 is the top row, column 0 the far right of the subject (ROAG layout); edge "
            "targets lie outside the other targets' span, so every learned method extrapolates "
            "there.",
            "",
        ]
        for key, title in (("rows", "row"), ("cols", "column")):
            n = len(next(iter(grid[key].values())))
            rows = [[m, *(_cm(v) for v in grid[key][m])] for m in shown]
            lines += [table(["method", *(f"{title} {i}" for i in range(n))], rows), ""]
    if len(summary["participants"]) > 1:
        for point in ("wrist", "elbow"):
            lines += [f"## Per participant (median {point} position error, cm)", ""]
            for protocol in summary["protocols"]:
                lines += [
                    f"### {protocol}",
                    "",
                    _participant_table(summary, protocol, methods, f"{point}_position_rms_m"),
                    "",
                ]
    lines += ["## Methods", "", *(f"- **{m}**: {d}" for m, d in doc["methods"].items()), ""]
    lines += [
        "Every method gets the training trials and the held-out trial's wrist and shoulder at its "
        "start and goal, and its duration. Nothing is tuned on held-out trials: npc = 4 and 8 "
        "neighbours are the paper's values, kernel hyper-parameters come from leave-one-out on "
        "the training trials, the elbow model's polynomial order from cross-validation on them.",
        "",
    ]
    if any(m.startswith("VSDH") for m in doc["methods"]):
        lines += [VSDH_NOTE, ""]
    lines += ["## Data", "", *(f"- `{s}`" for s in doc["sources"]), ""]
    if doc.get("command"):
        lines += ["Command:", "", "```sh", doc["command"], "```", ""]
    return "\n".join(lines)


# --- the whole job ---------------------------------------------------------------------------


def benchmark_document(
    arms: Sequence[ArmTrials],
    results: Sequence[SplitResult],
    options: BenchmarkOptions,
    fmt_name: str,
    wall_time_s: float,
) -> dict[str, Any]:
    """The ``benchmark.json`` document (contract keys ``protocols`` and per protocol
    ``n_tests``, ``methods`` and ``eea_angle_error_deg``; extras: per participant, arms, ...)."""
    from eigenmotion import __version__

    methods = list(options.methods)
    summary = summarise(results, methods)
    return {
        "benchmark": "eigenmotion human-likeness benchmark",
        "eigenmotion_version": __version__,
        "real_human_data": not any(a.trials.synthetic for a in arms),
        "format": fmt_name,
        "datasets": sorted({a.trials.dataset for a in arms}),
        "sources": sorted({s for a in arms for s in a.sources}),
        "arms": {
            a.name: {
                "participant": a.participant,
                "side": a.side,
                "n_trials": len(a.trials),
                "segmentation": a.segmentation,
                "end_point": a.end_point,
                "arm_lengths_m": list(arm_lengths(a)),
                "sources": list(a.sources),
                "notes": list(a.notes),
            }
            for a in arms
        },
        "n_frames": arms[0].trials.n_frames,
        "methods": method_descriptions(methods),
        "measures": list(MEASURES),
        "protocol_descriptions": {p: PROTOCOL_DESCRIPTIONS.get(p, p) for p in summary["protocols"]},
        "options": {
            k: v for k, v in asdict(options).items() if k not in ("methods", "quick", "data")
        },
        **summary,
        "by_grid": {
            p: grid
            for p in summary["protocols"]
            if p.startswith("leave-one-target-out")
            and (grid := by_grid([r for r in results if r.protocol == p], arms, methods))
        },
        "wall_time_s": wall_time_s,
    }


def write_report(
    folder: Path,
    arms: Sequence[ArmTrials],
    results: Sequence[SplitResult],
    options: BenchmarkOptions,
    fmt_name: str,
    started: float,
    figures: bool = True,
    progress: Progress | None = None,
    command: str = "",
) -> dict[str, Any]:
    """Write ``benchmark.json``, ``benchmark.md``, ``tests.csv``, ``paths.npz`` (every test's
    curves, for ``eigenmotion view``) and ``figures/*.png`` into ``folder``; returns the
    ``benchmark.json`` document.

    Args:
        folder: the (temporary) result folder.
        arms, results: the arms' trials and every test's measures (:func:`~.runner.run_tests`).
        options: what was run.
        fmt_name: the data's format.
        started: :func:`time.perf_counter` at the start of the job (for ``wall_time_s``).
        figures: draw figures.
        progress: callback for progress lines.
        command: the command line, recorded in the report.
    """
    say = progress or (lambda _m: None)
    doc = benchmark_document(arms, results, options, fmt_name, 0.0)
    if figures:
        say("drawing figures")
        doc["figures"] = draw_figures(arms, results, doc, list(options.methods), folder / "figures")
    doc["wall_time_s"] = time.perf_counter() - started
    if command:
        doc["command"] = command
    write_text(folder / "tests.csv", results_table(results))
    save_benchmark_paths(folder / PATHS_FILE, results, FIGURE_METHODS)
    write_json(folder / "benchmark.json", doc)
    write_text(folder / "benchmark.md", markdown(doc))
    return doc
