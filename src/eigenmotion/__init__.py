"""eigenmotion: human-like dual-arm motion generation and compliant control for humanoids.

Implements, and extends, Shin & Kim, "Human-Like Motion Generation and Control for Humanoids'
Dual Arm Object Manipulation", IEEE Trans. Industrial Electronics 62(4), 2015.

The public names: the data types (:class:`Recording`, :class:`TrialSet`, :class:`Trajectory`),
:func:`read_recording`, the models (:class:`EigenMotion`, :class:`ElbowElevationModel`,
:class:`ObjectMotionModel`), the robot (:func:`load_robot`, :func:`default_robot`) and the error
types. The models, the reader and the robot are imported on first use (they pull in SciPy and
Pinocchio). Everything else lives in the public submodules (``eigenmotion.prepare``,
``eigenmotion.generate``, ``eigenmotion.control``, ``eigenmotion.sim`` ...).
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

from eigenmotion.errors import (
    ConditioningWarning,
    DataFormatError,
    DivergenceError,
    EigenmotionError,
    InputError,
)
from eigenmotion.types import (
    DEFAULT_FRAMES,
    POINTS_OF_INTEREST,
    Recording,
    Trajectory,
    TrialSet,
)

if TYPE_CHECKING:
    from eigenmotion.generate import EigenMotion, ElbowElevationModel, ObjectMotionModel
    from eigenmotion.io import read_recording
    from eigenmotion.robot import default_robot, load_robot

#: Public names imported on first use: name -> module.
_LAZY = {
    "EigenMotion": "eigenmotion.generate",
    "ElbowElevationModel": "eigenmotion.generate",
    "ObjectMotionModel": "eigenmotion.generate",
    "read_recording": "eigenmotion.io",
    "load_robot": "eigenmotion.robot",
    "default_robot": "eigenmotion.robot",
}

try:
    __version__ = version("eigenmotion")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0+unknown"

__all__ = [
    "DEFAULT_FRAMES",
    "POINTS_OF_INTEREST",
    "ConditioningWarning",
    "DataFormatError",
    "DivergenceError",
    "EigenMotion",
    "EigenmotionError",
    "ElbowElevationModel",
    "InputError",
    "ObjectMotionModel",
    "Recording",
    "Trajectory",
    "TrialSet",
    "__version__",
    "default_robot",
    "load_robot",
    "read_recording",
]


def __getattr__(name: str) -> Any:
    """The lazily imported public names (:data:`_LAZY`)."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'eigenmotion' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
