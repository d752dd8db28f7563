"""The simulated robot: MuJoCo with gravity and contacts, stiff independent joint servos and wrist
force/torque sensors (docs/method.md §7 step 6).

Each joint is an independent PD position servo tracking the VDM set-points,

    τ_i = K_s (q_d,i − q_i) + D_s (q̇_d,i − q̇_i) + g_i(q)   (gravity feed-forward optional),

with K_s = 400 N·m/rad and D_s = 15 N·m·s/rad by default. The position and velocity feedback are
MuJoCo actuators (so the ``implicitfast`` integrator treats the servo damping implicitly); the
velocity feed-forward D_s q̇_d and the gravity feed-forward g(q) (Pinocchio, measured angles) are
applied as joint forces.

Wrist F/T: MuJoCo's force and torque sensors at the wrist sites give the wrench the forearm exerts
on the hand (site frame). The plant turns that into the wrench the *environment* exerts on the
hand, world frame, moment about the wrist point:

    w_env = w_hand(q, q̇, q̈) − w_sensor − bias,

where w_hand is the wrench the hand needs for its own weight and motion (Pinocchio RNEA of the
hand body: ``"dynamic"`` compensation, or its weight only: ``"static"``), and ``bias`` is a
sensor offset removed by :meth:`Plant.tare` (a simulated offset can be set with
``PlantParams.sensor_bias``). The joint accelerations come from the simulator (on hardware they
would be filtered encoder differences).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from eigenmotion.errors import InputError
from eigenmotion.robot.model import RobotModel
from eigenmotion.robot.scene import build_scene
from eigenmotion.sim.world import TaskWorld


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """3-vector cross product (``np.cross`` is slow on single small vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


@dataclass(frozen=True)
class ServoGains:
    """Independent joint servo gains (docs/method.md §7 step 6).

    Attributes:
        k_p: position gain, N·m/rad; k_d: velocity gain, N·m·s/rad.
        gravity_feedforward: add g(q) of the robot model.
        velocity_feedforward: add k_d q̇_d (track the set-point velocity, not only damp).
    """

    k_p: float = 400.0
    k_d: float = 15.0
    gravity_feedforward: bool = True
    velocity_feedforward: bool = True


@dataclass(frozen=True)
class PlantParams:
    """Plant options.

    Attributes:
        servo: joint servo gains.
        substeps: physics steps per control step (2 with ``scene.timestep = 0.5 ms`` runs the
            physics at 2 kHz under a 1 kHz controller).
        ft_compensation: ``"dynamic"`` (hand weight + inertial wrench), ``"static"`` (weight
            only) or ``"none"``.
        sensor_bias: simulated constant offset ``(K, 6)`` added to the raw F/T readings (site
            frame), to exercise :meth:`Plant.tare`; zeros by default.
    """

    servo: ServoGains = field(default_factory=ServoGains)
    substeps: int = 1
    ft_compensation: str = "dynamic"
    sensor_bias: tuple[tuple[float, ...], ...] = ()

    def __post_init__(self) -> None:
        if self.ft_compensation not in ("dynamic", "static", "none"):
            raise InputError(
                f"ft_compensation must be 'dynamic', 'static' or 'none', got "
                f"{self.ft_compensation!r}"
            )
        if self.substeps < 1:
            raise InputError("substeps must be >= 1")


class Plant:
    """MuJoCo simulation of the robot in the task scene.

    Args:
        robot: the robot model (MJCF-described, with hands and wrist F/T sensors for the F/T
            readings).
        params: plant options.
        world: the ball, stand and physics options of the scene (default :class:`TaskWorld`).
    """

    def __init__(
        self, robot: RobotModel, params: PlantParams | None = None, world: TaskWorld | None = None
    ) -> None:
        self.robot = robot
        self.params = params or PlantParams()
        self.world = world or TaskWorld()
        self.model = build_scene(robot, self.world.ball, self.world.scene)
        self.data = mujoco.MjData(self.model)
        m = self.model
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
        m.actuator_gainprm[self._act, 0] = gains.k_p
        m.actuator_biasprm[self._act, 1] = -gains.k_p
        m.actuator_biasprm[self._act, 2] = -gains.k_d
        ball_joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ball_free")
        self._ball_qadr = int(m.jnt_qposadr[ball_joint])
        self._ball_vadr = int(m.jnt_dofadr[ball_joint])
        self.ball_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
        self.ball_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ball_geom")
        self.sides = tuple(s for s in ("l", "r") if s in robot.hands)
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
            self.palm_geoms[side] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, hand.palm_geom)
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
        self.bias = np.zeros((len(self.sides), 6))
        self._q_meas = np.zeros(robot.nv)
        self._v_meas = np.zeros(robot.nv)
        self._a_meas = np.zeros(robot.nv)
        self._ball_rest = np.array(self.world.ball.position, dtype=float)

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
        m, d, gains = self.model, self.data, self.params.servo
        d.ctrl[self._act] = q_des
        for _ in range(self.params.substeps):
            ff = np.zeros(self.robot.nv)
            q = d.qpos[self._qadr]
            if gains.velocity_feedforward and v_des is not None:
                ff += gains.k_d * np.asarray(v_des, dtype=float)
            if gains.gravity_feedforward:
                ff += pin.computeGeneralizedGravity(self.robot.pin_model, self._pin_data, q)
            d.qfrc_applied[self._vadr] = ff
            self._q_meas[:] = q
            self._v_meas[:] = d.qvel[self._vadr]
            mujoco.mj_step(m, d)
            self._a_meas[:] = d.qacc[self._vadr]

    # -- sensing -------------------------------------------------------------------------------
    def raw_wrist_readings(self) -> np.ndarray:
        """Raw F/T readings ``(K, 6)`` (force N, torque N·m) in each wrist site frame, including
        the simulated sensor bias."""
        out = np.empty((len(self.sides), 6))
        for k, (fa, ta) in enumerate(self._sensors):
            out[k, :3] = self.data.sensordata[fa : fa + 3]
            out[k, 3:] = self.data.sensordata[ta : ta + 3]
        return out + self._raw_bias

    def _kinematics(self, mode: str) -> None:
        """One Pinocchio pass at the measured state: frame placements and, unless ``mode`` is
        ``"none"``, the RNEA joint wrenches (``data.f``) of the free hands."""
        pm, pd = self.robot.pin_model, self._pin_data
        if mode == "dynamic":
            pin.rnea(pm, pd, self._q_meas, self._v_meas, self._a_meas)
        elif mode == "static":
            zeros = np.zeros(self.robot.nv)
            pin.rnea(pm, pd, self._q_meas, zeros, zeros)
        pin.forwardKinematics(pm, pd, self._q_meas)  # rnea does not update data.oMi
        pin.updateFramePlacements(pm, pd)

    def _hand_wrenches(self, mode: str) -> np.ndarray:
        out = np.zeros((len(self.sides), 6))
        if mode == "none":
            return out
        pd = self._pin_data
        for k, (j, f) in enumerate(zip(self._hand_joint, self._wrist_frame, strict=True)):
            oMi, oMf = pd.oMi[j], pd.oMf[f]
            rot = oMi.rotation
            force = rot @ pd.f[j].linear
            out[k, :3] = force
            out[k, 3:] = rot @ pd.f[j].angular + _cross(oMi.translation - oMf.translation, force)
        return out

    def _measured(self) -> np.ndarray:
        raw = self.raw_wrist_readings() - self.bias
        pd = self._pin_data
        out = np.empty_like(raw)
        for k, f in enumerate(self._wrist_frame):
            rot = pd.oMf[f].rotation
            out[k, :3] = rot @ raw[k, :3]
            out[k, 3:] = rot @ raw[k, 3:]
        return out

    def hand_wrenches(self, mode: str | None = None) -> np.ndarray:
        """Wrench ``(K, 6)`` the forearm must exert on each free hand for its weight (and motion),
        world frame, moment about the wrist point (the compensation term)."""
        mode = mode or self.params.ft_compensation
        self._kinematics(mode)
        return self._hand_wrenches(mode)

    def measured_wrenches(self) -> np.ndarray:
        """Sensor wrench ``(K, 6)`` (forearm on hand) in the world frame about the wrist point,
        bias-corrected by :meth:`tare` but not compensated for the hand's weight."""
        self._kinematics("none")
        return self._measured()

    def wrist_wrenches(self) -> np.ndarray:
        """Wrench ``(K, 6)`` the environment exerts on each hand: force (N) and moment about the
        wrist point (N·m), world frame, hand weight/dynamics and sensor bias removed."""
        mode = self.params.ft_compensation
        self._kinematics(mode)
        return self._hand_wrenches(mode) - self._measured()

    def tare(self, n_steps: int = 50, q_hold: np.ndarray | None = None) -> np.ndarray:
        """Estimate the sensor bias with the hands free: hold ``q_hold`` (default the current
        angles) for ``n_steps`` control steps, average the compensated residual in the site frame
        and store it as :attr:`bias`. Returns the bias ``(K, 6)``."""
        q_hold = self.encoders()[0] if q_hold is None else np.asarray(q_hold, dtype=float)
        self.bias[:] = 0.0
        acc = np.zeros_like(self.bias)
        pm, pd = self.robot.pin_model, self._pin_data
        for _ in range(n_steps):
            self.step(q_hold, np.zeros(self.robot.nv))
            residual = self.measured_wrenches() - self.hand_wrenches()
            pin.framesForwardKinematics(pm, pd, self._q_meas)
            for k, f in enumerate(self._wrist_frame):
                rot = pd.oMf[f].rotation
                acc[k, :3] += rot.T @ residual[k, :3]
                acc[k, 3:] += rot.T @ residual[k, 3:]
        self.bias[:] = acc / n_steps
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
