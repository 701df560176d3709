"""Where a suite's episodes run: in this process, in a local process pool, or on Ray
(docs/scaling.md §1-§3).

An executor calls a picklable function on each item and hands every result to the driver as it
arrives (``finished``), in whatever order the items finish. The driver writes the episode files
(:func:`wheelchair_gym.evaluation.runner.run_suite`), so workers need no shared filesystem and
the resume logic is the same for every executor. An interrupt, or an exception in a task or in
``finished``, stops the remaining work at once and propagates.

Ray is optional (the ``ray`` extra): it is imported only when a :class:`RayExecutor` is made,
and its absence is a ValueError naming the extra, as is a cluster address where nothing
answers. Each item is one Ray task of one CPU, with the BLAS/OpenMP thread pools of its worker
limited to one thread (docs/scaling.md §4).
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import socket
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from wheelchair_gym import __version__

RAY_EXTRA = "pip install 'wheelchair-gym[ray]'"
EXECUTORS = ("local", "ray")
THREAD_LIMITS = {
    name: "1"
    for name in (
        "OMP_NUM_THREADS",
        "OPENBLAS_NUM_THREADS",
        "MKL_NUM_THREADS",
        "VECLIB_MAXIMUM_THREADS",
        "NUMEXPR_NUM_THREADS",
    )
}
"""Set in every Ray worker before it starts (its job's ``runtime_env``): one thread per task."""

RAY_CONNECT_TIMEOUT_S = 10.0
"""How long a cluster's address may take to answer before the run is refused (``ray.init``
itself retries for many minutes without a word)."""

Finished = Callable[[Any, Any], None]


class Executor(ABC):
    """Runs ``fn(item)`` for every item and calls ``finished(item, result)`` in the driver."""

    @abstractmethod
    def run(self, fn: Callable[[Any], Any], items: Sequence[Any], finished: Finished) -> None:
        """Run them all; stop the rest at once on an interrupt or an exception."""


class LocalPool(Executor):
    """``workers`` spawned processes on this machine; one worker (or one item) runs in this
    process. Workers end by themselves when the driver is gone."""

    def __init__(self, workers: int = 1) -> None:
        if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self.workers = workers

    def run(self, fn, items, finished) -> None:
        if self.workers == 1 or len(items) <= 1:
            for item in items:
                finished(item, fn(item))
            return
        # spawn, not fork: workers start clean of the parent's PyBullet clients and torch threads
        context = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_worker_init,
            initargs=(os.getpid(),),
        )
        try:
            futures = {pool.submit(fn, item): item for item in items}
            for future in as_completed(futures):
                finished(futures[future], future.result())
        except BaseException:  # an interrupt or a failed item: stop now, not after the queue
            _stop(pool)
            raise
        pool.shutdown()


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the workers at once (their running items are lost) and drop the queued ones.
    ProcessPoolExecutor has no public way to end its workers before Python 3.14, hence
    ``_processes``."""
    processes = list(pool._processes.values())
    for process in processes:
        process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.join(timeout=5)


def _worker_init(parent: int) -> None:
    """Leave interrupts to the parent, which stops the pool, and end this worker as soon as the
    parent is gone (killed before it could stop the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()


def _exit_with_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.2)
    os._exit(1)


def import_ray(what: str = "--executor ray"):
    """The ``ray`` module, or a ValueError naming the extra that installs it."""
    try:
        import ray
    except ImportError:
        raise ValueError(f"{what} needs Ray, which is not installed: {RAY_EXTRA}") from None
    return ray


def connect_ray(address: str | None = None, num_cpus: int | None = None) -> bool:
    """Join the Ray cluster at ``address`` (or ``RAY_ADDRESS``), or start a local Ray of
    ``num_cpus`` CPUs (default: all); nothing when this process is connected already. True
    when this call connected (the caller then shuts Ray down), docs/scaling.md §2."""
    ray = import_ray()
    if ray.is_initialized():
        return False
    joining = _joins_cluster(address, num_cpus)
    if joining:
        check_reachable(address)
    kwargs = {} if joining else {"num_cpus": num_cpus, "include_dashboard": False}
    ray.init(address=address, runtime_env={"env_vars": THREAD_LIMITS}, **kwargs)
    return True


def _joins_cluster(address: str | None, num_cpus: int | None) -> bool:
    """Whether ``ray.init`` would join a running cluster; a ValueError when it would and a
    local size was asked for too."""
    joining = address is not None or bool(os.environ.get("RAY_ADDRESS"))
    if joining and num_cpus is not None:
        raise ValueError(
            "--workers sizes a local Ray; a cluster's size is its nodes' CPUs: drop --workers "
            "or --ray-address (and RAY_ADDRESS)"
        )
    return joining


def _host_port(address: str) -> tuple[str, int] | None:
    """``(host, port)`` of a cluster address (``HOST:PORT``, ``ray://HOST:PORT``, ``[IPv6]:PORT``);
    None for ``auto``, ``local`` and addresses without a port (Ray resolves those itself)."""
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit() or not host:
        return None
    return host.strip("[]"), int(port)


def check_reachable(address: str | None) -> None:
    """A ValueError naming the cluster address (``address``, else ``RAY_ADDRESS``) when nothing
    accepts a connection there within :data:`RAY_CONNECT_TIMEOUT_S`."""
    given = "--ray-address" if address is not None else "RAY_ADDRESS"
    address = address if address is not None else os.environ.get("RAY_ADDRESS", "")
    target = _host_port(address)
    if target is None:
        return
    try:
        socket.create_connection(target, timeout=RAY_CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise ValueError(
            f"{given} {address}: no Ray cluster answers at {target[0]} port {target[1]} "
            f"({exc.strerror or exc}, waited up to {RAY_CONNECT_TIMEOUT_S:.0f} s); start the "
            "cluster there (ray start --head on that machine) or fix the address"
        ) from None


def _in_worker(fn: Callable[[Any], Any], item: Any) -> tuple[str, Any]:
    """One Ray task: the package version of the worker beside ``fn(item)``."""
    return __version__, fn(item)


@functools.cache
def _remote_call():
    """``_in_worker`` as a Ray remote function of one CPU, defined once per process."""
    return import_ray().remote(num_cpus=1)(_in_worker)


class RayExecutor(Executor):
    """One Ray task per item, submitted at once (Ray schedules them on the cluster's CPUs) and
    collected with ``ray.wait`` as they finish. A driver that is not connected yet joins
    ``address`` or starts a local Ray of ``num_cpus`` CPUs for the run and shuts it down
    after; an interrupt cancels the tasks still queued or running."""

    def __init__(self, address: str | None = None, num_cpus: int | None = None) -> None:
        import_ray()  # fail before any work when the extra is missing
        if num_cpus is not None and (not isinstance(num_cpus, int) or num_cpus < 1):
            raise ValueError(f"num_cpus must be an integer >= 1, got {num_cpus!r}")
        if _joins_cluster(address, num_cpus):
            check_reachable(address)  # fail before any work, not at the first episode
        self.address, self.num_cpus = address, num_cpus

    def run(self, fn, items, finished) -> None:
        if not items:
            return
        ray = import_ray()
        started = connect_ray(self.address, self.num_cpus)
        try:
            call = _remote_call()
            refs = {call.remote(fn, item): item for item in items}
            pending = list(refs)
            try:
                while pending:
                    ready, pending = ray.wait(pending, num_returns=1)
                    version, result = ray.get(ready[0])
                    if version != __version__:
                        raise ValueError(
                            f"a Ray worker runs wheelchair_gym {version}, this driver "
                            f"{__version__}: install the same version on every node "
                            "(docs/scaling.md §3)"
                        )
                    finished(refs[ready[0]], result)
            except BaseException:
                for ref in pending:
                    ray.cancel(ref, force=True)
                raise
        finally:
            if started:
                ray.shutdown()


def make_executor(
    name: str = "local", workers: int | None = None, address: str | None = None
) -> Executor:
    """The executor of ``--executor NAME [--workers N] [--ray-address ADDR]``."""
    if name not in EXECUTORS:
        raise ValueError(f"--executor {name!r} is not known; choose one of {list(EXECUTORS)}")
    if name == "local":
        if address is not None:
            raise ValueError("--ray-address needs --executor ray")
        return LocalPool(1 if workers is None else workers)
    return RayExecutor(address, workers)
