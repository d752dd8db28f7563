"""Virtual dynamics model (VDM) controller, docs/method.md §7, eqs. (9)-(12).

    (9)  M_VDM(q) q̈ + C_VDM(q, q̇) q̇ = τ_c + τ_ex
    (10) τ_c = Σ_j J_jᵀ(q) F_vsd,j − C₀ q̇ + τ_v
    (11) F_vsd,j = k_p (p_d,j − p_c,j) − k_d ṗ_c,j
    (12) τ_ex = α Σ_k J_kᵀ(q) F_FT,k

The VDM is a gravity-free copy of the robot with every mass, inertia and armature multiplied by
``inertia_scale``. Translational spring-dampers pull its points (any subset of the robot's
points, usually the ten points of interest) towards the targets; joint damping C₀ and a one-sided
joint-limit spring-damper τ_v (docs/method.md §7 step 5) act on the joints; the measured wrist
wrenches (the force and moment the environment exerts on each hand, world frame, moment about the
wrist point) enter through the 6-D wrist Jacobians scaled by α. RK4 at ``dt`` gives the joint
position / velocity / acceleration set-points of the robot's servos.

Settings have two owners: :class:`VDMGains` holds only the point springs (k_p, k_d), which a
task may change between phases (:func:`set_gains`, :func:`blend_gains`); :class:`VDMOptions`
holds everything fixed for the model (α, C₀, the joint-limit spring, inertia scale, time step,
the options below), set once by :func:`make_vdm`.

Options for the ambiguities of docs/method.md §13:

* #2 ``spring_state``: ``"vdm"`` (default) evaluates p_c, ṗ_c on the VDM state at every RK4 stage
  (a consistent ODE; with stiff servos FK(q_enc) ≈ FK(q_VDM)); ``"encoder"`` computes the spring
  forces once per step from the encoder angles and velocities (the paper's wording) and holds them
  over the step.
* #3 ``damper``: ``"current"`` (default, the paper) damps ṗ_c; ``"relative"`` damps ṗ_c − ṗ_d,
  which removes the velocity lag when tracking a moving target.

* ``wrist_moment_feedback`` (1 = eq. 12 with the full 6-D wrench, default): in the task, feeding
  back only the forces lets the spring couple on the hand turn the fingers into the ball, which
  then squirts out; the full wrench keeps the VDM hand conforming to the contact.

Two backends compute the same thing: ``"numba"`` (compiled kernels of :mod:`vdm_kernel`, the
default when numba is installed) and ``"pinocchio"`` (the reference: Pinocchio CRBA, non-linear
effects and frame Jacobians). ``benchmarks/bench_vdm.py`` prints the time of one step of each.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from eigenmotion import validate
from eigenmotion.control import vdm_kernel
from eigenmotion.control.gain_blend import blend_gain_arrays
from eigenmotion.control.vdm_checks import check_gains, check_options, spring_gain_arrays
from eigenmotion.errors import DivergenceError, InputError
from eigenmotion.robot.config import lookup
from eigenmotion.robot.loader import DEFAULT_VDM_DAMPING
from eigenmotion.robot.model import RobotModel
from eigenmotion.robot.tree import RevoluteTree, extract_tree, numba_available
from eigenmotion.types import POINTS_OF_INTEREST


@dataclass(frozen=True)
class VDMGains:
    """Point spring-damper gains of eq. (11): the only VDM settings that change between phases.

    Attributes:
        k_p: spring stiffness of every point, N/m.
        k_d: damper of every point, N·s/m.
        point_k_p, point_k_d: per-point overrides (point name -> value).

    Presets: :meth:`paper` (docs/method.md §12: k_p = 15 N/m, k_d = 2 N·s/m) and :meth:`stiff`
    (k_p = 150 N/m, k_d = 6 N·s/m: the task's reach gains); the defaults are k_p = 150 N/m,
    k_d = 3 N·s/m.
    """

    k_p: float = 150.0
    k_d: float = 3.0
    point_k_p: Mapping[str, float] = field(default_factory=dict)
    point_k_d: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_gains(self)

    @staticmethod
    def paper(**overrides: object) -> VDMGains:
        """docs/method.md §12's uniform gains: k_p = 15 N/m, k_d = 2 N·s/m (plus ``overrides``)."""
        return VDMGains(**{"k_p": 15.0, "k_d": 2.0, **overrides})

    @staticmethod
    def stiff(**overrides: object) -> VDMGains:
        """Stiff tracking gains: k_p = 150 N/m, k_d = 6 N·s/m on every point (plus ``overrides``)."""
        return VDMGains(**{"k_p": 150.0, "k_d": 6.0, **overrides})

    def spring_gains(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
        """Per-point ``(k_p (P,), k_d (P,))`` for the points ``names``."""
        k_p = np.array([float(self.point_k_p.get(n, self.k_p)) for n in names])
        k_d = np.array([float(self.point_k_d.get(n, self.k_d)) for n in names])
        if np.any(k_p < 0) or np.any(k_d < 0):
            raise InputError("VDM spring and damper gains must be >= 0")
        return k_p, k_d


@dataclass(frozen=True)
class VDMOptions:
    """Model-level settings of the VDM (fixed for a model; the springs are :class:`VDMGains`).

    Attributes:
        alpha: force scaling coefficient α of eq. (12), 0 <= α < 1 (0 disables force feedback).
        joint_damping: C₀, N·m·s/rad: ``None`` (default) takes the robot config's
            ``[joints.vdm_damping]`` (:attr:`RobotModel.vdm_damping`); a number sets every joint;
            a mapping of joint name or glob pattern -> value overrides the robot's values for the
            joints it matches (exact name first, then the first matching pattern).
        limit_stiffness, limit_damping, limit_margin: τ_v of docs/method.md §7 step 5: k_l
            N·m/rad, c_l N·m·s/rad and the margin δ inside each limit where it acts, rad.
        inertia_scale: VDM inertia = robot inertia × this (docs/method.md §12: 0.1).
        dt: control period, s (1 kHz).
        spring_state: ``"vdm"`` or ``"encoder"`` (docs/method.md §13 #2, see the module docstring).
        damper: ``"current"`` or ``"relative"`` (docs/method.md §13 #3).
        wrist_moment_feedback: fraction of α applied to the measured wrist moments: 1 feeds the
            full 6-D wrench back through the 6-D wrist Jacobian (eq. 12 as written: the force acts
            where the contact is), 0 feeds the forces only (they then act at the wrist point).
        max_kinetic_energy: divergence guard on ½ q̇ᵀ M_VDM q̇, J.
        backend: ``"auto"`` (numba when installed), ``"numba"`` or ``"pinocchio"``.
    """

    alpha: float = 0.6
    joint_damping: float | Mapping[str, float] | None = None
    limit_stiffness: float = 50.0
    limit_damping: float = 1.0
    limit_margin: float = float(np.deg2rad(5.0))
    inertia_scale: float = 0.1
    dt: float = 1e-3
    spring_state: str = "vdm"
    damper: str = "current"
    wrist_moment_feedback: float = 1.0
    max_kinetic_energy: float = 100.0
    backend: str = "auto"

    def __post_init__(self) -> None:
        check_options(self)
        if self.spring_state not in ("vdm", "encoder"):
            raise InputError(f"spring_state must be 'vdm' or 'encoder', got {self.spring_state!r}")
        if self.damper not in ("current", "relative"):
            raise InputError(f"damper must be 'current' or 'relative', got {self.damper!r}")
        if self.backend not in ("auto", "numba", "pinocchio"):
            raise InputError(
                f"backend must be 'auto', 'numba' or 'pinocchio', got {self.backend!r}"
            )

    @property
    def relative(self) -> float:
        """1.0 for the ``"relative"`` damper, 0.0 for ``"current"``."""
        return 1.0 if self.damper == "relative" else 0.0

    def damping_vector(self, robot: RobotModel) -> np.ndarray:
        """C₀ as a ``(nv,)`` vector for the robot's joints (see :attr:`joint_damping`)."""
        base = np.array(robot.vdm_damping, dtype=float)
        if base.shape != (robot.nv,):
            base = np.full(robot.nv, DEFAULT_VDM_DAMPING)
        if self.joint_damping is None:
            return base
        if not isinstance(self.joint_damping, Mapping):
            return np.full(robot.nv, float(self.joint_damping))
        for i, name in enumerate(robot.joint_names):
            value = lookup(self.joint_damping, name)
            if value is not None:
                base[i] = float(value)
        return base


@dataclass(frozen=True, eq=False)
class VDMModel:
    """The nominal model of the VDM controller (immutable).

    Attributes:
        robot: the robot it copies.
        point_names: the ``P`` spring points, in target order.
        wrist_sides: hands whose wrist wrench is fed back, in wrench order.
        gains: the initial spring gains (:func:`set_gains` changes those in use).
        options: the model-level settings.
        tree: the scaled, gravity-free tree.
        nominal: the scaled, gravity-free Pinocchio model (reference backend).
        frame_ids: ``(P + K,)`` Pinocchio frames of the spring points then the wrists.
        point_joint, point_offset: ``(P + K,)`` joint index and ``(P + K, 3)`` offset in the
            joint frame of the same points.
        joint_damping: C₀ ``(nv,)``.
        backend: ``"numba"`` or ``"pinocchio"``.
        kernel: the same, as the compiled kernels take it; kernel_tuple: as a plain tuple.
    """

    robot: RobotModel
    point_names: tuple[str, ...]
    wrist_sides: tuple[str, ...]
    gains: VDMGains
    options: VDMOptions
    tree: RevoluteTree
    nominal: pin.Model
    frame_ids: tuple[int, ...]
    point_joint: np.ndarray
    point_offset: np.ndarray
    joint_damping: np.ndarray
    backend: str
    kernel: vdm_kernel.KernelModel
    kernel_tuple: tuple = ()

    @property
    def nv(self) -> int:
        return self.robot.nv

    @property
    def n_points(self) -> int:
        return len(self.point_names)


@dataclass(eq=False)
class VDMData:
    """State and work buffers of a VDM.

    Attributes:
        q, v, a: joint position (rad), velocity (rad/s) and acceleration (rad/s²) set-points.
        t: time since the start, s.
        kinetic_energy: ½ q̇ᵀ M_VDM q̇ at the start of the last step, J.
        k_p, k_d: ``(P,)`` spring gains now in use (change them with :func:`set_gains`).
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    t: float
    kinetic_energy: float
    k_p: np.ndarray
    k_d: np.ndarray
    pin_data: pin.Data
    _zero_targets: np.ndarray
    _zero_wrench: np.ndarray
    _fixed: np.ndarray
    _q_new: np.ndarray
    _v_new: np.ndarray


def _nominal_model(model: pin.Model, scale: float) -> pin.Model:
    nominal = pin.Model(model)
    for i in range(1, nominal.njoints):
        body = nominal.inertias[i]
        nominal.inertias[i] = pin.Inertia(body.mass * scale, body.lever, body.inertia * scale)
    nominal.armature = np.array(model.armature) * scale
    nominal.gravity = pin.Motion.Zero()
    return nominal


def make_vdm(
    robot: RobotModel,
    points: Sequence[str] | None = None,
    gains: VDMGains | None = None,
    options: VDMOptions | None = None,
) -> VDMModel:
    """Build the VDM of ``robot``.

    Args:
        robot: the robot model.
        points: spring points (any subset of ``robot.point_names``); default the points of
            interest the robot has (the ten).
        gains, options: default :class:`VDMGains` / :class:`VDMOptions`.
    """
    gains = gains or VDMGains()
    options = options or VDMOptions()
    if points is None:
        points = [n for n in POINTS_OF_INTEREST if n in robot.point_names]
    points = tuple(points)
    frames = list(robot.frame_ids(points))
    sides = tuple(s for s in ("l", "r") if s in robot.hands)
    frames += [robot.hands[s].wrist_frame_id for s in sides]
    pm = robot.pin_model
    joint = np.array([pm.frames[f].parentJoint - 1 for f in frames], dtype=np.int64)
    # Offsets in the parent joint frame; for points on the fixed base (joint -1) the universe
    # placement of the parent joint is the identity, so the offset is the world position.
    offset = np.array([pm.frames[f].placement.translation for f in frames]).reshape(-1, 3)
    backend = options.backend
    if backend == "auto":
        backend = "numba" if numba_available() else "pinocchio"
    if backend == "numba" and not numba_available():
        raise InputError("backend 'numba' needs the numba package (pip install numba)")
    tree = extract_tree(pm, options.inertia_scale, gravity=False)
    offset = np.ascontiguousarray(offset)
    damping = options.damping_vector(robot)
    kernel = vdm_kernel.KernelModel(
        tree=tree.arrays(),
        point_joint=joint,
        point_offset=offset,
        damping=damping,
        q_min=np.ascontiguousarray(robot.q_min, dtype=float),
        q_max=np.ascontiguousarray(robot.q_max, dtype=float),
        limit_stiffness=float(options.limit_stiffness),
        limit_damping=float(options.limit_damping),
        limit_margin=float(options.limit_margin),
        alpha=float(options.alpha),
        moment_feedback=float(options.wrist_moment_feedback),
        relative=options.relative,
    )
    return VDMModel(
        robot=robot,
        point_names=points,
        wrist_sides=sides,
        gains=gains,
        options=options,
        tree=tree,
        nominal=_nominal_model(pm, options.inertia_scale),
        frame_ids=tuple(frames),
        point_joint=joint,
        point_offset=offset,
        joint_damping=damping,
        backend=backend,
        kernel=kernel,
        kernel_tuple=tuple(kernel),
    )


def make_data(model: VDMModel, q0: np.ndarray, v0: np.ndarray | None = None) -> VDMData:
    """VDM state at ``q0`` (rad) with velocity ``v0`` (default 0)."""
    nv = model.nv
    q0 = validate.array(q0, "q0 (rad)", (nv,), limit=1e3).copy()
    v0 = np.zeros(nv) if v0 is None else validate.array(v0, "v0 (rad/s)", (nv,), limit=1e4).copy()
    k_p, k_d = model.gains.spring_gains(model.point_names)
    p, k = model.n_points, len(model.wrist_sides)
    return VDMData(
        q=q0,
        v=v0,
        a=np.zeros(nv),
        t=0.0,
        kinetic_energy=0.0,
        k_p=k_p,
        k_d=k_d,
        pin_data=model.nominal.createData(),
        _zero_targets=np.zeros((p, 3)),
        _zero_wrench=np.zeros((k, 6)),
        _fixed=np.zeros((p, 3)),
        _q_new=np.zeros(nv),
        _v_new=np.zeros(nv),
    )


def set_gains(
    model: VDMModel, data: VDMData, k_p: np.ndarray | float, k_d: np.ndarray | float
) -> None:
    """Change the spring gains (``(P,)`` arrays or scalars, N/m and N·s/m), e.g. a gain blend."""
    data.k_p, data.k_d = spring_gain_arrays(k_p, k_d, model.n_points)


def blend_gains(
    start: VDMGains, end: VDMGains, names: Sequence[str], s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Spring gains blended from ``start`` (s = 0) to ``end`` (s = 1) with a smooth step.

    Returns ``(k_p (P,), k_d (P,))`` for the points ``names`` (docs/method.md §8: stiff reach gains
    blended to the soft hold gains at grasp onset).
    """
    return blend_gain_arrays(*start.spring_gains(names), *end.spring_gains(names), s)


def _inputs(
    model: VDMModel,
    data: VDMData,
    p_d: np.ndarray,
    v_d: np.ndarray | None,
    wrist_wrench: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p_d = np.ascontiguousarray(p_d, dtype=float)
    if p_d.shape != (model.n_points, 3):
        raise InputError(
            f"VDM targets must be ({model.n_points}, 3) for points "
            f"{model.point_names}, got {p_d.shape}"
        )
    v_d = data._zero_targets if v_d is None else np.ascontiguousarray(v_d, dtype=float)
    if wrist_wrench is None or not model.wrist_sides:
        wrench = data._zero_wrench
    else:
        wrench = np.ascontiguousarray(wrist_wrench, dtype=float)
        if wrench.shape != data._zero_wrench.shape:
            raise InputError(
                f"wrist wrench must be {data._zero_wrench.shape} for hands "
                f"{model.wrist_sides}, got {wrench.shape}"
            )
    return p_d, v_d, wrench


def point_states(model: VDMModel, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(P + K, 3)`` m and velocities ``(P + K, 3)`` m/s of the VDM's spring points
    then wrist points at (q, v) (numba backend; Pinocchio otherwise)."""
    n_all = len(model.frame_ids)
    if model.backend == "numba":
        pos, vel = np.empty((n_all, 3)), np.empty((n_all, 3))
        vdm_kernel.point_states(
            model.kernel_tuple, np.asarray(q, float), np.asarray(v, float), pos, vel
        )
        return pos, vel
    pm = model.nominal
    pd = pm.createData()
    pin.computeJointJacobians(pm, pd, np.asarray(q, float))
    pin.updateFramePlacements(pm, pd)
    pos = np.array([pd.oMf[f].translation for f in model.frame_ids])
    vel = np.array(
        [pin.getFrameJacobian(pm, pd, f, pin.LOCAL_WORLD_ALIGNED)[:3] @ v for f in model.frame_ids]
    )
    return pos, vel


def _fixed_forces(
    model: VDMModel,
    data: VDMData,
    p_d: np.ndarray,
    v_d: np.ndarray,
    q_enc: np.ndarray,
    v_enc: np.ndarray,
) -> None:
    pos, vel = point_states(model, q_enc, v_enc)
    p = model.n_points
    rel = model.options.relative
    data._fixed[:] = data.k_p[:, None] * (p_d - pos[:p]) - data.k_d[:, None] * (vel[:p] - rel * v_d)


def vdm_step(
    model: VDMModel,
    data: VDMData,
    p_d: np.ndarray,
    v_d: np.ndarray | None = None,
    wrist_wrench: np.ndarray | None = None,
    q_enc: np.ndarray | None = None,
    v_enc: np.ndarray | None = None,
) -> None:
    """Advance the VDM by one period ``dt`` (targets and wrenches held over the step).

    Args:
        p_d: ``(P, 3)`` target positions of the spring points, m.
        v_d: ``(P, 3)`` target velocities, m/s (used by the ``"relative"`` damper).
        wrist_wrench: ``(K, 6)`` force (N) and moment about the wrist point (N·m) that the
            environment exerts on each hand of ``model.wrist_sides``, world frame.
        q_enc, v_enc: encoder angles / velocities (needed when ``spring_state == "encoder"``).
    Raises:
        DivergenceError: non-finite state or kinetic energy above ``max_kinetic_energy``.
    """
    p_d, v_d, wrench = _inputs(model, data, p_d, v_d, wrist_wrench)
    opts = model.options
    fixed = opts.spring_state == "encoder"
    if fixed:
        if q_enc is None:
            raise InputError("spring_state 'encoder' needs q_enc (and v_enc) at every step")
        _fixed_forces(model, data, p_d, v_d, q_enc, np.zeros(model.nv) if v_enc is None else v_enc)
    inputs = (p_d, v_d, data.k_p, data.k_d, fixed, data._fixed, wrench)  # KernelInputs order
    if model.backend == "numba":
        energy = vdm_kernel.vdm_rk4(
            model.kernel_tuple, data.q, data.v, opts.dt, inputs, data._q_new, data._v_new, data.a
        )
    else:
        energy = _rk4_reference(model, data, inputs)
    finish_step(model, data, energy)


def kernel_inputs(
    model: VDMModel, data: VDMData, p_d: np.ndarray, v_d: np.ndarray | None, wrist_wrench
) -> tuple:
    """The checked inputs of one step as :func:`vdm_kernel.vdm_rk4` takes them (KernelInputs
    order), springs evaluated on the VDM state (``spring_state == "vdm"``); arguments as
    :func:`vdm_step`. For a caller that runs the compiled RK4 inside its own kernel, then
    :func:`finish_step`."""
    p_d, v_d, wrench = _inputs(model, data, p_d, v_d, wrist_wrench)
    return (p_d, v_d, data.k_p, data.k_d, False, data._fixed, wrench)


def finish_step(model: VDMModel, data: VDMData, energy: float) -> None:
    """Close a step whose RK4 wrote ``data._q_new``, ``data._v_new`` and ``data.a`` (``energy``:
    its return value): advance the time, check for divergence, make the new state current.

    Raises:
        DivergenceError: non-finite state or kinetic energy above ``max_kinetic_energy``.
    """
    data.t += model.options.dt
    if not energy <= model.options.max_kinetic_energy:
        _diverged(model, data, energy)
    data.q, data._q_new = data._q_new, data.q
    data.v, data._v_new = data._v_new, data.v
    data.kinetic_energy = energy


def _diverged(model: VDMModel, data: VDMData, energy: float) -> None:
    from eigenmotion.control.divergence import diverged_joint

    joint = diverged_joint(model, data._q_new, data._v_new)
    if not (
        np.isfinite(energy)
        and np.all(np.isfinite(data._q_new))
        and np.all(np.isfinite(data._v_new))
    ):
        raise DivergenceError(
            f"VDM diverged at t = {data.t:.4f} s: non-finite joint state at {joint} (check the "
            f"gains, the time step dt = {model.options.dt} s, the targets and the joint's "
            "inertia, limits and armature)"
        )
    raise DivergenceError(
        f"VDM diverged at t = {data.t:.4f} s: kinetic energy {energy:.3g} J exceeds "
        f"max_kinetic_energy = {model.options.max_kinetic_energy:g} J, mostly in {joint}"
    )


def vdm_dynamics(
    model: VDMModel,
    data: VDMData,
    q: np.ndarray,
    v: np.ndarray,
    p_d: np.ndarray,
    v_d: np.ndarray | None = None,
    wrist_wrench: np.ndarray | None = None,
    backend: str | None = None,
) -> tuple[np.ndarray, float]:
    """Joint accelerations ``(nv,)`` rad/s² of eq. (9) at (q, v) and the kinetic energy, J.

    Uses the data's current gains; ``backend`` overrides the model's (``"numba"`` or
    ``"pinocchio"``), so tests can compare the two.
    """
    p_d, v_d, wrench = _inputs(model, data, p_d, v_d, wrist_wrench)
    inputs = (p_d, v_d, data.k_p, data.k_d, False, data._fixed, wrench)  # KernelInputs order
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if (backend or model.backend) == "numba":
        qdd = np.empty(model.nv)
        energy = vdm_kernel.vdm_rhs(model.kernel_tuple, q, v, inputs, qdd)
        return qdd, float(energy)
    return _rhs_reference(model, data, q, v, inputs)


def limit_torque(model: VDMModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """τ_v of docs/method.md §7 step 5, ``(nv,)`` N·m."""
    g = model.options
    upper = model.robot.q_max - g.limit_margin
    lower = model.robot.q_min + g.limit_margin
    tau = np.zeros(model.nv)
    hi, lo = q > upper, q < lower
    tau[hi] = -g.limit_stiffness * (q[hi] - upper[hi]) - g.limit_damping * v[hi]
    tau[lo] = -g.limit_stiffness * (q[lo] - lower[lo]) - g.limit_damping * v[lo]
    return tau


def _rhs_reference(
    model: VDMModel,
    data: VDMData,
    q: np.ndarray,
    v: np.ndarray,
    inputs: tuple,
) -> tuple[np.ndarray, float]:
    """Eq. (9) with Pinocchio (CRBA, non-linear effects, frame Jacobians): the reference."""
    pm, pd = model.nominal, data.pin_data
    pin.computeJointJacobians(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    p_d, v_d, k_p, k_d, fixed, f_fixed, wrench = inputs
    rel, alpha = model.options.relative, model.options.alpha
    tau = -model.joint_damping * v + limit_torque(model, q, v)
    p = model.n_points
    for j, f in enumerate(model.frame_ids):
        jac = pin.getFrameJacobian(pm, pd, f, pin.LOCAL_WORLD_ALIGNED)
        if j >= p:  # eq. (12): a wrist point
            w = alpha * wrench[j - p]
            tau += jac[:3].T @ w[:3]
            tau += model.options.wrist_moment_feedback * (jac[3:].T @ w[3:])
        elif fixed:
            tau += jac[:3].T @ f_fixed[j]
        else:  # eq. (11)
            pos = pd.oMf[f].translation
            force = k_p[j] * (p_d[j] - pos) - k_d[j] * (jac[:3] @ v - rel * v_d[j])
            tau += jac[:3].T @ force
    mass = pin.crba(pm, pd, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    nle = pin.nonLinearEffects(pm, pd, q, v)
    return np.linalg.solve(mass, tau - nle), float(0.5 * v @ mass @ v)


def _rk4_reference(model: VDMModel, data: VDMData, inputs: tuple) -> float:
    dt = model.options.dt
    q, v = data.q, data.v
    k1, energy = _rhs_reference(model, data, q, v, inputs)
    v2 = v + 0.5 * dt * k1
    k2, _ = _rhs_reference(model, data, q + 0.5 * dt * v, v2, inputs)
    v3 = v + 0.5 * dt * k2
    k3, _ = _rhs_reference(model, data, q + 0.5 * dt * v2, v3, inputs)
    v4 = v + dt * k3
    k4, _ = _rhs_reference(model, data, q + dt * v3, v4, inputs)
    data.a[:] = (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    data._q_new[:] = q + dt * (v + 2 * v2 + 2 * v3 + v4) / 6.0
    data._v_new[:] = v + dt * data.a
    ok = np.all(np.isfinite(data._q_new)) and np.all(np.isfinite(data._v_new))
    return energy if ok else float("nan")


def kinetic_energy(model: VDMModel, q: np.ndarray, v: np.ndarray) -> float:
    """½ vᵀ M_VDM(q) v, J."""
    pd = model.nominal.createData()
    mass = pin.crba(model.nominal, pd, np.asarray(q, float))
    mass = np.triu(mass) + np.triu(mass, 1).T
    return float(0.5 * v @ mass @ v)
