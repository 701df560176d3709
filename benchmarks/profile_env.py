"""Where an env step's time goes: cProfile of the default envs, summarised per module.

For each case (the chair's residual env on PyBullet and on the analytic backend, real plant, one
core, 1,000 steps after 100 warm-up steps, episodes restarting as they end) the profile's own
time (``tottime``) is summed per source file and the top functions are listed. Writes
``benchmarks/results/profile_env.json`` and prints the tables that ``benchmarks/README.md``
quotes. The profiler inflates Python-level calls, so read the shares, not the absolute times
(``bench_envs.py`` and ``bench_real_plant.py`` time without it).

Run: ``.venv/bin/python benchmarks/profile_env.py``.
"""

from __future__ import annotations

import cProfile
import pstats
from collections import defaultdict
from pathlib import Path

from _common import environment, limit_threads, pin_to_one_core, write_results

limit_threads()  # before numpy is imported

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import wheelchair_gym  # noqa: E402,F401

ENV_ID = "wheelchair_gym/WheelchairTrackResidual-v0"
STEPS = 1000
TOP = 12


def _where(filename: str) -> str:
    """A short name for a profiled function's home: our module, a package, or builtins."""
    if filename.startswith("~") or filename.startswith("<"):
        return "builtins / C extensions"
    path = Path(filename)
    parts = path.parts
    if "wheelchair_gym" in parts:
        return "/".join(parts[parts.index("wheelchair_gym") :])
    if "site-packages" in parts:
        return parts[parts.index("site-packages") + 1]
    return path.name


def profile(backend: str) -> dict:
    env = gym.make(ENV_ID, backend=backend)
    env.reset(seed=0)
    zero = np.zeros(2, dtype=np.float32)

    def steps(n: int) -> None:
        for _ in range(n):
            *_, terminated, truncated, _ = env.step(zero)
            if terminated or truncated:
                env.reset(seed=0)

    steps(100)
    profiler = cProfile.Profile()
    profiler.enable()
    steps(STEPS)
    profiler.disable()
    env.close()
    stats = pstats.Stats(profiler).stats
    total = sum(row[2] for row in stats.values())
    by_file: dict[str, float] = defaultdict(float)
    functions = []
    for (filename, line, name), (_, calls, tottime, _, _) in stats.items():
        by_file[_where(filename)] += tottime
        functions.append((tottime, calls, f"{_where(filename)}:{line}({name})"))
    functions.sort(reverse=True)
    return {
        "backend": backend,
        "steps": STEPS,
        "us_per_step_profiled": total / STEPS * 1e6,
        "by_file": [
            {"where": k, "share": v / total}
            for k, v in sorted(by_file.items(), key=lambda kv: -kv[1])[:TOP]
        ],
        "top_functions": [
            {"function": f, "calls_per_step": c / STEPS, "share": t / total}
            for t, c, f in functions[:TOP]
        ],
    }


def main() -> None:
    cpus = pin_to_one_core()
    cases = [profile(backend) for backend in ("pybullet", "analytic")]
    for case in cases:
        print(f"\n{ENV_ID}, {case['backend']}, real plant: {case['us_per_step_profiled']:.0f} us "
              "per step under the profiler")  # fmt: skip
        print("  share  where")
        for row in case["by_file"]:
            print(f"  {100 * row['share']:5.1f}  {row['where']}")
        print("  share  calls/step  function")
        for row in case["top_functions"]:
            print(f"  {100 * row['share']:5.1f}  {row['calls_per_step']:10.1f}  {row['function']}")
    write_results(
        "profile_env",
        {
            "benchmark": "profile_env",
            "description": "cProfile of 1,000 env steps (real plant, zero residual), own time "
            "summed per source file and the top functions",
            "environment": environment(cpus),
            "cases": cases,
        },
    )


if __name__ == "__main__":
    main()
