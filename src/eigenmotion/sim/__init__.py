"""Simulation: the MuJoCo plant (stiff joint servos, gravity, contacts, wrist F/T), the task and
its targets."""

from eigenmotion.sim.feasibility import check_request
from eigenmotion.sim.grip import GripParams
from eigenmotion.sim.observation import PerceptionParams
from eigenmotion.sim.plant import Plant, PlantParams, ServoGains
from eigenmotion.sim.replan import ReplanParams
from eigenmotion.sim.targets import (
    TaskModels,
    fit_task_models,
    grasp_pose,
    minimum_jerk_targets,
    task_targets,
)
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
    "GripParams",
    "PerceptionParams",
    "Plant",
    "PlantParams",
    "ReplanParams",
    "ServoGains",
    "TaskCriteria",
    "TaskModels",
    "TaskParams",
    "TaskResult",
    "TaskTargets",
    "TaskWorld",
    "check_request",
    "evaluate_task",
    "fit_task_models",
    "grasp_hold_gains",
    "grasp_pose",
    "minimum_jerk_targets",
    "paper_task_params",
    "run_task",
    "stiff_task_params",
    "task_targets",
]
