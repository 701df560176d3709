"""Evaluator throughput: episodes per second on the ``nominal`` suite at 1 and 2 workers.

The same tasks run twice in this process, fresh output folders each time (no resume): first with
``workers=1`` (serial, in this process), then ``workers=2`` (two spawned worker processes). The
speed-up is the ratio of the two wall-clock times; its ideal is 2 on 2 free cores, less by the
workers' start-up (spawn + import, paid once per worker) and by whatever else uses the CPU. Each
row also checks that both runs gave identical metrics.

By default one seed per scenario and two controllers (``2tsm``, ``pid``): 30 PyBullet episodes of
the nominal suite, about a minute per pass. ``--full`` runs the whole suite (6 controllers x
15 scenarios x 3 seeds) instead.

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_suite.py [--full]``). Writes
``benchmarks/results/bench_suite.json``.
"""

from _common import environment, limit_threads, write_results

limit_threads()  # one BLAS thread per process, so that workers do not oversubscribe the cores

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import os  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from wheelchair_gym.control.factory import CONTROLLER_NAMES  # noqa: E402
from wheelchair_gym.evaluation.policies import resolve_policy  # noqa: E402
from wheelchair_gym.evaluation.runner import run_suite, tasks_for  # noqa: E402
from wheelchair_gym.evaluation.suites import load_suite  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="every controller, scenario, seed")
    args = parser.parse_args()
    suite = load_suite("nominal")
    names = CONTROLLER_NAMES if args.full else ("2tsm", "pid")
    if not args.full:
        scenarios = tuple(dataclasses.replace(s, seeds=s.seeds[:1]) for s in suite.scenarios)
        suite = dataclasses.replace(suite, scenarios=scenarios)
    policies = [resolve_policy(n) for n in names]
    n_episodes = len(tasks_for(suite, policies))
    rows, metrics = [], {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            results = run_suite(suite, policies, Path(tmp), workers=workers, progress=False)
            wall = time.perf_counter() - start
        metrics[workers] = [r.to_dict() for r in results]
        rows.append(
            {
                "workers": workers,
                "episodes": n_episodes,
                "wall_s": wall,
                "episodes_per_s": n_episodes / wall,
            }
        )
        print(
            f"workers={workers}: {n_episodes} episodes in {wall:.1f} s "
            f"({n_episodes / wall:.2f} episodes/s)"
        )
    speedup = rows[0]["wall_s"] / rows[1]["wall_s"]
    identical = metrics[1] == metrics[2]
    print(f"speed-up 2 vs 1 workers: {speedup:.2f}x; identical results: {identical}")
    path = write_results(
        "bench_suite",
        {
            "environment": environment(sorted(os.sched_getaffinity(0))),
            "suite": "nominal",
            "full": args.full,
            "controllers": list(names),
            "rows": rows,
            "speedup_2_vs_1": speedup,
            "identical_results": identical,
        },
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
