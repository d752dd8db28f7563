"""The paper's experiments (Tables I-IV, Figs. 8-11) on the embedded synthetic data set, the
``eigenmotion demo`` run and its report."""

from eigenmotion.paper.demo import DemoOptions, run_demo
from eigenmotion.paper.experiments import (
    ExperimentConfig,
    moving_experiment,
    reaching_experiment,
)

__all__ = [
    "DemoOptions",
    "ExperimentConfig",
    "moving_experiment",
    "reaching_experiment",
    "run_demo",
]
