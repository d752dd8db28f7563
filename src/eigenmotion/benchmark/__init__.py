"""The human-likeness benchmark on real recordings, in the order the data flows: :mod:`.data`
(recordings -> per-arm trials), :mod:`.protocols` (train / test splits), :mod:`.methods` (the
motion generators), :mod:`.measure` (one split), :mod:`.runner` (every split, the whole job),
:mod:`.summary` and :mod:`.report` (benchmark.json, benchmark.md, figures) and :mod:`.cli` (the
``eigenmotion benchmark`` verb)."""

from eigenmotion.benchmark.options import BenchmarkOptions, DataOptions
from eigenmotion.benchmark.runner import run_benchmark, run_tests

__all__ = ["BenchmarkOptions", "DataOptions", "run_benchmark", "run_tests"]
