"""The human-likeness benchmark on real recordings: data x protocols x methods, then the report.

:func:`run_benchmark` is the whole job behind the ``eigenmotion benchmark`` verb, top-down:
load the arms' trials (:mod:`.data`), cut every arm into splits (train trials, held-out trial) by
every protocol (:mod:`.protocols`), run every method (:mod:`.methods`) on every split and measure
it (:mod:`.measure`), then write the report (:mod:`.report`).

Nothing is tuned on the test trials: every model is fitted on the training trials only, with the
library's defaults (npc = 4, 8 neighbours, kernel hyper-parameters by leave-one-out on the
training trials); VSDH uses the test duration and its final elbow, as docs/method.md §9.4 prescribes.

Work is cut into units (an arm and a group of held-out trials, with every protocol's splits on
them) that run in this process or, with ``jobs > 1``, in worker processes; progress goes to a
callback (the command line prints it on stderr).
"""

from __future__ import annotations

import contextlib
import copy
import multiprocessing
import os
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from eigenmotion.benchmark.data import ArmTrials, arm_lengths, load_arm_trials, select_participants
from eigenmotion.benchmark.measure import SplitResult, run_split
from eigenmotion.benchmark.methods import Method, make_methods
from eigenmotion.benchmark.options import BenchmarkOptions, Progress
from eigenmotion.benchmark.protocols import (
    Split,
    grid_protocols,
    restrict_tests,
    segment_protocols,
)
from eigenmotion.benchmark.report import write_report
from eigenmotion.errors import InputError
from eigenmotion.evaluate.report import ResultDir

#: Test targets of ``quick`` on a grid: the 3x3 block at the centre of the ROAG grid.
QUICK_TARGETS = ("17", "18", "19", "24", "25", "26", "31", "32", "33")
TESTS_PER_UNIT = 8


def splits_for(arm: ArmTrials, options: BenchmarkOptions) -> dict[str, list[Split]]:
    """Every protocol's splits of one arm, restricted to ``options`` (protocols, targets)."""
    trials = arm.trials
    if arm.grid is not None:
        splits = grid_protocols(trials, arm.grid)
    else:
        splits = segment_protocols(trials, options.neighbours)
    if options.protocols is not None:
        splits = {k: v for k, v in splits.items() if k in options.protocols}
    if options.targets is not None:
        known = set(trials.labels)
        wanted = [t for t in options.targets if t in known]
        if not wanted:
            raise InputError(
                f"`targets`: none of {', '.join(options.targets[:5])} is a trial label of "
                f"{arm.name} (labels {trials.labels[0]} ... {trials.labels[-1]})"
            )
        splits = restrict_tests(splits, trials, wanted)
    return {k: v for k, v in splits.items() if v}


@dataclass(frozen=True, eq=False)
class _Unit:
    arm: ArmTrials
    splits: tuple[Split, ...]
    methods: tuple[Method, ...]

    @property
    def tests(self) -> list[str]:
        return sorted({self.arm.trials.labels[s.test] for s in self.splits}, key=_label_key)


def _label_key(label: str) -> tuple[int, str]:
    return (int(label), "") if label.isdigit() else (10**9, label)


def _run_unit(unit: _Unit) -> list[SplitResult]:
    lengths = arm_lengths(unit.arm)
    return [run_split(unit.arm, s, unit.methods, lengths)[0] for s in unit.splits]


def _units(
    arms: Sequence[ArmTrials], options: BenchmarkOptions, extra: Sequence[Method] = ()
) -> list[_Unit]:
    """Groups of held-out trials per arm, with every protocol's splits on them (so methods that
    ignore the training set, VSDH, run once per held-out trial)."""
    units = []
    for arm in arms:
        by_test: dict[int, list[Split]] = {}
        for group in splits_for(arm, options).values():
            for s in group:
                by_test.setdefault(s.test, []).append(s)
        tests = sorted(by_test)
        for lo in range(0, len(tests), TESTS_PER_UNIT):
            chunk = tests[lo : lo + TESTS_PER_UNIT]
            methods = (*make_methods(options.methods), *copy.deepcopy(list(extra)))
            units.append(_Unit(arm, tuple(s for t in chunk for s in by_test[t]), methods))
    return units


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _single_threaded_blas() -> Iterator[None]:
    """Environment for spawned workers: one BLAS / OpenMP thread (restored on exit)."""
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    os.environ.update(dict.fromkeys(BLAS_THREAD_VARIABLES, "1"))
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_tests(
    arms: Sequence[ArmTrials],
    options: BenchmarkOptions | None = None,
    progress: Progress | None = None,
    extra_methods: Sequence[Method] = (),
) -> list[SplitResult]:
    """Every split of every arm; results in a deterministic order (arm, protocol, test).

    Args:
        arms: the arms' trials (:func:`~.data.load_arm_trials`).
        options: methods, protocols, targets, jobs.
        progress: called with one line per finished work unit.
        extra_methods: method objects run besides ``options.methods`` (e.g. ablations;
            picklable for ``jobs > 1``); their names must be new.

    Raises:
        InputError: no split to run (e.g. ``targets`` or ``protocols`` excluded everything), or
            an extra method reuses a name.
    """
    options = options or BenchmarkOptions()
    names = [*options.methods, *(m.name for m in extra_methods)]
    if len(set(names)) != len(names):
        raise InputError(f"method names must be unique, got {names}")
    units = _units(arms, options, extra_methods)
    n_splits = sum(len(u.splits) for u in units)
    if not n_splits:
        raise InputError("nothing to run: the protocols / targets given leave no test")
    say = progress or (lambda _msg: None)
    say(
        f"benchmark: {len(arms)} arm(s), {n_splits} tests x {len(names)} methods, "
        f"{len(units)} work units, {options.jobs} job(s)"
    )
    t0 = time.perf_counter()
    done = 0
    results: list[SplitResult] = []

    def report(unit: _Unit, out: list[SplitResult]) -> None:
        nonlocal done
        done += len(out)
        elapsed = time.perf_counter() - t0
        eta = elapsed / done * (n_splits - done)
        tests = unit.tests
        say(
            f"  {done:4d}/{n_splits} tests  {unit.arm.name} held-out {tests[0]}..{tests[-1]}  "
            f"{elapsed:6.1f} s elapsed, ~{eta:5.0f} s left"
        )

    if options.jobs == 1 or len(units) == 1:
        for unit in units:
            out = _run_unit(unit)
            results.extend(out)
            report(unit, out)
    else:
        workers = min(options.jobs, len(units), os.cpu_count() or 1)
        # Fresh interpreters with one BLAS thread each: the work is many small matrices, and
        # busy-waiting BLAS threads of several workers fight over the cores.
        with (
            _single_threaded_blas(),
            ProcessPoolExecutor(
                max_workers=workers, mp_context=multiprocessing.get_context("spawn")
            ) as pool,
        ):
            futures = {pool.submit(_run_unit, u): u for u in units}
            for fut in as_completed(futures):
                out = fut.result()
                results.extend(out)
                report(futures[fut], out)
    arm_order = {a.name: i for i, a in enumerate(arms)}
    results.sort(key=lambda r: (arm_order[r.arm], r.protocol, r.test))
    return results


def quick_targets(arms: Sequence[ArmTrials]) -> tuple[str, ...]:
    """The test targets of ``quick``: :data:`QUICK_TARGETS` when the arms' targets lie on a grid
    (ROAG), else every 5th segment label of the arms."""
    if all(a.grid is not None for a in arms):
        return QUICK_TARGETS
    labels = [lab for a in arms for lab in a.trials.labels]
    return tuple(labels[::5])


def run_benchmark(
    paths: Sequence[str | Path],
    fmt_name: str,
    out_dir: str | Path,
    options: BenchmarkOptions | None = None,
    *,
    force: bool = False,
    figures: bool = True,
    progress: Progress | None = None,
    command: str = "",
) -> dict[str, Any]:
    """Load the recordings, run the benchmark and write ``out_dir/benchmark.json``,
    ``benchmark.md``, ``tests.csv`` (every test's measures) and ``out_dir/figures/*.png``.

    Args:
        paths: files or folders of the format.
        fmt_name: ``roag``, ``openpose``, ``bvh``, ``c3d`` or ``csv``.
        out_dir: output folder (must not exist unless ``force``).
        options: :class:`~.options.BenchmarkOptions` (methods, protocols, data options ...).
        force: replace an existing ``out_dir``.
        figures: draw figures.
        progress: callback for progress lines.
        command: the command line, recorded in the report.
    Returns:
        The ``benchmark.json`` document.
    Raises:
        InputError: bad files, options, or an existing ``out_dir`` without ``force``.
    """
    options = options or BenchmarkOptions()
    say = progress or (lambda _m: None)
    with ResultDir(out_dir, force=force) as result_dir:
        t0 = time.perf_counter()
        data = options.data
        arms = load_arm_trials(
            paths,
            fmt_name,
            reader_options=data.reader_options,
            participant_from=data.participant_from,
            segmentation=data.segmentation,
        )
        arms = select_participants(arms, data.participants)
        say(
            f"loaded {len(arms)} arm(s): "
            + ", ".join(f"{a.name} ({len(a.trials)} trials)" for a in arms)
        )
        if options.quick:
            options = replace(options, targets=quick_targets(arms), quick=False)
        results = run_tests(arms, options, say)
        doc = write_report(
            result_dir.path, arms, results, options, fmt_name, t0, figures, say, command
        )
    return doc
