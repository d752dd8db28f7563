"""Speed of one VDM RK4 step (15 DOF, ten point springs, two wrist wrenches) vs Pinocchio's aba.

Prints ``name: value`` lines. Target: one step at most 8x ``aba`` on the same model.

    .venv/bin/python benchmarks/bench_vdm.py [--repeat N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from eigenmotion.control.vdm import VDMOptions, make_data, make_vdm, point_states, vdm_step
from eigenmotion.robot.loader import default_robot
from eigenmotion.robot.tree import numba_available


def _median_us(fn, repeat: int) -> float:
    times = np.empty(repeat)
    for i in range(repeat):
        t0 = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5000)
    args = parser.parse_args()
    robot = default_robot()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.q_min + 0.2, robot.q_max - 0.2)
    v = 0.1 * rng.normal(size=robot.nv)
    tau = np.zeros(robot.nv)
    pm = robot.pin_model
    pd = pm.createData()

    results = {}
    for backend in ("numba", "pinocchio") if numba_available() else ("pinocchio",):
        model = make_vdm(robot, options=VDMOptions(backend=backend))
        data = make_data(model, q, v)
        target = point_states(model, q, v)[0][: model.n_points] + 0.01
        target_v = np.zeros_like(target)
        wrench = 0.1 * rng.normal(size=(2, 6))
        vdm_step(model, data, target, target_v, wrench)  # compile / warm up

        def step(model=model, data=data, target=target, target_v=target_v, wrench=wrench):
            vdm_step(model, data, target, target_v, wrench)

        repeat = args.repeat if backend == "numba" else max(200, args.repeat // 20)
        results[backend] = _median_us(step, repeat)
    aba = _median_us(lambda: pin.aba(pm, pd, q, v, tau), args.repeat)

    print(f"numba_available: {numba_available()}")
    print(f"points: {make_vdm(robot).n_points}")
    print(f"dof: {robot.nv}")
    print(f"pinocchio_aba_us: {aba:.2f}")
    if "numba" in results:
        print(f"vdm_rk4_step_us: {results['numba']:.2f}")
        print(f"vdm_rk4_step_over_aba: {results['numba'] / aba:.2f}")
        print(f"vdm_realtime_factor_1khz: {1e3 / results['numba']:.1f}")
    print(f"vdm_rk4_step_reference_pinocchio_us: {results['pinocchio']:.2f}")
    print(f"vdm_rk4_step_reference_over_aba: {results['pinocchio'] / aba:.2f}")
    print("target_over_aba: 8")


if __name__ == "__main__":
    main()
