"""Simulation: the MuJoCo plant (stiff joint servos, gravity, contacts, wrist F/T) and the task."""

from eigenmotion.sim.plant import Plant, PlantParams, ServoGains
from eigenmotion.sim.task import (
    GraspRamp,
    TaskCriteria,
    TaskParams,
    TaskResult,
    TaskTargets,
    evaluate_task,
    minimum_jerk_targets,
    run_task,
)

__all__ = [
    "GraspRamp",
    "Plant",
    "PlantParams",
    "ServoGains",
    "TaskCriteria",
    "TaskParams",
    "TaskResult",
    "TaskTargets",
    "evaluate_task",
    "minimum_jerk_targets",
    "run_task",
]
