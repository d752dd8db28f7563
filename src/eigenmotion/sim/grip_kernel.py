"""Compiled period of the grip force loop (:class:`eigenmotion.sim.grip.GripController`):
contact detection, the PI squeeze with anti-windup, slip detection and the payload estimate, on
two flat arrays, so the closed-loop task can run it inside its compiled control step.

The operations (and their order) are those the grip module documents; the state and settings
live at the indices below (:func:`grip_settings` builds the settings).
"""

from __future__ import annotations

import math

import numpy as np

from eigenmotion.robot.tree import njit

# -- state indices (GripController.state) ---------------------------------------------------------
#: low-passed normal (left, right) and tangential (left, right) forces, N
NORMAL, TANGENTIAL = 0, 2
#: payload estimate N, weighing flag, commanded radius m, contact flag, set-point boost N
PAYLOAD, WEIGHING, RADIUS, CONTACT, BOOST = 4, 5, 6, 7, 8
#: radius at contact m, integral term, time above the slip ratio s, slowed until s
R_CONTACT, INTEGRAL, SLIP_FOR, SLOW_UNTIL = 9, 10, 11, 12
#: contact time s (NaN before), 1 if the last period raised a slip event
CONTACT_TIME, SLIPPED = 13, 14
STATE_SIZE = 15

# -- setting indices (grip_settings: the GripParams fields of those names, dt s, compliance m/N,
# the radius bounds m and the low-pass weights dt / (τ + dt)) ------------------------------------
(
    SET_POINT, THRESHOLD, CLOSE_SPEED, APPROACH_SPEED, K_P, K_I, FRICTION, SLIP_RATIO, SLIP_TIME,
    SLIP_BOOST, MAX_BOOST, MARGIN, SLOW_RATE, SLOW_TIME, DT, COMPLIANCE, R_MIN, R_NEAR, ALPHA,
    ALPHA_PAYLOAD,
) = range(20)  # fmt: skip


def grip_settings(params, radius: float, dt: float, compliance: float) -> np.ndarray:
    """The settings ``(20,)`` of :func:`grip_update` from the grip's settings ``params``
    (:class:`~eigenmotion.sim.grip.GripParams`), the observed ball radius (m), the control
    period (s) and the hand's compliance α / k_hand (m/N)."""
    p = params
    return np.array(
        [
            p.set_point, p.contact_threshold, p.close_speed, p.approach_speed, p.k_p, p.k_i,
            p.friction, p.slip_ratio, p.slip_time, p.slip_boost, p.max_boost, p.payload_margin,
            p.slow_rate, p.slow_time, dt, compliance, radius - p.max_squeeze,
            radius + p.approach_gap, dt / (p.filter_time + dt),
            dt / (p.payload_filter_time + dt),
        ],
        dtype=float,
    )  # fmt: skip


def initial_state() -> np.ndarray:
    """The state ``(STATE_SIZE,)`` of a grip that has not started (radius NaN, weighing)."""
    state = np.zeros(STATE_SIZE)
    state[WEIGHING] = 1.0
    state[RADIUS] = math.nan
    state[SLOW_UNTIL] = -1.0
    state[CONTACT_TIME] = math.nan
    return state


@njit(cache=True)
def set_point(c, s):
    """Current set-point, N (:attr:`GripController.set_point`)."""
    carry = c[MARGIN] * s[PAYLOAD] / (2.0 * c[FRICTION])
    return min(max(c[SET_POINT], carry) + s[BOOST], c[SET_POINT] + c[MAX_BOOST])


@njit(cache=True)
def speed(c, s, t):
    """Motion speed factor at ``t`` s: the slow rate after a slip, else 1."""
    return c[SLOW_RATE] if t < s[SLOW_UNTIL] else 1.0


@njit(cache=True)
def hand_force(wrench, k, u):
    """Force of hand ``k`` along ``u (3,)`` and its magnitude across ``u`` (N), from the
    wrenches ``(2, 6)``."""
    fx, fy, fz = wrench[k, 0], wrench[k, 1], wrench[k, 2]
    along = fx * u[0] + fy * u[1] + fz * u[2]
    return along, math.sqrt(max(fx * fx + fy * fy + fz * fz - along * along, 0.0))


@njit(cache=True)
def grip_update(c, s, t, wrench, u):
    """Advance the grip state ``s`` by one period at time ``t`` (s) with the measured wrenches
    ``(2, 6)`` (N, N·m, world) and the right-to-left unit vector ``u (3,)``; returns the
    commanded radius, m (``c``: the settings)."""
    a = c[ALPHA]
    s[SLIPPED] = 0.0
    n_l, t_l = hand_force(wrench, 0, u)
    along_r, t_r = hand_force(wrench, 1, u)
    s[NORMAL] += a * (n_l - s[NORMAL])
    s[NORMAL + 1] += a * (-along_r - s[NORMAL + 1])
    s[TANGENTIAL] += a * (t_l - s[TANGENTIAL])
    s[TANGENTIAL + 1] += a * (t_r - s[TANGENTIAL + 1])
    if s[CONTACT] == 0.0:
        if min(s[NORMAL], s[NORMAL + 1]) > c[THRESHOLD]:
            s[CONTACT] = 1.0
            s[CONTACT_TIME] = t
            s[R_CONTACT] = s[RADIUS]
            force = 0.5 * (s[NORMAL] + s[NORMAL + 1])
            s[INTEGRAL] = -c[K_P] * (set_point(c, s) - force)  # bumpless start
        else:
            v = c[APPROACH_SPEED] if s[RADIUS] > c[R_NEAR] else c[CLOSE_SPEED]
            s[RADIUS] = max(s[RADIUS] - v * c[DT], c[R_MIN])
            return s[RADIUS]
    if s[WEIGHING] != 0.0:
        carried = max(-(wrench[0, 2] + wrench[1, 2]), 0.0)
        s[PAYLOAD] += c[ALPHA_PAYLOAD] * (carried - s[PAYLOAD])
    _slip(c, s, t)
    error = set_point(c, s) - 0.5 * (s[NORMAL] + s[NORMAL + 1])
    r = s[R_CONTACT] - c[COMPLIANCE] * (c[K_P] * error + s[INTEGRAL])
    saturated = (r <= c[R_MIN] and error > 0) or (r >= s[R_CONTACT] and error < 0)
    if not saturated:
        s[INTEGRAL] += c[K_I] * error * c[DT]
    s[RADIUS] = min(max(r, c[R_MIN]), s[R_CONTACT])
    return s[RADIUS]


@njit(cache=True)
def _slip(c, s, t):
    """Slip detection and its reaction (sets ``s[SLIPPED]`` on an event)."""
    limit = c[SLIP_RATIO] * c[FRICTION]
    n_l, n_r = s[NORMAL], s[NORMAL + 1]
    if min(n_l, n_r) < 0.5 * c[SET_POINT]:  # still closing: the ratio means nothing yet
        s[SLIP_FOR] = min(s[SLIP_FOR], 0.0)
    elif s[TANGENTIAL] > limit * n_l or s[TANGENTIAL + 1] > limit * n_r:
        s[SLIP_FOR] += c[DT]
        if s[SLIP_FOR] >= c[SLIP_TIME]:
            s[SLIPPED] = 1.0
            s[BOOST] = min(s[BOOST] + c[SLIP_BOOST], c[MAX_BOOST])
            s[SLOW_UNTIL] = t + c[SLOW_TIME]
            s[SLIP_FOR] = -c[SLOW_TIME]  # one event per slow-down at most
    elif s[SLIP_FOR] > 0:
        s[SLIP_FOR] = 0.0
