"""Cost of the real plant: microseconds per env step with ``plant="real"`` against
``plant="ideal"``, measured in the same run on one core, for both backends and both robots.

Each env is stepped with a zero residual (the 2TSM driving); episodes restart when they end.
Aim: the real plant's step at most 1.3x the ideal plant's.
Run: ``.venv/bin/python benchmarks/bench_real_plant.py`` (writes
``benchmarks/results/bench_real_plant.json``).
"""

from __future__ import annotations

from _common import (
    environment,
    limit_threads,
    paired_time_per_call,
    pin_to_one_core,
    write_results,
)

limit_threads()  # before numpy is imported

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import wheelchair_gym  # noqa: E402,F401

ENV_IDS = ("wheelchair_gym/WheelchairTrackResidual-v0", "wheelchair_gym/DDMRTrack-v0")
AIM_RATIO = 1.3


def stepper(env_id: str, backend: str, plant: str):
    """(step, close): one env step with a zero residual (the 2TSM driving), restarting
    episodes as they end."""
    kwargs = {"action_mode": "residual"} if "Residual" not in env_id else {}
    env = gym.make(env_id, backend=backend, plant=plant, **kwargs)
    env.reset(seed=0)
    zero = np.zeros(2, dtype=np.float32)

    def step() -> None:
        *_, terminated, truncated, _ = env.step(zero)
        if terminated or truncated:
            env.reset(seed=0)

    return step, env.close


def main() -> None:
    cpus = pin_to_one_core()
    rows = []
    for env_id in ENV_IDS:
        for backend in ("pybullet", "analytic"):
            (ideal, close_ideal), (real, close_real) = (
                stepper(env_id, backend, plant) for plant in ("ideal", "real")
            )
            t = paired_time_per_call(ideal, real)
            close_ideal()
            close_real()
            ratio = t["ratio_median"]
            rows.append({
                "env_id": env_id, "backend": backend,
                "ideal_us": t["a_median"] * 1e6, "real_us": t["b_median"] * 1e6,
                "ratio": ratio, "ratio_q25": t["ratio_q25"], "ratio_q75": t["ratio_q75"],
                "aim_met": ratio <= AIM_RATIO,
            })  # fmt: skip
            print(f"{env_id} {backend}: ideal {t['a_median'] * 1e6:.0f} us, real "
                  f"{t['b_median'] * 1e6:.0f} us, ratio {ratio:.2f} "
                  f"(IQR {t['ratio_q25']:.2f}-{t['ratio_q75']:.2f})")  # fmt: skip
    write_results(
        "bench_real_plant",
        {
            "benchmark": "bench_real_plant",
            "description": "us per env step, plant='real' vs plant='ideal', zero residual, "
            "one core, same run, timed in alternating loops",
            "aim": {"ratio_real_to_ideal": AIM_RATIO},
            "timing": "medians of 15 alternating perf_counter loops of ~50 ms after warm-up; "
            "ratio: median and IQR of the 15 pairs",
            "environment": environment(cpus),
            "rows": rows,
        },
    )


if __name__ == "__main__":
    main()
