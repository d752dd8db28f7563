"""The motion generators compared by the human-likeness benchmark, behind one interface.

Every method gets the same :class:`ReachTask`: the training trials of one arm (shoulder, elbow,
wrist), the held-out trial's start and goal and its duration, and predicts the wrist and shoulder
paths on normalised time (:class:`Prediction`); a method that simulates an arm (VSDH) also
predicts its own elbow. Elbows of every method are then rebuilt by the benchmark with the elbow
elevation model fitted on the same training trials.

What each method may use of the held-out trial:

* EM variants, MJ, DMP, ProMP: the start and goal of the wrist and of the shoulder, the duration.
* the elbow model that rebuilds every method's elbow (:mod:`.measure`) is also given the
  held-out trial's start elbow (the start posture is known, as for a robot).
* VSDH (docs/method.md §9.1, the paper's baseline): additionally the start elbow (to pose the arm at the
  start by inverse kinematics: a robot knows its own posture) and the final elbow, which the paper
  gives VSDH as an elbow spring (``VSDH-no-elbow`` runs without it).

How VSDH is run on a person's arm:

* the arm is a fixed-base 4-DOF arm (3 shoulder joints + elbow,
  :func:`~eigenmotion.robot.arm.build_arm_model`) with the participant's median segment lengths
  and no joint limits (a robot's limits are not the person's);
* human shoulders move (trunk lean, squat), a fixed base does not: the arm runs in the shoulder
  frame (posture relative to the start shoulder, targets relative to the final shoulder) and its
  base then follows the minimum-jerk shoulder path between the known start and end shoulders;
  the base's acceleration does not act on the arm (the nominal model is gravity-free anyway);
* the spring targets are the rigid arm's least-squares fit of the final elbow and wrist, so they
  are reachable; what the rigid arm cannot match (the human points' offsets from the fitted arm
  at the start and at the goal: marker noise, scapula motion, up to several cm on far reaches) is
  blended in with the same minimum-jerk profile, so VSDH starts exactly at the human start like
  every method;
* the stiffness comes from a 1-D sweep so the wrist covers 95 % of its distance at the test
  duration; constant stiffness, ζ = 0.8, C = C₀, RK4 at 1 kHz.
"""

from __future__ import annotations

import importlib.util
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from eigenmotion.errors import ConditioningWarning, DivergenceError, InputError
from eigenmotion.generate import (
    DMPBaseline,
    EigenMotion,
    EigenMotionOptions,
    ProMPBaseline,
    minimum_jerk,
)
from eigenmotion.generate.baselines import minimum_jerk_profile
from eigenmotion.types import TrialSet, normalised_time

SHOULDER, ELBOW, WRIST = 0, 1, 2


@dataclass(frozen=True, eq=False)
class ReachTask:
    """One test of one arm.

    Attributes:
        train: the training trials, points ``(shoulder, elbow, wrist)`` of ``side``.
        start: ``(3, 3)`` shoulder, elbow, wrist at the held-out trial's first frame, m.
        goal: ``(3, 3)`` the same at its last frame, m.
        duration: the held-out trial's duration, s.
        side: ``"l"`` or ``"r"``.
        arm_lengths: the participant's median ``(upper_arm, forearm)``, m.
        key: identifies the held-out trial (methods that ignore the training set may cache on it).
    """

    train: TrialSet
    start: np.ndarray
    goal: np.ndarray
    duration: float
    side: str
    arm_lengths: tuple[float, float]
    key: tuple[Any, ...] = ()

    @property
    def n_frames(self) -> int:
        return self.train.n_frames

    @property
    def points(self) -> tuple[str, str, str]:
        return self.train.point_names  # type: ignore[return-value]

    @property
    def hand_points(self) -> list[str]:
        """The points every method generates: shoulder and wrist."""
        return [self.points[SHOULDER], self.points[WRIST]]


@dataclass(frozen=True, eq=False)
class Prediction:
    """A method's motion for one task, on normalised time.

    Attributes:
        shoulder: ``(f, 3)`` m.
        wrist: ``(f, 3)`` m.
        elbow: ``(f, 3)`` m from the method itself (VSDH), else ``None``.
        info: method-specific numbers (e.g. the VSDH stiffness, warnings raised).
        std: ``(f, 2, 3)`` predictive standard deviation of the shoulder and the wrist, m, for
            methods with a calibrated band, else ``None``.
        radii: the band radii of the 50 % and 95 % levels (standardised error norm of a point).
    """

    shoulder: np.ndarray
    wrist: np.ndarray
    elbow: np.ndarray | None = None
    info: dict[str, float] = field(default_factory=dict)
    std: np.ndarray | None = None
    radii: tuple[float, float] | None = None


class Method(Protocol):
    """A motion generator of the benchmark."""

    name: str

    def predict(self, task: ReachTask) -> Prediction:
        """The motion for ``task`` (may raise :class:`InputError` when it cannot)."""
        ...


def _split(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(f, 2, 3)`` shoulder-and-wrist positions -> shoulder ``(f, 3)``, wrist ``(f, 3)``."""
    return positions[:, 0].copy(), positions[:, 1].copy()


@dataclass(frozen=True, eq=False)
class EigenMotionMethod:
    """:class:`~eigenmotion.generate.EigenMotion` fitted on the training shoulders and wrists."""

    name: str
    options: EigenMotionOptions

    def predict(self, task: ReachTask) -> Prediction:
        pts = task.hand_points
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConditioningWarning)
            model = EigenMotion.fit(task.train, points=pts, options=self.options)
            traj = model.generate(
                task.start[[SHOULDER, WRIST]], task.goal[[SHOULDER, WRIST]], task.duration
            )
        n_warn = sum(issubclass(w.category, ConditioningWarning) for w in caught)
        shoulder, wrist = _split(traj.positions)
        info = {"conditioning_warnings": float(n_warn)}
        if model.coupled is None:
            return Prediction(shoulder, wrist, info=info)
        idx = [SHOULDER, WRIST]
        std = model.predictive_std(task.start[None, idx], task.goal[None, idx])[0]
        info["shrinkage"] = model.coupled.gp.shrinkage
        info["kernel_weight"] = max(model.coupled.kernel_weights, default=0.0)
        return Prediction(
            shoulder,
            wrist,
            info=info,
            std=std,
            radii=(model.band_radius(0.5), model.band_radius(0.95)),
        )


@dataclass(frozen=True, eq=False)
class MinimumJerkMethod:
    """Straight-line minimum-jerk shoulder and wrist (Flash & Hogan 1985)."""

    name: str = "MJ"

    def predict(self, task: ReachTask) -> Prediction:
        idx = [SHOULDER, WRIST]
        shoulder, wrist = _split(minimum_jerk(task.start[idx], task.goal[idx], task.n_frames))
        return Prediction(shoulder, wrist)


def nearest_trials(task: ReachTask, k: int) -> TrialSet:
    """The ``k`` training trials whose shoulder and wrist goals are nearest the task's goal
    (Euclidean over the stacked goals, as :class:`EigenMotionOptions` ``neighbours``)."""
    idx = [SHOULDER, WRIST]
    ends = task.train.positions[:, -1][:, idx].reshape(len(task.train), -1)
    d = np.linalg.norm(ends - task.goal[idx].reshape(-1), axis=1)
    return task.train.subset(np.sort(np.argsort(d, kind="stable")[:k]))


def _primitive_prediction(
    baseline: type[ProMPBaseline] | type[DMPBaseline],
    task: ReachTask,
    n_weights_per_dim: int,
    neighbours: int | None,
) -> Prediction:
    """A movement primitive fitted on the training trials (or the ``neighbours`` with the nearest
    goals) and generated from the task's shoulder and wrist start to its goal."""
    train = task.train if neighbours is None else nearest_trials(task, neighbours)
    model = baseline.fit(train, task.hand_points, n_weights_per_dim)
    idx = [SHOULDER, WRIST]
    traj = model.generate(task.start[idx], task.goal[idx], task.duration)
    return Prediction(*_split(traj.positions))


@dataclass(frozen=True, eq=False)
class ProMPMethod:
    """movement_primitives ProMP of the training trials, conditioned on the start and goal.

    Attributes:
        neighbours: fit on this many training trials with the nearest goals (``None``: all).
    """

    name: str = "ProMP"
    n_weights_per_dim: int = 10
    neighbours: int | None = None

    def predict(self, task: ReachTask) -> Prediction:
        return _primitive_prediction(ProMPBaseline, task, self.n_weights_per_dim, self.neighbours)


@dataclass(frozen=True, eq=False)
class DMPMethod:
    """movement_primitives DMP imitating the training mean, re-targeted to the start and goal.

    Attributes:
        neighbours: imitate the mean of this many training trials with the nearest goals
            (``1``: the single nearest demonstration, the usual DMP use; ``None``: all).
    """

    name: str = "DMP"
    n_weights_per_dim: int = 10
    neighbours: int | None = None

    def predict(self, task: ReachTask) -> Prediction:
        return _primitive_prediction(DMPBaseline, task, self.n_weights_per_dim, self.neighbours)


@dataclass(eq=False)
class VSDHMethod:
    """VSDH (Arimoto & Sekimoto) on a participant-sized arm; see the module docstring.

    Attributes:
        fraction: share of the wrist's distance covered at the test duration (stiffness sweep).
        zeta: damping factor ζ (point damper ζ √k).
        dt: integration step, s.
        elbow_spring: pull the elbow to the final elbow too (the paper's reaching VSDH).
        blend_offsets: add the human points' offsets from the fitted rigid arm at the start and
            at the goal, blended with the minimum-jerk profile (see the module docstring).
    """

    name: str = "VSDH"
    fraction: float = 0.95
    zeta: float = 0.8
    dt: float = 1e-3
    elbow_spring: bool = True
    blend_offsets: bool = True
    _arms: dict[tuple[str, float, float], Any] = field(default_factory=dict, repr=False)
    _cache: dict[tuple[Any, ...], Prediction] = field(default_factory=dict, repr=False)

    def _arm(self, side: str, lengths: tuple[float, float]) -> Any:
        from eigenmotion.robot.arm import build_arm_model
        from eigenmotion.robot.mjcf import ArmParams

        key = (side, round(lengths[0], 4), round(lengths[1], 4))
        if key not in self._arms:
            self._arms[key] = build_arm_model(ArmParams(key[1], key[2], side, n_dof=4))
        return self._arms[key]

    def predict(self, task: ReachTask) -> Prediction:
        if task.key and task.key in self._cache:
            return self._cache[task.key]
        out = self._predict(task)
        if task.key:
            self._cache[task.key] = out
        return out

    def _targets(
        self, arm: Any, task: ReachTask, q0: np.ndarray
    ) -> tuple[dict[str, np.ndarray], np.ndarray, float]:
        """Spring targets in the shoulder frame, the human points' offsets from them at the goal
        ``(2, 3)`` (elbow, wrist) and the fit residual, m.

        With the elbow spring: the rigid arm's least-squares fit of the final elbow and wrist
        (human markers never keep exact segment lengths; far reaches overstretch). Without it
        (the final elbow unknown): the final wrist, pulled inside the arm's reach.
        """
        from eigenmotion.robot.model import point_positions

        _, el, wr = task.points
        rel_goal = task.goal - task.goal[SHOULDER]
        if self.elbow_spring:
            q_f, residual = arm_inverse_kinematics(
                arm, {el: rel_goal[ELBOW], wr: rel_goal[WRIST]}, q0
            )
            fit = point_positions(arm, arm.create_data(), q_f, [el, wr])
            return {el: fit[0], wr: fit[1]}, rel_goal[[ELBOW, WRIST]] - fit, residual
        reach = sum(task.arm_lengths) - 1e-3
        d = float(np.linalg.norm(rel_goal[WRIST]))
        target = rel_goal[WRIST] * min(1.0, reach / d) if d > 0 else rel_goal[WRIST]
        offset = np.stack([np.zeros(3), rel_goal[WRIST] - target])
        return {wr: target}, offset, float(np.linalg.norm(offset[1]))

    def _predict(self, task: ReachTask) -> Prediction:
        from eigenmotion.control.vsdh import VSDHParams, simulate_vsdh, tune_vsdh_stiffness
        from eigenmotion.robot.model import point_positions

        arm = self._arm(task.side, task.arm_lengths)
        _, el, wr = task.points
        rel_start = task.start - task.start[SHOULDER]
        q0, residual = arm_inverse_kinematics(arm, {el: rel_start[ELBOW], wr: rel_start[WRIST]})
        targets, goal_offset, goal_residual = self._targets(arm, task, q0)
        params = VSDHParams(zeta=self.zeta, dt=self.dt, joint_limits=False)
        try:
            k = tune_vsdh_stiffness(
                arm,
                q0,
                targets,
                task.duration,
                self.fraction,
                params,
                progress=[wr],
                k_range=(0.5, 1000.0),
                xtol=1e-2,
            )
            run = simulate_vsdh(
                arm,
                q0,
                targets,
                task.duration,
                VSDHParams(k=k, zeta=self.zeta, dt=self.dt, joint_limits=False),
                record=[el, wr],
            )
        except DivergenceError as exc:
            raise InputError(f"VSDH diverged: {exc}") from None
        rel = run.trajectory(task.duration, task.n_frames).positions  # (f, 2, 3)
        m = minimum_jerk_profile(normalised_time(task.n_frames))[:, None, None]
        # What the rigid arm cannot follow (the shoulder's own motion, and the human points'
        # offsets from the fitted arm at the start and the goal) is blended in with the
        # minimum-jerk profile, so the motion starts exactly at the human start.
        data = arm.create_data()
        start_fit = point_positions(arm, data, q0, [el, wr])
        offset = (1.0 - m) * (rel_start[[ELBOW, WRIST]] - start_fit) + m * goal_offset
        shoulder = (1.0 - m[:, 0]) * task.start[SHOULDER] + m[:, 0] * task.goal[SHOULDER]
        arm_points = rel + offset if self.blend_offsets else rel
        return Prediction(
            shoulder=shoulder,
            wrist=shoulder + arm_points[:, 1],
            elbow=shoulder + arm_points[:, 0],
            info={
                "stiffness_N_per_m": k,
                "start_pose_residual_m": residual,
                "goal_pose_residual_m": goal_residual,
            },
        )


def arm_inverse_kinematics(
    arm: Any,
    targets: dict[str, np.ndarray],
    q0: np.ndarray | None = None,
    iterations: int = 100,
    damping: float = 1e-6,
) -> tuple[np.ndarray, float]:
    """Joint angles putting the arm's points at ``targets`` (damped least squares, no limits).

    Args:
        arm: a :class:`~eigenmotion.robot.model.RobotModel`.
        targets: point name -> ``(3,)`` position in the arm's frame, m.
        q0: initial angles (default: the rest pose).
        iterations, damping: Gauss-Newton iterations and damping λ².
    Returns:
        ``(q (nv,), rms residual m)``; human points never fit rigid links exactly, so the
        residual is the part the segment-length noise leaves.
    """
    from eigenmotion.robot.model import point_jacobians, point_positions, rest_pose

    names = list(targets)
    goal = np.array([targets[n] for n in names])
    data = arm.create_data()
    q = rest_pose(arm) if q0 is None else np.array(q0, dtype=float)
    for _ in range(iterations):
        err = (goal - point_positions(arm, data, q, names)).reshape(-1)
        jac = point_jacobians(arm, data, q, names).reshape(-1, arm.nv)
        step = np.linalg.solve(jac.T @ jac + damping * np.eye(arm.nv), jac.T @ err)
        q = q + step
        if np.linalg.norm(step) < 1e-10:
            break
    err = goal - point_positions(arm, data, q, names)
    return q, float(np.sqrt(np.mean(np.sum(err**2, axis=-1))))


#: name -> (factory, one-line description) of every method the benchmark knows.
METHODS: dict[str, tuple[Callable[[], Method], str]] = {
    "EM": (
        lambda: EigenMotionMethod("EM", EigenMotionOptions()),
        "eigenmotion, library default: the residual from a minimum-jerk blend of all "
        "coordinates from one GP over start and goal (shared kernel; its kernel, noise and "
        "shrinkage the simplest candidate within one standard error of the smallest "
        "leave-one-out error), shrunk towards minimum jerk by leave-one-out on the training "
        "trials, each coordinate blended with the kernel "
        "regression's and a linear regression's means where leave-one-out on the training "
        "trials says they predict better (for a goal inside the training goals, on the "
        "training trials inside the others' goals), with a calibrated band",
    ),
    "EM-kernel": (
        lambda: EigenMotionMethod("EM-kernel", EigenMotionOptions(conditioning="kernel")),
        "an earlier default: per-coordinate PCA of the residual, coefficients predicted from "
        "start and goal by kernel ridge regression",
    ),
    "EM-knn8": (
        lambda: EigenMotionMethod("EM-knn8", EigenMotionOptions(neighbours=8)),
        "the library default fitted on the 8 training trials whose goals are nearest the goal",
    ),
    "EM-paper-uniform": (
        lambda: EigenMotionMethod("EM-paper-uniform", EigenMotionOptions.paper()),
        "the paper's closed form (eqs. 1-8): absolute PCA, coefficients closest to the mean",
    ),
    "EM-paper-eigenvalue": (
        lambda: EigenMotionMethod(
            "EM-paper-eigenvalue", EigenMotionOptions.paper(weighting="eigenvalue")
        ),
        "the paper's form with coefficients penalised by 1/eigenvalue",
    ),
    "EM-paper-knn8": (
        lambda: EigenMotionMethod("EM-paper-knn8", EigenMotionOptions.paper(neighbours=8)),
        "the paper's form fitted on the 8 training trials whose goals are nearest the goal",
    ),
    "MJ": (MinimumJerkMethod, "minimum jerk, straight lines (Flash & Hogan 1985)"),
    "VSDH": (
        VSDHMethod,
        "virtual spring-damper hypothesis on a participant-sized 4-DOF arm (final elbow and "
        "wrist springs, stiffness for 95 % of the distance at the test duration)",
    ),
    "VSDH-no-elbow": (
        lambda: VSDHMethod("VSDH-no-elbow", elbow_spring=False),
        "VSDH with the wrist spring only (not given the final elbow)",
    ),
    "DMP": (DMPMethod, "movement_primitives DMP imitating the training mean"),
    "DMP-nearest": (
        lambda: DMPMethod("DMP-nearest", neighbours=1),
        "movement_primitives DMP imitating the training trial whose goal is nearest",
    ),
    "ProMP": (ProMPMethod, "movement_primitives ProMP conditioned on the start and goal"),
    "ProMP-knn8": (
        lambda: ProMPMethod("ProMP-knn8", neighbours=8),
        "ProMP fitted on the 8 training trials whose goals are nearest the goal",
    ),
}
#: The baselines EM must beat (the contract's four, then their goal-relevant variants).
BASELINES = ("MJ", "VSDH", "DMP", "ProMP", "VSDH-no-elbow", "DMP-nearest", "ProMP-knn8")
DEFAULT_METHODS = tuple(METHODS)


def make_methods(names: Sequence[str] | None = None) -> list[Method]:
    """Fresh method objects for ``names`` (default: all of :data:`METHODS`).

    Raises:
        InputError: an unknown method name.
    """
    names = list(DEFAULT_METHODS if names is None else names)
    unknown = [n for n in names if n not in METHODS]
    if unknown:
        raise InputError(
            f"`methods`: unknown method(s) {', '.join(unknown)}; choose from {', '.join(METHODS)}"
        )
    primitives = [n for n in names if n.startswith(("DMP", "ProMP"))]
    if primitives and importlib.util.find_spec("movement_primitives") is None:
        raise InputError(
            f"`methods`: {', '.join(primitives)} need the package movement-primitives (pip install "
            "'eigenmotion[bench]'); or leave them out of `methods`"
        )
    return [METHODS[n][0]() for n in dict.fromkeys(names)]
