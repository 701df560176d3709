"""Shared helpers of the benchmark scripts: timing loops, run metadata, results file.

This module must not import numpy at import time: the scripts import it first, call
:func:`limit_threads`, and only then import numpy. So it imports nothing of ``wheelchair_gym``
at the top either (the package's ``__init__`` loads numpy through the envs).
"""

from __future__ import annotations

import datetime
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

THREAD_ENV_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)
"""Thread-pool sizes of the BLAS/OpenMP libraries numpy may load; all set to 1."""

RESULTS = Path(__file__).resolve().parent / "results"


def limit_threads() -> None:
    """Set every :data:`THREAD_ENV_VARS` to 1. Call it before numpy is first imported."""
    for name in THREAD_ENV_VARS:
        os.environ[name] = "1"


def pin_to_one_core() -> list[int] | None:
    """Pin this process to one CPU (the first it may use); the CPU list, or None if unsupported."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return sorted(os.sched_getaffinity(0))


def time_per_call(
    fn: Callable[[], object], *, repeat: int = 9, target_s: float = 0.05
) -> dict[str, float]:
    """Seconds per call of ``fn``: warm-up, then ``repeat`` timed loops of ``number`` calls.

    ``number`` is chosen from the warm-up so that one loop takes about ``target_s``. Returns
    ``{"min": ..., "median": ..., "number": ..., "repeat": ...}`` (min and median in s per call).
    """
    # Warm-up: at least 3 calls and 5 ms, which also estimates the cost of one call.
    calls, start = 0, time.perf_counter()
    while calls < 3 or time.perf_counter() - start < 0.005:
        fn()
        calls += 1
    per_call = (time.perf_counter() - start) / calls
    number = max(1, int(target_s / per_call))
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number)
    q25, _, q75 = statistics.quantiles(samples, n=4)
    return {
        "min": min(samples),
        "median": statistics.median(samples),
        "q25": q25,
        "q75": q75,
        "number": number,
        "repeat": repeat,
    }


def paired_time_per_call(
    fn_a: Callable[[], object],
    fn_b: Callable[[], object],
    *,
    repeat: int = 15,
    target_s: float = 0.05,
) -> dict[str, float]:
    """Seconds per call of ``fn_a`` and ``fn_b`` timed in alternating loops (a b, b a, ...), so
    that a drift of the machine's speed hits both alike; the ratio b / a of each pair.

    Returns the medians of ``a`` and ``b`` (s per call) and of the pairs' ratio, with the
    ratio's interquartile range ``ratio_q25``, ``ratio_q75``.
    """
    numbers = []
    for fn in (fn_a, fn_b):  # warm-up, as time_per_call
        calls, start = 0, time.perf_counter()
        while calls < 3 or time.perf_counter() - start < 0.005:
            fn()
            calls += 1
        numbers.append(max(1, int(target_s * calls / (time.perf_counter() - start))))

    def loop(fn, number):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        return (time.perf_counter() - start) / number

    a, b = [], []
    for k in range(repeat):
        if k % 2:
            b.append(loop(fn_b, numbers[1]))
            a.append(loop(fn_a, numbers[0]))
        else:
            a.append(loop(fn_a, numbers[0]))
            b.append(loop(fn_b, numbers[1]))
    ratios = sorted(y / x for x, y in zip(a, b, strict=True))
    q25, q75 = statistics.quantiles(ratios, n=4)[0], statistics.quantiles(ratios, n=4)[2]
    return {
        "a_median": statistics.median(a),
        "b_median": statistics.median(b),
        "ratio_median": statistics.median(ratios),
        "ratio_q25": q25,
        "ratio_q75": q75,
        "repeat": repeat,
    }


def cpu_model() -> str:
    """The ``model name`` line of /proc/cpuinfo, else ``platform.processor()``."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def environment(cpus: list[int] | None) -> dict[str, object]:
    """Metadata stored next to the numbers."""
    import numpy as np  # here, not at the top: see the module docstring

    from wheelchair_gym.evaluation.report import git_revision

    return {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "git_revision": git_revision(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "pinned_cpus": cpus,
        "single_core": cpus is not None and len(cpus) == 1,
        "thread_env": {name: os.environ.get(name) for name in THREAD_ENV_VARS},
    }


def write_results(name: str, obj: dict) -> Path:
    """Write ``benchmarks/results/<name>.json`` atomically."""
    from wheelchair_gym.io import write_json_atomic

    return write_json_atomic(RESULTS / f"{name}.json", obj)
