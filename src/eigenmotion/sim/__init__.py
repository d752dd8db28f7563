"""Simulation: the MuJoCo plant (stiff joint servos, gravity, contacts, wrist F/T) and the task."""

from eigenmotion.sim.plant import Plant, PlantParams, ServoGains
from eigenmotion.sim.task import (
    GraspRamp,
    TaskCriteria,
    TaskParams,
    TaskResult,
    TaskTargets,
    evaluate_task,
    grasp_hold_gains,
    minimum_jerk_targets,
    paper_task_params,
    run_task,
    stiff_task_params,
)
from eigenmotion.sim.world import SQUEEZE_RADIUS, STIFF_SQUEEZE_RADIUS, TaskWorld

__all__ = [
    "SQUEEZE_RADIUS",
    "STIFF_SQUEEZE_RADIUS",
    "GraspRamp",
    "Plant",
    "PlantParams",
    "ServoGains",
    "TaskCriteria",
    "TaskParams",
    "TaskResult",
    "TaskTargets",
    "TaskWorld",
    "evaluate_task",
    "grasp_hold_gains",
    "minimum_jerk_targets",
    "paper_task_params",
    "run_task",
    "stiff_task_params",
]
