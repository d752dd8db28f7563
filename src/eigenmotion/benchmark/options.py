"""What the benchmark runs and on which data: :class:`BenchmarkOptions` and :class:`DataOptions`."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from eigenmotion.benchmark.methods import DEFAULT_METHODS, make_methods
from eigenmotion.benchmark.protocols import PROTOCOL_DESCRIPTIONS
from eigenmotion.errors import InputError

#: A callback for progress lines.
Progress = Callable[[str], None]


@dataclass(frozen=True)
class DataOptions:
    """How recordings become per-arm trial sets (:func:`~.data.load_arm_trials`).

    Attributes:
        reader_options: keyword arguments of the reader (``frame_rate``, ``point_map``,
            ``units``, ``columns`` ...).
        participant_from: ``"file"``, ``"folder"`` or ``"auto"``.
        segmentation: ``"labels"``, ``"speed"``, ``"none"`` or ``"auto"``.
        participants: keep only these participants (ids such as ``p01``); ``None`` = all.
    """

    reader_options: Mapping[str, Any] = field(default_factory=dict)
    participant_from: str = "auto"
    segmentation: str = "auto"
    participants: tuple[str, ...] | None = None


@dataclass(frozen=True)
class BenchmarkOptions:
    """What the benchmark runs.

    Attributes:
        methods: method names (:data:`~.methods.METHODS`); default all.
        protocols: protocol names to run; ``None`` = every protocol the data allows.
        targets: test only the trials with these labels (training sets are unchanged).
        quick: test only a few targets (:func:`~.runner.quick_targets`); not with ``targets``.
        neighbours: k of the nearest-goal protocol (data without a grid).
        jobs: worker processes (1 = run here).
        data: how the recordings are read and cut into trials.
    """

    methods: tuple[str, ...] = DEFAULT_METHODS
    protocols: tuple[str, ...] | None = None
    targets: tuple[str, ...] | None = None
    quick: bool = False
    neighbours: int = 8
    jobs: int = 1
    data: DataOptions = field(default_factory=DataOptions)

    def __post_init__(self) -> None:
        make_methods(self.methods)  # validates the names
        if self.jobs < 1:
            raise InputError(f"`jobs` must be >= 1, got {self.jobs}")
        if self.quick and self.targets:
            raise InputError("`quick` and `targets`: give one of them")
        unknown = [p for p in self.protocols or () if p not in PROTOCOL_DESCRIPTIONS]
        if unknown:
            raise InputError(
                f"`protocols`: unknown {', '.join(unknown)}; choose from "
                f"{', '.join(PROTOCOL_DESCRIPTIONS)}"
            )
