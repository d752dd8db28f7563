"""The embedded default data set: a virtual human demonstrator. **Synthetic, not recorded motion.**

It produces, deterministically from a seed, the two data sets of Shin & Kim (2015) in our point
names at 120 Hz: (1) both-hand reaches from a rest pose (arms hanging) to a 30 cm ball centred at
each of the 27 positions of a 3x3x3 grid in front of the chest, and (2) 20 trials of moving the
held ball along one closed path. Every frame has ten points (thumb, middle finger, pinky, elbow,
shoulder of each arm) plus both wrists. Every data set name made here contains ``"synthetic"``.

Generative model (all lengths in m, angles in rad; world frame x forward, y left, z up, origin on
the waist axis at waist height):

* **Body.** Shoulders at ``(0, ±w, h_s)`` on a trunk that pitches (leans forward) and yaws about
  the waist. Upper arm ``l_u``, forearm ``l_f``, and a rigid hand: the hand centre ``h`` lies
  ``d_wh`` beyond the wrist along the finger direction, the middle-finger point ``d_m`` beyond
  ``h``, thumb and pinky ``±d_t`` across the hand, so ``h = (thumb + pinky) / 2``. All segment
  lengths are exact in every frame.
* **Hand path.** ``h(τ) = h0 + (h1 - h0) s(τ) + A · 4 s(1 - s) · n``: progress ``s(τ)`` is a
  regularised incomplete beta function with its peak speed before mid-movement (asymmetric speed
  profile, zero velocity and acceleration at both ends), and ``n`` bends the path away from the
  shoulder and slightly outward (curved, arc-like hand paths) by ``A ≈ 0.15 |h1 - h0|``.
* **Hand orientation.** Slerp, lagging the position slightly, from the rest orientation (fingers
  down, palm to the thigh) to the grasp orientation (fingers forward, palms facing the ball,
  turned towards the target).
* **Trunk.** Leans just enough that the wrist targets stay within 88 % of the arm's reach, plus a
  little lean for far targets, and yaws towards lateral targets, on a slower, later profile.
* **Elbow.** The elbow elevation angle (docs/method.md §6) rises from its rest value to a goal value that
  grows with target height and with inward (contralateral) reach, with a mid-movement bump; the
  elbow then follows from shoulder, wrist and the two link lengths exactly.
* **Variability.** Per trial: rest pose (±1 cm), ball placement (±5 mm), duration (≈ Fitts-like
  in distance), speed-profile skew, path curvature, elbow angles, and separate left / right
  values of these with a small left-arm lag.
* **Moving.** The held ball's centre follows a closed loop in front of the chest (left, up, right,
  down and back) while the ball tilts; hands stay on the ball's sides at the ball's radius, the
  trunk follows a little, elbows from the same elevation-angle law; each trial draws its own
  amplitude, timing and a smooth shape perturbation that vanishes at both ends. Start and end are
  the same hold pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp
from scipy.special import betainc

from eigenmotion.generate.elbow import elbow_position
from eigenmotion.prepare import PrepareOptions, trials_from_recordings
from eigenmotion.types import DEFAULT_FRAMES, Recording, TrialSet

SYNTHETIC_TAG = "synthetic"
REACH_DATASET = "synthetic-reaching (eigenmotion virtual demonstrator)"
MOVE_DATASET = "synthetic-moving (eigenmotion virtual demonstrator)"
POINTS = (
    "l_thumb",
    "l_middle",
    "l_pinky",
    "l_elbow",
    "l_shoulder",
    "r_thumb",
    "r_middle",
    "r_pinky",
    "r_elbow",
    "r_shoulder",
    "l_wrist",
    "r_wrist",
)
_SIGN = {"l": 1.0, "r": -1.0}


@dataclass(frozen=True)
class Demonstrator:
    """Body and task geometry of the virtual demonstrator (a human-sized adult).

    Attributes:
        upper_arm, forearm: link lengths, m.
        wrist_to_hand: wrist to hand centre along the fingers, m.
        hand_to_middle: hand centre to the middle-finger point, m.
        hand_half_width: hand centre to thumb and to pinky, m.
        shoulder_half_width: half the distance between the shoulders, m.
        shoulder_height: shoulder height above the waist axis, m.
        frame_rate: sampling rate, Hz.
        ball_radius: radius of the ball, m (the hand centres touch its sides).
        grid_centre: ``(3,)`` centre of the 3x3x3 target grid, m (0.35 m ahead of the sternum at
            mid-chest height).
        grid_spacing: grid spacing, m.
        rest_eea: elbow elevation angle at rest, rad.
    """

    upper_arm: float = 0.30
    forearm: float = 0.26
    wrist_to_hand: float = 0.08
    hand_to_middle: float = 0.07
    hand_half_width: float = 0.045
    shoulder_half_width: float = 0.19
    shoulder_height: float = 0.46
    frame_rate: float = 120.0
    ball_radius: float = 0.15
    grid_centre: tuple[float, float, float] = (0.45, 0.0, 0.30)
    grid_spacing: float = 0.15
    rest_eea: float = np.deg2rad(8.0)
    move_duration: float = 3.6
    move_amplitude: tuple[float, float, float] = (0.05, 0.10, 0.10)
    move_tilt: tuple[float, float, float] = (np.deg2rad(14.0), np.deg2rad(8.0), np.deg2rad(10.0))
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def reach(self) -> float:
        return self.upper_arm + self.forearm

    def shoulder_rest(self, side: str) -> np.ndarray:
        return np.array([0.0, _SIGN[side] * self.shoulder_half_width, self.shoulder_height])


# --- grid ---------------------------------------------------------------------------------------


def grid_targets(demo: Demonstrator | None = None) -> np.ndarray:
    """Ball centres of the 27 reaching targets, ``(27, 3)`` m, label ``k`` at row ``k - 1``.

    Index order: ``k - 1 = 9 i + 3 j + l`` with ``i, j, l ∈ {0, 1, 2}`` along x, y, z.
    """
    d = demo or Demonstrator()
    g = np.asarray(d.grid_centre)
    steps = (np.arange(3) - 1) * d.grid_spacing
    return np.array([g + np.array([a, b, c]) for a in steps for b in steps for c in steps])


#: Labels of the eight corner targets (the paper's training set) and of the centre (its test).
CORNER_LABELS = tuple(1 + 9 * i + 3 * j + k for i in (0, 2) for j in (0, 2) for k in (0, 2))
CENTRE_LABEL = 14


# --- kinematics ---------------------------------------------------------------------------------


def _profile(tau: np.ndarray, a: float, b: float) -> np.ndarray:
    """Smooth monotone progress 0 -> 1 (regularised incomplete beta), peak speed at (a-1)/(a+b-2)."""
    return betainc(a, b, np.clip(tau, 0.0, 1.0))


def _rot_y(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def _rot_z(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def _hand_frames(side: str) -> tuple[np.ndarray, np.ndarray]:
    """Rest and grasp hand rotations (columns: finger direction, palm normal, x × y)."""
    palm = np.array([0.0, -_SIGN[side], 0.0])  # the palm faces the body midline / the ball
    rest_x = np.array([0.0, 0.0, -1.0])
    grasp_x = np.array([1.0, 0.0, 0.0])
    rest = np.stack([rest_x, palm, np.cross(rest_x, palm)], axis=1)
    grasp = np.stack([grasp_x, palm, np.cross(grasp_x, palm)], axis=1)
    return rest, grasp


def _hand_offsets(demo: Demonstrator, side: str) -> dict[str, np.ndarray]:
    """Hand points in the hand frame; the thumb is on the upper side at the grasp for both hands."""
    thumb_z = -_SIGN[side] * demo.hand_half_width  # left: x × palm points down, so the thumb is -z
    return {
        "thumb": np.array([0.0, 0.0, thumb_z]),
        "middle": np.array([demo.hand_to_middle, 0.0, 0.0]),
        "pinky": np.array([0.0, 0.0, -thumb_z]),
        "wrist": np.array([-demo.wrist_to_hand, 0.0, 0.0]),
    }


def _goal_eea(demo: Demonstrator, shoulder: np.ndarray, hand: np.ndarray, side: str) -> np.ndarray:
    """Goal elbow elevation angle: higher for high and for inward (contralateral) hand positions."""
    rel = (hand - shoulder) / demo.reach
    inward = -_SIGN[side] * rel[..., 1]
    deg = (
        24.0
        + 55.0 * (rel[..., 2] + 0.35)
        + 45.0 * inward
        + 30.0 * (rel[..., 2] + 0.35) ** 2
        - 15.0 * (rel[..., 0] - 0.7)
    )
    return np.deg2rad(np.clip(deg, 2.0, 85.0))


@dataclass(frozen=True)
class _ArmDraw:
    """Per-trial, per-arm random parameters."""

    a: float
    b: float
    curvature: float
    eea_offset: float
    eea_bump: float
    lag: float


def _draw_arm(rng: np.random.Generator, side: str) -> _ArmDraw:
    return _ArmDraw(
        a=2.2 + 0.2 * rng.standard_normal(),
        b=3.6 + 0.3 * rng.standard_normal(),
        curvature=0.15 + 0.04 * rng.standard_normal(),
        eea_offset=np.deg2rad(3.0 * rng.standard_normal() + (1.5 if side == "l" else -1.5)),
        eea_bump=np.deg2rad(8.0 + 2.0 * rng.standard_normal()),
        lag=(0.02 if side == "l" else 0.0) + 0.01 * abs(rng.standard_normal()),
    )


def _limit_reach(shoulder: np.ndarray, wrist: np.ndarray, reach: float) -> np.ndarray:
    """Pull wrist positions beyond 90 % of the reach smoothly back to at most 98.5 % of it."""
    rel = wrist - shoulder
    d = np.linalg.norm(rel, axis=-1, keepdims=True)
    d0, d1 = 0.90 * reach, 0.985 * reach
    limited = np.where(d > d0, d0 + (d1 - d0) * np.tanh((d - d0) / (d1 - d0)), d)
    return shoulder + rel * limited / d


def _bezier_path(
    h0: np.ndarray, h1: np.ndarray, prog: np.ndarray, curvature: float, rng: np.random.Generator
) -> np.ndarray:
    """Curved hand path: a cubic Bezier leaving the rest pose forward-up, arriving moving forward."""
    line = h1 - h0
    length = np.linalg.norm(line)
    along = line / length
    forward, up = np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    depart = 0.5 * forward + 0.5 * along + 0.3 * up
    arrive = 0.6 * forward + 0.4 * along
    p1 = h0 + curvature * 2.0 * length * depart / np.linalg.norm(depart)
    p2 = (
        h1
        - curvature * 2.0 * length * arrive / np.linalg.norm(arrive)
        + 0.01 * rng.standard_normal(3)
    )
    s = prog[:, None]
    return (1 - s) ** 3 * h0 + 3 * (1 - s) ** 2 * s * p1 + 3 * (1 - s) * s**2 * p2 + s**3 * h1


def _arm_points(
    demo: Demonstrator,
    side: str,
    shoulder: np.ndarray,
    hand: np.ndarray,
    rot: np.ndarray,
    eea: np.ndarray,
) -> dict[str, np.ndarray]:
    """All points of one arm from shoulder, hand centre, hand rotation and elevation angle."""
    off = _hand_offsets(demo, side)
    wrist = hand + rot @ off["wrist"]
    hand = hand + _limit_reach(shoulder, wrist, demo.reach) - wrist
    pts = {k: hand + rot @ v for k, v in off.items()}
    pts["elbow"] = elbow_position(shoulder, pts["wrist"], eea, demo.upper_arm, demo.forearm, side)
    pts["shoulder"] = shoulder
    return pts


def _trunk_shoulders(
    demo: Demonstrator, pitch: np.ndarray, yaw: np.ndarray
) -> dict[str, np.ndarray]:
    rot = _rot_z(yaw) @ _rot_y(pitch)
    return {s: rot @ demo.shoulder_rest(s) for s in ("l", "r")}


def _rest_hand(
    demo: Demonstrator, side: str, shoulder: np.ndarray, jitter: np.ndarray
) -> np.ndarray:
    rest_rot, _ = _hand_frames(side)
    wrist = shoulder + np.array([0.04, 0.03 * _SIGN[side], -0.95 * demo.reach]) + jitter
    return wrist - rest_rot @ _hand_offsets(demo, side)["wrist"]


def _lean_needed(demo: Demonstrator, wrists: dict[str, np.ndarray], yaw: float) -> float:
    """Smallest trunk pitch keeping both wrist targets within 88 % of the reach."""
    for pitch in np.deg2rad(np.arange(0.0, 40.5, 0.5)):
        sh = _trunk_shoulders(demo, np.array(pitch), np.array(yaw))
        if all(np.linalg.norm(wrists[s] - sh[s]) <= 0.88 * demo.reach for s in ("l", "r")):
            return float(pitch)
    return float(np.deg2rad(40.0))


def _grasp_rotation(side: str, target: np.ndarray, shoulder_mid: np.ndarray) -> np.ndarray:
    _, grasp = _hand_frames(side)
    rel = target - shoulder_mid
    yaw = 0.5 * np.arctan2(rel[1], rel[0]) - _SIGN[side] * np.deg2rad(10.0)
    pitch = -0.3 * np.arctan2(rel[2], np.hypot(rel[0], rel[1]))
    return _rot_z(np.array(yaw)) @ _rot_y(np.array(pitch)) @ grasp


def _record(
    points: dict[str, dict[str, np.ndarray]], demo: Demonstrator, **kw: object
) -> Recording:
    pos = np.stack([points[n[0]][n[2:]] for n in POINTS], axis=1)
    return Recording(
        positions=pos, point_names=POINTS, frame_rate=demo.frame_rate, synthetic=True, **kw
    )


# --- reaching -----------------------------------------------------------------------------------


def _reach_trial(
    demo: Demonstrator, target: np.ndarray, label: int, rng: np.random.Generator, seed: int
) -> Recording:
    target = target + 0.005 * rng.standard_normal(3)
    sides = ("l", "r")
    sh0 = {s: demo.shoulder_rest(s) for s in sides}
    mid0 = 0.5 * (sh0["l"] + sh0["r"])
    goal_h = {s: target + _SIGN[s] * np.array([0.0, demo.ball_radius, 0.0]) for s in sides}
    goal_rot = {s: _grasp_rotation(s, target, mid0) for s in sides}
    goal_w = {s: goal_h[s] - goal_rot[s] @ _hand_offsets(demo, s)["wrist"] for s in sides}
    yaw1 = 0.35 * np.arctan2(target[1], target[0])
    pitch1 = (
        _lean_needed(demo, goal_w, yaw1)
        + 0.25 * max(target[0] - 0.4, 0.0)
        + np.deg2rad(1.0) * abs(rng.standard_normal())
    )
    distance = float(
        np.mean([np.linalg.norm(goal_h[s] - _rest_hand(demo, s, sh0[s], 0.0)) for s in sides])
    )
    duration = 0.65 + 0.85 * distance + 0.05 * rng.standard_normal()
    n = round(duration * demo.frame_rate) + 1
    tau = np.linspace(0.0, 1.0, n)
    trunk = _profile(np.clip((tau - 0.05) / 0.95, 0, 1), 2.8, 2.8)
    sh = _trunk_shoulders(demo, pitch1 * trunk, yaw1 * trunk)
    points = {}
    for s in sides:
        draw = _draw_arm(rng, s)
        prog = _profile(np.clip((tau - draw.lag) / (1 - draw.lag), 0, 1), draw.a, draw.b)
        jitter = 0.01 * rng.standard_normal(3)
        h0 = _rest_hand(demo, s, sh0[s], jitter)
        h1 = goal_h[s]
        hand = _bezier_path(h0, h1, prog, draw.curvature, rng)
        rest_rot, _ = _hand_frames(s)
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([rest_rot, goal_rot[s]])))
        rot = slerp(
            _profile(
                np.clip((tau - draw.lag - 0.04) / (0.96 - draw.lag), 0, 1), draw.a + 0.4, draw.b
            )
        ).as_matrix()
        eea_goal = _goal_eea(demo, sh[s][-1], h1, s) + draw.eea_offset
        eea = (
            demo.rest_eea
            + (eea_goal - demo.rest_eea) * prog
            + draw.eea_bump * 4 * prog * (1 - prog)
        )
        points[s] = _arm_points(demo, s, sh[s], hand, rot, eea)
    return _record(
        points,
        demo,
        labels=np.full(n, label),
        targets={label: target},
        source=f"synthetic:reaching/seed{seed}/target{label:02d}",
        dataset=f"{REACH_DATASET}#{label}",
    )


def reaching_recordings(seed: int = 0, demo: Demonstrator | None = None) -> list[Recording]:
    """The 27 synthetic reaching trials at 120 Hz, one :class:`Recording` each (label = target)."""
    demo = demo or Demonstrator()
    rng = np.random.default_rng(seed)
    return [_reach_trial(demo, c, k + 1, rng, seed) for k, c in enumerate(grid_targets(demo))]


# --- moving -------------------------------------------------------------------------------------


def moving_path(s: np.ndarray, demo: Demonstrator | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The nominal closed object path: ball centre and roll-pitch-yaw at path parameter ``s``.

    Args:
        s: ``(T,)`` path parameter in [0, 1]; ``s = 0`` and ``s = 1`` are the hold pose.
    Returns:
        ``(centre (T, 3) m, rpy (T, 3) rad)``.
    """
    d = demo or Demonstrator()
    ph = 2 * np.pi * np.asarray(s, dtype=float)
    ax, ay, az = d.move_amplitude
    offset = np.stack([ax * np.sin(2 * ph) / 2, ay * np.sin(ph), az * (1 - np.cos(ph))], -1)
    tr, tp, ty = d.move_tilt
    rpy = np.stack([tr * np.sin(ph), tp * (1 - np.cos(ph)) / 2, ty * np.sin(ph)], -1)
    return np.asarray(d.grid_centre) + offset, rpy


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    return Rotation.from_euler("ZYX", rpy[..., ::-1]).as_matrix()


def _move_trial(demo: Demonstrator, k: int, rng: np.random.Generator, seed: int) -> Recording:
    duration = demo.move_duration * (1 + 0.07 * rng.standard_normal())
    n = round(duration * demo.frame_rate) + 1
    tau = np.linspace(0.0, 1.0, n)
    s = _profile(tau, 2.2 + 0.2 * rng.standard_normal(), 2.6 + 0.25 * rng.standard_normal())
    centre, rpy = moving_path(s, demo)
    gain = 1 + 0.08 * rng.standard_normal(3)
    c0 = np.asarray(demo.grid_centre)
    wiggle = sum(
        (0.012 / m) * rng.standard_normal(3)[None, :] * np.sin(m * np.pi * s)[:, None]
        for m in (1, 2, 3)
    )
    centre = c0 + gain * (centre - c0) + wiggle
    rpy = rpy * (1 + 0.1 * rng.standard_normal(3)) + np.deg2rad(1.5) * np.sin(np.pi * s)[
        :, None
    ] * rng.standard_normal(3)
    rot_o = _rpy_matrix(rpy)
    mid0 = 0.5 * (demo.shoulder_rest("l") + demo.shoulder_rest("r"))
    yaw = 0.3 * np.arctan2(centre[:, 1], centre[:, 0])
    pitch = np.deg2rad(4.0) + 0.3 * (centre[:, 0] - c0[0]) - 0.2 * (centre[:, 2] - c0[2])
    sh = _trunk_shoulders(demo, pitch, yaw)
    points = {}
    for side in ("l", "r"):
        draw = _draw_arm(rng, side)
        grasp = _grasp_rotation(side, c0, mid0)
        hand = centre + _SIGN[side] * demo.ball_radius * rot_o[:, :, 1]
        rot = rot_o @ grasp
        eea = (
            _goal_eea(demo, sh[side], hand, side)
            + draw.eea_offset
            + np.deg2rad(3.0)
            * np.sin(2 * np.pi * s + rng.uniform(0, 2 * np.pi))
            * np.sin(np.pi * s)
        )
        points[side] = _arm_points(demo, side, sh[side], hand, rot, eea)
    return _record(
        points,
        demo,
        labels=np.full(n, k),
        targets={k: c0.copy()},
        source=f"synthetic:moving/seed{seed}/trial{k:02d}",
        dataset=f"{MOVE_DATASET}#{k}",
    )


def moving_recordings(
    seed: int = 0, n_trials: int = 20, demo: Demonstrator | None = None
) -> list[Recording]:
    """The synthetic moving trials at 120 Hz (default 20), one :class:`Recording` each."""
    demo = demo or Demonstrator()
    rng = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    return [_move_trial(demo, k + 1, rng, seed) for k in range(n_trials)]


# --- trial sets ---------------------------------------------------------------------------------


def reaching_trials(
    seed: int = 0, n_frames: int = DEFAULT_FRAMES, demo: Demonstrator | None = None
) -> TrialSet:
    """The 27 reaching trials, time-normalised (no smoothing: the data are noise-free). Human size."""
    trials = trials_from_recordings(
        reaching_recordings(seed, demo), PrepareOptions(n_frames=n_frames, smooth=False)
    )
    return _named(trials, REACH_DATASET, seed)


def moving_trials(
    seed: int = 0, n_frames: int = DEFAULT_FRAMES, demo: Demonstrator | None = None
) -> TrialSet:
    """The 20 moving trials, time-normalised. Human size; targets are the hold position."""
    trials = trials_from_recordings(
        moving_recordings(seed, demo=demo), PrepareOptions(n_frames=n_frames, smooth=False)
    )
    return _named(trials, MOVE_DATASET, seed)


def _named(trials: TrialSet, name: str, seed: int) -> TrialSet:
    from dataclasses import replace

    labels = tuple(lab.split("#")[-1] for lab in trials.labels)
    return replace(trials, dataset=f"{name}, seed {seed}", labels=labels, synthetic=True)
