"""The paper-form generator as a precomputed affine map (docs/method.md §4, eqs. 5-8).

For one model and constraint set the motion is affine in the start, the goal and the prior PC
coefficients: :func:`build_linear_generator` precomputes that map once, so a call does no
decomposition. :func:`prior_motion` and :func:`correct` are the general (via-point) path.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from eigenmotion.errors import ConditioningWarning
from eigenmotion.generate.constraints import (
    ConstraintSolver,
    ConstraintSpec,
    build_solver,
    constraint_rows,
)
from eigenmotion.generate.eigenmotion_options import (
    EigenMotionOptions,
    boundary_blend,
    boundary_features,
)
from eigenmotion.generate.pca import ParameterPCA
from eigenmotion.generate.regression import KernelRidge


@dataclass(frozen=True, eq=False)
class LinearGenerator:
    """Precomputed affine map of one model and constraint set (the fast path).

    Per parameter ``d``: ``p_d(τ) = Σ_j basis[d, j, τ] c_j`` with inputs
    ``c = [1, start_d, goal_d, α̂_d1 .. α̂_dk]`` (``α̂`` the kernel-predicted coefficients minus
    their mean, absent without a prior).
    """

    basis: np.ndarray  # (D, J, f)
    prior: KernelRidge | None
    bad: list[str]

    def __call__(
        self, s: np.ndarray, g: np.ndarray, condition_on: str, weights: np.ndarray | None = None
    ) -> np.ndarray:
        """Motions ``(D, B, f)`` for flat ``(B, D)`` starts and goals (``weights``: the prior's
        kernel weights ``(B, N)`` of their boundary values, if already computed)."""
        d, j, _ = self.basis.shape
        coef = np.empty((d, s.shape[0], j))
        coef[:, :, 0] = 1.0
        coef[:, :, 1] = s.T
        coef[:, :, 2] = g.T
        if self.prior is not None:
            w = weights
            if w is None:
                w = self.prior.weights(boundary_features(s, g, condition_on))  # (B, N)
            coef[:, :, 3:] = (w @ self.prior.dual).reshape(s.shape[0], d, j - 3).transpose(1, 0, 2)
        return np.matmul(coef, self.basis)


def prior_motion(
    pca: ParameterPCA,
    representation: str,
    s: np.ndarray,
    g: np.ndarray,
    coeffs: np.ndarray | None,
) -> np.ndarray:
    """The prior trajectory ``(B, f, D)`` for ``(B, D)`` boundaries, before any correction.

    ``coeffs``: ``(B, D, k)`` prior PC coefficients, or ``None`` for the mean.
    """
    if representation == "residual":
        out = boundary_blend(s, g, pca.mean.shape[0])
        out += pca.mean
    else:
        out = np.repeat(pca.mean[None], s.shape[0], axis=0)
    if coeffs is not None:
        out += np.einsum("dfk,bdk->bfd", pca.components, coeffs)
    return out


def correct(
    out: np.ndarray,
    s: np.ndarray,
    g: np.ndarray,
    solver: ConstraintSolver,
    spec: ConstraintSpec,
    via: np.ndarray | None,
) -> np.ndarray:
    """``out`` ``(B, f, D)`` changed (in place) as little as possible in the PCA to meet ``spec``."""
    targets = np.zeros((s.shape[0], spec.n_rows, out.shape[2]))
    targets[:, 0] = s
    targets[:, 1] = g
    if via is not None:
        targets[:, spec.n_rows - via.shape[1] :] = via
    errors = targets - np.einsum("mf,bfd->bmd", solver.rows, out)
    out += np.einsum("mfd,bmd->bfd", solver.gain, errors)
    return out


def build_pca_solver(
    pca: ParameterPCA,
    options: EigenMotionOptions,
    weighting: str,
    spec: ConstraintSpec,
    parameter_names: tuple[str, ...],
) -> tuple[ConstraintSolver, list[str]]:
    """The constraint solver of ``spec`` in the PCA, and the parameters it had to truncate.

    With the residual representation the start and goal rows are inactive: the boundary blend
    meets them by construction.
    """
    rows = constraint_rows(pca.mean.shape[0], spec)
    active = np.ones(rows.shape[0], dtype=bool)
    if options.representation == "residual":
        active[:2] = False  # the blend meets start and goal by construction
    solver = build_solver(
        pca.components, pca.eigenvalues, rows, active, weighting, options.max_condition
    )
    bad = [parameter_names[i] for i in np.flatnonzero(solver.truncated)]
    return solver, bad


def build_linear_generator(
    pca: ParameterPCA,
    prior: KernelRidge | None,
    representation: str,
    solver: ConstraintSolver,
    spec: ConstraintSpec,
    bad: list[str],
) -> LinearGenerator:
    """The affine map (start, goal, prior coefficients) -> motion for ``spec``."""
    k, d = pca.npc, pca.mean.shape[1]
    n_in = 3 + (k if prior is not None else 0)
    s = np.zeros((n_in, d))
    g = np.zeros((n_in, d))
    s[1] = 1.0
    g[2] = 1.0
    coeffs = np.zeros((n_in, d, k))
    for j in range(n_in - 3):
        coeffs[3 + j, :, j] = 1.0
    resp = prior_motion(pca, representation, s, g, coeffs)
    resp = correct(resp, s, g, solver, spec, None)  # (n_in, f, D)
    basis = resp - resp[0] * (np.arange(n_in) > 0)[:, None, None]
    if prior is not None:  # fold the prior mean into the constant term
        mean = prior.output_mean.reshape(d, k)
        basis[0] += np.einsum("jfd,dj->fd", basis[3:], mean)
    return LinearGenerator(
        basis=np.ascontiguousarray(basis.transpose(2, 0, 1)),  # (D, J, f)
        prior=prior,
        bad=bad,
    )


def warn_conditioning(bad: list[str], max_condition: float) -> None:
    """Warn that the parameters ``bad`` met their constraints only through the guard.

    The warning points at the public method three calls up (the caller's caller's caller).
    """
    shown = ", ".join(bad[:6]) + (" ..." if len(bad) > 6 else "")
    warnings.warn(
        f"eigenmotion: the {len(bad)} parameter(s) {shown} cannot meet their constraints "
        f"with well-conditioned components (cond > {max_condition:g}, e.g. all "
        "demonstrations share a start, or more constraints than components); used the "
        "regularised solution plus a polynomial blend (constraints still met exactly). "
        "representation='residual' avoids the start/goal part of this.",
        ConditioningWarning,
        stacklevel=4,
    )
