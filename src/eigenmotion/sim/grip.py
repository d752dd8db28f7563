"""Grip force regulation from the wrist F/T: contact detection, a PI squeeze, slip detection and
the payload estimate (closed-loop mode of the task, ``docs/method.md`` §8).

The paper squeezes open loop: the hands are commanded to a radius r_o inside the ball and the
VDM's force feedback α F_FT with the ball's resistance sets the force, so the force depends on the
ball's radius, pose and the hand's stiffness. Here the commanded radius r (half the distance
between the commanded hand centres) is the actuator of a force loop on the measured normal force:

* **Contact** is detected from the measured force, not from timing: the hands close from the
  pre-grasp radius at ``approach_speed`` to ``approach_gap`` off the observed ball, then at
  ``close_speed`` until the low-passed normal force of both hands exceeds ``contact_threshold``.
* **Squeeze**: from contact on, r = r_c − c (k_p e + I) with e = F* − F̂ (F̂ the mean low-passed
  normal force of the two hands, F* the set-point) and İ = k_i e, clamped to [r_min, r_c] with
  conditional integration (anti-windup). c = α / k_hand is the hand's compliance under the VDM's
  force feedback (eq. 12: the static plant gain is ∂F/∂r ≈ −1/c, 750 N/m with the default
  ``hold_gains``), so the loop gains are dimensionless: k_i = 4 /s is a 0.25 s time constant.
  Because the force no longer comes from the gains, the hold gains can be stiff (150 N/m per
  point): the ball sags α ΔW / (2 k_hand) ≈ 2 mm for a 1 N error of the payload estimate, where
  the paper's soft hold gains sag 1.3 cm.
* **Slip**: the ratio of the tangential to the normal force of a hand (F/T only, no ground truth)
  above ``slip_ratio`` × ``friction`` for ``slip_time`` (once both normal forces exceed half the
  set-point) is a slip event; the reaction raises the
  set-point by ``slip_boost`` (at most ``max_boost`` in total) and slows the motion to
  ``slow_rate`` of its speed for ``slow_time``.
* **Payload**: the weight the hands carry is the low-passed sum of the measured downward forces
  of both hands once they hold the ball (what the F/T sees after lift-off), not the ball's known
  mass; it is kept (``weighing`` False) once the ball is set back near its support, where the
  support would take part of the weight.

Normal and tangential forces: with u the unit vector from the right to the left commanded hand
centre, the ball pushes the left palm along +u and the right palm along −u, so the normal force
of side s is n_s = σ_s F_s · u (σ_l = 1, σ_r = −1) and the tangential force |F_s − (F_s · u) u|.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from eigenmotion.control.vdm import VDMGains
from eigenmotion.errors import InputError
from eigenmotion.sim import grip_kernel as gk
from eigenmotion.sim.grip_kernel import grip_settings, grip_update, hand_force, initial_state
from eigenmotion.types import SIDES

GRAVITY = 9.81


def grasp_hold_gains(
    hand_stiffness: float = 45.0,
    k_p: float = 15.0,
    k_d: float = 2.0,
    sides: Sequence[str] = SIDES,
) -> VDMGains:
    """Hold gains with each hand's stiffness centred on its contact point (the default).

    Args:
        hand_stiffness: spring stiffness of one hand, N/m, split equally between its thumb and
            pinky springs (docs/method.md §12: 3 × 15 N/m); the middle-finger spring gets 0.
        k_p: stiffness of every other point (elbows, shoulders), N/m.
        k_d: damper of every point, N·s/m.
        sides: hand prefixes.

    The thumb and pinky springs pull on points symmetric about the hand centre (T + Pk)/2, the
    point that touches the ball, so the squeeze and the carried weight put no moment on the VDM
    hand (see the module docstring). Squeeze ≈ ``hand_stiffness`` · (R − r_o) / α.
    """
    half = 0.5 * hand_stiffness
    point_k_p = {f"{s}_{p}": half for s in sides for p in ("thumb", "pinky")}
    point_k_p.update({f"{s}_middle": 0.0 for s in sides})
    return VDMGains(k_p=k_p, k_d=k_d, point_k_p=point_k_p)


@dataclass(frozen=True)
class GripParams:
    """Settings of the closed-loop grip.

    Attributes:
        set_point: normal force per hand to hold, N.
        contact_threshold: low-passed normal force of a hand that counts as contact, N.
        filter_time: time constant of the force low-pass, s.
        close_speed: speed at which the commanded radius closes before contact once within
            ``approach_gap`` of the observed radius, m/s; approach_speed: before that, m/s.
        k_p: proportional loop gain (dimensionless); k_i: integral loop gain, 1/s.
        max_squeeze: the commanded radius stays ≥ (observed radius − max_squeeze), m.
        friction: the lowest palm friction the grip is designed for (slip threshold).
        slip_ratio: slip when tangential / normal > slip_ratio × friction.
        slip_time: the ratio must stay above it this long, s.
        slip_boost: set-point increase per slip event, N; max_boost: most the set-point is
            raised in total (slips and payload), N.
        payload_margin: the set-point is at least this times the weight each hand carries by
            friction at ``friction`` (payload estimate / (2 ``friction``)).
        slow_rate: motion speed factor after a slip, in (0, 1]; slow_time: for how long, s.
        payload_filter_time: time constant of the payload estimate, s.
        lift: the hold raises the grasped ball this much off its support (minimum jerk), m, so
            the F/T weighs it before the move; the move is planned from the raised pose.
        tangential_feedback: share of the measured tangential force (after removing the
            estimated payload) fed back to the VDM once in contact (1: the whole wrench, eq. 12;
            0: hybrid force/position control, the VDM yielding only along the squeeze, which
            dropped the ball in our runs).
        torsion_feedback: share of the measured torsion on each palm (the moment about the
            grip axis at the palm centre) fed back to the VDM once in contact (1: eq. 12's whole
            moment). The palms hold a ball about the grip axis by torsional friction only, which
            the friction cone counts against the same limit as the carrying friction; fed back
            whole, it let the two hands turn apart about that axis and a heavy ball on a
            low-friction palm creep out (docs/method.md §8.2).
        palm_stiffness: stiffness of the middle-finger springs from the grasp on, N/m (their
            targets stay on the ball's surface, so they hold the palm's orientation without
            adding to the squeeze); 0: those of ``hold_gains``.
        hold_stiffness, hold_k_p: the default hold gains of the closed loop,
            :func:`grasp_hold_gains` with this hand stiffness and this stiffness of the other
            points (N/m): the force loop sets the squeeze, so the hands can be stiff (they
            track the move with less lag) and the shoulders and elbows soft (they let the
            waist follow the hands).
        hold_gains: point springs from the grasp on (blended in from the reach gains);
            ``None``: ``grasp_hold_gains(hold_stiffness, hold_k_p)``.
    """

    set_point: float = 7.0
    contact_threshold: float = 1.0
    filter_time: float = 0.02
    close_speed: float = 0.04
    approach_speed: float = 0.04
    approach_gap: float = 0.015
    k_p: float = 0.3
    k_i: float = 4.0
    max_squeeze: float = 0.14
    friction: float = 0.5
    slip_ratio: float = 0.9
    slip_time: float = 0.03
    slip_boost: float = 0.4
    max_boost: float = 0.9
    payload_margin: float = 1.4
    slow_rate: float = 0.5
    slow_time: float = 0.5
    payload_filter_time: float = 0.2
    lift: float = 0.02
    tangential_feedback: float = 1.0
    torsion_feedback: float = 0.5
    palm_stiffness: float = 0.0
    hold_stiffness: float = 150.0
    hold_k_p: float = 5.0
    hold_gains: VDMGains | None = None

    def hold(self) -> VDMGains:
        """The hold gains of the closed loop (see :attr:`hold_gains`)."""
        return self.hold_gains or grasp_hold_gains(self.hold_stiffness, self.hold_k_p)

    def __post_init__(self) -> None:
        positive = {
            "set_point": self.set_point,
            "contact_threshold": self.contact_threshold,
            "filter_time": self.filter_time,
            "close_speed": self.close_speed,
            "k_i": self.k_i,
            "max_squeeze": self.max_squeeze,
            "friction": self.friction,
            "slip_ratio": self.slip_ratio,
            "payload_filter_time": self.payload_filter_time,
        }
        for name, value in positive.items():
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"GripParams.{name} must be > 0, got {value}")
        if not 0 < self.slow_rate <= 1:
            raise InputError(f"GripParams.slow_rate must be in (0, 1], got {self.slow_rate}")
        if self.contact_threshold >= self.set_point:
            raise InputError("GripParams.contact_threshold must be below the set-point")
        for name in ("tangential_feedback", "torsion_feedback"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise InputError(f"GripParams.{name} must be in [0, 1], got {value}")


@dataclass
class GripEvents:
    """What the grip did: contact time (s, NaN if never), slip event times (s)."""

    contact_time: float = float("nan")
    slip_times: list[float] = field(default_factory=list)


def hand_forces(wrench: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normal ``(2,)`` and tangential ``(2,)`` forces (N) of the left and right hand from their
    environment wrenches ``(2, 6)`` (world) and the unit right-to-left vector ``u`` ``(3,)``."""
    w, u = np.ascontiguousarray(wrench, dtype=float), np.ascontiguousarray(u, dtype=float)
    (n_l, t_l), (n_r, t_r) = hand_force(w, 0, u), hand_force(w, 1, u)
    return np.array([n_l, -n_r]), np.array([t_l, t_r])


class GripController:
    """The force loop of one grasp (see the module docstring).

    Its state is one array (:attr:`state`, the indices of :mod:`eigenmotion.sim.grip_kernel`)
    and :meth:`update` one compiled call (:func:`~eigenmotion.sim.grip_kernel.grip_update`),
    which the closed-loop task also runs inside its compiled control step; :meth:`sync` then
    records the events of that period.

    Args:
        params: grip settings.
        radius: the observed ball radius, m (bounds the commanded radius).
        dt: control period, s.
        compliance: α / k_hand of the hold gains, m/N (scales the loop gains).
    """

    def __init__(self, params: GripParams, radius: float, dt: float, compliance: float) -> None:
        self.params = params
        self.dt = dt
        self.compliance = compliance
        self.r_min = radius - params.max_squeeze
        self.r_near = radius + params.approach_gap
        self.r_surface = radius
        self.settings = grip_settings(params, radius, dt, compliance)
        self.state = initial_state()
        self.events = GripEvents()

    @property
    def normal(self) -> np.ndarray:
        """Low-passed normal force of the left and right hand ``(2,)``, N."""
        return self.state[gk.NORMAL : gk.NORMAL + 2].copy()

    @property
    def tangential(self) -> np.ndarray:
        """Low-passed tangential force of the left and right hand ``(2,)``, N."""
        return self.state[gk.TANGENTIAL : gk.TANGENTIAL + 2].copy()

    @property
    def payload(self) -> float:
        """Estimated weight the hands carry, N."""
        return float(self.state[gk.PAYLOAD])

    @property
    def weighing(self) -> bool:
        """Whether :meth:`update` refines the payload estimate (False: it is kept)."""
        return bool(self.state[gk.WEIGHING])

    @weighing.setter
    def weighing(self, on: bool) -> None:
        self.state[gk.WEIGHING] = float(bool(on))

    @property
    def radius(self) -> float:
        """Commanded radius, m (NaN before :meth:`start`)."""
        return float(self.state[gk.RADIUS])

    @property
    def contact(self) -> bool:
        """Whether contact has been detected."""
        return bool(self.state[gk.CONTACT])

    @property
    def boost(self) -> float:
        """Set-point raise of the slip events so far, N."""
        return float(self.state[gk.BOOST])

    @property
    def set_point(self) -> float:
        """Current set-point, N: the configured one, raised to ``payload_margin`` × the weight
        each hand must carry by friction (payload / (2 ``friction``)) for a heavy ball, plus the
        slip boosts; at most ``max_boost`` above the configured one in all."""
        return float(gk.set_point(self.settings, self.state))

    def start(self, radius: float) -> None:
        """Begin closing from the commanded radius ``radius`` (m)."""
        self.state[gk.RADIUS] = float(radius)

    def force(self) -> float:
        """Low-passed normal force, mean of both hands, N."""
        return 0.5 * (float(self.state[gk.NORMAL]) + float(self.state[gk.NORMAL + 1]))

    def speed(self, t: float) -> float:
        """Motion speed factor at time ``t`` (s): ``slow_rate`` after a slip, else 1."""
        return self.params.slow_rate if t < self.state[gk.SLOW_UNTIL] else 1.0

    def update(self, t: float, wrench: np.ndarray, u: np.ndarray) -> float:
        """Advance by one period with the measured wrenches ``(2, 6)`` (N, N·m, world) and the
        right-to-left unit vector ``u`` ``(3,)``; returns the commanded radius, m."""
        w, u = np.ascontiguousarray(wrench, dtype=float), np.ascontiguousarray(u, dtype=float)
        radius = float(grip_update(self.settings, self.state, float(t), w, u))
        self.sync(t)
        return radius

    def sync(self, t: float) -> None:
        """Record the events of the period just run at time ``t`` (s) in :attr:`events`."""
        state = self.state
        if state[gk.SLIPPED]:
            self.events.slip_times.append(t)
        if self.events.contact_time != self.events.contact_time:  # NaN: no contact yet
            self.events.contact_time = float(state[gk.CONTACT_TIME])
