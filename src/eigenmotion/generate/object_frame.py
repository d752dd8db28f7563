"""Moving a held object: hands <-> object pose + radius (docs/method.md §5), and eigenmotion on it.

Forward map, per frame, from the hand triangles (thumb T, middle M, pinky Pk) of both hands:
``h = (T + Pk)/2`` per hand, object position ``p_o = (h_l + h_r)/2``, ``y_o`` from the right to
the left hand centre, ``x_o`` the mean hand direction ``M - h`` made orthogonal to ``y_o``,
``z_o = x_o × y_o``; roll, pitch, yaw of ``R_o = [x_o y_o z_o]`` (``R_z R_y R_x``), unwrapped
over time; radius ``r = |h_l - h_r|/2``.

Inverse: ``h_l = p_o + r R_o e_y``, ``h_r = p_o - r R_o e_y``, each hand point ``h + R_o a`` with
constant offsets ``a`` in the object frame (averaged from the data, or the robot's own hand).

:class:`ObjectMotionModel` runs :class:`~eigenmotion.generate.eigenmotion.EigenMotion` on the 12
object parameters (object position, roll, pitch, yaw, both shoulders) and rebuilds the hands for
any radius ``r_o`` (the paper squeezes a 0.15 m ball with ``r_o = 0.05 m``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.generate.constraints import ConstraintSpec
from eigenmotion.generate.eigenmotion import EigenMotion, EigenMotionOptions
from eigenmotion.generate.hand import hand_centre
from eigenmotion.generate.rotations import (
    normalise,
    rotation_to_rpy,
    rpy_to_rotation,
    unwrap_angles,
)
from eigenmotion.types import Trajectory, TrialSet

#: Hand points of both hands, in the order used by the offsets and the rebuilt hands.
HAND_POINT_NAMES = ("l_thumb", "l_middle", "l_pinky", "r_thumb", "r_middle", "r_pinky")
SHOULDER_NAMES = ("l_shoulder", "r_shoulder")
#: The 12 object parameters.
OBJECT_PARAMETERS = (
    "object.x",
    "object.y",
    "object.z",
    "object.roll",
    "object.pitch",
    "object.yaw",
    "l_shoulder.x",
    "l_shoulder.y",
    "l_shoulder.z",
    "r_shoulder.x",
    "r_shoulder.y",
    "r_shoulder.z",
)
_ROLL = slice(3, 6)


@dataclass(frozen=True, eq=False)
class ObjectPose:
    """Pose of the held object, over any leading axes.

    Attributes:
        position: ``(..., 3)`` object position (mid-point of the hand centres), m.
        rpy: ``(..., 3)`` roll, pitch, yaw, rad.
        radius: ``(...,)`` half the distance between the hand centres, m.
    """

    position: np.ndarray
    rpy: np.ndarray
    radius: np.ndarray

    @property
    def rotation(self) -> np.ndarray:
        """``(..., 3, 3)`` rotation matrices ``R_o``."""
        return rpy_to_rotation(self.rpy)


@dataclass(frozen=True, eq=False)
class HandOffsets:
    """Hand-point offsets in the object frame relative to each hand centre.

    Attributes:
        left: ``(3, 3)`` rows thumb, middle, pinky of the left hand, m.
        right: ``(3, 3)`` the same for the right hand.
    """

    left: np.ndarray
    right: np.ndarray

    @staticmethod
    def robot(thumb: float = 0.04, middle: float = 0.06) -> HandOffsets:
        """Offsets of the default robot hand (docs/method.md §11): thumb ``+z``, middle ``+x``, pinky ``-z``."""
        a = np.array([[0.0, 0.0, thumb], [middle, 0.0, 0.0], [0.0, 0.0, -thumb]])
        return HandOffsets(a.copy(), a.copy())


def _hand_points(positions: np.ndarray, point_names: Sequence[str]) -> np.ndarray:
    names = tuple(point_names)
    missing = [n for n in HAND_POINT_NAMES if n not in names]
    if missing:
        raise InputError(
            f"object frame needs both hand triangles; missing {missing} in {list(names)}"
        )
    return np.stack([positions[..., names.index(n), :] for n in HAND_POINT_NAMES], axis=-2)


def _frame(hands: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Hand centres ``(..., 3)`` x2, object rotation ``(..., 3, 3)`` and position ``(..., 3)``."""
    h_l = hand_centre(hands, HAND_POINT_NAMES, "l")
    h_r = hand_centre(hands, HAND_POINT_NAMES, "r")
    y = normalise(h_l - h_r, fallback=np.array([0.0, 1.0, 0.0]))
    x_raw = 0.5 * ((hands[..., 1, :] - h_l) + (hands[..., 4, :] - h_r))
    x = normalise(x_raw - (x_raw * y).sum(axis=-1, keepdims=True) * y)
    z = np.cross(x, y)
    return h_l, h_r, np.stack([x, y, z], axis=-1), 0.5 * (h_l + h_r)


def object_pose(positions: np.ndarray, point_names: Sequence[str]) -> ObjectPose:
    """Object pose from points ``(..., P, 3)`` holding both hand triangles (angles not unwrapped)."""
    h_l, h_r, rot, pos = _frame(_hand_points(np.asarray(positions, dtype=float), point_names))
    return ObjectPose(pos, rotation_to_rpy(rot), 0.5 * np.linalg.norm(h_l - h_r, axis=-1))


def hand_offsets(positions: np.ndarray, point_names: Sequence[str]) -> HandOffsets:
    """Hand-point offsets in the object frame, averaged over all samples of ``(..., P, 3)``."""
    hands = _hand_points(np.asarray(positions, dtype=float), point_names)
    h_l, h_r, rot, _ = _frame(hands)
    rel_l = hands[..., :3, :] - h_l[..., None, :]
    rel_r = hands[..., 3:, :] - h_r[..., None, :]
    a_l = np.einsum("...ji,...kj->...ki", rot, rel_l).reshape(-1, 3, 3).mean(axis=0)
    a_r = np.einsum("...ji,...kj->...ki", rot, rel_r).reshape(-1, 3, 3).mean(axis=0)
    return HandOffsets(a_l, a_r)


def object_frame(
    positions: np.ndarray, point_names: Sequence[str]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, HandOffsets]:
    """The object frame of one frame of points ``(P, 3)`` holding both hand triangles.

    Returns position ``(3,)`` m, rotation ``R_o`` ``(3, 3)``, radius (m, 0-d array) and the
    hand offsets: the exact inverse of :func:`hands_from_frame` for these points.
    """
    hands = _hand_points(np.asarray(positions, dtype=float), point_names)
    h_l, h_r, rot, pos = _frame(hands)
    return pos, rot, 0.5 * np.linalg.norm(h_l - h_r, axis=-1), hand_offsets(positions, point_names)


def hands_from_frame(
    position: np.ndarray, rotation: np.ndarray, radius: float | np.ndarray, offsets: HandOffsets
) -> np.ndarray:
    """Hand points ``(..., 6, 3)`` (order :data:`HAND_POINT_NAMES`) for an object frame.

    Args:
        position: ``(..., 3)`` object position, m.
        rotation: ``(..., 3, 3)`` rotation ``R_o``.
        radius: object radius ``r_o`` (hand centres ``2 r_o`` apart), m; scalar or ``(...,)``.
        offsets: hand-point offsets in the object frame, ``(3, 3)`` or ``(..., 3, 3)`` per side.
    """
    rot = np.asarray(rotation, dtype=float)
    position = np.asarray(position, dtype=float)
    r = np.asarray(radius, dtype=float)[..., None]
    y = rot[..., :, 1]
    h_l = position + r * y
    h_r = position - r * y
    left = h_l[..., None, :] + np.einsum("...ij,...kj->...ki", rot, offsets.left)
    right = h_r[..., None, :] + np.einsum("...ij,...kj->...ki", rot, offsets.right)
    return np.concatenate([left, right], axis=-2)


def hands_from_object(
    position: np.ndarray, rpy: np.ndarray, radius: float | np.ndarray, offsets: HandOffsets
) -> np.ndarray:
    """Hand points ``(..., 6, 3)`` (order :data:`HAND_POINT_NAMES`) for an object pose.

    Args:
        position: ``(..., 3)`` object position, m.
        rpy: ``(..., 3)`` roll, pitch, yaw, rad.
        radius: object radius ``r_o`` (hand centres ``2 r_o`` apart), m; scalar or ``(...,)``.
        offsets: hand-point offsets in the object frame.
    """
    return hands_from_frame(position, rpy_to_rotation(rpy), radius, offsets)


def object_parameters(positions: np.ndarray, point_names: Sequence[str]) -> np.ndarray:
    """The 12 object parameters ``(N, f, 12)`` of trials ``(N, f, P, 3)`` (angles unwrapped over
    time and moved to one 2π branch across trials); order :data:`OBJECT_PARAMETERS`."""
    positions = np.asarray(positions, dtype=float)
    names = tuple(point_names)
    if positions.ndim != 4:
        raise InputError(f"object parameters need (N, f, P, 3) trials, got {positions.shape}")
    missing = [n for n in SHOULDER_NAMES if n not in names]
    if missing:
        raise InputError(f"object motion needs both shoulders; missing {missing} in {list(names)}")
    pose = object_pose(positions, names)
    shoulders = [positions[..., names.index(n), :] for n in SHOULDER_NAMES]
    return np.concatenate([pose.position, unwrap_angles(pose.rpy), *shoulders], axis=-1)


@dataclass(frozen=True, eq=False)
class ObjectMotionModel:
    """Eigenmotion of a held object (12 parameters) and the hands rebuilt around it.

    Attributes:
        eigenmotion: the generic-parameter :class:`EigenMotion` on :data:`OBJECT_PARAMETERS`.
        offsets: hand-point offsets averaged from the training data.
        radius: median half hand separation in the training data, m.
    """

    eigenmotion: EigenMotion
    offsets: HandOffsets
    radius: float

    @staticmethod
    def fit(
        trials: TrialSet, options: EigenMotionOptions | None = None, **overrides: Any
    ) -> ObjectMotionModel:
        """Fit on trials holding both hand triangles and both shoulders.

        ``options`` / ``overrides`` are :class:`EigenMotionOptions` for the 12-parameter model.
        """
        values = object_parameters(trials.positions, trials.point_names)
        model = EigenMotion.fit_parameters(
            values,
            trials.durations,
            OBJECT_PARAMETERS,
            options=options,
            dataset=trials.dataset,
            **overrides,
        )
        pose = object_pose(trials.positions, trials.point_names)
        return ObjectMotionModel(
            eigenmotion=model,
            offsets=hand_offsets(trials.positions, trials.point_names),
            radius=float(np.median(pose.radius)),
        )

    def parameters_of(
        self, positions: np.ndarray, point_names: Sequence[str], end: int
    ) -> np.ndarray:
        """The 12 parameters ``(..., 12)`` of one pose ``(..., P, 3)``, angles moved to the 2π branch
        nearest the training mean at frame ``end`` (0 = start, -1 = goal)."""
        pos = np.asarray(positions, dtype=float)
        names = tuple(point_names)
        pose = object_pose(pos, names)
        ref = self.eigenmotion.values[:, end, _ROLL].mean(axis=0)
        rpy = pose.rpy + 2 * np.pi * np.round((ref - pose.rpy) / (2 * np.pi))
        shoulders = [pos[..., names.index(n), :] for n in SHOULDER_NAMES]
        return np.concatenate([pose.position, rpy, *shoulders], axis=-1)

    def points_from_parameters(
        self,
        parameters: np.ndarray,
        radius: float | None = None,
        offsets: HandOffsets | None = None,
    ) -> np.ndarray:
        """Hand points and shoulders ``(..., 8, 3)`` (hands of :data:`HAND_POINT_NAMES`, then
        ``l_shoulder``, ``r_shoulder``) from parameters ``(..., 12)``."""
        p = np.asarray(parameters, dtype=float)
        hands = hands_from_object(
            p[..., 0:3],
            p[..., _ROLL],
            self.radius if radius is None else radius,
            self.offsets if offsets is None else offsets,
        )
        shoulders = np.stack([p[..., 6:9], p[..., 9:12]], axis=-2)
        return np.concatenate([hands, shoulders], axis=-2)

    def generate(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        point_names: Sequence[str],
        radius: float | None = None,
        offsets: HandOffsets | None = None,
        duration: float | None = None,
        *,
        constraints: ConstraintSpec | None = None,
        via_points: np.ndarray | None = None,
    ) -> Trajectory:
        """Move the object from the pose of ``start`` to that of ``goal``.

        Args:
            start: ``(P, 3)`` points holding both hand triangles and shoulders, m.
            goal: ``(P, 3)`` the same at the end (equal to ``start`` for a closed path).
            point_names: the ``P`` names of ``start`` / ``goal``.
            radius: object radius ``r_o`` used to rebuild the hands, m (default: the data's).
            offsets: hand-point offsets (default: averaged from the data; the robot's own via
                :meth:`HandOffsets.robot`).
            duration: s; default: the learned duration model.
            constraints, via_points: as in :meth:`EigenMotion.generate_parameters` (via values
                ``(n, 12)`` object parameters).
        Returns:
            A :class:`Trajectory` of the six hand points and both shoulders.
        """
        s = self.parameters_of(start, point_names, 0)
        g = self.parameters_of(goal, point_names, -1)
        params = self.eigenmotion.generate_parameters(
            s, g, constraints=constraints, via_points=via_points
        )
        if duration is None:
            duration = float(self.eigenmotion.predict_duration(s, g))
        points = self.points_from_parameters(params, radius, offsets)
        return Trajectory(points, (*HAND_POINT_NAMES, *SHOULDER_NAMES), duration, "EM-object")
