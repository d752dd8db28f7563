"""Compiled rigid-body algorithms for a tree of revolute joints, extracted from a Pinocchio model.

The VDM controller integrates a 15-DOF model at 1 kHz with RK4 (four dynamics evaluations per
step). Calling Pinocchio from Python costs a few microseconds per call, and one RK4 step with
ten point springs needs dozens of calls (``benchmarks/bench_vdm.py`` prints both). These kernels (numba, ``@njit(cache=True)``) compute
the same quantities in one compiled call: forward kinematics, point positions and velocities,
the joint-space inertia matrix (CRBA), inverse dynamics with external point forces (RNEA) and a
Cholesky solve. Tests check them against Pinocchio to 1e-10.

Formulation: spatial vectors in world coordinates at the world origin (Featherstone's
"ground-frame" form). A motion vector is ``(ω, v_O)`` with ``v_O`` the velocity of the body point
at the origin; a force vector is ``(n_O, f)``. Joint ``i`` has world axis ``a_i`` through its
origin ``p_i``, so its motion subspace is ``S_i = (a_i, p_i × a_i)``.

Without numba the same functions run as plain (slow) Python; :func:`numba_available` tells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from eigenmotion.errors import InputError

try:  # pragma: no cover - exercised by the environment, not by a test
    from numba import njit

    _NUMBA = True
except ImportError:  # pragma: no cover
    _NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        if args and callable(args[0]):
            return args[0]
        return lambda f: f


def numba_available() -> bool:
    """Whether the kernels are compiled (numba installed) rather than plain Python."""
    return _NUMBA


@dataclass(frozen=True, eq=False)
class RevoluteTree:
    """Arrays describing a tree of ``n`` revolute joints (joint ``i`` drives ``q[i]``).

    Attributes:
        parent: ``(n,)`` parent joint index, -1 for joints on the fixed base.
        rotation0, position0: ``(n, 3, 3)``, ``(n, 3)`` placement of each joint frame in its
            parent joint frame at q = 0, m.
        axis: ``(n, 3)`` unit joint axis in the joint frame.
        mass: ``(n,)`` body mass, kg; com: ``(n, 3)`` centre of mass in the joint frame, m;
            inertia: ``(n, 3, 3)`` rotational inertia about the centre of mass, joint axes, kg·m².
        armature: ``(n,)`` rotor inertia added to the diagonal of M, kg·m².
        gravity: ``(3,)`` gravity acceleration, m/s² (zero for a gravity-free model).
    """

    parent: np.ndarray
    rotation0: np.ndarray
    position0: np.ndarray
    axis: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray

    @property
    def n(self) -> int:
        return self.parent.shape[0]

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays in kernel argument order."""
        return (
            self.parent,
            self.rotation0,
            self.position0,
            self.axis,
            self.mass,
            self.com,
            self.inertia,
            self.armature,
        )


_AXES = {
    "JointModelRX": (1.0, 0.0, 0.0),
    "JointModelRY": (0.0, 1.0, 0.0),
    "JointModelRZ": (0.0, 0.0, 1.0),
}


def extract_tree(
    model: pin.Model, inertia_scale: float = 1.0, gravity: bool = True
) -> RevoluteTree:
    """The :class:`RevoluteTree` of a Pinocchio model whose joints are all 1-DOF revolute.

    Args:
        model: the Pinocchio model (joint ``i + 1`` must drive ``q[i]``).
        inertia_scale: factor applied to every mass, inertia and armature.
        gravity: keep the model's gravity (True) or make the tree gravity-free.
    Raises:
        InputError: a joint is not a revolute joint.
    """
    n = model.njoints - 1
    parent = np.empty(n, dtype=np.int64)
    rot0 = np.empty((n, 3, 3))
    pos0 = np.empty((n, 3))
    axis = np.empty((n, 3))
    mass = np.empty(n)
    com = np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    for i in range(n):
        joint = model.joints[i + 1]
        kind = joint.shortname()
        if kind in _AXES:
            axis[i] = _AXES[kind]
        elif kind == "JointModelRevoluteUnaligned":
            axis[i] = joint.extract().axis
        else:
            raise InputError(
                f"joint {model.names[i + 1]!r} is {kind}; only revolute joints "
                "are supported by the compiled kernels"
            )
        if joint.idx_q != i or joint.idx_v != i:
            raise InputError("joints must be ordered like the configuration vector")
        parent[i] = model.parents[i + 1] - 1
        placement = model.jointPlacements[i + 1]
        rot0[i] = placement.rotation
        pos0[i] = placement.translation
        body = model.inertias[i + 1]
        mass[i] = body.mass * inertia_scale
        com[i] = body.lever
        inertia[i] = body.inertia * inertia_scale
    g = np.array(model.gravity.linear) if gravity else np.zeros(3)
    return RevoluteTree(
        parent, rot0, pos0, axis, mass, com, inertia, np.array(model.armature) * inertia_scale, g
    )


@njit(cache=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def forward_kinematics(parent, rotation0, position0, axis, q, v, rot, pos, motion, velocity):
    """World joint frames, motion subspaces and body spatial velocities.

    Outputs (filled in place): ``rot (n, 3, 3)``, ``pos (n, 3)``, ``motion (n, 6)`` = S_i,
    ``velocity (n, 6)`` = (ω_i, v_O,i).
    """
    n = parent.shape[0]
    rq = np.empty((3, 3))
    tmp = np.empty((3, 3))
    for i in range(n):
        # Rodrigues rotation about the local axis by q[i].
        x, y, z = axis[i, 0], axis[i, 1], axis[i, 2]
        c = np.cos(q[i])
        s = np.sin(q[i])
        t = 1.0 - c
        rq[0, 0] = c + x * x * t
        rq[0, 1] = x * y * t - z * s
        rq[0, 2] = x * z * t + y * s
        rq[1, 0] = y * x * t + z * s
        rq[1, 1] = c + y * y * t
        rq[1, 2] = y * z * t - x * s
        rq[2, 0] = z * x * t - y * s
        rq[2, 1] = z * y * t + x * s
        rq[2, 2] = c + z * z * t
        k = parent[i]
        for r in range(3):
            for col in range(3):
                acc = 0.0
                if k >= 0:
                    for m in range(3):
                        acc += rot[k, r, m] * rotation0[i, m, col]
                else:
                    acc = rotation0[i, r, col]
                tmp[r, col] = acc
            if k >= 0:
                acc = pos[k, r]
                for m in range(3):
                    acc += rot[k, r, m] * position0[i, m]
            else:
                acc = position0[i, r]
            pos[i, r] = acc
        for r in range(3):
            for col in range(3):
                acc = 0.0
                for m in range(3):
                    acc += tmp[r, m] * rq[m, col]
                rot[i, r, col] = acc
        for r in range(3):
            motion[i, r] = tmp[r, 0] * x + tmp[r, 1] * y + tmp[r, 2] * z
        p = pos[i]
        a = motion[i]
        motion[i, 3] = p[1] * a[2] - p[2] * a[1]
        motion[i, 4] = p[2] * a[0] - p[0] * a[2]
        motion[i, 5] = p[0] * a[1] - p[1] * a[0]
        for r in range(6):
            base = velocity[k, r] if k >= 0 else 0.0
            velocity[i, r] = base + motion[i, r] * v[i]


@njit(cache=True)
def point_kinematics(point_joint, point_offset, rot, pos, velocity, out_pos, out_vel):
    """World positions ``(P, 3)`` and velocities ``(P, 3)`` of points fixed to joint bodies.

    A point with ``point_joint = -1`` is on the fixed base: its offset is its world position.
    """
    for j in range(point_joint.shape[0]):
        i = point_joint[j]
        if i < 0:
            for r in range(3):
                out_pos[j, r] = point_offset[j, r]
                out_vel[j, r] = 0.0
            continue
        for r in range(3):
            out_pos[j, r] = pos[i, r] + (
                rot[i, r, 0] * point_offset[j, 0]
                + rot[i, r, 1] * point_offset[j, 1]
                + rot[i, r, 2] * point_offset[j, 2]
            )
        w = velocity[i]
        p = out_pos[j]
        out_vel[j, 0] = w[3] + w[1] * p[2] - w[2] * p[1]
        out_vel[j, 1] = w[4] + w[2] * p[0] - w[0] * p[2]
        out_vel[j, 2] = w[5] + w[0] * p[1] - w[1] * p[0]


@njit(cache=True)
def body_inertia(i, mass, com, inertia, rot, pos, c, h, ibar):
    """Body ``i``'s world first moment ``h (3,)`` = m c and rotational inertia about the origin
    ``ibar (3, 3)`` = R I_c Rᵀ + m(|c|² 1 - c cᵀ); ``c (3,)`` is work space (its world centre of
    mass on return)."""
    for r in range(3):
        c[r] = (
            pos[i, r]
            + rot[i, r, 0] * com[i, 0]
            + rot[i, r, 1] * com[i, 1]
            + rot[i, r, 2] * com[i, 2]
        )
        h[r] = mass[i] * c[r]
    cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    for r in range(3):
        for col in range(3):
            acc = 0.0
            for a in range(3):
                for b in range(3):
                    acc += rot[i, r, a] * inertia[i, a, b] * rot[i, col, b]
            acc -= mass[i] * c[r] * c[col]
            if r == col:
                acc += mass[i] * cc
            ibar[r, col] = acc


@njit(cache=True)
def body_inertias(mass, com, inertia, rot, pos, h, ibar):
    """World first moments ``h (n, 3)`` and rotational inertias ``ibar (n, 3, 3)`` of every body
    (:func:`body_inertia`)."""
    c = np.empty(3)
    for i in range(mass.shape[0]):
        body_inertia(i, mass, com, inertia, rot, pos, c, h[i], ibar[i])


@njit(cache=True)
def inertia_times(m, h, ibar, x, out):
    """Spatial inertia (m, h, ibar) times motion x = (ω, v): (ibar ω + h × v, m v - h × ω)."""
    for r in range(3):
        out[r] = ibar[r, 0] * x[0] + ibar[r, 1] * x[1] + ibar[r, 2] * x[2]
    out[0] += h[1] * x[5] - h[2] * x[4]
    out[1] += h[2] * x[3] - h[0] * x[5]
    out[2] += h[0] * x[4] - h[1] * x[3]
    out[3] = m * x[3] - (h[1] * x[2] - h[2] * x[1])
    out[4] = m * x[4] - (h[2] * x[0] - h[0] * x[2])
    out[5] = m * x[5] - (h[0] * x[1] - h[1] * x[0])


@njit(cache=True)
def mass_matrix(parent, mass, h, ibar, armature, motion, out):
    """Joint-space inertia matrix (CRBA with world-frame composite inertias), ``out (n, n)``."""
    n = parent.shape[0]
    mc = mass.copy()
    hc = h.copy()
    ic = ibar.copy()
    for i in range(n - 1, -1, -1):
        k = parent[i]
        if k >= 0:
            mc[k] += mc[i]
            for r in range(3):
                hc[k, r] += hc[i, r]
                for col in range(3):
                    ic[k, r, col] += ic[i, r, col]
    f = np.empty(6)
    for j in range(n):
        inertia_times(mc[j], hc[j], ic[j], motion[j], f)
        k = j
        while k >= 0:
            acc = 0.0
            for r in range(6):
                acc += motion[k, r] * f[r]
            out[k, j] = acc
            out[j, k] = acc
            k = parent[k]
        out[j, j] += armature[j]
    # Entries of non-related joints are zero.
    for j in range(n):
        for k in range(j + 1, n):
            related = False
            a = k
            while a >= 0:
                if a == j:
                    related = True
                    break
                a = parent[a]
            if not related:
                out[j, k] = 0.0
                out[k, j] = 0.0


@njit(cache=True)
def inverse_dynamics(parent, mass, h, ibar, armature, motion, velocity, v, qdd, gravity, fext, out):
    """Joint torques ``out (n,)`` = M qdd + C v + g - Jᵀ fext (RNEA, world frame; M includes the
    armature).

    ``fext (n, 6)`` are world spatial forces (n_O, f) acting on each body.
    """
    n = parent.shape[0]
    acc = np.empty((n, 6))
    force = np.empty((n, 6))
    tmp = np.empty(6)
    tmp2 = np.empty(6)
    for i in range(n):
        k = parent[i]
        w = velocity[i]
        s = motion[i]
        # (V_i x S_i) v_i, the velocity-product acceleration.
        cx0 = w[1] * s[2] - w[2] * s[1]
        cx1 = w[2] * s[0] - w[0] * s[2]
        cx2 = w[0] * s[1] - w[1] * s[0]
        cx3 = w[1] * s[5] - w[2] * s[4] + w[4] * s[2] - w[5] * s[1]
        cx4 = w[2] * s[3] - w[0] * s[5] + w[5] * s[0] - w[3] * s[2]
        cx5 = w[0] * s[4] - w[1] * s[3] + w[3] * s[1] - w[4] * s[0]
        for r in range(6):
            if k >= 0:
                acc[i, r] = acc[k, r]
            else:
                acc[i, r] = 0.0 if r < 3 else -gravity[r - 3]
            acc[i, r] += s[r] * qdd[i]
        acc[i, 0] += cx0 * v[i]
        acc[i, 1] += cx1 * v[i]
        acc[i, 2] += cx2 * v[i]
        acc[i, 3] += cx3 * v[i]
        acc[i, 4] += cx4 * v[i]
        acc[i, 5] += cx5 * v[i]
        inertia_times(mass[i], h[i], ibar[i], acc[i], tmp)
        inertia_times(mass[i], h[i], ibar[i], w, tmp2)
        # V x* (I V) = (ω × n + v × f, ω × f)
        force[i, 0] = tmp[0] + w[1] * tmp2[2] - w[2] * tmp2[1] + w[4] * tmp2[5] - w[5] * tmp2[4]
        force[i, 1] = tmp[1] + w[2] * tmp2[0] - w[0] * tmp2[2] + w[5] * tmp2[3] - w[3] * tmp2[5]
        force[i, 2] = tmp[2] + w[0] * tmp2[1] - w[1] * tmp2[0] + w[3] * tmp2[4] - w[4] * tmp2[3]
        force[i, 3] = tmp[3] + w[1] * tmp2[5] - w[2] * tmp2[4]
        force[i, 4] = tmp[4] + w[2] * tmp2[3] - w[0] * tmp2[5]
        force[i, 5] = tmp[5] + w[0] * tmp2[4] - w[1] * tmp2[3]
        for r in range(6):
            force[i, r] -= fext[i, r]
    for i in range(n - 1, -1, -1):
        total = 0.0
        for r in range(6):
            total += motion[i, r] * force[i, r]
        out[i] = total + armature[i] * qdd[i]
        k = parent[i]
        if k >= 0:
            for r in range(6):
                force[k, r] += force[i, r]


@njit(cache=True)
def cholesky_solve(a, b, out):
    """Solve ``a x = b`` for symmetric positive definite ``a (n, n)``; ``a`` is overwritten by
    its Cholesky factor. Returns False when ``a`` is not positive definite."""
    n = a.shape[0]
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= a[i, k] * out[k]
        out[i] = s / a[i, i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= a[k, i] * out[k]
        out[i] = s / a[i, i]
    return True


def tree_kinematics(
    tree: RevoluteTree, q: np.ndarray, v: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """World joint rotations ``(n, 3, 3)``, origins ``(n, 3)``, motion subspaces ``(n, 6)`` and
    body spatial velocities ``(n, 6)`` at ``(q, v)`` (convenience wrapper, allocates)."""
    n = tree.n
    rot, pos = np.empty((n, 3, 3)), np.empty((n, 3))
    motion, velocity = np.empty((n, 6)), np.empty((n, 6))
    vel = np.zeros(n) if v is None else np.asarray(v, dtype=float)
    forward_kinematics(
        tree.parent,
        tree.rotation0,
        tree.position0,
        tree.axis,
        np.asarray(q, dtype=float),
        vel,
        rot,
        pos,
        motion,
        velocity,
    )
    return rot, pos, motion, velocity


def tree_mass_matrix(tree: RevoluteTree, q: np.ndarray) -> np.ndarray:
    """Joint-space inertia matrix ``(n, n)`` at ``q`` (kg·m²)."""
    rot, pos, motion, _ = tree_kinematics(tree, q)
    h, ibar = np.empty((tree.n, 3)), np.empty((tree.n, 3, 3))
    body_inertias(tree.mass, tree.com, tree.inertia, rot, pos, h, ibar)
    out = np.empty((tree.n, tree.n))
    mass_matrix(tree.parent, tree.mass, h, ibar, tree.armature, motion, out)
    return out


def tree_inverse_dynamics(
    tree: RevoluteTree,
    q: np.ndarray,
    v: np.ndarray,
    qdd: np.ndarray,
    fext: np.ndarray | None = None,
) -> np.ndarray:
    """Joint torques ``(n,)`` N·m = M qdd + C v + g - Jᵀ fext (``fext (n, 6)`` world spatial)."""
    rot, pos, motion, velocity = tree_kinematics(tree, q, v)
    h, ibar = np.empty((tree.n, 3)), np.empty((tree.n, 3, 3))
    body_inertias(tree.mass, tree.com, tree.inertia, rot, pos, h, ibar)
    out = np.empty(tree.n)
    f = np.zeros((tree.n, 6)) if fext is None else np.asarray(fext, dtype=float)
    inverse_dynamics(
        tree.parent,
        tree.mass,
        h,
        ibar,
        tree.armature,
        motion,
        velocity,
        np.asarray(v, float),
        np.asarray(qdd, float),
        tree.gravity,
        f,
        out,
    )
    return out
