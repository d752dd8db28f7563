"""One split of the benchmark: every method on one held-out trial, and its measures.

Every method (:mod:`.methods`) gets the same :class:`~.methods.ReachTask` and predicts the wrist
and shoulder paths; the elbow model (:class:`~eigenmotion.generate.ElbowSignalModel`, its form
chosen by cross-validation on the same training trials, given the held-out trial's start elbow:
the start posture is known, as for a robot) rebuilds each method's elbow from its wrist and
shoulder paths. Measures against the held-out human trial, on normalised time (f frames), per test:

* ``wrist_position_rms_m`` / ``wrist_velocity_rms_mps``: RMS of the wrist position / velocity
  error (Euclidean, over normalised time; velocities with the test duration);
  ``wrist_path_rms_m``: the distance between the wrist's path and the human's whatever the
  timing (:func:`~eigenmotion.evaluate.metrics.path_error`: the path alone, timing left out);
* ``elbow_position_rms_m``: the elbow from the elbow model on the method's wrist and shoulder
  (VSDH: its own simulated elbow); ``elbow_eea_position_rms_m``: the elbow model's elbow for
  every method (VSDH included);
* ``shoulder_position_rms_m``, ``wrist_end_error_m`` (distance of the last wrist sample from the
  goal; DMP and VSDH do not meet the goal exactly);
* ``elbow_paper_position_rms_m``: the elbow of the paper's response-surface model
  (:class:`~eigenmotion.generate.ElbowElevationModel`, docs/method.md §6) on the method's wrist
  and shoulder;
* calibration, for methods with a predictive band (EM): ``wrist_band50_coverage`` and
  ``wrist_band95_coverage``, the share of the held-out wrist's frames (both ends excluded: they
  are exact) inside the method's calibrated 50 % and 95 % bands;
* per test, independent of the methods: ``eea_angle_error_deg``, the RMS over frames of the elbow
  elevation angle predicted from the true shoulder and wrist minus the true angle, and
  ``eea_elbow_position_rms_m``, the elbow error it gives (the floor of every elbow error); the
  same for the paper's response surface (``eea_paper_*``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from eigenmotion.benchmark.data import ArmTrials, arm_lengths
from eigenmotion.benchmark.methods import (
    ELBOW,
    SHOULDER,
    WRIST,
    Method,
    Prediction,
    ReachTask,
)
from eigenmotion.benchmark.protocols import Split
from eigenmotion.errors import InputError
from eigenmotion.evaluate.metrics import curve_error, path_error, rms
from eigenmotion.generate import ElbowElevationModel, ElbowSignalModel
from eigenmotion.generate.gp import band_coverage

MEASURES = (
    "wrist_position_rms_m",
    "wrist_path_rms_m",
    "wrist_velocity_rms_mps",
    "elbow_position_rms_m",
    "elbow_eea_position_rms_m",
    "shoulder_position_rms_m",
    "wrist_end_error_m",
    "elbow_paper_position_rms_m",
    "wrist_band50_coverage",
    "wrist_band95_coverage",
)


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
        curves: the human and predicted curves (when kept, for ``paths.npz``).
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
    curves: SplitCurves | None = None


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
    c50, c95 = (band_coverage(true, mean, std, r) for r in pred.radii)
    return c50, c95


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
        "wrist_path_rms_m": path_error(pred.wrist, truth[:, WRIST]),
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
        eea_form=f"{elbow_model.target}/{elbow_model.form}/{elbow_model.order}/{elbow_model.start_correction}",
    )
    if not keep_curves:
        return result, None
    truth_curves = {
        "shoulder": truth[:, SHOULDER],
        "elbow": truth[:, ELBOW],
        "wrist": truth[:, WRIST],
    }
    kept = SplitCurves(truth_curves, curves, task.duration)
    return replace(result, curves=kept), kept
