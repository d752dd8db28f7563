"""Controllers on the robot's nominal model: the VDM (docs/method.md §7) and the VSDH baseline (§9)."""

from eigenmotion.control.vdm import (
    VDMData,
    VDMGains,
    VDMModel,
    VDMOptions,
    blend_gains,
    limit_torque,
    make_data,
    make_vdm,
    point_states,
    set_gains,
    vdm_dynamics,
    vdm_step,
)
from eigenmotion.control.vsdh import (
    VSDHParams,
    VSDHResult,
    reach_progress,
    simulate_vsdh,
    tune_vsdh_stiffness,
)

__all__ = [
    "VDMData",
    "VDMGains",
    "VDMModel",
    "VDMOptions",
    "VSDHParams",
    "VSDHResult",
    "blend_gains",
    "limit_torque",
    "make_data",
    "make_vdm",
    "point_states",
    "reach_progress",
    "set_gains",
    "simulate_vsdh",
    "tune_vsdh_stiffness",
    "vdm_dynamics",
    "vdm_step",
]
