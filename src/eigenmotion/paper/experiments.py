"""The paper's experiments (docs/method.md §10.1) on a data set of both-hand reaches and ball moves.

* Reaching (Tables II-III, Figs. 8-9): the eigenmotion is fitted on the 8 corner targets of the
  3x3x3 grid and tested on the centre target. Hands: EM (the paper's closed form), EM-VDM (the
  VDM following EM + EEA targets), VSDH (point-to-point springs to the test trial's final points)
  and minimum jerk (MJ), against the held-out trial (HM). Elbows: EEA (the elbow elevation model
  applied to the EM hands), EEA-VDM and VSDH.
* Moving (Table IV, Fig. 10): the object-frame eigenmotion fitted on all moving trials, from and
  back to the mean trial's start pose; elbows by EEA, EEA-VDM and VSDH (springs on the hands and
  shoulders following the EM, no elbow spring), against the mean moving trial (HM).

Every motion is compared on normalised time with the RMS of the Euclidean error of the left hand
centre ``(l_thumb + l_pinky) / 2`` or the left elbow (:mod:`eigenmotion.evaluate.metrics`).
All data are robot-scaled (docs/method.md §3.4) before use.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from eigenmotion.control.rollout import settle, track
from eigenmotion.control.vdm import VDMGains, VDMOptions
from eigenmotion.control.vsdh import VSDHParams, simulate_vsdh, tune_vsdh_stiffness
from eigenmotion.errors import ConditioningWarning
from eigenmotion.evaluate.metrics import PointError, curve_error
from eigenmotion.generate import (
    EigenMotion,
    EigenMotionOptions,
    ElbowElevationModel,
    ObjectMotionModel,
    explained_variance,
    explained_variance_table,
    minimum_jerk_trajectory,
)
from eigenmotion.generate.hand import hand_centre as generic_hand_centre
from eigenmotion.generate.hand import measure_wrist_offsets, wrists_from_hands
from eigenmotion.robot.model import RobotModel, rest_pose
from eigenmotion.sim.targets import EM_POINTS
from eigenmotion.synthetic import CENTRE_LABEL, CORNER_LABELS
from eigenmotion.types import POINTS_OF_INTEREST, Trajectory, TrialSet

Progress = Callable[[str], None]
HAND = "left hand"
ELBOW = "left elbow"


def _quiet(_: str) -> None:
    pass


@dataclass(frozen=True)
class ExperimentConfig:
    """Settings of the paper's experiments.

    Attributes:
        npc: principal components (the paper: 4).
        vdm_gains, vdm_options: the VDM that follows the generated targets (EM-VDM, EEA-VDM):
            by default the task's reach gains (stiff springs, damper on the velocity error).
        paper_vdm_gains, paper_vdm_options: the paper-sized soft VDM (docs/method.md §7.7), reported as an extra row.
        vsdh: VSDH parameters (ζ = 0.8, C = C₀); k is found by the 1-D sweep of docs/method.md §9.1.
    """

    npc: int = EigenMotionOptions.npc
    vdm_gains: VDMGains = field(default_factory=VDMGains.stiff)
    vdm_options: VDMOptions = field(
        default_factory=lambda: VDMOptions(alpha=0.0, damper="relative")
    )
    paper_vdm_gains: VDMGains = field(default_factory=VDMGains.paper)
    paper_vdm_options: VDMOptions = field(default_factory=lambda: VDMOptions(alpha=0.0))
    vsdh: VSDHParams = field(default_factory=VSDHParams)


def hand_centre(traj: Trajectory, side: str = "l") -> np.ndarray:
    """Hand centre ``(T + Pk) / 2`` of one side, ``(f, 3)`` m."""
    return generic_hand_centre(traj.positions, traj.point_names, side)


@dataclass(frozen=True, eq=False)
class Comparison:
    """Curves of several methods for one point and their errors against the reference (HM).

    Attributes:
        point: what the curves are (``"left hand"``, ``"left elbow"``).
        curves: method -> ``((f, 3) positions m, duration s)``; includes ``"HM"``.
        errors: method -> :class:`PointError` against HM.
    """

    point: str
    curves: dict[str, tuple[np.ndarray, float]]
    errors: dict[str, PointError]


def compare(
    point: str, reference: tuple[np.ndarray, float], **methods: tuple[np.ndarray, float]
) -> Comparison:
    """Errors of each method's ``(curve, duration)`` against ``reference``."""
    errors = {name: curve_error(c, d, *reference) for name, (c, d) in methods.items()}
    return Comparison(point, {"HM": reference, **methods}, errors)


def _with_elbows(
    traj: Trajectory, elbow_model: ElbowElevationModel, wrist_offsets: dict[str, np.ndarray]
) -> Trajectory:
    """The generated hands and shoulders plus wrists (data offsets) and EEA elbows."""
    return elbow_model.add_elbows(wrists_from_hands(traj, wrist_offsets))


def _settled_start(robot: RobotModel, pose: Trajectory) -> np.ndarray:
    """Robot posture with its ten points pulled onto the first frame of ``pose``."""
    names = [n for n in POINTS_OF_INTEREST if n in pose.point_names]
    first = {n: pose.point(n)[0] for n in names}
    return settle(robot, rest_pose(robot), first)


def _track(
    robot: RobotModel,
    q0: np.ndarray,
    targets: Trajectory,
    gains: VDMGains,
    options: VDMOptions,
    springs: tuple[str, ...] | None = None,
) -> Trajectory:
    record = [n for n in POINTS_OF_INTEREST if n in robot.point_names]
    return track(robot, q0, targets, gains, options, springs=springs, record=record)[0]


@dataclass(frozen=True, eq=False)
class ReachingResult:
    """Table II (hands), Table III (elbows), explained variance (Table I) and the curves."""

    hands: Comparison
    elbows: Comparison
    trajectories: dict[str, Trajectory]
    explained_variance: dict[str, float]
    vsdh_stiffness: float
    train_labels: tuple[str, ...]
    test_label: str
    notes: tuple[str, ...] = ()


def split_reaching(trials: TrialSet) -> tuple[TrialSet, Trajectory]:
    """The 8 corner trials (training) and the centre trial (test) of the 3x3x3 grid."""
    index = {lab: i for i, lab in enumerate(trials.labels)}
    missing = [k for k in (*CORNER_LABELS, CENTRE_LABEL) if str(k) not in index]
    if missing:
        raise ValueError(f"{trials.dataset}: the grid labels {missing} are missing")
    train = trials.subset([index[str(k)] for k in CORNER_LABELS])
    return train, trials.trial(index[str(CENTRE_LABEL)])


def reaching_experiment(
    robot: RobotModel,
    trials: TrialSet,
    config: ExperimentConfig | None = None,
    progress: Progress = _quiet,
) -> ReachingResult:
    """Tables I-III on robot-scaled reaching trials (27 targets labelled 1..27)."""
    config = config or ExperimentConfig()
    train, hm = split_reaching(trials)
    start, goal = hm.select(EM_POINTS).positions[[0, -1]]
    T = hm.duration
    paper = EigenMotion.fit(
        train, points=EM_POINTS, options=EigenMotionOptions.paper(), npc=config.npc
    )
    default = EigenMotion.fit(train, points=EM_POINTS, npc=config.npc)
    elbow_model = ElbowElevationModel.fit(train)
    offsets = measure_wrist_offsets(train)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConditioningWarning)
        em = _with_elbows(paper.generate(start, goal, duration=T), elbow_model, offsets)
    notes = tuple(
        f"EM (paper form): {w.message}"
        for w in caught
        if issubclass(w.category, ConditioningWarning)
    )
    em_default = _with_elbows(default.generate(start, goal, duration=T), elbow_model, offsets)
    mj = _with_elbows(
        minimum_jerk_trajectory(start, goal, T, EM_POINTS, hm.n_frames), elbow_model, offsets
    )

    progress("reaching: settling the robot on the test trial's start pose")
    q0 = _settled_start(robot, hm)
    progress("reaching: VDM following the eigenmotion (EM-VDM)")
    springs = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    em_vdm = _track(robot, q0, em.select(springs), config.vdm_gains, config.vdm_options)
    em_vdm_paper = _track(
        robot, q0, em.select(springs), config.paper_vdm_gains, config.paper_vdm_options
    )
    progress("reaching: VSDH stiffness sweep (95 % of the distance at the human duration)")
    finals = {n: hm.point(n)[-1] for n in springs}
    k = tune_vsdh_stiffness(robot, q0, finals, T, params=config.vsdh)
    vsdh_params = VSDHParams(**{**config.vsdh.__dict__, "k": k})
    vsdh = simulate_vsdh(robot, q0, finals, T, vsdh_params, record=springs).trajectory(
        T, hm.n_frames
    )

    trajectories = {
        "HM": hm,
        "EM": em,
        "EM (library default)": em_default,
        "EM-VDM": em_vdm,
        "EM-VDM (paper gains)": em_vdm_paper,
        "VSDH": vsdh,
        "MJ": mj,
    }
    hands = compare(
        HAND,
        (hand_centre(hm), T),
        **{name: (hand_centre(t), t.duration) for name, t in trajectories.items() if name != "HM"},
    )
    elbow_names = {
        "EEA": "EM",
        "EEA (library default)": "EM (library default)",
        "EEA-VDM": "EM-VDM",
        "EEA-VDM (paper gains)": "EM-VDM (paper gains)",
        "VSDH": "VSDH",
        "MJ+EEA": "MJ",
    }
    elbows = compare(
        ELBOW,
        (hm.point("l_elbow"), T),
        **{name: (trajectories[src].point("l_elbow"), T) for name, src in elbow_names.items()},
    )
    ev = explained_variance_table(train, npc=config.npc, points=list(EM_POINTS))
    return ReachingResult(
        hands=hands,
        elbows=elbows,
        trajectories=trajectories,
        explained_variance=ev,
        vsdh_stiffness=k,
        train_labels=train.labels,
        test_label=str(CENTRE_LABEL),
        notes=notes,
    )


@dataclass(frozen=True, eq=False)
class MovingResult:
    """Table IV (elbows while moving the held ball) and the curves."""

    elbows: Comparison
    hands: Comparison
    trajectories: dict[str, Trajectory]
    explained_variance: dict[str, float]
    n_trials: int


def moving_experiment(
    robot: RobotModel,
    trials: TrialSet,
    vsdh_stiffness: float,
    config: ExperimentConfig | None = None,
    progress: Progress = _quiet,
) -> MovingResult:
    """Table IV on robot-scaled moving trials; HM is the mean trial."""
    config = config or ExperimentConfig()
    hm = trials.mean()
    model = ObjectMotionModel.fit(trials, npc=config.npc)
    pose = hm.select(EM_POINTS).positions
    em_hands = model.generate(pose[0], pose[-1], EM_POINTS, duration=hm.duration)
    elbow_model = ElbowElevationModel.fit(trials)
    em = _with_elbows(em_hands, elbow_model, measure_wrist_offsets(trials))
    progress("moving: VDM following the object-frame eigenmotion (EEA-VDM)")
    q0 = _settled_start(robot, hm)
    springs = tuple(n for n in POINTS_OF_INTEREST if n in robot.point_names)
    em_vdm = _track(robot, q0, em.select(springs), config.vdm_gains, config.vdm_options)
    progress("moving: VSDH following the eigenmotion hands (no elbow spring)")
    v = config.vsdh
    vsdh_gains = VDMGains(k_p=vsdh_stiffness, k_d=v.zeta * np.sqrt(vsdh_stiffness))
    no_elbow = tuple(n for n in springs if not n.endswith("_elbow"))
    vsdh = _track(
        robot,
        q0,
        em.select(springs),
        vsdh_gains,
        VDMOptions(
            alpha=0.0, joint_damping=v.joint_damping, inertia_scale=v.inertia_scale, dt=v.dt
        ),
        springs=no_elbow,
    )
    trajectories = {"HM": hm, "EEA": em, "EEA-VDM": em_vdm, "VSDH": vsdh}
    T = hm.duration
    elbows = compare(
        ELBOW,
        (hm.point("l_elbow"), T),
        **{name: (t.point("l_elbow"), T) for name, t in trajectories.items() if name != "HM"},
    )
    hands = compare(
        HAND,
        (hand_centre(hm), T),
        **{name: (hand_centre(t), T) for name, t in trajectories.items() if name != "HM"},
    )
    fitted = model.eigenmotion
    ev_values = explained_variance(fitted.values, config.npc)
    ev = dict(zip(fitted.parameter_names, map(float, ev_values), strict=True))
    ev |= {"mean": float(ev_values.mean()), "min": float(ev_values.min())}
    return MovingResult(elbows, hands, trajectories, ev, len(trials))
