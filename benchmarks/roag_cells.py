"""EM variants cell by cell on the real ROAG reaches: which participant x protocol cells they win.

A cell (one participant, one protocol) is won when the variant's median wrist and elbow errors are
both below every baseline's (:data:`~eigenmotion.benchmark.methods.BASELINES`), as in the
benchmark report. A subset of participants is won when the variant's medians pooled over its
participants are below every baseline's in every protocol: the test that a held-out set of
participants makes. The grid's edge rows and columns (leave-one-target-out, median wrist error)
are compared with ProMP. The baselines' per-test measures come from the ``tests.csv`` of an
``eigenmotion benchmark`` run on the same data (they do not depend on the EM variant), so only
the variants run here; every variant is fitted on each test's training trials only.

Run: ``.venv/bin/python benchmarks/roag_cells.py --baselines BENCH/tests.csv [--variants
EM,EM-no-blend] [--participants p01,p02] [--jobs N]`` — prints one line per cell and variant and
``name: value`` summary lines, among them each lost subset of participants with the comparisons
it loses (``subset_lost.SIZE``).
"""

from __future__ import annotations

import argparse
import csv
import itertools
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from eigenmotion.benchmark.data import load_arm_trials
from eigenmotion.benchmark.measure import SplitResult
from eigenmotion.benchmark.methods import BASELINES, EigenMotionMethod
from eigenmotion.benchmark.options import BenchmarkOptions
from eigenmotion.benchmark.protocols import roag_grid
from eigenmotion.benchmark.runner import run_tests
from eigenmotion.generate import EigenMotionOptions

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared/data/mocap/roag-imperial-mtl"
MEASURES = ("wrist_position_rms_m", "elbow_position_rms_m")
#: The variants this script knows, by name.
VARIANTS = {
    "EM": EigenMotionOptions(),
    "EM-kernel-blend": EigenMotionOptions(blend="kernel"),
    "EM-no-blend": EigenMotionOptions(blend="none"),
    "EM-linear": EigenMotionOptions(blend="kernel+linear", linear_trust="spacing"),
    "EM-linear-spread": EigenMotionOptions(blend="kernel+linear", linear_trust="spread"),
    "EM-best-loo": EigenMotionOptions(gp_selection="best"),
    "EM-kernel": EigenMotionOptions(conditioning="kernel"),
    "EM-point": EigenMotionOptions(blend="kernel", blend_group="point"),
    "EM-linear-point": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spacing", blend_group="point"
    ),
    "EM-linear-spread-point": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spread", blend_group="point"
    ),
    "EM-linear-ridge": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spacing", linear_ridge="parameter"
    ),
    "EM-linear-spread-ridge": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spread", linear_ridge="parameter"
    ),
    "EM-promp": EigenMotionOptions(
        blend="kernel+linear", linear_inputs="smoothed", linear_trust="spacing"
    ),
    "EM-promp-spread": EigenMotionOptions(
        blend="kernel+linear", linear_inputs="smoothed", linear_trust="spread"
    ),
    "EM-local": EigenMotionOptions(blend="kernel", blend_choice="local"),
    "EM-linear-local": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spacing", blend_choice="local"
    ),
    "EM-linear-spread-local": EigenMotionOptions(
        blend="kernel+linear", linear_trust="spread", blend_choice="local"
    ),
    "EM-global": EigenMotionOptions(blend_choice="global"),
    "EM-mean-shrinkage": EigenMotionOptions(gp_shrinkage="mean"),
}
EDGES = (("row", 0), ("row", 6), ("column", 0), ("column", 6))

Key = tuple[str, str, str]  # arm, protocol, label


def read_baselines(path: Path) -> dict[str, dict[Key, dict[str, float]]]:
    """method -> (arm, protocol, label) -> measure -> value, from a benchmark ``tests.csv``."""
    out: dict[str, dict[Key, dict[str, float]]] = defaultdict(dict)
    with path.open(newline="") as fh:
        for row in csv.DictReader(fh):
            key = (row["arm"], row["protocol"], row["label"])
            out[row["method"]][key] = {m: float(row[m]) for m in MEASURES}
    return out


def as_table(results: list[SplitResult], name: str) -> dict[Key, dict[str, float]]:
    return {(r.arm, r.protocol, r.label): r.measures[name] for r in results}


def cell_medians(table: dict[Key, dict[str, float]], keys: list[Key]) -> dict[str, float]:
    return {m: float(np.nanmedian([table[k][m] for k in keys])) for m in MEASURES}


def edge_median(table: dict[Key, dict[str, float]], arms: list[str], kind: str, i: int) -> float:
    keys = [
        k
        for k in table
        if k[0] in arms
        and k[1] == "leave-one-target-out"
        and roag_grid(k[2])[0 if kind == "row" else 1] == i
    ]
    return float(np.median([table[k]["wrist_position_rms_m"] for k in keys]))


def subset_failures(
    table: dict[Key, dict[str, float]],
    base: dict[str, dict[Key, dict[str, float]]],
    subset: tuple[str, ...],
) -> list[str]:
    """The comparisons a subset of participants loses: one ``"protocol measure baseline EM cm
    >= baseline cm"`` string for each protocol, measure and baseline whose pooled median over
    ``subset`` is not above the variant's (empty: the subset is won)."""
    out = []
    for protocol in sorted({k[1] for k in table}):
        keys = [k for k in table if k[0] in subset and k[1] == protocol]
        med = cell_medians(table, keys)
        for b in BASELINES:
            if b not in base:
                continue
            ref = cell_medians(base[b], keys)
            out += [
                f"{protocol} {m.split('_')[0]} {b} {100 * med[m]:.2f} >= {100 * ref[m]:.2f}"
                for m in MEASURES
                if not med[m] < ref[m]
            ]
    return out


def subset_wins(
    table: dict[Key, dict[str, float]],
    base: dict[str, dict[Key, dict[str, float]]],
    arms: list[str],
    size: int,
) -> tuple[int, int, dict[tuple[str, ...], list[str]]]:
    """Of the subsets of ``size`` participants, how many the variant wins as a whole: its
    pooled median wrist and elbow errors below every baseline's in every protocol (the test a
    held-out set of ``size`` participants makes); returns ``(won, subsets, lost)``, ``lost``
    each lost subset's :func:`subset_failures`."""
    lost = {}
    subsets = list(itertools.combinations(arms, size))
    for subset in subsets:
        fails = subset_failures(table, base, subset)
        if fails:
            lost[subset] = fails
    return len(subsets) - len(lost), len(subsets), lost


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="ROAG folder")
    parser.add_argument("--baselines", type=Path, required=True, help="a benchmark's tests.csv")
    parser.add_argument("--variants", default="EM,EM-no-blend", help="comma-separated names")
    parser.add_argument("--participants", default="p01,p02,p03,p04,p05")
    parser.add_argument("--protocols", default=None, help="comma-separated (default all)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    args = parser.parse_args()
    t0 = time.perf_counter()
    files = [args.data / f"{p}_h_complete_data.csv" for p in args.participants.split(",")]
    arms = load_arm_trials(files, "roag")
    names = args.variants.split(",")
    variants = [EigenMotionMethod(n, VARIANTS[n]) for n in names]
    protocols = tuple(args.protocols.split(",")) if args.protocols else None
    options = BenchmarkOptions(methods=("MJ",), protocols=protocols, jobs=args.jobs)
    results = run_tests(arms, options, lambda m: print(m, file=sys.stderr), variants)
    base = read_baselines(args.baselines)
    tables = {n: as_table(results, n) for n in names}
    cells: dict[tuple[str, str], list[Key]] = defaultdict(list)
    for r in results:
        cells[(r.arm, r.protocol)].append((r.arm, r.protocol, r.label))
    won = dict.fromkeys(names, 0)
    for (arm, protocol), keys in sorted(cells.items()):
        best = {}
        for m in MEASURES:
            best[m] = min((cell_medians(base[b], keys)[m], b) for b in BASELINES if b in base)
        for n in names:
            med = cell_medians(tables[n], keys)
            wins = all(med[m] < best[m][0] for m in MEASURES)
            won[n] += wins
            print(
                f"cell {arm} {protocol} {n}: wrist {100 * med[MEASURES[0]]:.2f} "
                f"(best {best[MEASURES[0]][1]} {100 * best[MEASURES[0]][0]:.2f}) elbow "
                f"{100 * med[MEASURES[1]]:.2f} (best {best[MEASURES[1]][1]} "
                f"{100 * best[MEASURES[1]][0]:.2f}) {'WIN' if wins else 'loss'}"
            )
    arm_names = [a.name for a in arms]
    for kind, i in EDGES:
        promp = edge_median(base["ProMP"], arm_names, kind, i)
        for n in names:
            em = edge_median(tables[n], arm_names, kind, i)
            print(f"edge.{kind}{i}.{n}: {100 * em:.2f} (ProMP {100 * promp:.2f})")
    for n in names:
        print(f"cells_won.{n}: {won[n]} of {len(cells)}")
        for size in range(2, len(arm_names)):
            w, total, lost = subset_wins(tables[n], base, arm_names, size)
            print(f"subsets_won.{size}.{n}: {w} of {total}")
            for subset, fails in lost.items():
                print(
                    f"subset_lost.{size}.{n}: {'+'.join(a.split('/')[0] for a in subset)}: "
                    + "; ".join(fails)
                )
        for protocol in sorted({p for _, p in cells}):
            keys = [k for k in tables[n] if k[1] == protocol]
            med = cell_medians(tables[n], keys)
            print(
                f"pooled.{protocol}.{n}: wrist {100 * med[MEASURES[0]]:.2f} elbow "
                f"{100 * med[MEASURES[1]]:.2f}"
            )
        for key in ("kernel_weight",):
            v = np.array([r.info[n].get(key, np.nan) for r in results])
            print(f"{key}.{n}: nonzero {np.mean(v > 0):.2f}, mean {np.nanmean(v):.2f}")
    print(f"wall_time_s: {time.perf_counter() - t0:.1f}")


if __name__ == "__main__":
    main()
