"""The human-likeness benchmark on real recordings: protocols x methods x measures.

For every arm of every participant (:mod:`.benchmark_data`), every protocol
(:mod:`.protocols`) gives splits (train trials, held-out trial). For each split every method
(:mod:`.methods`) gets the same :class:`~.methods.ReachTask` and predicts the wrist and shoulder
paths; the elbow elevation model (:class:`~eigenmotion.generate.ElbowElevationModel`) fitted on the
same training trials rebuilds each method's elbow from its wrist and shoulder paths. Measures
against the held-out human trial, on normalised time (f frames), per test:

* ``wrist_position_rms_m`` / ``wrist_velocity_rms_mps``: RMS of the wrist position / velocity
  error (Euclidean, over normalised time; velocities with the test duration);
* ``elbow_position_rms_m``: the elbow from the elbow model on the method's wrist and shoulder
  (VSDH: its own simulated elbow); ``elbow_eea_position_rms_m``: the elbow model's elbow for
  every method (VSDH included);
* ``shoulder_position_rms_m``, ``wrist_end_error_m`` (distance of the last wrist sample from the
  goal; DMP and VSDH do not meet the goal exactly);
* ``elbow_paper_position_rms_m``: the elbow of the paper's response-surface model (METHOD §6)
  on the method's wrist and shoulder;
* calibration, for methods with a predictive band (EM): ``wrist_band50_coverage`` and
  ``wrist_band95_coverage``, the share of the held-out wrist's frames (both ends excluded: they
  are exact) inside the method's calibrated 50 % and 95 % bands;
* per test, independent of the methods: ``eea_angle_error_deg``, the RMS over frames of the elbow
  elevation angle predicted from the true shoulder and wrist minus the true angle, and
  ``eea_elbow_position_rms_m``, the elbow error it gives (the floor of every elbow error); the
  same for the paper's response surface (``eea_paper_*``).

Elbows come from :class:`~eigenmotion.generate.elbow_signal.ElbowSignalModel` fitted on the
training trials (its form chosen by cross-validation on them), given the held-out trial's start
elbow (the start posture is known, as for a robot).

Summaries are median and mean over tests, pooled over participants and per participant.
Nothing is tuned on the test trials: every model is fitted on the training trials only, with the
library's defaults (npc = 4, 8 neighbours, kernel hyper-parameters by leave-one-out on the
training trials); VSDH uses the test duration and its final elbow, as METHOD §9 prescribes.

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
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.evaluate.benchmark_data import ArmTrials, arm_lengths
from eigenmotion.evaluate.methods import (
    BASELINES,
    DEFAULT_METHODS,
    ELBOW,
    METHODS,
    SHOULDER,
    WRIST,
    Method,
    Prediction,
    ReachTask,
    make_methods,
)
from eigenmotion.evaluate.metrics import Summary, curve_error, rms
from eigenmotion.evaluate.protocols import (
    Split,
    grid_protocols,
    restrict_tests,
    segment_protocols,
)
from eigenmotion.generate import ElbowElevationModel
from eigenmotion.generate.elbow_signal import ElbowSignalModel
from eigenmotion.generate.gp import band_coverage

#: Per-method measures, in report order.
MEASURES = (
    "wrist_position_rms_m",
    "wrist_velocity_rms_mps",
    "elbow_position_rms_m",
    "elbow_eea_position_rms_m",
    "shoulder_position_rms_m",
    "wrist_end_error_m",
    "elbow_paper_position_rms_m",
    "wrist_band50_coverage",
    "wrist_band95_coverage",
)
#: Measures EM must win on.
HEADLINE = ("wrist_position_rms_m", "elbow_position_rms_m")
TESTS_PER_UNIT = 8

Progress = Callable[[str], None]


@dataclass(frozen=True)
class BenchmarkOptions:
    """What the benchmark runs.

    Attributes:
        methods: method names (:data:`~.methods.METHODS`); default all.
        protocols: protocol names to run; ``None`` = every protocol the data allows.
        targets: test only the trials with these labels (training sets are unchanged).
        neighbours: k of the nearest-goal protocol (data without a grid).
        jobs: worker processes (1 = run here).
    """

    methods: tuple[str, ...] = DEFAULT_METHODS
    protocols: tuple[str, ...] | None = None
    targets: tuple[str, ...] | None = None
    neighbours: int = 8
    jobs: int = 1

    def __post_init__(self) -> None:
        make_methods(self.methods)  # validates the names
        if self.jobs < 1:
            raise InputError(f"--jobs must be >= 1, got {self.jobs}")


@dataclass(frozen=True)
class SplitResult:
    """The measures of one split.

    Attributes:
        arm: arm name (``participant/side``).
        participant: participant id.
        protocol: protocol name.
        label: the held-out trial's label.
        test: its index in the arm's trials.
        n_train: number of training trials.
        train: the training trial indices.
        distance_m: the held-out wrist's start-goal distance, m.
        duration_s: the held-out trial's duration, s.
        errors: why methods failed on this test (``"<method>: <message>"``).
        measures: method -> measure -> value (NaN where the method failed).
        eea_angle_error_deg: RMS elbow elevation angle error on the true shoulder and wrist, deg.
        eea_elbow_position_rms_m: elbow error of the elbow model on the true shoulder and wrist, m.
        eea_paper_angle_error_deg, eea_paper_elbow_position_rms_m: the same for the paper's
            response surface.
        eea_form: the elbow model's form chosen on the training trials.
        info: method -> method-specific numbers (warnings, VSDH stiffness, failure flag).
    """

    arm: str
    participant: str
    protocol: str
    label: str
    test: int
    n_train: int
    measures: dict[str, dict[str, float]]
    eea_angle_error_deg: float
    eea_elbow_position_rms_m: float
    info: dict[str, dict[str, float]] = field(default_factory=dict)
    train: tuple[int, ...] = ()
    distance_m: float = float("nan")
    duration_s: float = float("nan")
    errors: tuple[str, ...] = ()
    eea_paper_angle_error_deg: float = float("nan")
    eea_paper_elbow_position_rms_m: float = float("nan")
    eea_form: str = ""


@dataclass(frozen=True, eq=False)
class SplitCurves:
    """Curves of one split for figures: ``(f, 3)`` arrays, m.

    Attributes:
        truth: point (``"shoulder"``, ``"elbow"``, ``"wrist"``) -> the human curve.
        methods: method -> point -> curve (elbow from the method itself for VSDH, else EEA).
        duration: the test duration, s.
    """

    truth: dict[str, np.ndarray]
    methods: dict[str, dict[str, np.ndarray]]
    duration: float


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
                f"--targets: none of {', '.join(options.targets[:5])} is a trial label of "
                f"{arm.name} (labels {trials.labels[0]} ... {trials.labels[-1]})"
            )
        splits = restrict_tests(splits, trials, wanted)
    return {k: v for k, v in splits.items() if v}


def _task(arm: ArmTrials, split: Split, lengths: tuple[float, float]) -> ReachTask:
    trials = arm.trials
    return ReachTask(
        train=trials.subset(split.train),
        start=trials.positions[split.test, 0],
        goal=trials.positions[split.test, -1],
        duration=float(trials.durations[split.test]),
        side=arm.side,
        arm_lengths=lengths,
        key=(arm.name, split.test),
    )


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return rms(np.asarray(a) - np.asarray(b))


def _coverage(pred: Prediction, truth: np.ndarray) -> tuple[float, float]:
    """Share of the interior wrist frames inside the 50 % and 95 % bands (NaN without a band)."""
    if pred.std is None or pred.radii is None:
        return float("nan"), float("nan")
    mean, std, true = pred.wrist[1:-1], pred.std[1:-1, 1], truth[1:-1, WRIST]
    return tuple(band_coverage(true, mean, std, r) for r in pred.radii)  # type: ignore[return-value]


def _measure(
    pred: Prediction,
    eea_elbow: np.ndarray,
    truth: np.ndarray,
    duration: float,
    paper_elbow: np.ndarray | None = None,
) -> dict[str, float]:
    wrist = curve_error(pred.wrist, duration, truth[:, WRIST], duration)
    own = pred.elbow if pred.elbow is not None else eea_elbow
    c50, c95 = _coverage(pred, truth)
    paper = float("nan") if paper_elbow is None else _rms(paper_elbow, truth[:, ELBOW])
    return {
        "elbow_paper_position_rms_m": paper,
        "wrist_band50_coverage": c50,
        "wrist_band95_coverage": c95,
        "wrist_position_rms_m": wrist.position,
        "wrist_velocity_rms_mps": wrist.velocity,
        "elbow_position_rms_m": _rms(own, truth[:, ELBOW]),
        "elbow_eea_position_rms_m": _rms(eea_elbow, truth[:, ELBOW]),
        "shoulder_position_rms_m": _rms(pred.shoulder, truth[:, SHOULDER]),
        "wrist_end_error_m": float(np.linalg.norm(pred.wrist[-1] - truth[-1, WRIST])),
    }


def run_split(
    arm: ArmTrials,
    split: Split,
    methods: Sequence[Method],
    lengths: tuple[float, float] | None = None,
    keep_curves: bool = False,
) -> tuple[SplitResult, SplitCurves | None]:
    """Run every method on one split and measure it.

    Args:
        arm: the arm's trials.
        split: training indices and held-out trial.
        methods: method objects (:func:`~.methods.make_methods`).
        lengths: the participant's arm lengths (default: :func:`arm_lengths`).
        keep_curves: also return the curves (for figures).
    """
    lengths = lengths or arm_lengths(arm)
    task = _task(arm, split, lengths)
    truth = arm.trials.positions[split.test]
    names = arm.points
    eea = ElbowElevationModel.fit(task.train)
    elbow_model = ElbowSignalModel.fit(task.train, paper=eea)
    start_angle = elbow_model.start_angle(truth[0], names, arm.side)
    test_set = arm.trials.subset([split.test])
    angle_err = float(np.degrees(np.sqrt(np.mean(elbow_model.angle_errors(test_set) ** 2))))
    paper_err = float(np.degrees(np.sqrt(np.mean(eea.angle_errors(test_set) ** 2))))
    eea_true = elbow_model.elbows(truth, names, arm.side, start_angle)
    paper_true = eea.elbows(truth, names, arm.side)
    measures: dict[str, dict[str, float]] = {}
    info: dict[str, dict[str, float]] = {}
    curves: dict[str, dict[str, np.ndarray]] = {}
    errors: list[str] = []
    for method in methods:
        try:
            pred = method.predict(task)
        except InputError as exc:  # a method that cannot do this test counts as failed
            measures[method.name] = dict.fromkeys(MEASURES, float("nan"))
            info[method.name] = {"failed": 1.0}
            errors.append(f"{method.name}: {exc}"[:300])
            continue
        arm_path = np.stack([pred.shoulder, pred.wrist], axis=1)
        sw = (names[SHOULDER], names[WRIST])
        eea_elbow = elbow_model.elbows(arm_path, sw, arm.side, start_angle)
        paper_elbow = eea.elbows(arm_path, sw, arm.side)
        measures[method.name] = _measure(pred, eea_elbow, truth, task.duration, paper_elbow)
        info[method.name] = dict(pred.info)
        if keep_curves:
            curves[method.name] = {
                "shoulder": pred.shoulder,
                "elbow": pred.elbow if pred.elbow is not None else eea_elbow,
                "wrist": pred.wrist,
            }
    result = SplitResult(
        arm=arm.name,
        participant=arm.participant,
        protocol=split.protocol,
        label=arm.trials.labels[split.test],
        test=split.test,
        n_train=len(split.train),
        measures=measures,
        eea_angle_error_deg=angle_err,
        eea_elbow_position_rms_m=_rms(eea_true, truth[:, ELBOW]),
        info=info,
        train=tuple(int(i) for i in split.train),
        distance_m=float(np.linalg.norm(truth[-1, WRIST] - truth[0, WRIST])),
        duration_s=task.duration,
        errors=tuple(errors),
        eea_paper_angle_error_deg=paper_err,
        eea_paper_elbow_position_rms_m=_rms(paper_true, truth[:, ELBOW]),
        eea_form=f"{elbow_model.form}/{elbow_model.order}/{elbow_model.start_correction}",
    )
    if not keep_curves:
        return result, None
    truth_curves = {
        "shoulder": truth[:, SHOULDER],
        "elbow": truth[:, ELBOW],
        "wrist": truth[:, WRIST],
    }
    return result, SplitCurves(truth_curves, curves, task.duration)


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
        arms: the arms' trials (:func:`~.benchmark_data.load_arm_trials`).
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


# --- aggregation -----------------------------------------------------------------------------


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
