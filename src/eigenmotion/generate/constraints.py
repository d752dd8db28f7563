"""Linear constraints on trajectories sampled on the normalised-time grid, and their solver.

A constraint is a row ``g`` (length f) with target value ``t``: ``g · p = t`` for one scalar
trajectory ``p`` (f,). Rows: the position at τ = 0 and τ = 1, the velocity dp/dτ at τ = 0 or 1
(the same one-sided second-order stencil as :func:`eigenmotion.types.time_derivative`, so a
generated :class:`~eigenmotion.types.Trajectory` reports exactly zero velocity there) and
positions at interior via times (linear interpolation between grid frames).

The solver finds the coefficient change of smallest weighted norm ``½ Δαᵀ W Δα`` that meets the
rows (eq. 8 with a prior). When the components cannot meet them (ill-conditioned boundary
rows, e.g. all demonstrations share a start, or more rows than components), the badly conditioned
directions are dropped and the remaining error is removed by the lowest-degree polynomial that
meets every row — for the two position rows alone that is the linear blend of docs/method.md §4 — so the
constraints always hold exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre

from eigenmotion.errors import InputError

#: Singular values below this (relative to the largest weight) count as zero.
_ABS_TOL = 1e-10


@dataclass(frozen=True)
class ConstraintSpec:
    """Which constraints a generated motion must meet besides its start and goal.

    Attributes:
        zero_start_velocity: velocity zero at τ = 0.
        zero_end_velocity: velocity zero at τ = 1.
        via_times: normalised times in (0, 1) at which via positions are imposed.
    """

    zero_start_velocity: bool = False
    zero_end_velocity: bool = False
    via_times: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        times = self.via_times
        if any(not 0.0 < t < 1.0 for t in times):
            raise InputError(f"via times must lie strictly inside (0, 1), got {times}")
        if len(set(times)) != len(times):
            raise InputError(f"via times must be distinct, got {times}")

    @staticmethod
    def make(
        zero_start_velocity: bool = False,
        zero_end_velocity: bool = False,
        via_times: Sequence[float] | np.ndarray | None = None,
    ) -> ConstraintSpec:
        times = () if via_times is None else tuple(float(t) for t in np.ravel(via_times))
        return ConstraintSpec(bool(zero_start_velocity), bool(zero_end_velocity), times)

    @property
    def n_rows(self) -> int:
        return 2 + self.zero_start_velocity + self.zero_end_velocity + len(self.via_times)


def constraint_rows(n_frames: int, spec: ConstraintSpec) -> np.ndarray:
    """The constraint rows on a grid of ``n_frames``, ``(m, n_frames)``.

    Order: start position, end position, [start velocity], [end velocity], via positions.
    """
    if n_frames < 4:
        raise InputError(f"constraints need at least 4 frames, got {n_frames}")
    h = 1.0 / (n_frames - 1)
    rows = [np.zeros(n_frames), np.zeros(n_frames)]
    rows[0][0] = 1.0
    rows[1][-1] = 1.0
    if spec.zero_start_velocity:
        r = np.zeros(n_frames)
        r[:3] = np.array([-3.0, 4.0, -1.0]) / (2 * h)
        rows.append(r)
    if spec.zero_end_velocity:
        r = np.zeros(n_frames)
        r[-3:] = np.array([1.0, -4.0, 3.0]) / (2 * h)
        rows.append(r)
    for t in spec.via_times:
        r = np.zeros(n_frames)
        x = t * (n_frames - 1)
        i = min(int(np.floor(x)), n_frames - 2)
        w = x - i
        r[i] += 1.0 - w
        r[i + 1] += w
        rows.append(r)
    return np.array(rows)


def correction_basis(rows: np.ndarray) -> np.ndarray:
    """Grid values ``(f, m)`` of polynomials of degree < m with ``rows @ basis = I``.

    ``basis @ e`` is the lowest-degree polynomial meeting the constraint errors ``e`` exactly.
    """
    m, f = rows.shape
    x = np.linspace(-1.0, 1.0, f)
    vander = legendre.legvander(x, m - 1)  # (f, m)
    return vander @ np.linalg.inv(rows @ vander)


@dataclass(frozen=True, eq=False)
class ConstraintSolver:
    """Precomputed linear map from constraint errors to the trajectory change meeting them.

    For each parameter ``d``: ``Δp_d = gain[:, :, d]ᵀ e_d`` with ``e_d`` the ``m`` constraint
    errors of the prior trajectory.

    Attributes:
        rows: ``(m, f)`` constraint rows.
        gain: ``(m, f, D)`` trajectory change per unit error of each row.
        truncated: ``(D,)`` True where the components alone could not meet the active rows
            (the polynomial correction carries part of it).
    """

    rows: np.ndarray
    gain: np.ndarray
    truncated: np.ndarray


def build_solver(
    components: np.ndarray,
    eigenvalues: np.ndarray,
    rows: np.ndarray,
    active: np.ndarray,
    weighting: str,
    max_condition: float,
) -> ConstraintSolver:
    """Build the solver for ``rows`` on the components of each parameter.

    Args:
        components: ``(D, f, k)`` principal components.
        eigenvalues: ``(D, k)`` their variances.
        rows: ``(m, f)`` constraint rows.
        active: ``(m,)`` bool, the rows the components should meet (rows that the prior already
            meets by construction, like the ends of a residual representation, are inactive).
        weighting: ``"uniform"`` (W = I, eq. 8) or ``"eigenvalue"`` (W = diag(1/λ)).
        max_condition: largest allowed condition number of ``C W⁻¹ Cᵀ``; directions beyond it
            are dropped and handled by the polynomial correction.
    """
    if weighting not in ("uniform", "eigenvalue"):
        raise InputError(f"weighting must be 'uniform' or 'eigenvalue', got {weighting!r}")
    if not max_condition > 1:
        raise InputError(f"max_condition must be > 1, got {max_condition}")
    d, f, k = components.shape
    m = rows.shape[0]
    q = correction_basis(rows)  # (f, m)
    gain = np.zeros((d, f, m))
    truncated = np.zeros(d, dtype=bool)
    act = np.flatnonzero(active)
    for i in range(d):
        a = components[i]
        if weighting == "uniform":
            w_half = np.ones(k)
        else:
            lam = np.maximum(eigenvalues[i], 0.0)
            w_half = np.sqrt(lam / lam.max()) if lam.max() > 0 else np.zeros(k)
        k_full = np.zeros((k, m))
        if act.size:
            b = (rows[act] @ a) * w_half  # C W^-1/2, (m_a, k)
            u, s, vt = np.linalg.svd(b, full_matrices=False)
            keep = (s > _ABS_TOL) & (s**2 * max_condition >= (s[0] ** 2 if s.size else 0.0))
            truncated[i] = int(keep.sum()) < act.size
            inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
            k_full[:, act] = (w_half[:, None] * vt.T) @ (inv[:, None] * u.T)
        change = a @ k_full  # (f, m)
        residual_map = np.eye(m) - rows @ change
        gain[i] = change + q @ residual_map
    return ConstraintSolver(
        rows=rows, gain=np.ascontiguousarray(gain.transpose(2, 1, 0)), truncated=truncated
    )
