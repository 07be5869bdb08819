"""Executors: evaluate a batch of items with one picklable evaluator, here or elsewhere.

* ``serial`` — in this process (tests, debugging).
* ``local`` — a pool of local worker processes (the default). The evaluator is sent to each worker
  once, at start-up, and keeps its caches (compiled MuJoCo worlds) there.
* ``ray`` — Ray actors (Ray is an existing distributed engine; nothing here re-implements one): one
  actor per worker holding the evaluator, fed through ``ray.util.ActorPool``. ``address`` joins a
  running cluster; without it a local Ray instance is started. Needs ``pip install ray``.

Every executor returns results in the order of the items, so an optimiser's run is the same
whichever executor evaluated it.
"""

from __future__ import annotations

import multiprocessing
import os
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Literal

from gaitstack import GaitstackError, Params
from pydantic import Field

# Under `uv run`, Ray packages the working tree and rebuilds the uv environment for its workers
# (slow, and it fails on a loaded machine); local workers already share this interpreter's
# environment. Ray reads the switch when it is imported, so it is set here, before any import of ray.
os.environ.setdefault("RAY_ENABLE_UV_RUN_RUNTIME_ENV", "0")


class ExecutorParams(Params):
    kind: Literal["serial", "local", "ray"] = Field("local", description="where evaluations run")
    workers: int = Field(0, ge=0, description="worker processes / Ray actors; 0 = one per CPU core")
    address: str | None = Field(None, description="ray: address of a running cluster (default: start a local one)")


class Executor(ABC):
    @abstractmethod
    def map(self, items: Sequence[Any]) -> list[Any]:
        """evaluator(item) for every item, in order."""

    def close(self) -> None:
        pass

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialExecutor(Executor):
    def __init__(self, evaluator: Callable[[Any], Any]) -> None:
        self.evaluator = evaluator

    def map(self, items: Sequence[Any]) -> list[Any]:
        return [self.evaluator(item) for item in items]


_WORKER_EVALUATOR: Callable[[Any], Any] | None = None


def _die_with_parent(parent: int) -> None:
    """Ask the kernel to SIGKILL this worker when the process that started it dies (Linux
    ``prctl(PR_SET_PDEATHSIG)``): a killed ``gaitstack evolve`` must not leave its workers running,
    re-parented to PID 1. Elsewhere nothing is set (the pool's own shutdown still stops them)."""
    import signal
    import sys

    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            return
    if os.getppid() != parent:  # the parent died before the request was in place
        os._exit(1)


def _init_worker(evaluator: Callable[[Any], Any], parent: int) -> None:
    global _WORKER_EVALUATOR
    _die_with_parent(parent)
    _WORKER_EVALUATOR = evaluator
    os.environ.setdefault("OMP_NUM_THREADS", "1")


def _call_worker(item: Any) -> Any:
    assert _WORKER_EVALUATOR is not None
    return _WORKER_EVALUATOR(item)


class ProcessExecutor(Executor):
    def __init__(self, evaluator: Callable[[Any], Any], workers: int = 0) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.pool = ProcessPoolExecutor(
            self.workers,
            mp_context=multiprocessing.get_context("fork"),
            initializer=_init_worker,
            initargs=(evaluator, os.getpid()),
        )

    def map(self, items: Sequence[Any]) -> list[Any]:
        chunk = max(1, len(items) // (4 * self.workers))
        return list(self.pool.map(_call_worker, items, chunksize=chunk))

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class _RayWorker:
    def __init__(self, evaluator: Callable[[Any], Any]) -> None:
        self.evaluator = evaluator

    def call(self, item: Any) -> Any:
        return self.evaluator(item)


class RayExecutor(Executor):
    def __init__(self, evaluator: Callable[[Any], Any], workers: int = 0, address: str | None = None) -> None:
        try:
            import ray
            from ray.util import ActorPool
        except ImportError:
            raise GaitstackError(
                "executor 'ray' needs Ray, which is not installed",
                where="executor.kind",
                fix="pip install ray (or uv add ray), or use kind = 'local'",
            ) from None
        self.ray = ray
        self.started = not ray.is_initialized()

        if self.started:
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(num_cpus=workers or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False)
        self.workers = workers or int(ray.cluster_resources().get("CPU", 1))
        actor = ray.remote(num_cpus=1)(_RayWorker)
        handle = ray.put(evaluator)
        self.actors = [actor.remote(handle) for _ in range(self.workers)]
        self.pool = ActorPool(self.actors)

    def map(self, items: Sequence[Any]) -> list[Any]:
        return list(self.pool.map(lambda a, item: a.call.remote(item), list(items)))

    def close(self) -> None:
        for a in self.actors:
            self.ray.kill(a)
        if self.started:
            self.ray.shutdown()


def make_executor(params: ExecutorParams, evaluator: Callable[[Any], Any]) -> Executor:
    if params.kind == "serial":
        return SerialExecutor(evaluator)
    if params.kind == "local":
        return ProcessExecutor(evaluator, params.workers)
    return RayExecutor(evaluator, params.workers, params.address)
