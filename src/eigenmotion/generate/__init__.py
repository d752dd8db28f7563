"""Human-like motion generation: eigenmotion, elbow elevation angle, object frame, baselines.

- :class:`EigenMotion` (:mod:`.eigenmotion`): PCA of demonstrations and boundary-constrained
  generation (docs/method.md §4), with the paper's form and well-conditioned, goal-adaptive variants.
- :class:`ElbowElevationModel` (:mod:`.elbow`): elbows from hands and shoulders (docs/method.md §6);
  :class:`ElbowSignalModel` (:mod:`.elbow_signal`): the angle over a whole motion.
- :class:`CoupledResidualModel` (:mod:`.coupled`, :mod:`.gp`): the calibrated joint model of all
  coordinates behind the default :class:`EigenMotion`.
- :class:`ObjectMotionModel` (:mod:`.object_frame`): moving a held object (docs/method.md §5).
- :func:`minimum_jerk`, :class:`ProMPBaseline`, :class:`DMPBaseline` (:mod:`.baselines`).
"""

from eigenmotion.generate.baselines import (
    DMPBaseline,
    ProMPBaseline,
    minimum_jerk,
    minimum_jerk_parameters,
    minimum_jerk_profile,
    minimum_jerk_trajectory,
)
from eigenmotion.generate.constraints import ConstraintSpec
from eigenmotion.generate.coupled import CoupledResidualModel
from eigenmotion.generate.duration import DurationModel, fit_duration_model, movement_distance
from eigenmotion.generate.eigenmotion import (
    EigenMotion,
    EigenMotionOptions,
    explained_variance_table,
    point_parameter_names,
)
from eigenmotion.generate.elbow import (
    ElbowElevationModel,
    ElbowOptions,
    elbow_elevation_angle,
    elbow_position,
)
from eigenmotion.generate.elbow_signal import ElbowSignalModel
from eigenmotion.generate.gp import SharedKernelGP, band_coverage, fit_shared_gp
from eigenmotion.generate.object_frame import (
    HAND_POINT_NAMES,
    OBJECT_PARAMETERS,
    HandOffsets,
    ObjectMotionModel,
    ObjectPose,
    hand_offsets,
    hands_from_object,
    object_parameters,
    object_pose,
)
from eigenmotion.generate.pca import ParameterPCA, explained_variance, fit_pca
from eigenmotion.generate.regression import KernelRidge, fit_kernel_ridge

__all__ = [
    "HAND_POINT_NAMES",
    "OBJECT_PARAMETERS",
    "ConstraintSpec",
    "CoupledResidualModel",
    "DMPBaseline",
    "DurationModel",
    "EigenMotion",
    "EigenMotionOptions",
    "ElbowElevationModel",
    "ElbowOptions",
    "ElbowSignalModel",
    "HandOffsets",
    "KernelRidge",
    "ObjectMotionModel",
    "ObjectPose",
    "ParameterPCA",
    "ProMPBaseline",
    "SharedKernelGP",
    "band_coverage",
    "elbow_elevation_angle",
    "elbow_position",
    "explained_variance",
    "explained_variance_table",
    "fit_duration_model",
    "fit_kernel_ridge",
    "fit_pca",
    "fit_shared_gp",
    "hand_offsets",
    "hands_from_object",
    "minimum_jerk",
    "minimum_jerk_parameters",
    "minimum_jerk_profile",
    "minimum_jerk_trajectory",
    "movement_distance",
    "object_parameters",
    "object_pose",
    "point_parameter_names",
]
