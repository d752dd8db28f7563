"""Summaries of the benchmark's per-test measures: medians, paired comparisons, tables.

Summaries are median and mean over tests, pooled over participants and per participant.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence

import numpy as np

from eigenmotion.benchmark.data import ArmTrials
from eigenmotion.benchmark.measure import MEASURES, SplitResult
from eigenmotion.benchmark.methods import BASELINES, METHODS
from eigenmotion.evaluate.metrics import Summary

#: Measures EM must win on.
HEADLINE = ("wrist_position_rms_m", "elbow_position_rms_m")


def _summary(values: Iterable[float]) -> dict[str, float]:
    return Summary.of(list(values)).as_dict()


def summarise_protocol(results: Sequence[SplitResult], methods: Sequence[str]) -> dict[str, object]:
    """Contract block of one protocol: n_tests, per-method measure summaries, EEA error, and EM
    against each baseline (medians and the share of tests EM wins, paired)."""
    out: dict[str, object] = {
        "n_tests": len(results),
        "n_participants": len({r.participant for r in results}),
        "methods": {
            m: {
                meas: _summary(r.measures[m][meas] for r in results if m in r.measures)
                for meas in MEASURES
            }
            for m in methods
        },
        "eea_angle_error_deg": _summary(r.eea_angle_error_deg for r in results),
        "eea_elbow_position_rms_m": _summary(r.eea_elbow_position_rms_m for r in results),
        "eea_paper_angle_error_deg": _summary(r.eea_paper_angle_error_deg for r in results),
        "eea_paper_elbow_position_rms_m": _summary(
            r.eea_paper_elbow_position_rms_m for r in results
        ),
        "eea_forms": dict(Counter(r.eea_form for r in results).most_common()),
        "held_out": {
            "wrist_distance_m": _summary(r.distance_m for r in results),
            "duration_s": _summary(r.duration_s for r in results),
        },
        "failures": {
            m: sum(1 for r in results if r.info.get(m, {}).get("failed")) for m in methods
        },
    }
    examples = [f"{r.arm} {r.label}: {e}" for r in results for e in r.errors]
    if examples:
        out["failure_examples"] = examples[:10]
    warnings_count = {
        m: int(sum(r.info.get(m, {}).get("conditioning_warnings", 0.0) for r in results))
        for m in methods
        if m.startswith("EM")
    }
    if any(warnings_count.values()):
        out["conditioning_warnings"] = warnings_count
    if "EM" in methods:
        out["em_vs_baselines"] = compare(results, "EM", [b for b in BASELINES if b in methods])
    return out


def compare(
    results: Sequence[SplitResult], method: str, baselines: Sequence[str]
) -> dict[str, object]:
    """``method`` against each baseline on the headline measures.

    Returns:
        ``{measure: {baseline: {"method_median", "baseline_median", "wins_median", "win_rate",
        "median_difference", "wilcoxon_p", "n"}}, "beats_every_baseline": bool}``; ``win_rate``
        is the share of tests where ``method``'s error is lower, ``median_difference`` the median
        of the paired differences (method - baseline), ``wilcoxon_p`` the two-sided p-value of
        the Wilcoxon signed-rank test (paired, tests where both ran).
    """
    out: dict[str, object] = {}
    every = True
    for meas in HEADLINE:
        block = {}
        for b in baselines:
            pairs = np.array(
                [
                    (r.measures[method][meas], r.measures[b][meas])
                    for r in results
                    if method in r.measures and b in r.measures
                ]
            ).reshape(-1, 2)
            pairs = pairs[np.isfinite(pairs).all(axis=1)]
            if not len(pairs):
                continue
            med_m, med_b = float(np.median(pairs[:, 0])), float(np.median(pairs[:, 1]))
            wins = med_m < med_b
            every &= wins
            block[b] = {
                "method_median": med_m,
                "baseline_median": med_b,
                "wins_median": bool(wins),
                "win_rate": float(np.mean(pairs[:, 0] < pairs[:, 1])),
                "median_difference": float(np.median(pairs[:, 0] - pairs[:, 1])),
                "wilcoxon_p": _wilcoxon(pairs[:, 0] - pairs[:, 1]),
                "n": len(pairs),
            }
        out[meas] = block
    out["beats_every_baseline"] = bool(every)
    return out


def results_table(results: Sequence[SplitResult]) -> str:
    """Every test's measures as CSV text: one row per test and method."""
    cols = ["arm", "protocol", "label", "n_train", "method", *MEASURES, "eea_angle_error_deg"]
    lines = [",".join(cols)]
    for r in results:
        for m, values in r.measures.items():
            row = [r.arm, r.protocol, r.label, str(r.n_train), m]
            row += [f"{values[k]:.6g}" for k in MEASURES]
            row.append(f"{r.eea_angle_error_deg:.6g}")
            lines.append(",".join(_csv_field(x) for x in row))
    return "\n".join(lines) + "\n"


def _csv_field(text: str) -> str:
    return f'"{text}"' if any(c in text for c in ',"\n') else text


def _wilcoxon(differences: np.ndarray) -> float:
    """Two-sided p-value of the Wilcoxon signed-rank test of paired differences (NaN if < 6
    non-zero pairs)."""
    from scipy.stats import wilcoxon

    d = differences[differences != 0]
    if d.size < 6:
        return float("nan")
    return float(wilcoxon(d).pvalue)


def summarise(results: Sequence[SplitResult], methods: Sequence[str]) -> dict[str, object]:
    """``{"protocols": {...pooled...}, "participants": {arm: {"protocols": {...}}}}``."""
    protocols = list(dict.fromkeys(r.protocol for r in results))
    arms = list(dict.fromkeys(r.arm for r in results))
    return {
        "protocols": {
            p: summarise_protocol([r for r in results if r.protocol == p], methods)
            for p in protocols
        },
        "participants": {
            a: {
                "protocols": {
                    p: summarise_protocol(
                        [r for r in results if r.arm == a and r.protocol == p], methods
                    )
                    for p in protocols
                    if any(r.arm == a and r.protocol == p for r in results)
                }
            }
            for a in arms
        },
    }


def by_grid(
    results: Sequence[SplitResult],
    arms: Sequence[ArmTrials],
    methods: Sequence[str],
    measure: str = "wrist_position_rms_m",
) -> dict[str, dict[str, list[float]]] | None:
    """Median ``measure`` per grid row and per grid column of the held-out target.

    Returns:
        ``{"rows": {method: [median of row 0, 1, ...]}, "cols": {...}}`` (NaN where a row has no
        test), or ``None`` when an arm has no grid.
    """
    grids = {a.name: a.grid for a in arms}
    if not results or any(grids.get(r.arm) is None for r in results):
        return None
    cells = [grids[r.arm](r.label) for r in results]  # type: ignore[misc]
    out: dict[str, dict[str, list[float]]] = {}
    for axis, key in ((0, "rows"), (1, "cols")):
        n = max(c[axis] for c in cells) + 1
        out[key] = {}
        for m in methods:
            vals: list[list[float]] = [[] for _ in range(n)]
            for r, c in zip(results, cells, strict=True):
                if m in r.measures:
                    vals[c[axis]].append(r.measures[m][measure])
            out[key][m] = [Summary.of(v).median for v in vals]
    return out


def pick_figure_tests(
    results: Sequence[SplitResult], protocol: str, method: str = "EM"
) -> dict[str, SplitResult]:
    """The representative (median) and the worst test of ``protocol`` by ``method``'s wrist
    position error: ``{"median": ..., "worst": ...}`` (empty if the method never ran)."""
    rows = [
        r
        for r in results
        if r.protocol == protocol
        and np.isfinite(r.measures.get(method, {}).get("wrist_position_rms_m", np.nan))
    ]
    if not rows:
        return {}
    errs = np.array([r.measures[method]["wrist_position_rms_m"] for r in rows])
    order = np.argsort(errs, kind="stable")
    return {"median": rows[order[len(order) // 2]], "worst": rows[order[-1]]}


def method_descriptions(methods: Sequence[str]) -> dict[str, str]:
    """One-line description of each method (``""`` for methods outside the registry)."""
    return {m: METHODS[m][1] if m in METHODS else "" for m in methods}
