"""The simulated robot: MuJoCo with gravity and contacts, stiff independent joint servos and wrist
force/torque sensors (docs/method.md §7 step 6).

Each joint is an independent PD position servo tracking the VDM set-points,

    τ_i = K_s (q_d,i − q_i) + D_s (q̇_d,i − q̇_i) + g_i(q)   (gravity feed-forward optional),

with per-joint gains K_s, D_s from the robot config (``[joints.servo]``; 400 N·m/rad and
15 N·m·s/rad by default) unless :class:`ServoGains` sets one pair for every joint. The position and
velocity feedback are MuJoCo actuators (so the ``implicitfast`` integrator treats the servo damping
implicitly); the velocity feed-forward D_s q̇_d and the gravity feed-forward g(q) (the robot model,
measured angles) are applied as joint forces. The whole command respects the joint's effort
limit τ_max: the feed-forward is clipped so that feedback + feed-forward stays within ±τ_max
(clipping the feedback alone, as a force range on the actuator would, breaks the cancellation of
D_s q̇_d and −D_s q̇ on a fast light joint and loses it).

Wrist F/T: MuJoCo's force and torque sensors at the wrist sites give the wrench the forearm exerts
on the hand (site frame). The plant turns that into the wrench the *environment* exerts on the
hand, world frame, moment about the wrist point:

    w_env = w_hand(q, q̇, q̈) − w_sensor − bias,

where w_hand is the wrench the hand needs for its own weight and motion (RNEA of the hand body:
``"dynamic"`` compensation, or its weight only: ``"static"``), and ``bias`` is a sensor offset
removed by :meth:`Plant.tare` (a simulated offset can be set with ``PlantParams.sensor_bias``).
The joint accelerations come from the simulator (on hardware they would be filtered encoder
differences).

The per-step work (feed-forward, compensation, the sensor wrench in world axes) runs in the
compiled kernels of :mod:`eigenmotion.sim.plant_kernel` on the robot's tree, which match
Pinocchio to rounding; :func:`eigenmotion.sim.control_step.control_step` also runs them inside the
VDM's compiled step, and with them the physics step (:mod:`eigenmotion.sim.raw_step`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.mjspec import palm_geom_name
from eigenmotion.robot.model import RobotModel
from eigenmotion.robot.scene import build_scene
from eigenmotion.robot.tree import extract_tree
from eigenmotion.sim.contact_kernel import (
    after_physics_step,
    contact_index,
    palm_forces,
    record_row,
)
from eigenmotion.sim.plant_kernel import (
    COMPENSATION,
    buffer_size,
    environment_wrenches,
    pack,
    palm_levers,
    servo_command,
    wrist_wrenches,
)
from eigenmotion.sim.plant_params import FT_NOISE_LEVER, PlantParams, ServoGains
from eigenmotion.sim.raw_step import physics_inputs, physics_step
from eigenmotion.sim.world import TaskWorld

__all__ = ["FT_NOISE_LEVER", "Plant", "PlantParams", "ServoGains", "started_plant"]


class Plant:
    """MuJoCo simulation of the robot in the task scene.

    Args:
        robot: the robot model (MJCF-described, with hands and wrist F/T sensors for the F/T
            readings).
        params: plant options.
        world: the ball, stand and physics options of the scene (default :class:`TaskWorld`),
            completed for the robot (:meth:`TaskWorld.for_robot`).
    """

    def __init__(
        self, robot: RobotModel, params: PlantParams | None = None, world: TaskWorld | None = None
    ) -> None:
        self.robot = robot
        self.params = params or PlantParams()
        self.world = (world or TaskWorld()).for_robot(robot)
        self.model = build_scene(robot, self.world.ball, self.world.scene)
        self.data = mujoco.MjData(self.model)
        m = self.model
        cones = {
            "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC,
            "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL,
        }
        if self.params.friction_cone not in cones or not self.params.impratio >= 1:
            raise InputError("friction_cone must be 'elliptic' or 'pyramidal', impratio >= 1")
        m.opt.cone = cones[self.params.friction_cone]
        m.opt.impratio = self.params.impratio
        m.opt.noslip_iterations = self.params.noslip_iterations
        jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
        if min(jid) < 0:
            raise InputError("the scene lacks some robot joints")
        self._qadr = np.array([m.jnt_qposadr[j] for j in jid])
        self._vadr = np.array([m.jnt_dofadr[j] for j in jid])
        self._act = np.array(
            [
                mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"servo_{n}")
                for n in robot.joint_names
            ]
        )
        gains = self.params.servo
        self.k_p = np.array(robot.servo_kp if gains.k_p is None else np.full(robot.nv, gains.k_p))
        self.k_d = np.array(robot.servo_kd if gains.k_d is None else np.full(robot.nv, gains.k_d))
        m.actuator_gainprm[self._act, 0] = self.k_p
        m.actuator_biasprm[self._act, 1] = -self.k_p
        m.actuator_biasprm[self._act, 2] = -self.k_d
        self.effort_limit = np.array(robot.effort_limit, dtype=float)
        ball_joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ball_free")
        self._ball_qadr = int(m.jnt_qposadr[ball_joint])
        self._ball_vadr = int(m.jnt_dofadr[ball_joint])
        self.ball_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
        self.ball_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball_geom")
        self.sides = tuple(s for s in ("l", "r") if s in robot.hands)
        # the palm forces summed since the grip window opened (K), the last step's (K) and the
        # number of physics steps summed (mean_palm_normal_forces)
        self._grip = np.zeros(2 * len(self.sides) + 1)
        self._sensors = []
        self.palm_geoms: dict[str, int] = {}
        for side in self.sides:
            hand = robot.hands[side]
            f_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, hand.force_sensor)
            t_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, hand.torque_sensor)
            if f_id < 0 or t_id < 0:
                raise InputError(
                    f"the robot MJCF lacks the {side} wrist sensors "
                    f"{hand.force_sensor!r} / {hand.torque_sensor!r}"
                )
            self._sensors.append((int(m.sensor_adr[f_id]), int(m.sensor_adr[t_id])))
            palm = palm_geom_name(robot, side)
            self.palm_geoms[side] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, palm)
            if self.palm_geoms[side] < 0:
                raise InputError(f"the scene has no palm geom {palm!r} for hand {side!r}")
        pm = robot.pin_model
        self._pin_data = pm.createData()
        self._hand_joint = [
            pm.frames[robot.hands[s].wrist_frame_id].parentJoint for s in self.sides
        ]
        self._wrist_frame = [robot.hands[s].wrist_frame_id for s in self.sides]
        bias = np.asarray(self.params.sensor_bias, dtype=float)
        self._raw_bias = (
            bias.reshape(len(self.sides), 6) if bias.size else np.zeros((len(self.sides), 6))
        )
        self._sensor_index = np.array(
            [[fa + i for i in range(3)] + [ta + i for i in range(3)] for fa, ta in self._sensors],
            dtype=np.int64,
        ).reshape(len(self.sides), 6)
        self._noise_sigma = self.params.noise_sigma()
        self._noisy = bool(np.any(self._noise_sigma > 0))
        self._rng = np.random.default_rng(self.params.ft_seed)
        # one mutable buffer for the kernels: the measured q, q̇, q̈ (see :meth:`step`), the
        # tared bias and the current F/T noise
        k, nv = len(self.sides), robot.nv
        self._buffer = np.zeros(buffer_size(nv, k))
        self._state = self._buffer[: 3 * nv].reshape(3, nv)
        self._q_meas, self._v_meas, self._a_meas = self._state
        self.bias = self._buffer[3 * nv : 3 * nv + 6 * k].reshape(k, 6)
        self._noise = self._buffer[3 * nv + 6 * k : 3 * nv + 12 * k].reshape(k, 6)
        self._ball_rest = np.array(self.world.ball.position, dtype=float)
        self._compiled(robot)

    def _compiled(self, robot: RobotModel) -> None:
        """What the compiled per-step kernels (:mod:`eigenmotion.sim.plant_kernel`) take."""
        pm, d, gains = robot.pin_model, self.data, self.params.servo
        tree = extract_tree(pm, 1.0, gravity=True)
        # MuJoCo's arrays as NumPy views (their buffers live as long as ``self.data``); the
        # contact list follows d.ncon (its field views do not: taken after each step)
        self._qpos, self._qacc, self._sensordata = d.qpos, d.qacc, d.sensordata
        self._contacts = d.contact
        self._mj = (d.qpos, d.qvel, d.ctrl, d.qfrc_applied)
        limit = np.ascontiguousarray(self.effort_limit)
        flags = [gains.velocity_feedforward, gains.gravity_feedforward, np.any(np.isfinite(limit))]
        self._zero_v = np.zeros(robot.nv)
        palms = [self.palm_geoms[s] for s in self.sides]
        self._contact_index = contact_index(self.model.ngeom, self.ball_geom, palms, self._vadr)
        self._pyramidal = self.model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
        self._no_dims = np.zeros(0, dtype=np.int32)
        self._no_grip = np.zeros(0)
        frames = [pm.frames[f] for f in self._wrist_frame]
        wrist = (
            np.array([f.parentJoint - 1 for f in frames], dtype=np.int64),
            np.array([f.placement.translation for f in frames]).reshape(-1, 3),
            np.array([f.placement.rotation for f in frames]).reshape(-1, 3, 3),
        )
        names = [f"{s}_{p}" for s in self.sides for p in ("thumb", "pinky", "wrist")]
        levers = (np.zeros(0, dtype=np.int64), np.zeros((0, 3)))
        self._has_levers = all(n in robot.point_names for n in names) and bool(self.sides)
        if self._has_levers:
            lever = [pm.frames[f] for f in robot.frame_ids(names)]
            levers = (
                np.array([f.parentJoint - 1 for f in lever], dtype=np.int64),
                np.array([f.placement.translation for f in lever]),
            )
        self._fixed = pack(
            tree,
            np.array([self._qadr, self._vadr, self._act]),
            np.array([self.k_p, self.k_d, limit], dtype=float),
            np.array(flags),
            wrist,
            (self._sensor_index, self._raw_bias),
            levers,
            COMPENSATION[self.params.ft_compensation],
            self._noisy,
            self.params.substeps,
        )
        self._servo_inputs = (*self._fixed, self._buffer, self._mj)
        self._physics = physics_inputs(self.model, d, self.sides, self._vadr, self._grip)

    # -- state ---------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self.data.time)

    @property
    def dt(self) -> float:
        """Control period (physics step × substeps), s."""
        return self.model.opt.timestep * self.params.substeps

    def reset(self, q0: np.ndarray, ball_position: np.ndarray | None = None) -> None:
        """Put the robot at rest at ``q0`` (rad) and the ball at rest at ``ball_position``."""
        mujoco.mj_resetData(self.model, self.data)
        d = self.data
        d.qpos[self._qadr] = q0
        d.ctrl[self._act] = q0
        pos = self._ball_rest if ball_position is None else np.asarray(ball_position, float)
        d.qpos[self._ball_qadr : self._ball_qadr + 3] = pos
        d.qpos[self._ball_qadr + 3 : self._ball_qadr + 7] = (1.0, 0.0, 0.0, 0.0)
        mujoco.mj_forward(self.model, d)
        self._q_meas[:] = q0
        self._v_meas[:] = 0.0
        self._a_meas[:] = d.qacc[self._vadr]
        self._clear_grip_window()

    def encoders(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles ``(nv,)`` rad and velocities ``(nv,)`` rad/s now."""
        return self.data.qpos[self._qadr].copy(), self.data.qvel[self._vadr].copy()

    def ball_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Ball centre ``(3,)`` m and orientation quaternion ``(4,)`` (w, x, y, z)."""
        a = self._ball_qadr
        return self.data.qpos[a : a + 3].copy(), self.data.qpos[a + 3 : a + 7].copy()

    def ball_velocity(self) -> np.ndarray:
        """Ball linear velocity ``(3,)`` m/s (world)."""
        return self.data.qvel[self._ball_vadr : self._ball_vadr + 3].copy()

    # -- stepping ------------------------------------------------------------------------------
    def step(self, q_des: np.ndarray, v_des: np.ndarray | None = None) -> None:
        """Apply the servo set-points ``q_des`` (rad), ``v_des`` (rad/s) for one control period.

        After the call, :meth:`wrist_wrenches` refers to the state at the start of the last
        physics step (when MuJoCo evaluated its sensors).
        """
        q_des = self._set_point(q_des, "q_des (rad)")
        feedforward = v_des is not None
        v_des = self._set_point(v_des, "v_des (rad/s)") if feedforward else self._zero_v
        self._physics_steps(self.params.substeps, q_des, v_des, feedforward)

    def _physics_steps(
        self, n: int, q_des: np.ndarray, v_des: np.ndarray, feedforward: bool
    ) -> None:
        """``n`` physics steps, each after the servo command on the set-points."""
        fixed, mj = self._fixed, self._mj
        for _ in range(n):
            servo_command(fixed[0], fixed[1], self._buffer, mj, q_des, v_des, feedforward)
            self.physics_step()

    @property
    def servo_inputs(self) -> tuple:
        """``(fdata, idata, mdata, mj)``: what :func:`~eigenmotion.sim.plant_kernel.servo_command`
        takes besides the set-points (for a caller that runs it inside its own compiled step,
        then :meth:`physics_step`)."""
        return self._servo_inputs

    def _set_point(self, x: np.ndarray, name: str) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=float)
        if x.shape != self._zero_v.shape:
            raise InputError(f"{name} must be ({len(self._zero_v)},), got {x.shape}")
        return x

    def physics_step(self) -> None:
        """One MuJoCo step with the servo command already in place (what :meth:`step` does after
        writing it): the measured acceleration, the palm forces of the grip metric
        (:meth:`mean_palm_normal_forces`) and the next F/T noise draw follow it (compiled:
        :func:`~eigenmotion.sim.raw_step.physics_step`, then :meth:`after_step`)."""
        status = physics_step(self._physics, self._buffer)
        if status or self._noisy:
            self.after_step(status)

    @property
    def physics_inputs(self) -> tuple:
        """What :func:`~eigenmotion.sim.raw_step.physics_step` takes besides the kernels'
        buffer (for a caller that runs it inside its own compiled step, then
        :meth:`after_period` when it returns non-zero or :attr:`noisy`)."""
        return self._physics

    @property
    def noisy(self) -> bool:
        """Whether the F/T readings are noisy (a draw after every physics step)."""
        return self._noisy

    def after_step(self, status: int) -> None:
        """What follows :func:`~eigenmotion.sim.raw_step.physics_step` returning ``status``:
        (2) ``mujoco.mj_step``, (1, 2) the accelerations and palm forces from MuJoCo's contact
        arrays, then the next F/T noise draw."""
        d = self.data
        if status == 2:
            mujoco.mj_step(self.model, d)
        if status:
            contact = self._contacts
            dims = contact.dim if self._pyramidal else self._no_dims
            after_physics_step(
                self._contact_index, self._qacc, self._a_meas, contact.geom,
                contact.efc_address, dims, d.efc_force, self._pyramidal, self._grip,
            )  # fmt: skip
        if self._noisy:
            self._draw_noise()

    def _draw_noise(self) -> None:
        self._noise[:] = self._rng.standard_normal(self._noise.shape) * self._noise_sigma

    def after_period(self, status: int, done: int, q_des: np.ndarray, v_des: np.ndarray) -> None:
        """Finish a control period whose compiled call (:func:`~eigenmotion.sim.control_step.
        servo_steps`) ran ``done`` of its :attr:`PlantParams.substeps` physics steps on the
        set-points ``q_des``, ``v_des`` (rad, rad/s) and stopped with ``status``: the last step's
        :meth:`after_step` (``status`` 1; 2: that step is run here), the F/T noise draws of the
        steps done, then the period's remaining steps as :meth:`step` runs them."""
        if status:
            self.after_step(status)  # (its own noise draw)
            done += status == 2
        if self._noisy:
            for _ in range(done - (status != 0)):
                self._draw_noise()
        self._physics_steps(self.params.substeps - done, q_des, v_des, True)

    def servo_feedback(self, q: np.ndarray, v: np.ndarray, q_des: np.ndarray) -> np.ndarray:
        """The servo feedback K_s (q_d − q) − D_s q̇ ``(nv,)`` N·m (the actuators' force)."""
        return self.k_p * (np.asarray(q_des, dtype=float) - q) - self.k_d * v

    def joint_command(self) -> np.ndarray:
        """The whole servo command ``(nv,)`` N·m of the last physics step (actuator force +
        feed-forward)."""
        return self.data.actuator_force[self._act] + self.data.qfrc_applied[self._vadr]

    # -- sensing -------------------------------------------------------------------------------
    def raw_wrist_readings(self) -> np.ndarray:
        """Raw F/T readings ``(K, 6)`` (force N, torque N·m) in each wrist site frame, including
        the simulated sensor bias and noise (one draw per physics step)."""
        out = self.data.sensordata[self._sensor_index]  # (K, 6), one gather
        out += self._raw_bias
        if self._noisy:
            out += self._noise
        return out

    def _wrenches(self, mode: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Hand compensation ``(K, 6)`` (``mode``), bias-corrected sensor wrench ``(K, 6)``
        (world, moments about the wrist points) and wrist rotations ``(K, 3, 3)`` at the
        measured state: one compiled pass (:func:`~eigenmotion.sim.plant_kernel.wrist_wrenches`)."""
        k = len(self.sides)
        hand, measured, rot = np.empty((k, 6)), np.empty((k, 6)), np.empty((k, 3, 3))
        fdata, idata = self._fixed
        wrist_wrenches(
            fdata, idata, self._buffer, self._sensordata, COMPENSATION[mode], hand, measured, rot
        )
        return hand, measured, rot

    def hand_wrenches(self, mode: str | None = None) -> np.ndarray:
        """Wrench ``(K, 6)`` the forearm must exert on each free hand for its weight (and motion),
        world frame, moment about the wrist point (the compensation term)."""
        return self._wrenches(mode or self.params.ft_compensation)[0]

    def measured_wrenches(self) -> np.ndarray:
        """Sensor wrench ``(K, 6)`` (forearm on hand) in the world frame about the wrist point,
        bias-corrected by :meth:`tare` but not compensated for the hand's weight."""
        return self._wrenches("none")[1]

    def wrist_wrenches(self, payload: float | None = None) -> np.ndarray:
        """Wrench ``(K, 6)`` the environment exerts on each hand: force (N) and moment about the
        wrist point (N·m), world frame, hand weight/dynamics and sensor bias removed; with
        ``payload`` N (>= 0), also a held object's weight: a downward force of ``payload`` N at
        each palm centre (:meth:`palm_levers`, encoder angles now)."""
        out = np.empty((len(self.sides), 6))
        fdata, idata = self._fixed
        environment_wrenches(
            fdata,
            idata,
            self._buffer,
            self._sensordata,
            self._qpos,
            self.payload_share(payload),
            out,
        )
        return out

    def payload_share(self, payload: float | None) -> float:
        """``payload`` N (>= 0) as the compiled wrist wrenches take it: -1 for none."""
        if payload is None:
            return -1.0
        self._levers()
        share = float(payload)
        if not share >= 0:
            raise InputError(f"payload must be >= 0 N, got {payload}")
        return share

    @property
    def sensor_data(self) -> np.ndarray:
        """MuJoCo's sensor data (a view), as the compiled wrist wrenches read it."""
        return self._sensordata

    def _levers(self) -> None:
        if not self._has_levers:
            raise InputError("the robot lacks the thumb, pinky and wrist points of its hands")

    def palm_levers(self) -> np.ndarray:
        """Palm centre (thumb + pinky)/2 − wrist point ``(K, 3)`` m of each hand at the encoder
        angles now (the lever of a force at the palm about the wrist point)."""
        self._levers()
        out = np.empty((len(self.sides), 3))
        palm_levers(*self._fixed, self._buffer, self._qpos[self._qadr], out)
        return out

    def tare(self, n_steps: int = 50, q_hold: np.ndarray | None = None) -> np.ndarray:
        """Estimate the sensor bias with the hands free: hold ``q_hold`` (default the current
        angles) for ``n_steps`` control steps, average the compensated residual in the site frame
        and store it as :attr:`bias`. Returns the bias ``(K, 6)``."""
        q_hold = self.encoders()[0] if q_hold is None else np.asarray(q_hold, dtype=float)
        self.bias[:] = 0.0
        acc = np.zeros_like(self.bias)
        for _ in range(n_steps):
            self.step(q_hold, np.zeros(self.robot.nv))
            hand, measured, rot = self._wrenches(self.params.ft_compensation)
            residual = measured - hand
            for k in range(len(self.sides)):
                acc[k, :3] += rot[k].T @ residual[k, :3]
                acc[k, 3:] += rot[k].T @ residual[k, 3:]
        self.bias[:] = acc / n_steps
        self._clear_grip_window()
        return self.bias.copy()

    def contact_force_on_hand(self, side: str, other_geom: int | None = None) -> np.ndarray:
        """Total contact force ``(3,)`` N (world) on the palm of ``side`` from ``other_geom``
        (default the ball), from ``mujoco.mj_contactForce`` (an independent check of the F/T)."""
        palm = self.palm_geoms[side]
        other = self.ball_geom if other_geom is None else other_geom
        total = np.zeros(3)
        result = np.zeros(6)
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            if {int(c.geom1), int(c.geom2)} != {palm, other}:
                continue
            mujoco.mj_contactForce(self.model, d, i, result)
            force = c.frame.reshape(3, 3).T @ result[:3]  # on geom2, from geom1
            total += force if int(c.geom2) == palm else -force
        return total

    def mean_palm_normal_forces(self) -> np.ndarray:
        """Mean of :meth:`palm_normal_forces` over the physics steps since the last call (or
        the reset or tare), ``(K,)`` N: the grip a force sensor of that bandwidth reports. MuJoCo's
        soft contact between a ball and two stiff palms can alternate step to step by several N
        around its mean while a palm slips about its normal (docs/method.md §7.6); the mean over
        a few steps is the physical squeeze."""
        k, n = len(self.sides), self._grip[-1]
        if n == 0:
            return self.palm_normal_forces()
        out = self._grip[:k] / n
        self._clear_grip_window()
        return out

    def _clear_grip_window(self) -> None:
        self._grip[:] = 0.0

    def palm_normal_forces(self, out: np.ndarray | None = None) -> np.ndarray:
        """Normal contact force ``(K,)`` N of the ball on each palm (MuJoCo's contact solution,
        the first component of ``mj_contactForce``, from its contact arrays:
        :mod:`eigenmotion.sim.contact_kernel`; ground truth for the grip metric, not available
        to the controller),
        written into ``out`` when given."""
        out = np.zeros(len(self.sides)) if out is None else out
        d = self.data
        contact = self._contacts
        dims = contact.dim if self._pyramidal else self._no_dims
        palm_forces(
            self._contact_index, contact.geom, contact.efc_address, dims, d.efc_force,
            self._pyramidal, out,
        )  # fmt: skip
        return out

    def record(
        self,
        q: np.ndarray,
        ball_position: np.ndarray,
        ball_quat: np.ndarray,
        grip: np.ndarray | None = None,
    ) -> None:
        """Copy the joint angles ``(nv,)`` rad, the ball centre ``(3,)`` m and its orientation
        ``(4,)`` (w, x, y, z) now into the given arrays (a log row), and with ``grip``, the
        :meth:`mean_palm_normal_forces` ``(K,)`` N into it (one compiled call)."""
        row = self._no_grip if grip is None else grip
        args = (self._qpos, self._qadr, self._ball_qadr, self._grip)
        if not record_row(*args, q, ball_position, ball_quat, row):  # an empty window
            row[:] = self.palm_normal_forces()

    @property
    def record_inputs(self) -> tuple[np.ndarray, int]:
        """``(qadr (nv,), the ball's qpos address)``: where :meth:`record` reads ``qpos`` (for a
        caller logging with :func:`~eigenmotion.sim.contact_kernel.record_row` itself)."""
        return self._qadr, self._ball_qadr

    def ball_contact_sides(self) -> set[str]:
        """The hands whose palm touches the ball now."""
        touching = set()
        d = self.data
        for i in range(d.ncon):
            pair = {int(d.contact[i].geom1), int(d.contact[i].geom2)}
            for side, palm in self.palm_geoms.items():
                if pair == {palm, self.ball_geom}:
                    touching.add(side)
        return touching


def started_plant(
    robot: RobotModel,
    params: PlantParams,
    world: TaskWorld,
    q0: np.ndarray,
    tare_steps: int,
    control_dt: float,
) -> Plant:
    """A plant holding ``q0`` with its F/T sensors tared (``tare_steps`` steps), after checking
    that the controller's time step ``control_dt`` s is the plant's."""
    plant = Plant(robot, params, world)
    plant.reset(q0)
    plant.tare(tare_steps, q0)
    if abs(plant.dt - control_dt) > 1e-12:
        raise InputError(
            f"VDM dt {control_dt} s differs from the plant's control period {plant.dt} s (scene "
            f"timestep {plant.model.opt.timestep} s × PlantParams.substeps {plant.params.substeps})"
        )
    return plant
