"""The elbow elevation angle over a whole motion (docs/method.md §6.5).

The paper's model (:class:`~eigenmotion.generate.elbow.ElbowElevationModel`) maps each frame's
hand position, relative to the shoulder, to the elbow elevation angle (EEA) on its own. This
module models the EEA of a motion as a signal:

* ``"paper"`` regressors: the hand position ``h(τ)`` (and the hand orientation where the data
  has hand triangles), as docs/method.md §6.3;
* ``"path"`` regressors (in the spirit of Kim et al.'s swivel-angle regression on the arm state,
  IEEE TBME 2012): ``h(τ)``, the hand's goal ``h(1)`` and the phase ``τ``: the same hand
  position is reached with a different elbow on the way to different goals; ``"velocity"`` adds
  the hand's distance from the shoulder and its velocity on normalised time;
* ``"trunk"`` adds to those the shoulder's displacement from its start: a person who leans,
  bends or squats towards a far target carries the elbow along a different circle position than
  one who reaches from a still trunk; ``"trunk-linear"`` lets the displacement enter the
  polynomial linearly only (no squares or products with the other regressors), which
  extrapolates less where the trunk moves further than in the training trials;
* two targets: the angle itself, or (the default) the elbow's **direction** from the
  shoulder-wrist axis as a 3-D unit vector ``cos φ u + sin φ w`` (docs/method.md §6.1), whose
  angle on the arm's own circle is the prediction. The angle is singular where the arm hangs
  straight down (the lowest direction ``u`` turns with the smallest hand motion, so the angle of
  a resting arm swings through tens of degrees while the elbow barely moves); the direction is
  smooth there, so its regression needs no such jumps;
* a start correction: the start posture is known (a robot knows its own elbow), and the error of
  the regression at ``τ = 0`` persists into the motion; its decay ``ψ(τ)`` is the regression of
  the training trials' errors at ``τ`` on their errors at ``τ = 0``:
  ``ŷ(τ) = f(x(τ)) + ψ(τ) (y(0) - f(x(0)))`` (``y`` the angle or the direction).

The target, the regressors' form, the polynomial order, the ridge term and whether to use the
start correction are chosen together by 5-fold cross-validation over whole training trials, the
score the RMS angle error in every case (never the held-out trial: everything is fitted on the
trials passed to :meth:`ElbowSignalModel.fit`). A GP of the chosen candidate's out-of-fold errors
over the motion, on the start and goal hand positions, adds what nearby demonstrations share
(shrunk to zero by leave-one-out where they do not predict each other).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.elbow import (
    MIRROR,
    ElbowElevationModel,
    _end_point,
    _inputs,
    circle_frame,
    elbow_elevation_angle,
    elbow_position,
    wrap,
)
from eigenmotion.generate.elbow_design import PolynomialDesign, decay, design_features
from eigenmotion.generate.gp import SharedKernelGP, fit_shared_gp
from eigenmotion.types import SIDES, Trajectory, TrialSet, normalised_time

#: Regressor forms and the polynomial orders tried for each.
FORMS = {
    "paper": (1, 2, 3),
    "path": (1, 2),
    "velocity": (1, 2),
    "trunk-linear": (1, 2),
    "trunk": (1, 2),
}
#: Trailing regressors of a form that enter its polynomial linearly only.
LINEAR_REGRESSORS = {"trunk-linear": 3}
#: What the regression predicts: the angle, or the elbow's direction on the arm's circle.
TARGETS = ("angle", "direction")
#: The targets :meth:`ElbowSignalModel.fit` chooses from by default: the direction (smooth at the
#: hanging rest pose, where the angle is singular).
DEFAULT_TARGETS = ("direction",)
#: Ridge terms tried (on standardised regressors, relative to the number of samples).
RIDGES = (0.0, 1e-4, 1e-3, 1e-2)
N_FOLDS = 5


def _regressors(
    positions: np.ndarray,
    names: Sequence[str],
    side: str,
    kind: str,
    reference: np.ndarray | None,
    form: str,
) -> np.ndarray:
    """Regressors ``(..., f, q)`` of motions ``(..., f, P, 3)`` (the trunk forms' last three:
    the shoulder's displacement from its first frame, m, mirrored like the hand)."""
    x = _inputs(positions, names, side, kind, (1.0, 1.0), False, reference)
    if form == "paper":
        return x
    f = x.shape[-2]
    hand = x[..., :3]
    goal = np.broadcast_to(hand[..., -1:, :], hand.shape)
    tau = np.broadcast_to(normalised_time(f)[:, None], (*hand.shape[:-1], 1))
    if form == "path":
        return np.concatenate([x, goal, tau], axis=-1)
    dist = np.linalg.norm(hand, axis=-1, keepdims=True)
    vel = np.gradient(hand, axis=-2) * (f - 1)
    if form == "velocity":
        return np.concatenate([x, goal, tau, dist, vel], axis=-1)
    sh = positions[..., tuple(names).index(f"{side}_shoulder"), :]
    trunk = sh - sh[..., :1, :]
    if side == "r":
        trunk = trunk * MIRROR
    return np.concatenate([x, goal, tau, dist, vel, trunk], axis=-1)


def _circle_axes(
    positions: np.ndarray, names: Sequence[str], side: str, kind: str
) -> tuple[np.ndarray, np.ndarray]:
    """The lowest and outward directions ``u, w`` ``(..., f, 3)`` of the arm's elbow circle,
    mirrored into the left-arm frame for the right arm (like the regressors)."""
    sh = positions[..., tuple(names).index(f"{side}_shoulder"), :]
    _, u, w, _ = circle_frame(sh, _end_point(positions, names, side, kind), side)
    if side == "r":
        u, w = u * MIRROR, w * MIRROR
    return u, w


def _angle_of(direction: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The EEA ``(...)`` of elbow directions ``(..., 3)`` on circles with axes ``u, w``."""
    return np.arctan2((direction * w).sum(axis=-1), (direction * u).sum(axis=-1))


@dataclass(frozen=True, eq=False)
class ElbowSignalModel:
    """The EEA of whole motions, form chosen by cross-validation (see the module docstring).

    Attributes:
        paper: the paper's response-surface model fitted on the same trials (link lengths, end
            point, orientation regressors and its own angle errors come from it).
        form: a key of :data:`FORMS` (``"paper"``, ``"path"``, ``"velocity"``,
            ``"trunk-linear"`` or ``"trunk"``).
        order: polynomial order; ridge: ridge term.
        start_correction: whether the known start angle corrects the motion.
        coefficients: ``(p, k)`` on standardised regressors (``k`` = 1 for the angle, 3 for the
            direction); feature_mean, feature_scale ``(p-1,)``.
        decay: ``(f,)`` ``ψ(τ)`` (``ψ(0) = 1``).
        angle_offset: circular mean of the training angles, rad (the angle target is fitted
            relative to it).
        cv_rms_deg: cross-validated RMS angle error of each candidate, degrees,
            ``"target/form/order/ridge/start"`` -> value.
        residual_gp: GP of the regression's out-of-fold errors over the motion, on the start and
            goal hand positions (shrunk to zero by leave-one-out where they do not predict them).
        target: ``"angle"`` or ``"direction"`` (:data:`TARGETS`).
    """

    paper: ElbowElevationModel
    form: str
    order: int
    ridge: float
    start_correction: bool
    coefficients: np.ndarray
    feature_mean: np.ndarray
    feature_scale: np.ndarray
    decay: np.ndarray
    angle_offset: float
    cv_rms_deg: dict[str, float]
    residual_gp: SharedKernelGP | None = None
    target: str = "angle"

    @property
    def sides(self) -> tuple[str, ...]:
        return self.paper.sides

    @property
    def link_lengths(self) -> dict[str, tuple[float, float]]:
        return self.paper.link_lengths

    @property
    def key(self) -> str:
        """The chosen candidate, ``"target/form/order/ridge/start"`` (a key of ``cv_rms_deg``)."""
        return _key(self.target, self.form, self.order, self.ridge, self.start_correction)

    @staticmethod
    def fit(
        trials: TrialSet,
        forms: Sequence[str] | None = None,
        paper: ElbowElevationModel | None = None,
        targets: Sequence[str] | None = None,
    ) -> ElbowSignalModel:
        """Fit on ``trials`` ``(N, f, P, 3)`` (every arm with shoulder, elbow and wrist/hand).

        Args:
            trials: the training trials only.
            forms: regressor forms to choose from (default: all of :data:`FORMS`).
            paper: the paper's model already fitted on the same ``trials`` (else fitted here).
            targets: targets to choose from (default :data:`DEFAULT_TARGETS`; any of
                :data:`TARGETS`).
        Raises:
            InputError: no arm with the needed points, or an unknown form or target.
        """
        forms = tuple(FORMS) if forms is None else tuple(forms)
        targets = DEFAULT_TARGETS if targets is None else tuple(targets)
        unknown = [f for f in forms if f not in FORMS]
        if unknown:
            raise InputError(f"unknown elbow form(s) {unknown}; choose from {list(FORMS)}")
        if not targets or any(t not in TARGETS for t in targets):
            raise InputError(f"elbow targets {list(targets)}: choose from {list(TARGETS)}")
        paper = paper or ElbowElevationModel.fit(trials)
        data = _TrainingData.of(trials, paper)
        feats = {
            form: np.concatenate(
                [
                    _regressors(trials.positions, data.names, s, paper.end_point, data.ref, form)
                    for s in paper.sides
                ]
            )
            for form in forms
        }
        scores: dict[str, float] = {}
        best: tuple[float, str, str, int, float, bool, np.ndarray] | None = None
        folds = np.tile(
            np.arange(trials.n_trials) % min(N_FOLDS, trials.n_trials), len(paper.sides)
        )
        for form in forms:
            for order in FORMS[form]:
                design = PolynomialDesign(feats[form], order, LINEAR_REGRESSORS.get(form, 0))
                for ridge in RIDGES:
                    for target in targets:
                        cv = design.cv_predictions(
                            data.outputs(target), folds, ridge, target == "angle"
                        )
                        if cv is None:
                            continue
                        for start in (False, True):
                            err = data.angle_errors(target, cv[int(start)])
                            rms = float(np.degrees(np.sqrt(np.mean(err**2))))
                            scores[_key(target, form, order, ridge, start)] = rms
                            # ties (e.g. a still trunk) keep the earlier, simpler candidate
                            if best is None or rms < best[0] * (1.0 - 1e-9):
                                best = (rms, target, form, order, ridge, start, err)
        if best is None:
            raise InputError(f"too few training frames ({data.angle.size}) for the elbow model")
        _, target, form, order, ridge, start, cv_err = best
        design = PolynomialDesign(feats[form], order, LINEAR_REGRESSORS.get(form, 0))
        y = data.outputs(target)
        rows = np.ones(y.shape[0], dtype=bool)
        coef = design.solve(rows, y, ridge)
        resid = y - design.predict(coef)
        hand = feats[form][..., :3]
        residual_gp = fit_shared_gp(
            _gp_inputs(hand[:, 0], hand[:, -1]), -cv_err, [[k] for k in range(1, y.shape[1])]
        )
        return ElbowSignalModel(
            paper=paper,
            form=form,
            order=order,
            ridge=ridge,
            start_correction=start,
            coefficients=coef,
            feature_mean=design.mean,
            feature_scale=design.scale,
            decay=decay(wrap(resid) if target == "angle" else resid),
            angle_offset=data.offset,
            cv_rms_deg=scores,
            residual_gp=residual_gp,
            target=target,
        )

    def predict_angle(
        self,
        positions: np.ndarray,
        point_names: Sequence[str],
        side: str,
        start_angle: float | np.ndarray | None = None,
    ) -> np.ndarray:
        """EEA ``(..., f)`` rad of motions ``(..., f, P, 3)`` holding the arm's shoulder and wrist.

        Args:
            start_angle: the true EEA at ``τ = 0`` (``(...)`` or scalar), rad; without it the
                start correction is not applied.
        """
        if side not in SIDES:
            raise InputError(f"side must be 'l' or 'r', got {side!r}")
        pos = np.asarray(positions, dtype=float)
        if pos.ndim < 3 or pos.shape[-3] < 2:
            raise InputError(f"positions must be (..., f, P, 3) motions, got shape {pos.shape}")
        names = tuple(point_names)
        reference = self.paper.orientation_reference if self.paper.orientation else None
        x = _regressors(pos, names, side, self.paper.end_point, reference, self.form)
        raw = design_features(x, self.order, LINEAR_REGRESSORS.get(self.form, 0))[..., 1:]
        fit = (
            self.coefficients[0]
            + ((raw - self.feature_mean) / self.feature_scale) @ (self.coefficients[1:])
        )  # (..., f, k)
        use_start = self.start_correction and start_angle is not None
        psi = self._decay_for(fit.shape[-2])[:, None]
        if self.target == "angle":
            if use_start:
                y0 = np.asarray(start_angle, dtype=float)[..., None] - self.angle_offset
                fit = fit + wrap(y0 - fit[..., 0, :])[..., None, :] * psi
            angle = self.angle_offset + fit[..., 0]
        else:
            u, w = _circle_axes(pos, names, side, self.paper.end_point)
            if use_start:
                a0 = np.asarray(start_angle, dtype=float)[..., None]
                d0 = np.cos(a0) * u[..., 0, :] + np.sin(a0) * w[..., 0, :]
                fit = fit + (d0 - fit[..., 0, :])[..., None, :] * psi
            angle = _angle_of(fit, u, w)
        if self.residual_gp is not None and (use_start or not self.start_correction):
            hand = x[..., :3]
            lead = hand.shape[:-2]
            q = {
                k: v.reshape(-1, v.shape[-1])
                for k, v in _gp_inputs(hand[..., 0, :], hand[..., -1, :]).items()
            }
            extra = self.residual_gp.mean(q[self.residual_gp.input_set])
            if extra.shape[-1] == angle.shape[-1]:
                angle = angle + extra.reshape(*lead, angle.shape[-1])
        return wrap(angle)

    def _decay_for(self, n_frames: int) -> np.ndarray:
        if n_frames == self.decay.size:
            return self.decay
        return np.interp(normalised_time(n_frames), normalised_time(self.decay.size), self.decay)

    def start_angle(self, start: np.ndarray, point_names: Sequence[str], side: str) -> np.ndarray:
        """The EEA of start poses ``(..., P, 3)`` that include the elbow, rad."""
        names = tuple(point_names)
        sh = start[..., names.index(f"{side}_shoulder"), :]
        el = start[..., names.index(f"{side}_elbow"), :]
        wr = _end_point(start, names, side, self.paper.end_point)
        return elbow_elevation_angle(sh, el, wr, side)

    def elbows(
        self,
        positions: np.ndarray,
        point_names: Sequence[str],
        side: str,
        start_angle: float | np.ndarray | None = None,
        upper_arm: float | None = None,
        forearm: float | None = None,
    ) -> np.ndarray:
        """Elbow positions ``(..., f, 3)`` m of motions ``(..., f, P, 3)``."""
        names = tuple(point_names)
        pos = np.asarray(positions, dtype=float)
        lu, lf = self.paper._lengths(side, upper_arm, forearm)
        angle = self.predict_angle(pos, names, side, start_angle)
        sh = pos[..., names.index(f"{side}_shoulder"), :]
        wr = _end_point(pos, names, side, self.paper.end_point)
        return elbow_position(sh, wr, angle, lu, lf, side)

    def add_elbows(
        self, trajectory: Trajectory, start_angles: dict[str, float] | None = None
    ) -> Trajectory:
        """The motion with ``*_elbow`` points for every arm it has (start angles per side, rad)."""
        names = trajectory.point_names
        sides = [s for s in self.sides if f"{s}_shoulder" in names]
        if not sides:
            raise InputError(f"no arm of {self.sides} in {names}")
        angles = start_angles or {}
        new = [self.elbows(trajectory.positions, names, s, angles.get(s)) for s in sides]
        return trajectory.with_points([f"{s}_elbow" for s in sides], np.stack(new, axis=1))

    def angle_errors(self, trials: TrialSet, use_start: bool = True) -> np.ndarray:
        """Predicted minus true EEA ``(n_sides, N, f)`` rad on ``trials`` (true shoulder and
        wrist; the true start angle when ``use_start``)."""
        names = trials.point_names
        out = []
        for s in self.sides:
            sh, el = trials.point(f"{s}_shoulder"), trials.point(f"{s}_elbow")
            wr = _end_point(trials.positions, names, s, self.paper.end_point)
            true = elbow_elevation_angle(sh, el, wr, s)
            start = true[:, 0] if use_start else None
            out.append(wrap(self.predict_angle(trials.positions, names, s, start) - true))
        return np.stack(out)


def _key(target: str, form: str, order: int, ridge: float, start: bool) -> str:
    return f"{target}/{form}/{order}/{ridge:g}/{start}"


@dataclass(frozen=True, eq=False)
class _TrainingData:
    """The training arms stacked over sides: angles ``(M, f)`` (true, and relative to their
    circular mean), elbow directions and circle axes ``(M, f, 3)`` in the left-arm frame."""

    names: tuple[str, ...]
    ref: np.ndarray | None
    angle: np.ndarray
    offset: float
    direction: np.ndarray
    u: np.ndarray
    w: np.ndarray

    @staticmethod
    def of(trials: TrialSet, paper: ElbowElevationModel) -> _TrainingData:
        names = trials.point_names
        angles, us, ws = [], [], []
        for s in paper.sides:
            sh, el = trials.point(f"{s}_shoulder"), trials.point(f"{s}_elbow")
            wr = _end_point(trials.positions, names, s, paper.end_point)
            angles.append(elbow_elevation_angle(sh, el, wr, s))
            u, w = _circle_axes(trials.positions, names, s, paper.end_point)
            us.append(u)
            ws.append(w)
        angle, u, w = np.concatenate(angles), np.concatenate(us), np.concatenate(ws)
        direction = np.cos(angle)[..., None] * u + np.sin(angle)[..., None] * w
        offset = float(np.angle(np.exp(1j * angle).mean()))
        ref = paper.orientation_reference if paper.orientation else None
        return _TrainingData(names, ref, angle, offset, direction, u, w)

    def outputs(self, target: str) -> np.ndarray:
        """Regression outputs ``(M, f, k)`` of ``target``."""
        if target == "angle":
            return wrap(self.angle - self.offset)[..., None]
        return self.direction

    def angle_errors(self, target: str, predicted: np.ndarray) -> np.ndarray:
        """Predicted minus true angle ``(M, f)`` of predicted outputs ``(M, f, k)``."""
        if target == "angle":
            return wrap(predicted[..., 0] + self.offset - self.angle)
        return wrap(_angle_of(predicted, self.u, self.w) - self.angle)


def _gp_inputs(start: np.ndarray, goal: np.ndarray) -> dict[str, np.ndarray]:
    """Candidate inputs of the residual GP: the goal hand position, or start and goal."""
    return {"goal": goal, "boundary": np.concatenate([start, goal], axis=-1)}


__all__ = ["DEFAULT_TARGETS", "FORMS", "LINEAR_REGRESSORS", "TARGETS", "ElbowSignalModel"]
