"""The elbow elevation angle over a whole motion (docs/method.md §6).

The paper's model (:class:`~eigenmotion.generate.elbow.ElbowElevationModel`) maps each frame's
hand position, relative to the shoulder, to the elbow elevation angle (EEA) on its own. This
module models the EEA of a motion as a signal:

* ``"paper"`` regressors: the hand position ``h(τ)`` (and the hand orientation where the data
  has hand triangles), as docs/method.md §6;
* ``"path"`` regressors (in the spirit of Kim et al.'s swivel-angle regression on the arm state,
  IEEE TBME 2012): ``h(τ)``, the hand's goal ``h(1)`` and the phase ``τ``: the same hand
  position is reached with a different elbow on the way to different goals;
* a start correction: the start posture is known (a robot knows its own elbow), and the error of
  the regression at ``τ = 0`` persists into the motion; its decay ``ψ(τ)`` is the regression of
  the training trials' errors at ``τ`` on their errors at ``τ = 0``:
  ``θ̂(τ) = f(x(τ)) + ψ(τ) (θ(0) - f(x(0)))``.

The regressors' form, the polynomial order, the ridge term and whether to use the start
correction are chosen together by 5-fold cross-validation over whole training trials (never the
held-out trial: everything is fitted on the trials passed to :meth:`ElbowSignalModel.fit`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.elbow import (
    ElbowElevationModel,
    _end_point,
    _inputs,
    elbow_elevation_angle,
    elbow_position,
    response_surface_features,
    wrap,
)
from eigenmotion.generate.gp import SharedKernelGP, fit_shared_gp
from eigenmotion.types import SIDES, Trajectory, TrialSet, normalised_time

#: Regressor forms and the polynomial orders tried for each.
FORMS = {"paper": (1, 2, 3), "path": (1, 2), "velocity": (1, 2)}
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
    """Regressors ``(..., f, q)`` of motions ``(..., f, P, 3)``."""
    x = _inputs(positions, names, side, kind, (1.0, 1.0), False, reference)
    if form == "paper":
        return x
    f = x.shape[-2]
    hand = x[..., :3]
    goal = np.broadcast_to(hand[..., -1:, :], hand.shape)
    tau = np.broadcast_to(normalised_time(f)[:, None], (*hand.shape[:-1], 1))
    if form == "path":
        return np.concatenate([x, goal, tau], axis=-1)
    start = np.broadcast_to(hand[..., :1, :], hand.shape)
    dist = np.linalg.norm(hand, axis=-1, keepdims=True)
    vel = np.gradient(hand, axis=-2) * (f - 1)
    if form == "state":
        return np.concatenate([x, goal, start, tau, dist], axis=-1)
    return np.concatenate([x, goal, tau, dist, vel], axis=-1)


@dataclass(frozen=True, eq=False)
class ElbowSignalModel:
    """The EEA of whole motions, form chosen by cross-validation (see the module docstring).

    Attributes:
        paper: the paper's response-surface model fitted on the same trials (link lengths, end
            point, orientation regressors and its own angle errors come from it).
        form: ``"paper"`` or ``"path"``.
        order: polynomial order; ridge: ridge term.
        start_correction: whether the known start angle corrects the motion.
        coefficients: ``(p,)`` on standardised regressors; feature_mean, feature_scale ``(p-1,)``.
        decay: ``(f,)`` ``ψ(τ)`` (``ψ(0) = 1``).
        angle_offset: circular mean of the training angles, rad.
        cv_rms_deg: cross-validated RMS angle error of each candidate, degrees,
            ``"form/order/ridge/start"`` -> value.
        residual_gp: GP of the regression's out-of-fold errors over the motion, on the start and
            goal hand positions (shrunk to zero by leave-one-out where they do not predict them).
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

    @property
    def sides(self) -> tuple[str, ...]:
        return self.paper.sides

    @property
    def link_lengths(self) -> dict[str, tuple[float, float]]:
        return self.paper.link_lengths

    @staticmethod
    def fit(
        trials: TrialSet,
        forms: Sequence[str] | None = None,
        paper: ElbowElevationModel | None = None,
    ) -> ElbowSignalModel:
        """Fit on ``trials`` ``(N, f, P, 3)`` (every arm with shoulder, elbow and wrist/hand).

        Args:
            trials: the training trials only.
            forms: regressor forms to choose from (default: all of :data:`FORMS`).
            paper: the paper's model already fitted on the same ``trials`` (else fitted here).
        Raises:
            InputError: no arm with the needed points, or an unknown form.
        """
        forms = tuple(FORMS) if forms is None else tuple(forms)
        unknown = [f for f in forms if f not in FORMS]
        if unknown:
            raise InputError(f"unknown elbow form(s) {unknown}; choose from {list(FORMS)}")
        paper = paper or ElbowElevationModel.fit(trials)
        names = trials.point_names
        reference = paper.orientation_reference if paper.orientation else None
        ys = []
        for s in paper.sides:
            sh, el = trials.point(f"{s}_shoulder"), trials.point(f"{s}_elbow")
            wr = _end_point(trials.positions, names, s, paper.end_point)
            ys.append(elbow_elevation_angle(sh, el, wr, s))
        y = np.concatenate(ys)  # (n_sides * N, f)
        offset = float(np.angle(np.exp(1j * y).mean()))
        y = wrap(y - offset)
        feats = {
            form: np.concatenate(
                [
                    _regressors(trials.positions, names, s, paper.end_point, reference, form)
                    for s in paper.sides
                ]
            )
            for form in forms
        }
        scores: dict[str, float] = {}
        best: tuple[float, str, int, float, bool] | None = None
        folds = np.tile(
            np.arange(trials.n_trials) % min(N_FOLDS, trials.n_trials), len(paper.sides)
        )
        for form in forms:
            for order in FORMS[form]:
                design = _Design(feats[form], order)
                for ridge in RIDGES:
                    errs = design.cv_errors(y, folds, ridge)
                    if errs is None:
                        continue
                    for start in (False, True):
                        e = errs[1] if start else errs[0]
                        rms = float(np.degrees(np.sqrt(np.mean(e**2))))
                        scores[f"{form}/{order}/{ridge:g}/{start}"] = rms
                        if best is None or rms < best[0]:
                            best = (rms, form, order, ridge, start)
        if best is None:
            raise InputError(f"too few training frames ({y.size}) for the elbow model")
        _, form, order, ridge, start = best
        design = _Design(feats[form], order)
        coef = design.solve(np.ones(y.shape[0], dtype=bool), y, ridge)
        resid = wrap(y - design.predict(coef))
        cv = design.cv_errors(y, folds, ridge)
        assert cv is not None
        hand = feats[form][..., :3]
        residual_gp = fit_shared_gp(
            _gp_inputs(hand[:, 0], hand[:, -1]),
            -(cv[1] if start else cv[0]),
            [[k] for k in range(1, y.shape[1])],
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
            decay=_decay(resid),
            angle_offset=offset,
            cv_rms_deg=scores,
            residual_gp=residual_gp,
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
        reference = self.paper.orientation_reference if self.paper.orientation else None
        x = _regressors(pos, tuple(point_names), side, self.paper.end_point, reference, self.form)
        raw = response_surface_features(x, self.order)[..., 1:]
        fit = (
            self.coefficients[0]
            + ((raw - self.feature_mean) / self.feature_scale) @ (self.coefficients[1:])
        )
        use_start = self.start_correction and start_angle is not None
        if use_start:
            err0 = wrap(np.asarray(start_angle, dtype=float) - self.angle_offset - fit[..., 0])
            fit = fit + np.asarray(err0)[..., None] * self._decay_for(fit.shape[-1])
        if self.residual_gp is not None and (use_start or not self.start_correction):
            hand = x[..., :3]
            lead = hand.shape[:-2]
            q = {
                k: v.reshape(-1, v.shape[-1])
                for k, v in _gp_inputs(hand[..., 0, :], hand[..., -1, :]).items()
            }
            extra = self.residual_gp.mean(q[self.residual_gp.input_set])
            if extra.shape[-1] == fit.shape[-1]:
                fit = fit + extra.reshape(*lead, fit.shape[-1])
        return wrap(self.angle_offset + fit)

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


def _gp_inputs(start: np.ndarray, goal: np.ndarray) -> dict[str, np.ndarray]:
    """Candidate inputs of the residual GP: the goal hand position, or start and goal."""
    return {"goal": goal, "boundary": np.concatenate([start, goal], axis=-1)}


def _decay(resid: np.ndarray) -> np.ndarray:
    """``ψ(τ)`` ``(f,)``: least-squares regression of the errors at τ on those at τ = 0."""
    r0 = resid[:, 0]
    den = float(r0 @ r0)
    if den <= 0:
        return np.zeros(resid.shape[1])
    return (r0 @ resid) / den


class _Design:
    """Polynomial design of stacked motions ``(M, f, q)`` with cross-validation helpers."""

    def __init__(self, x: np.ndarray, order: int) -> None:
        m, f, _ = x.shape
        raw = response_surface_features(x.reshape(m * f, -1), order)[:, 1:]
        self.mean = raw.mean(axis=0)
        scale = raw.std(axis=0)
        self.scale = np.where(scale > 1e-12, scale, 1.0)
        self.features = np.column_stack([np.ones(m * f), (raw - self.mean) / self.scale])
        self.shape = (m, f)
        p = self.features.shape[1]
        blocks = self.features.reshape(m, f, p)
        self.gram = np.matmul(blocks.transpose(0, 2, 1), blocks)  # per motion
        self.blocks = blocks

    def solve(self, rows: np.ndarray, y: np.ndarray, ridge: float) -> np.ndarray:
        """Coefficients fitted on the motions ``rows`` (bool ``(M,)``) of ``y`` ``(M, f)``."""
        f = self.shape[1]
        p = self.features.shape[1]
        gram = self.gram[rows].sum(axis=0)
        rhs = self.blocks[rows].reshape(-1, p).T @ y[rows].reshape(-1)
        reg = ridge * rows.sum() * f * np.eye(p)
        reg[0, 0] = 0.0
        return np.linalg.lstsq(gram + reg, rhs, rcond=None)[0]

    def predict(self, coef: np.ndarray) -> np.ndarray:
        return (self.features @ coef).reshape(self.shape)

    def cv_errors(
        self, y: np.ndarray, folds: np.ndarray, ridge: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Out-of-fold errors ``(M, f)`` without and with the start correction (``None`` when a
        fold has too few frames for an unregularised fit)."""
        m, f = self.shape
        p = self.features.shape[1]
        plain = np.empty((m, f))
        corrected = np.empty((m, f))
        for k in np.unique(folds):
            test = folds == k
            if ridge == 0 and (~test).sum() * f <= 2 * p:
                return None
            coef = self.solve(~test, y, ridge)
            pred = self.predict(coef)
            decay = _decay(wrap(y[~test] - pred[~test]))
            err = wrap(pred[test] - y[test])
            plain[test] = err
            corrected[test] = wrap(err - err[:, :1] * decay)
        return plain, corrected


__all__ = ["FORMS", "ElbowSignalModel"]
