"""Checks made before a task is simulated: can the arms reach the grasp, does the ball collide
with the robot? A refused request raises :class:`~eigenmotion.errors.InputError` naming the reason
(``"unreachable: ..."`` or ``"colliding: ..."``).

Reach: in the :func:`grasp_posture` (the trunk leaning in as far as the grasp needs), at the
pre-grasp (hand centres ``clearance`` off the ball's sides, fingers forward, thumbs up) each wrist
point must lie within ``reach_margin`` of the arm's length (upper arm + forearm) from its
shoulder; at the grasp (hand centres on the ball's surface) within ``grasp_slack`` more (the palm
reaches 9 cm ahead of the hand centre, so the contact may move forward along it). Collision: the
ball must not overlap the chest box of the robot's MJCF (geom ``chest``) nor reach below the floor.
"""

from __future__ import annotations

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.rotations import rpy_to_rotation
from eigenmotion.robot.model import RobotModel, point_positions
from eigenmotion.robot.reach import trunk_posture
from eigenmotion.robot.scene import BallParams


def grasp_posture(
    robot: RobotModel, centre: np.ndarray, radius: float, pitch: float = 0.0
) -> np.ndarray:
    """The robot's posture for grasping a ball of ``radius`` at ``centre``, ``(nq,)`` rad: the
    rest pose with the trunk leaning in as far as the wrists at the grasp (hands on the ball's
    sides, fingers forward, turned by ``pitch`` rad about the grip axis) need
    (:func:`~eigenmotion.robot.reach.trunk_posture`)."""
    centre = np.asarray(centre, dtype=float)
    turn = rpy_to_rotation(np.array([0.0, pitch, 0.0]))
    wrists = {
        side: centre
        + [0.0, sign * radius, 0.0]
        + turn @ np.asarray(robot.wrist_offsets[side], float)
        for side, sign in (("l", 1.0), ("r", -1.0))
        if side in robot.wrist_offsets
    }
    return trunk_posture(robot, wrists)


def _chest_box(
    robot: RobotModel, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """World centre ``(3,)``, orientation ``(3, 3)`` and half sizes ``(3,)`` of the chest box at
    the posture ``q``."""
    import mujoco

    from eigenmotion.robot.mjspec import robot_mujoco_model

    model = robot_mujoco_model(robot)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "chest")
    if gid < 0 or model.geom_type[gid] != mujoco.mjtGeom.mjGEOM_BOX:
        return None
    data = mujoco.MjData(model)
    for name, value in zip(robot.joint_names, q, strict=True):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if jid >= 0:
            data.qpos[model.jnt_qposadr[jid]] = value
    mujoco.mj_forward(model, data)
    frame = data.geom_xmat[gid].reshape(3, 3).copy()
    return data.geom_xpos[gid].copy(), frame, model.geom_size[gid].copy()


def check_request(
    robot: RobotModel,
    ball: BallParams,
    clearance: float = 0.05,
    reach_margin: float = 1.0,
    grasp_slack: float = 0.03,
    floor_height: float = -0.95,
) -> None:
    """Refuse a ball the robot cannot grasp (see the module docstring).

    Raises:
        InputError: ``"unreachable: ..."`` or ``"colliding: ..."``.
    """
    centre = np.asarray(ball.position, dtype=float)
    if not np.all(np.isfinite(centre)) or not ball.radius > 0:
        raise InputError(f"ball position {ball.position} / radius {ball.radius} not valid")
    arm = robot.link_lengths["upper_arm"] + robot.link_lengths["forearm"]
    names = [f"{s}_shoulder" for s in ("l", "r")]
    posture = grasp_posture(robot, centre, ball.radius)
    shoulders = point_positions(robot, robot.create_data(), posture, names)
    for (side, sign), shoulder in zip((("l", 1.0), ("r", -1.0)), shoulders, strict=True):
        for gap, slack in ((clearance, 0.0), (0.0, grasp_slack)):
            hand = centre + [0.0, sign * (ball.radius + gap), 0.0]
            wrist = hand + np.asarray(robot.wrist_offsets[side], dtype=float)
            distance = float(np.linalg.norm(wrist - shoulder))
            if distance > reach_margin * arm + slack:
                raise InputError(
                    f"unreachable: the ball at ({centre[0]:.3f}, {centre[1]:.3f}, "
                    f"{centre[2]:.3f}) m puts the {side} wrist {distance:.3f} m from its "
                    f"shoulder; the arm reaches {reach_margin * arm:.3f} m"
                )
    if centre[2] - ball.radius < floor_height:
        raise InputError(f"colliding: the ball at z = {centre[2]:.3f} m reaches below the floor")
    box = _chest_box(robot, posture)
    if box is not None:
        c, frame, half = box
        local = frame.T @ (centre - c)
        overlap = ball.radius - float(np.linalg.norm(local - np.clip(local, -half, half)))
        if overlap > 0:
            raise InputError(
                f"colliding: the ball (radius {ball.radius:.3f} m at x = {centre[0]:.3f} m) "
                f"overlaps the robot's chest (front at x = {c[0] + half[0]:.3f} m) by "
                f"{overlap:.3f} m"
            )
