"""eigenmotion: human-like dual-arm motion generation and compliant control for humanoids.

Implements, and extends, Shin & Kim, "Human-Like Motion Generation and Control for Humanoids'
Dual Arm Object Manipulation", IEEE Trans. Industrial Electronics 62(4), 2015.
"""

from importlib.metadata import PackageNotFoundError, version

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
    "EigenmotionError",
    "InputError",
    "Recording",
    "Trajectory",
    "TrialSet",
    "__version__",
]
