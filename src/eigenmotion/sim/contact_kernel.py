"""Compiled per-physics-step bookkeeping of the plant (:mod:`eigenmotion.sim.plant`): the normal
contact force of the ball on each palm from MuJoCo's contact arrays, summed for the grip metric,
and the measured joint accelerations.

The normal force of contact ``i`` is the first component of ``mujoco.mj_contactForce``: with
elliptic cones (or a frictionless contact) the first constraint force of the contact,
``efc_force[efc_address[i]]``; with pyramidal cones the sum of its ``2 (dim − 1)`` pyramid edge
forces (MuJoCo's ``mju_decodePyramid``, in its order); 0 for a contact without constraint rows
(``efc_address < 0``). Reading the arrays saves a Python loop and one ``mj_contactForce`` call
per contact and physics step.

The scene's palm contact sensors (:func:`eigenmotion.robot.scene.palm_contact_sensors`) report
the same numbers: each sensor slot's force is ``mj_contactForce`` of one matched contact, in
MuJoCo's contact order; :func:`sensed_after_step` sums their normal components in that order,
which is :func:`palm_forces`' sum bit for bit, without the contact arrays (so inside a compiled
call that ran the physics step, :mod:`eigenmotion.sim.raw_step`).
"""

from __future__ import annotations

import numpy as np

from eigenmotion.robot.tree import njit


def contact_index(n_geoms: int, ball: int, palms: list[int], vadr: np.ndarray) -> np.ndarray:
    """The fixed ints :func:`after_physics_step` takes: ``[ball geom, K, nv, palm side of each
    geom (n_geoms,) (-1: not a palm), the robot's dof addresses (nv,)]``."""
    side = np.full(n_geoms, -1, dtype=np.int64)
    for k, geom in enumerate(palms):
        side[geom] = k
    head = [ball, len(palms), len(vadr)]
    return np.concatenate([np.array(head, dtype=np.int64), side, np.asarray(vadr, np.int64)])


@njit(cache=True)
def palm_forces(index, geom, efc_address, dim, efc_force, pyramidal, out):
    """Normal force ``out (K,)`` N of the ball on each palm: the sum over the contacts
    ``geom (ncon, 2)`` between the ball and a palm (``index``: :func:`contact_index`) of their
    normal constraint force (``efc_address (ncon,)`` into ``efc_force (nefc,)``, N; ``dim
    (ncon,)`` the contact dimensions, read only when ``pyramidal``)."""
    ball = index[0]
    for k in range(out.shape[0]):
        out[k] = 0.0
    for i in range(geom.shape[0]):
        g1, g2 = geom[i, 0], geom[i, 1]
        palm = g2 if g1 == ball else g1 if g2 == ball else -1
        if palm < 0:
            continue
        k = index[3 + palm]
        if k < 0:
            continue
        adr = efc_address[i]
        normal = 0.0
        if adr >= 0:
            if pyramidal and dim[i] > 1:
                for j in range(2 * (dim[i] - 1)):
                    normal += efc_force[adr + j]
            else:
                normal = efc_force[adr]
        out[k] += normal


@njit(cache=True)
def after_physics_step(index, qacc, accel, geom, efc_address, dim, efc_force, pyramidal, grip):
    """After one ``mj_step``: the robot's accelerations ``accel (nv,)`` rad/s² from ``qacc``
    (at the dof addresses of ``index``), this step's palm normal forces into ``grip[K:2K]`` and
    added to their sums ``grip[:K]`` N, and ``grip[2K]``, the number of steps summed, + 1
    (contact arguments as :func:`palm_forces`)."""
    k, nv = index[1], index[2]
    vadr = index[index.shape[0] - nv :]
    for i in range(nv):
        accel[i] = qacc[vadr[i]]
    step = grip[k : 2 * k]
    palm_forces(index, geom, efc_address, dim, efc_force, pyramidal, step)
    for j in range(k):
        grip[j] += step[j]
    grip[2 * k] += 1.0


#: Values per slot of a palm contact sensor (``data="found force"``: the number of matched
#: contacts, then the force in the contact frame, normal first).
SLOT = 4


def sensor_index(nv: int, num: int, addresses: list[int], vadr: np.ndarray) -> np.ndarray:
    """The fixed ints :func:`sensed_after_step` takes: ``[K, nv, num, the sensordata address of
    each hand's palm contact sensor (K,), the robot's dof addresses (nv,)]`` (``num``: the
    sensors' slots)."""
    head = [len(addresses), nv, num, *addresses]
    return np.concatenate([np.array(head, dtype=np.int64), np.asarray(vadr, np.int64)])


@njit(cache=True)
def sensed_after_step(index, qacc, accel, sensordata, grip):
    """:func:`after_physics_step` with the palm forces from the palm contact sensors in
    ``sensordata`` (``index``: :func:`sensor_index`); returns False, with ``grip`` untouched,
    when a sensor matched more contacts than it has slots (then call
    :func:`after_physics_step`)."""
    k, nv, num = index[0], index[1], index[2]
    for j in range(k):
        if sensordata[index[3 + j]] > num:
            return False
    vadr = index[3 + k :]
    for i in range(nv):
        accel[i] = qacc[vadr[i]]
    for j in range(k):
        at = index[3 + j]
        found = min(int(sensordata[at]), num)
        normal = 0.0
        for c in range(found):
            normal += sensordata[at + SLOT * c + 1]
        grip[k + j] = normal
        grip[j] += normal
    grip[2 * k] += 1.0
    return True


@njit(cache=True)
def record_row(qpos, qadr, ball_qadr, grip, q, ball_position, ball_quat, grip_mean):
    """A log row of the plant: the joint angles ``q (nv,)`` rad at ``qadr``, the ball centre
    ``(3,)`` m and quaternion ``(4,)`` at ``ball_qadr`` of ``qpos``, and (unless ``grip_mean``
    is empty) the mean palm forces ``grip_mean (K,)`` N of the window ``grip``
    (:func:`after_physics_step`), which is then cleared; returns False (``grip_mean`` not
    written) for an empty window."""
    for i in range(qadr.shape[0]):
        q[i] = qpos[qadr[i]]
    for r in range(3):
        ball_position[r] = qpos[ball_qadr + r]
    for r in range(4):
        ball_quat[r] = qpos[ball_qadr + 3 + r]
    k = grip_mean.shape[0]
    if k == 0:
        return True
    n = grip[2 * k]
    if n == 0:
        return False
    for j in range(k):
        grip_mean[j] = grip[j] / n
    for j in range(grip.shape[0]):
        grip[j] = 0.0
    return True
