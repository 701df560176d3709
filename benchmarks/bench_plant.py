"""Throughput of the analytic plant's RK4 step, in robot-steps per second, on one core.

For N = 1, 1024 and 4096 robots (lab DDMR, no payload) it times ``AnalyticPlant.step`` in three
configurations: bare, with a ``SinusoidalDisturbance``, and with the disturbance plus rolling
resistance. Every step starts from the same state (random heading and velocities, so that the
sin/cos/tanh see varied arguments) with random torques. A bare ``np.sin`` over an (N,) array is
timed in the same run as a reference. The project's aim: above 1 million robot-steps/s at
N = 4096 on one core.

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_plant.py``). Writes
``benchmarks/results/bench_plant.json``.
"""

from _common import environment, limit_threads, pin_to_one_core, time_per_call, write_results

limit_threads()  # OMP_NUM_THREADS=1 etc.: must run before numpy is imported
CPUS = pin_to_one_core()

import numpy as np  # noqa: E402

from wheelchair_gym.dynamics.model import (  # noqa: E402
    AnalyticPlant,
    DDMRModel,
    SinusoidalDisturbance,
    initial_state,
)
from wheelchair_gym.robots import LAB_DDMR  # noqa: E402

SIZES = (1, 1024, 4096)
DT = 1e-3
AIM_N, AIM_STEPS_PER_S = 4096, 1e6


def plants(model: DDMRModel) -> dict[str, AnalyticPlant]:
    disturbance = SinusoidalDisturbance(force=0.5, moment=0.05, frequency=0.5, phase=0.3)
    return {
        "bare": AnalyticPlant(model, disturbance=None, rolling_resistance=0.0),
        "disturbance": AnalyticPlant(model, disturbance=disturbance, rolling_resistance=0.0),
        "disturbance+rolling": AnalyticPlant(
            model, disturbance=disturbance, rolling_resistance=0.015
        ),
    }


def main() -> None:
    rng = np.random.default_rng(0)
    rows = []
    for n in SIZES:
        model = DDMRModel.from_bodies([LAB_DDMR.params.rigid_body()] * n)
        state = initial_state(n, (0.0, 0.0, 0.0))
        state[:, 2] = rng.uniform(-np.pi, np.pi, n)  # heading
        state[:, 3] = rng.uniform(-0.6, 0.6, n)  # v, m/s
        state[:, 4] = rng.uniform(-2.0, 2.0, n)  # w, rad/s
        torque = rng.uniform(-LAB_DDMR.params.torque_limit, LAB_DDMR.params.torque_limit, (n, 2))
        angles = state[:, 2].copy()
        ref = time_per_call(lambda a=angles: np.sin(a))
        for config, plant in plants(model).items():
            t = time_per_call(lambda p=plant, s=state, u=torque: p.step(s, u, 0.25, DT))
            rows.append(
                {
                    "n": n,
                    "config": config,
                    "us_per_step_min": t["min"] * 1e6,
                    "us_per_step_median": t["median"] * 1e6,
                    "robot_steps_per_s": n / t["min"],
                    "robot_steps_per_s_median": n / t["median"],
                    "ns_per_robot_step": t["min"] / n * 1e9,
                    "ref_sin_us": ref["min"] * 1e6,
                    "ratio_to_sin": t["min"] / ref["min"],
                    "loops": t["number"],
                    "repeats": t["repeat"],
                }
            )

    aim = {
        "n": AIM_N,
        "robot_steps_per_s": AIM_STEPS_PER_S,
        "met_by": {
            r["config"]: r["robot_steps_per_s"] >= AIM_STEPS_PER_S for r in rows if r["n"] == AIM_N
        },
    }
    results = {
        "benchmark": "bench_plant",
        "description": "AnalyticPlant.step (RK4, lab DDMR), robot-steps per second, one core",
        "dt": DT,
        "timing": "perf_counter loops after warm-up; min and median over repeats",
        "reference": "np.sin over an (N,) float64 array, timed in the same run",
        "aim": aim,
        "environment": environment(CPUS),
        "results": rows,
    }
    path = write_results("bench_plant", results)

    single = "one core" if results["environment"]["single_core"] else "NOT pinned to one core"
    print(f"AnalyticPlant.step, dt = {DT} s, {single} ({results['environment']['cpu_model']})")
    print(
        f"{'N':>5} {'config':<20} {'us/step':>9} {'median':>9} {'robot-steps/s':>14} "
        f"{'ns/robot':>9} {'x np.sin':>9}"
    )
    for r in rows:
        print(
            f"{r['n']:>5} {r['config']:<20} {r['us_per_step_min']:>9.1f} "
            f"{r['us_per_step_median']:>9.1f} {r['robot_steps_per_s']:>14,.0f} "
            f"{r['ns_per_robot_step']:>9.1f} {r['ratio_to_sin']:>9.1f}"
        )
    verdict = ", ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in aim["met_by"].items())
    print(f"aim > {AIM_STEPS_PER_S:,.0f} robot-steps/s at N = {AIM_N}: {verdict}")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
