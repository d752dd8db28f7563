"""Cost of the reach -> grasp -> hold -> move -> hold simulation.

Prints ``name: value`` lines: the real-time factor of the task (paper and closed-loop mode,
minimum-jerk targets), the cost of one task step against its parts measured in the same run (one
VDM RK4 step and the period's ``mj_step`` calls, ``PlantParams.substeps`` of them: 2 at the
default 2 kHz physics; target: task step <= 1.5x their sum) and the projected wall time of a
100-condition sweep on 2 processes (target < 180 s).

``mj_step`` is timed two ways: from the robot at rest with the ball falling free (no contact with
the hands; ``*_mj_step_us``), and from the physics states the task itself visits, every 25th physics step
of the same task recorded and stepped again (``*_mj_step_in_task_us``; the held ball's contacts
make MuJoCo's step 1.2-1.5x dearer; the recording run takes the Python ``mujoco.mj_step``, the
timed runs MuJoCo's C ``mj_step`` inside the compiled control step, the same states bit for
bit). ``*_step_ratio`` divides by the parts at rest (the target's definition),
``*_step_ratio_in_task`` by the parts in the task's states (what is left is the loop's own
overhead: the plant's compiled servo, F/T and contact work, the Python between the compiled
calls and the log). The task runs and the timings of its parts alternate ``--repeat`` times and
the ratios compare best-of figures, since the machine is shared and timings are noisy
(``*_step_ratio_median``: the median task step over the best parts).

    .venv/bin/python benchmarks/bench_task.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from eigenmotion.control.vdm import VDMOptions, make_data, make_vdm, point_states, vdm_step
from eigenmotion.robot.loader import default_robot
from eigenmotion.robot.model import rest_pose
from eigenmotion.sim import raw_step
from eigenmotion.sim.plant import Plant
from eigenmotion.sim.targets import minimum_jerk_targets
from eigenmotion.sim.task import TaskParams, grasp_hold_gains, run_task


def _parts(robot, names, n: int = 2000) -> tuple[float, float]:
    """Seconds per VDM RK4 step and per mj_step (the ball held still by nothing: free fall)."""
    vdm = make_vdm(robot, names, grasp_hold_gains(), VDMOptions(damper="relative"))
    q0 = rest_pose(robot)
    data = make_data(vdm, q0)
    targets = np.zeros((len(names), 3))
    wrench = np.zeros((2, 6))
    vdm_step(vdm, data, targets, None, wrench)
    data = make_data(vdm, q0)
    targets = point_states(vdm, q0, np.zeros_like(q0))[0][: len(names)]
    t0 = time.perf_counter()
    for _ in range(n):
        vdm_step(vdm, data, targets, None, wrench)
    t_vdm = (time.perf_counter() - t0) / n
    plant = Plant(robot)
    plant.reset(q0)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(plant.model, plant.data)
    t_mj = (time.perf_counter() - t0) / n
    return t_vdm, t_mj


def _task_states(robot, targets, params: TaskParams, every: int = 25) -> list[np.ndarray]:
    """The physics states one run of the task visits (every ``every``-th step, ``mj_getState``;
    the run takes the Python ``mujoco.mj_step`` so that each step passes through
    ``Plant.after_step``)."""
    states, spec = [], mujoco.mjtState.mjSTATE_INTEGRATION
    after, address = Plant.after_step, raw_step.mj_step_address

    def recording(plant: Plant, status: int) -> None:
        t = plant.data.time
        if status == 2 and t > 0 and round(t / plant.model.opt.timestep) % every == 0:
            state = np.empty(mujoco.mj_stateSize(plant.model, spec))
            mujoco.mj_getState(plant.model, plant.data, state, spec)
            states.append((plant.model, state))
        after(plant, status)

    Plant.after_step, raw_step.mj_step_address = recording, lambda: 0
    try:
        run_task(robot, targets, params)
    finally:
        Plant.after_step, raw_step.mj_step_address = after, address
    return states


def _mj_step_in_task(states) -> float:
    """Seconds per ``mj_step`` from the recorded task states (each set, then stepped once)."""
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    model = states[0][0]
    data = mujoco.MjData(model)
    total = 0.0
    for _, state in states:
        mujoco.mj_setState(model, data, state, spec)
        t0 = time.perf_counter()
        mujoco.mj_step(model, data)
        total += time.perf_counter() - t0
    return total / len(states)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    robot = default_robot()
    targets = minimum_jerk_targets(robot)
    names = targets.reach.point_names
    run_task(robot, targets)  # compile the kernels, warm the caches
    for mode in ("paper", "closed_loop"):
        params = TaskParams(mode=mode)
        states = _task_states(robot, targets, params)
        runs, parts, in_task = [], [], []
        for _ in range(max(args.repeat, 1)):  # the task and its parts interleaved
            runs.append(run_task(robot, targets, params))
            parts.append(_parts(robot, names))
            in_task.append(_mj_step_in_task(states))
        m = runs[-1].metrics
        walls = [r.metrics["wall_time_s"] for r in runs]
        wall, best = float(np.median(walls)), min(walls)
        steps = m["sim_time_s"] / params.vdm_options.dt  # control periods
        t_vdm, t_mj = min(p[0] for p in parts), min(p[1] for p in parts)
        t_mj_task = min(in_task)
        n_mj = params.plant.substeps  # mj_step calls per control period
        print(f"{mode}_sim_time_s: {m['sim_time_s']:.2f}")
        print(f"{mode}_wall_time_s_median: {wall:.3f}")
        print(f"{mode}_wall_time_s_best: {best:.3f}")
        print(f"{mode}_realtime_factor: {m['sim_time_s'] / wall:.2f}")
        print(f"{mode}_task_step_us: {1e6 * best / steps:.1f} (best of {len(runs)})")
        print(f"{mode}_task_step_us_median: {1e6 * wall / steps:.1f}")
        print(f"{mode}_vdm_step_us: {1e6 * t_vdm:.1f} (best of {len(parts)})")
        print(f"{mode}_mj_step_us: {1e6 * t_mj:.1f} (at rest, best of {len(parts)})")
        print(f"{mode}_mj_step_in_task_us: {1e6 * t_mj_task:.1f} (best of {len(in_task)})")
        print(f"{mode}_mj_steps_per_task_step: {n_mj}")
        ratio = best / steps / (t_vdm + n_mj * t_mj)
        print(f"{mode}_step_ratio: {ratio:.2f} (best of / (VDM + mj_steps at rest); target <= 1.5)")
        ratio = best / steps / (t_vdm + n_mj * t_mj_task)
        print(f"{mode}_step_ratio_in_task: {ratio:.2f} (/ (VDM + mj_steps in the task); <= 1.5)")
        ratio = wall / steps / (t_vdm + n_mj * t_mj)
        print(f"{mode}_step_ratio_median: {ratio:.2f} (median task step / the parts at rest)")
        print(f"{mode}_success: {m['success']}")
        print(f"{mode}_grip_force_mean_N: {m['grip_force_mean_N']:.2f}")
        print(f"{mode}_ball_path_rms_m: {m['ball_path_rms_m']:.4f}")
    per_run = wall + 0.7  # + target generation (eigenmotion fit and generation) per run
    print(f"sweep_100_runs_2_processes_s_projected: {100 * per_run / 2:.0f} (target < 180)")


if __name__ == "__main__":
    main()
