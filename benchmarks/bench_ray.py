"""Ray against the local pool: per-task overhead, speed-up at 1 and 2 workers, and the expected
wall-clock of the full ``standard`` + ``hard`` suites on a 64-core cluster (docs/scaling.md §7).

Workload: the first seed of every scenario of the ``standard`` and ``hard`` suites with ``2tsm``
(21 PyBullet episodes on the real plant). It runs four times in this process into fresh folders
(no resume): the local pool at 1 worker (serial, in-process) and 2 workers (spawned), then Ray
at 1 and 2 CPUs (a local Ray started for each, its start timed apart: ``ray.init``). Each pass's
metrics are checked against the serial pass's. Ray's per-task overhead is measured twice: as
the round trip of one empty task (submit and ``ray.get``, one at a time) and as the throughput
of 400 empty tasks submitted at once; the driver's cost per result (writing one episode's
``.npz`` and ``.json``) is timed too, since the driver writes every file.

The 64-core estimate scales the serial per-episode times measured here: 10 policies x 5 seeds x
(the 21 scenarios), each episode's cost taken as the serial one times Ray's 1-CPU overhead
factor measured here, spread over 64 one-CPU tasks at a time, plus the longest episode (the
tail: the last task to start may be the longest), plus Ray's start. It assumes every policy
costs what ``2tsm`` costs (SB3 agents add their network's inference per step) and cluster cores
as fast as this machine's.

Run: ``make bench`` (or ``.venv/bin/python benchmarks/bench_ray.py``, about 4 minutes; needs
the ``ray`` extra). Writes ``benchmarks/results/bench_ray.json``.
"""

from _common import environment, limit_threads, time_per_call, write_results

limit_threads()  # one BLAS thread per process, so that workers do not oversubscribe the cores

import dataclasses  # noqa: E402
import os  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import ray  # noqa: E402

from wheelchair_gym.evaluation import runner  # noqa: E402
from wheelchair_gym.evaluation.executors import LocalPool, RayExecutor, connect_ray  # noqa: E402
from wheelchair_gym.evaluation.policies import resolve_policy  # noqa: E402
from wheelchair_gym.evaluation.suites import Suite, load_suite  # noqa: E402

CLUSTER_CORES = 64
POLICIES = 10
SEEDS = 5


def workload() -> Suite:
    scenarios = []
    for name in ("standard", "hard"):
        suite = load_suite(name)
        scenarios += [dataclasses.replace(s, seeds=s.seeds[:1]) for s in suite.scenarios]
    return Suite("standard+hard", tuple(scenarios))


def _noop(x):
    return x


def task_overhead() -> dict:
    """Round trip of one empty task, and per-task time of 400 submitted at once (1 CPU)."""
    noop = ray.remote(num_cpus=1)(_noop)
    ray.get([noop.remote(i) for i in range(20)])  # warm the worker
    trip = time_per_call(lambda: ray.get(noop.remote(0)), repeat=9, target_s=0.2)
    samples = []
    for _ in range(5):
        start = time.perf_counter()
        ray.get([noop.remote(i) for i in range(400)])
        samples.append((time.perf_counter() - start) / 400)
    batch = {"min": min(samples), "median": statistics.median(samples)}
    return {"round_trip_s": trip, "batch_per_task_s": batch}


def save_cost(suite: Suite) -> dict:
    """The driver's time to write one episode's files."""
    task = runner.tasks_for(suite, [resolve_policy("2tsm")])[0]
    played = runner.play(task)
    with tempfile.TemporaryDirectory() as tmp:
        return time_per_call(
            lambda: runner._save(task, Path(tmp), "f" * 16, None, *played), repeat=5
        )


def timed(suite: Suite, policies, executor) -> tuple[float, list]:
    """Wall-clock of one fresh pass and its results."""
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        results = runner.run_suite(suite, policies, Path(tmp), executor=executor, progress=False)
        wall = time.perf_counter() - start
    return wall, [r.to_dict() for r in results]


def main() -> None:
    suite = workload()
    policies = [resolve_policy("2tsm")]
    n = len(runner.tasks_for(suite, policies))
    episode_s = {}

    runner_play = runner.play

    def serial_play(task):
        start = time.perf_counter()
        out = runner_play(task)
        episode_s[task.scenario.name] = time.perf_counter() - start
        return out

    rows, reference = [], None
    runner.play = serial_play  # the serial pass runs in this process: time each episode
    try:
        wall, reference = timed(suite, policies, LocalPool(1))
    finally:
        runner.play = runner_play
    rows.append({"executor": "local", "workers": 1, "wall_s": wall, "identical": True})
    print(f"local pool, 1 worker: {n} episodes in {wall:.1f} s")
    wall, results = timed(suite, policies, LocalPool(2))
    same = results == reference
    rows.append({"executor": "local", "workers": 2, "wall_s": wall, "identical": same})
    print(f"local pool, 2 workers: {wall:.1f} s")
    overhead, driver = None, save_cost(suite)
    for cpus in (1, 2):
        start = time.perf_counter()
        connect_ray(num_cpus=cpus)
        init_s = time.perf_counter() - start
        try:
            if cpus == 1:
                overhead = task_overhead()
            wall, results = timed(suite, policies, RayExecutor())
        finally:
            ray.shutdown()
        same = results == reference
        rows.append(
            {
                "executor": "ray",
                "workers": cpus,
                "wall_s": wall,
                "init_s": init_s,
                "identical": same,
            }
        )
        print(f"ray, {cpus} CPU(s): {wall:.1f} s (+ ray.init {init_s:.1f} s)")
    local1 = rows[0]["wall_s"]
    for row in rows:
        row["episodes"] = n
        row["episodes_per_s"] = n / row["wall_s"]
        row["speedup_vs_local_1"] = local1 / row["wall_s"]
    ray1, ray2 = rows[2], rows[3]
    factor = ray1["wall_s"] / local1
    work = POLICIES * SEEDS * sum(episode_s.values()) * factor
    longest = max(episode_s.values()) * factor
    estimate = {
        "cores": CLUSTER_CORES,
        "episodes": POLICIES * SEEDS * len(episode_s),
        "serial_work_s": work,
        "ray_overhead_factor_1cpu": factor,
        "lower_s": work / CLUSTER_CORES + ray2["init_s"],
        "upper_s": work / CLUSTER_CORES + longest + ray2["init_s"],
        "driver_results_per_s_needed": CLUSTER_CORES / statistics.mean(episode_s.values()),
        "driver_results_per_s_possible": 1 / driver["median"],
    }
    per_task = overhead["batch_per_task_s"]["median"]
    print(
        f"Ray per-task overhead: {overhead['round_trip_s']['median'] * 1e3:.2f} ms round trip, "
        f"{per_task * 1e3:.2f} ms per task in a batch; per episode "
        f"{(ray1['wall_s'] - local1) / n * 1e3:.0f} ms (1 CPU against the serial pool)"
    )
    for row in rows:
        speedup, same = row["speedup_vs_local_1"], row["identical"]
        print(f"  {row['executor']:5} x{row['workers']}: {speedup:.2f}x, identical {same}")
    print(
        f"64 cores: {estimate['episodes']} episodes, {work / 3600:.2f} core-hours -> "
        f"{estimate['lower_s'] / 60:.1f} to {estimate['upper_s'] / 60:.1f} min"
    )
    path = write_results(
        "bench_ray",
        {
            "environment": environment(sorted(os.sched_getaffinity(0))),
            "workload": "standard+hard, first seed, 2tsm",
            "episode_serial_s": episode_s,
            "task_overhead": overhead,
            "driver_save_s": driver,
            "rows": rows,
            "estimate_64_cores": estimate,
        },
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
