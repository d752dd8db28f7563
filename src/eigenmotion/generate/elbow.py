"""Elbow elevation angle (EEA): definition, elbow reconstruction and response-surface model (docs/method.md §6).

The elbow of a two-link arm lies on a circle about the shoulder-wrist axis ``n``. The EEA is the
angle on that circle measured from its lowest point ``u`` (the direction of gravity projected
off ``n``), positive outward for both arms: ``w = n × u`` for the left arm and ``w = u × n`` for
the right arm, so mirroring a right arm in y gives a left arm with the same angle.

Degenerate geometry never gives NaN: with the wrist straight below (or above) the shoulder the
lowest direction falls back to ``g' = (-1, 0, 0)``; a shoulder-wrist distance beyond reach is
clamped to ``l_u + l_f - 1 mm`` (and below ``|l_u - l_f| + 1 mm`` raised to it); a wrist at the
shoulder uses ``n = (0, 0, -1)``.

:class:`ElbowElevationModel` predicts the EEA from the hand (wrist) position relative to the
same-side shoulder, plus the hand orientation where the data has the hand triangle (thumb,
middle, pinky), with a second-order response surface (ordinary or ridge least squares).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from itertools import combinations_with_replacement
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from eigenmotion.errors import InputError
from eigenmotion.generate.hand import hand_centre
from eigenmotion.generate.rotations import frame_from_axes, normalise
from eigenmotion.types import SIDES, Trajectory, TrialSet

GRAVITY_DOWN = np.array([0.0, 0.0, -1.0])
FALLBACK_DOWN = np.array([-1.0, 0.0, 0.0])
#: Reach margin: the shoulder-wrist distance is kept 1 mm inside the reachable annulus.
REACH_MARGIN = 1e-3
_PARALLEL = 1e-9
MIRROR = np.array([1.0, -1.0, 1.0])


def _check_side(side: str) -> str:
    if side not in SIDES:
        raise InputError(f"side must be 'l' or 'r', got {side!r}")
    return side


def circle_frame(
    shoulder: np.ndarray, wrist: np.ndarray, side: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Axis ``n``, lowest direction ``u``, outward direction ``w`` and distance ``d`` of the elbow
    circle, for shoulders and wrists ``(..., 3)`` m.

    Returns:
        ``(n, u, w, d)``: three ``(..., 3)`` unit vectors and ``(...,)`` distances, m.
    """
    side = _check_side(side)
    v = np.asarray(wrist, dtype=float) - np.asarray(shoulder, dtype=float)
    d = np.linalg.norm(v, axis=-1)
    n = normalise(v, fallback=GRAVITY_DOWN)
    u_raw = GRAVITY_DOWN - (n @ GRAVITY_DOWN)[..., None] * n
    alt = FALLBACK_DOWN - (n @ FALLBACK_DOWN)[..., None] * n
    small = np.linalg.norm(u_raw, axis=-1, keepdims=True) < _PARALLEL
    u = normalise(np.where(small, alt, u_raw))
    w = np.cross(n, u) if side == "l" else np.cross(u, n)
    return n, u, w, d


def elbow_elevation_angle(
    shoulder: np.ndarray, elbow: np.ndarray, wrist: np.ndarray, side: str
) -> np.ndarray:
    """EEA ``(...,)`` rad in (-π, π] of arms given by shoulder, elbow, wrist ``(..., 3)`` m."""
    n, u, w, _ = circle_frame(shoulder, wrist, side)
    e = np.asarray(elbow, dtype=float) - np.asarray(shoulder, dtype=float)
    e = e - (e * n).sum(axis=-1, keepdims=True) * n
    return np.arctan2((e * w).sum(axis=-1), (e * u).sum(axis=-1))


def elbow_position(
    shoulder: np.ndarray,
    wrist: np.ndarray,
    angle: np.ndarray,
    upper_arm: float,
    forearm: float,
    side: str,
) -> np.ndarray:
    """Elbow positions ``(..., 3)`` m from shoulder, wrist ``(..., 3)``, EEA ``(...,)`` and link lengths.

    ``|E - S| = upper_arm`` always; ``|W - E| = forearm`` whenever the wrist is reachable (else the
    distance is clamped as described in the module docstring).
    """
    if not (upper_arm > 0 and forearm > 0):
        raise InputError(f"link lengths must be > 0 m, got {upper_arm}, {forearm}")
    n, u, w, d = circle_frame(shoulder, wrist, side)
    lo = abs(upper_arm - forearm) + REACH_MARGIN
    hi = upper_arm + forearm - REACH_MARGIN
    d = np.clip(d, lo, max(hi, lo))
    a = (upper_arm**2 - forearm**2 + d**2) / (2 * d)
    rho = np.sqrt(np.maximum(upper_arm**2 - a**2, 0.0))
    angle = np.asarray(angle, dtype=float)[..., None]
    return (
        np.asarray(shoulder, dtype=float)
        + a[..., None] * n
        + rho[..., None] * (np.cos(angle) * u + np.sin(angle) * w)
    )


def response_surface_features(x: np.ndarray, order: int = 2) -> np.ndarray:
    """Polynomial response-surface regressors of ``(..., q)`` inputs up to ``order``.

    Columns: ``1``, then every monomial of degree 1..order (``x_i``; ``x_i²``, ``x_i x_j``; ...).
    For order 2: ``1 + 2q + q(q-1)/2`` columns (10 for q = 3, 28 for q = 6).
    """
    x = np.asarray(x, dtype=float)
    q = x.shape[-1]
    cols = [np.ones(x.shape[:-1])]
    for degree in range(1, order + 1):
        for combo in combinations_with_replacement(range(q), degree):
            cols.append(np.prod(x[..., list(combo)], axis=-1))
    return np.stack(cols, axis=-1)


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-π, π]."""
    return np.angle(np.exp(1j * np.asarray(angle, dtype=float)))


@dataclass(frozen=True)
class ElbowOptions:
    """How :class:`ElbowElevationModel` is fitted.

    Attributes:
        orientation: include the hand orientation (roll, pitch, yaw of the hand triangle) as
            regressors; ``None`` = whenever the data has thumb, middle and pinky.
        wrist: the arm's end point: ``"wrist"`` (the ``*_wrist`` point), ``"hand"`` (hand centre
            ``(T + Pk)/2``, docs/method.md §6 last resort) or ``"auto"`` (wrist if present, else hand).
        normalise: divide hand positions by the arm length ``l_u + l_f`` before the fit.
        ridge: ridge term on the standardised regressors (0 = ordinary least squares);
            ``None`` (default) chooses it from :data:`RIDGE_CHOICES` together with the order.
        order: polynomial order of the response surface (2 = the paper's quadratic); ``None``
            (default) chooses 1, 2 or 3 (with the ridge) by 5-fold cross-validation over the
            training trials.
    """

    orientation: bool | None = None
    wrist: str = "auto"
    normalise: bool = False
    ridge: float | None = None
    order: int | None = None

    def __post_init__(self) -> None:
        if self.wrist not in ("auto", "wrist", "hand"):
            raise InputError(f"wrist must be 'auto', 'wrist' or 'hand', got {self.wrist!r}")
        if self.ridge is not None and self.ridge < 0:
            raise InputError(f"ridge must be >= 0, got {self.ridge}")
        if self.order is not None and self.order not in (1, 2, 3, 4):
            raise InputError(f"order must be 1..4, got {self.order}")


def _has_hand(names: Sequence[str], side: str) -> bool:
    return all(f"{side}_{p}" in names for p in ("thumb", "middle", "pinky"))


def _end_point_name(names: Sequence[str], side: str, wrist: str) -> str:
    if wrist in ("auto", "wrist") and f"{side}_wrist" in names:
        return "wrist"
    if wrist in ("auto", "hand") and _has_hand(names, side):
        return "hand"
    raise InputError(
        f"side {side!r}: no {'wrist' if wrist == 'wrist' else 'wrist or hand triangle'} point "
        f"among {list(names)}"
    )


def _end_point(positions: np.ndarray, names: Sequence[str], side: str, kind: str) -> np.ndarray:
    if kind == "wrist":
        return positions[..., names.index(f"{side}_wrist"), :]
    return hand_centre(positions, names, side)


def hand_rotation(positions: np.ndarray, names: Sequence[str], side: str) -> np.ndarray:
    """Rotation ``(..., 3, 3)`` of the hand frame of ``side`` (x: hand centre -> middle, z: pinky ->
    thumb made orthogonal), mirrored into the left-arm convention for the right arm."""
    t = positions[..., names.index(f"{side}_thumb"), :]
    m = positions[..., names.index(f"{side}_middle"), :]
    k = positions[..., names.index(f"{side}_pinky"), :]
    h = hand_centre(positions, names, side)
    if side == "r":
        t, m, k, h = t * MIRROR, m * MIRROR, k * MIRROR, h * MIRROR
    return frame_from_axes(m - h, np.cross(t - k, m - h))  # y = palm normal direction


def mean_rotation(rotations: np.ndarray) -> np.ndarray:
    """Chordal mean ``(3, 3)`` of rotations ``(..., 3, 3)`` (the nearest rotation to their mean)."""
    u, _, vt = np.linalg.svd(rotations.reshape(-1, 3, 3).mean(axis=0))
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt


def orientation_features(rotations: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Rotation vectors ``(..., 3)`` rad of ``referenceᵀ R``: a smooth 3-parameter hand orientation.

    Unlike roll-pitch-yaw it has no singularity at pitch ±90° (fingers pointing down, the rest
    pose of a hanging arm); it is singular only at 180° from the reference.
    """
    rel = np.einsum("ji,...jk->...ik", reference, rotations)
    flat = Rotation.from_matrix(rel.reshape(-1, 3, 3)).as_rotvec()
    return flat.reshape(*rotations.shape[:-2], 3)


@dataclass(frozen=True, eq=False)
class ElbowElevationModel:
    """Response-surface model of the elbow elevation angle, both arms (right arm mirrored in y).

    Attributes:
        sides: the arms it was fitted on (``"l"``, ``"r"``).
        link_lengths: per side ``(upper_arm, forearm)`` m (medians over the training frames).
        end_point: ``"wrist"`` or ``"hand"`` — the arm end point used.
        orientation: whether hand orientation is a regressor.
        options: the fitting options.
        coefficients: ``(n_features,)`` response-surface coefficients (standardised regressors).
        feature_mean, feature_scale: ``(n_features - 1,)`` standardisation of the regressors.
        angle_offset: circular mean of the training angles, rad (the fit is relative to it).
        fit_rms_deg: RMS fit error over the training frames, degrees.
        fit_r2: coefficient of determination of the fit.
        n_samples: number of training frames.
        orientation_reference: ``(3, 3)`` mean training hand rotation; the orientation regressors
            are rotation vectors relative to it (:func:`orientation_features`).
        order_by_cv: whether the order (and ridge) were chosen by cross-validation on the training
            trials.
    """

    sides: tuple[str, ...]
    link_lengths: dict[str, tuple[float, float]]
    end_point: str
    orientation: bool
    options: ElbowOptions
    coefficients: np.ndarray
    feature_mean: np.ndarray
    feature_scale: np.ndarray
    angle_offset: float
    fit_rms_deg: float
    fit_r2: float
    n_samples: int
    orientation_reference: np.ndarray = field(default_factory=lambda: np.eye(3))
    order_by_cv: bool = False

    @property
    def order(self) -> int:
        """Polynomial order of the fitted response surface."""
        return int(self.options.order or 2)

    @staticmethod
    def fit(
        trials: TrialSet, options: ElbowOptions | None = None, **overrides: Any
    ) -> ElbowElevationModel:
        """Fit on every frame of ``trials`` (every arm with shoulder, elbow and wrist/hand).

        Raises:
            InputError: no arm with the needed points, or orientation asked for without hands.
        """
        opts = options or ElbowOptions()
        if overrides:
            opts = replace(opts, **overrides)
        names = trials.point_names
        sides = tuple(
            s
            for s in SIDES
            if f"{s}_shoulder" in names
            and f"{s}_elbow" in names
            and (f"{s}_wrist" in names or _has_hand(names, s))
        )
        if not sides:
            raise InputError(
                f"elbow model needs shoulder, elbow and wrist (or thumb/middle/pinky) points of "
                f"an arm; got {list(names)}"
            )
        kinds = {s: _end_point_name(names, s, opts.wrist) for s in sides}
        if len(set(kinds.values())) > 1:
            raise InputError(f"arms use different end points {kinds}; pass wrist='hand' or 'wrist'")
        kind = kinds[sides[0]]
        has_hands = all(_has_hand(names, s) for s in sides)
        use_orientation = has_hands if opts.orientation is None else opts.orientation
        if use_orientation and not has_hands:
            raise InputError("orientation=True needs thumb, middle and pinky points of each arm")
        n_trials = trials.n_trials
        pos = trials.positions
        lengths: dict[str, tuple[float, float]] = {}
        reference = (
            mean_rotation(np.stack([hand_rotation(pos, names, s) for s in sides]))
            if use_orientation
            else None
        )
        xs, ys, groups = [], [], []
        for s in sides:
            sh = pos[:, :, names.index(f"{s}_shoulder")]
            el = pos[:, :, names.index(f"{s}_elbow")]
            wr = _end_point(pos, names, s, kind)
            lengths[s] = (
                float(np.median(np.linalg.norm(el - sh, axis=-1))),
                float(np.median(np.linalg.norm(wr - el, axis=-1))),
            )
            ys.append(elbow_elevation_angle(sh, el, wr, s).reshape(-1))
            x_side = _inputs(pos, names, s, kind, lengths[s], opts.normalise, reference)
            xs.append(x_side.reshape(-1, x_side.shape[-1]))
            groups.append(np.repeat(np.arange(n_trials), trials.n_frames))
        x = np.concatenate(xs)
        y = np.concatenate(ys)
        group = np.concatenate(groups)
        offset = float(np.angle(np.exp(1j * y).mean()))
        y_rel = wrap(y - offset)
        order_by_cv = opts.order is None or opts.ridge is None
        order, ridge = _choose(x, y_rel, group, opts.order, opts.ridge)
        coef, mean, scale = _least_squares(x, y_rel, order, ridge)
        resid = y_rel - _evaluate(x, coef, mean, scale, order)
        ss_tot = float(((y_rel - y_rel.mean()) ** 2).sum())
        opts = replace(opts, order=order, ridge=ridge)
        return ElbowElevationModel(
            sides=sides,
            link_lengths=lengths,
            end_point=kind,
            orientation=bool(use_orientation),
            options=opts,
            coefficients=coef,
            feature_mean=mean,
            feature_scale=scale,
            angle_offset=offset,
            fit_rms_deg=float(np.degrees(np.sqrt(np.mean(resid**2)))),
            fit_r2=1.0 - float((resid**2).sum()) / ss_tot if ss_tot > 0 else 1.0,
            n_samples=len(x),
            orientation_reference=np.eye(3) if reference is None else reference,
            order_by_cv=order_by_cv,
        )

    def predict_angle(
        self,
        positions: np.ndarray,
        point_names: Sequence[str],
        side: str,
        upper_arm: float | None = None,
        forearm: float | None = None,
    ) -> np.ndarray:
        """Predicted EEA ``(...,)`` rad for points ``(..., P, 3)`` holding the arm's shoulder and
        wrist (or hand triangle).

        ``upper_arm``/``forearm`` override the training link lengths (used only when the model
        normalises positions by the arm length).
        """
        side = _check_side(side)
        names = tuple(point_names)
        pos = np.asarray(positions, dtype=float)
        lengths = self._lengths(side, upper_arm, forearm)
        reference = self.orientation_reference if self.orientation else None
        x = _inputs(pos, names, side, self.end_point, lengths, self.options.normalise, reference)
        fit = _evaluate(x, self.coefficients, self.feature_mean, self.feature_scale, self.order)
        return wrap(self.angle_offset + fit)

    def elbows(
        self,
        positions: np.ndarray,
        point_names: Sequence[str],
        side: str,
        upper_arm: float | None = None,
        forearm: float | None = None,
    ) -> np.ndarray:
        """Elbow positions ``(..., 3)`` m of ``side`` for points ``(..., P, 3)``.

        Link lengths default to the training medians; pass the robot's to rebuild a robot arm.
        """
        names = tuple(point_names)
        pos = np.asarray(positions, dtype=float)
        lu, lf = self._lengths(side, upper_arm, forearm)
        angle = self.predict_angle(pos, names, side, lu, lf)
        sh = pos[..., names.index(f"{side}_shoulder"), :]
        wr = _end_point(pos, names, side, self.end_point)
        return elbow_position(sh, wr, angle, lu, lf, side)

    def add_elbows(
        self,
        trajectory: Trajectory,
        link_lengths: dict[str, tuple[float, float]] | None = None,
    ) -> Trajectory:
        """The trajectory with ``*_elbow`` points added (or replaced) for every arm it can.

        Args:
            trajectory: motion with each arm's shoulder and wrist (or hand triangle).
            link_lengths: per side ``(upper_arm, forearm)`` m; default: the training medians.
        """
        names = trajectory.point_names
        sides = [
            s
            for s in self.sides
            if f"{s}_shoulder" in names
            and (f"{s}_wrist" in names if self.end_point == "wrist" else _has_hand(names, s))
        ]
        if not sides:
            raise InputError(
                f"no arm of {self.sides} with shoulder and {self.end_point} in {names}"
            )
        lengths = link_lengths or {}
        new = [
            self.elbows(trajectory.positions, names, s, *lengths.get(s, (None, None)))
            for s in sides
        ]
        return trajectory.with_points([f"{s}_elbow" for s in sides], np.stack(new, axis=1))

    def angle_errors(self, trials: TrialSet) -> np.ndarray:
        """Predicted minus true EEA ``(n_sides, N, f)`` rad on ``trials`` (true shoulder, elbow, wrist)."""
        names = trials.point_names
        out = []
        for s in self.sides:
            sh = trials.point(f"{s}_shoulder")
            el = trials.point(f"{s}_elbow")
            wr = _end_point(trials.positions, names, s, self.end_point)
            true = elbow_elevation_angle(sh, el, wr, s)
            out.append(wrap(self.predict_angle(trials.positions, names, s) - true))
        return np.stack(out)

    def _lengths(
        self, side: str, upper_arm: float | None, forearm: float | None
    ) -> tuple[float, float]:
        base = self.link_lengths.get(side) or next(iter(self.link_lengths.values()))
        return (
            base[0] if upper_arm is None else upper_arm,
            base[1] if forearm is None else forearm,
        )


def _inputs(
    positions: np.ndarray,
    names: Sequence[str],
    side: str,
    kind: str,
    lengths: tuple[float, float],
    normalise_by_length: bool,
    reference: np.ndarray | None,
) -> np.ndarray:
    """Regressors ``(..., 3 or 6)``: hand position relative to the shoulder, mirrored into the
    left-arm frame for the right arm, optionally over arm length, plus (with a ``reference``
    rotation) the hand orientation as a rotation vector relative to it."""
    sh = positions[..., names.index(f"{side}_shoulder"), :]
    rel = _end_point(positions, names, side, kind) - sh
    if side == "r":
        rel = rel * MIRROR
    if normalise_by_length:
        rel = rel / (lengths[0] + lengths[1])
    if reference is None:
        return rel
    orient = orientation_features(hand_rotation(positions, names, side), reference)
    return np.concatenate([rel, orient], axis=-1)


def _least_squares(
    x: np.ndarray, y: np.ndarray, order: int, ridge: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Response-surface coefficients on standardised regressors: ``(coef, mean, scale)``."""
    raw = response_surface_features(x, order)[:, 1:]
    mean = raw.mean(axis=0)
    scale = raw.std(axis=0)
    scale = np.where(scale > 1e-12, scale, 1.0)
    feats = np.column_stack([np.ones(len(x)), (raw - mean) / scale])
    if ridge > 0:
        reg = ridge * len(x) * np.eye(feats.shape[1])
        reg[0, 0] = 0.0
        coef = np.linalg.solve(feats.T @ feats + reg, feats.T @ y)
    else:
        coef = np.linalg.lstsq(feats, y, rcond=None)[0]
    return coef, mean, scale


def _evaluate(
    x: np.ndarray, coef: np.ndarray, mean: np.ndarray, scale: np.ndarray, order: int
) -> np.ndarray:
    feats = (response_surface_features(x, order)[..., 1:] - mean) / scale
    return coef[0] + feats @ coef[1:]


#: Candidate orders and ridge terms of the cross-validated choice.
ORDER_CHOICES = (1, 2, 3)
RIDGE_CHOICES = (0.0, 1e-4, 1e-3, 1e-2)


def _choose(
    x: np.ndarray, y: np.ndarray, group: np.ndarray, order: int | None, ridge: float | None
) -> tuple[int, float]:
    """The (order, ridge) with the smallest 5-fold cross-validated error, folds = whole trials;
    fixed values are kept. Chosen on the training trials only."""
    orders = ORDER_CHOICES if order is None else (order,)
    ridges = RIDGE_CHOICES if ridge is None else (ridge,)
    trials = np.unique(group)
    n_folds = min(5, trials.size)
    if len(orders) * len(ridges) == 1 or n_folds < 2:
        return orders[min(1, len(orders) - 1)], ridges[0]
    fold = np.searchsorted(trials, group) % n_folds
    best, best_err = (orders[0], ridges[0]), np.inf
    for o in orders:
        n_feat = response_surface_features(x[:1], o).shape[1]
        for r in ridges:
            err = 0.0
            for k in range(n_folds):
                train = fold != k
                if r == 0 and train.sum() <= n_feat:
                    err = np.inf
                    break
                coef, mean, scale = _least_squares(x[train], y[train], o, r)
                err += float(
                    (wrap(y[~train] - _evaluate(x[~train], coef, mean, scale, o)) ** 2).sum()
                )
            if err < best_err:
                best, best_err = (o, r), err
    return best
