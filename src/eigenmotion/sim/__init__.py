"""Simulation: the MuJoCo plant (stiff joint servos, gravity, contacts, wrist F/T), the task and
its targets."""

from eigenmotion.sim.plant import Plant, PlantParams, ServoGains
from eigenmotion.sim.targets import grasp_pose, minimum_jerk_targets, task_targets
from eigenmotion.sim.task import (
    GraspRamp,
    TaskCriteria,
    TaskParams,
    TaskResult,
    TaskTargets,
    evaluate_task,
    grasp_hold_gains,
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
    "grasp_pose",
    "minimum_jerk_targets",
    "paper_task_params",
    "run_task",
    "stiff_task_params",
    "task_targets",
]
