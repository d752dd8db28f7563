"""eigenmotion: human-like dual-arm motion generation and compliant control for humanoids.

Implements, and extends, Shin & Kim, "Human-Like Motion Generation and Control for Humanoids'
Dual Arm Object Manipulation", IEEE Trans. Industrial Electronics 62(4), 2015.
"""

from importlib.metadata import PackageNotFoundError, version
from typing import Any

from eigenmotion.errors import (
    ConditioningWarning,
    DataFormatError,
    DivergenceError,
    EigenmotionError,
    InputError,
)

#: Names imported on first use (PEP 562), so that ``import eigenmotion`` (and the command line's
#: start-up, where a Ctrl-C must give one line) does not wait for numpy and scipy.
_LAZY = {
    "DEFAULT_FRAMES": "eigenmotion.types",
    "POINTS_OF_INTEREST": "eigenmotion.types",
    "Recording": "eigenmotion.types",
    "Trajectory": "eigenmotion.types",
    "TrialSet": "eigenmotion.types",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'eigenmotion' has no attribute {name!r}")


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
