"""Runs independent, deterministic cases as tasks of Dask distributed: an embedded local
cluster (``workers`` processes of one thread each on this machine) by default, or an
existing cluster by its scheduler's address (``dask scheduler`` and ``dask worker ADDR``
started on other hosts, each with this project's clone and venv).

Results stream back as they finish (:meth:`CaseEngine.run`'s ``on_result``). A worker
that dies loses only the case it was running: the scheduler runs that case again on
another worker once (its ``allowed_failures`` set to :data:`RETRIES` for this client's
run, and one case per worker thread at a time, so that no queued case shares the blame);
a case whose second worker dies too comes back as a :class:`LostCase`. An
exception inside a case is the case function's to turn into a result (the battery's and
the sweep's do); if one escapes, it comes back as a :class:`LostCase` with its text.
``workers = 0`` runs the cases one after the other in this process (no engine).
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass
from typing import Any, Callable, Hashable, Sequence

#: How often a case is run again after its worker died under it.
RETRIES = 1


class EngineError(RuntimeError):
    """The engine cannot start: the scheduler does not answer, or the local cluster does
    not come up (the message says which and why)."""


@dataclass(frozen=True)
class LostCase:
    """A case that gave no result: ``reason`` (its worker died RETRIES + 1 times, or the
    error that escaped the case function)."""

    key: Hashable
    reason: str


def add_engine_arguments(parser: argparse.ArgumentParser, what: str = "cases") -> None:
    """--jobs N (local workers, default 2; 0 = in this process) and --scheduler ADDR."""
    parser.add_argument("--jobs", type=int, default=2, metavar="N",
                        help=f"worker processes of the local Dask cluster that runs the "
                             f"{what} (default 2; 0 = in this process, no engine)")
    parser.add_argument("--scheduler", metavar="ADDR",
                        help="run on the Dask cluster of this scheduler (tcp://HOST:PORT) "
                             "instead of a local one")


def _configure_scheduler(dask_scheduler, settings: tuple[int, float] | None = None
                         ) -> tuple[int, float]:
    """On the scheduler: how many workers may die under a task before it is given up
    (``allowed_failures``), and how many tasks a worker holds per thread
    (``WORKER_SATURATION``: 1.0, so that a worker that dies holds only the case it runs; the
    default 1.1 rounds up to 2 per one-thread worker, and the queued one would be counted
    as having killed its worker too). ``settings`` None: this engine's. Returns the
    settings it replaced."""
    previous = (dask_scheduler.allowed_failures, dask_scheduler.WORKER_SATURATION)
    allowed, saturation = settings if settings is not None else (RETRIES, 1.0)
    dask_scheduler.allowed_failures = allowed
    dask_scheduler.WORKER_SATURATION = saturation
    return previous


class CaseEngine:
    """A Dask client for a run of cases (a context manager: the local cluster, if any,
    lives as long as the ``with`` block).

    ``scheduler``: "tcp://HOST:PORT" of an existing cluster; None: a local cluster of
    ``workers`` processes (0: no engine, in this process)."""

    def __init__(self, scheduler: str | None = None, workers: int = 2,
                 connect_timeout: float = 30.0) -> None:
        if scheduler is None and workers < 0:
            raise ValueError(f"workers must be >= 0, not {workers}")
        self.scheduler = scheduler
        self.workers = workers
        self.connect_timeout = connect_timeout  # [s wall] for the scheduler to answer
        self._client = None
        self._cluster = None
        self._previous: tuple[int, float] | None = None

    @property
    def in_process(self) -> bool:
        """No engine: the cases run here, one after the other."""
        return self.scheduler is None and self.workers == 0

    def describe(self) -> str:
        """Where the cases run, for a log line."""
        if self.in_process:
            return "in this process"
        if self._client is None:
            return f"scheduler {self.scheduler}" if self.scheduler else \
                f"local cluster of {self.workers} worker(s)"
        n = len(self._client.scheduler_info(n_workers=-1)["workers"])
        where = self.scheduler or self._client.scheduler.address
        return f"Dask scheduler {where}, {n} worker(s)"

    def __enter__(self) -> CaseEngine:
        if self.in_process:
            return self
        from distributed import Client, LocalCluster

        if self.scheduler:
            try:
                self._client = Client(self.scheduler, timeout=self.connect_timeout)
            except (OSError, TimeoutError, ValueError) as error:
                raise EngineError(f"cannot reach the Dask scheduler {self.scheduler} within "
                                  f"{self.connect_timeout:g} s: {error}") from error
        else:
            self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                         processes=True, dashboard_address=None,
                                         silence_logs=logging.ERROR)
            self._client = Client(self._cluster)
        self._previous = self._client.run_on_scheduler(_configure_scheduler)
        return self

    def __exit__(self, *exc) -> None:
        if self._client is not None:
            try:
                if self._previous is not None and self.scheduler:  # a shared cluster
                    self._client.run_on_scheduler(_configure_scheduler,
                                                  settings=self._previous)
            finally:
                self._client.close()
                self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def wait_for_workers(self, n: int, timeout: float = 60.0) -> None:
        """Block until the cluster has ``n`` workers [s wall at most]."""
        if self._client is not None:
            self._client.wait_for_workers(n, timeout=timeout)

    def run(self, function: Callable[[Any], Any], cases: Sequence[tuple[Hashable, Any]],
            on_result: Callable[[Hashable, Any], None] | None = None) -> dict[Hashable, Any]:
        """``function(argument)`` for every (key, argument) of ``cases`` (keys unique;
        arguments picklable, ``function`` importable on the workers); returns key -> result
        (or :class:`LostCase`), and calls ``on_result(key, result)`` as each finishes."""
        keys = [key for key, _ in cases]
        if len(set(keys)) != len(keys):
            raise ValueError("case keys must be unique")
        results: dict[Hashable, Any] = {}

        def finished(key: Hashable, result: Any) -> None:
            results[key] = result
            if on_result is not None:
                on_result(key, result)

        if self.in_process:
            for key, argument in cases:
                finished(key, function(argument))
            return results
        if self._client is None:
            raise RuntimeError("CaseEngine.run outside its 'with' block")
        from distributed import as_completed

        stamp = f"{time.time_ns():x}"
        arguments = dict(cases)
        futures: dict[Any, Hashable] = {}
        resubmitted: set[Hashable] = set()

        def submit(key: Hashable, attempt: int) -> Any:
            # pure=False and a key of this run: the same case asked twice runs twice
            future = self._client.submit(function, arguments[key], pure=False,
                                         key=f"case-{stamp}-{keys.index(key)}-{attempt}")
            futures[future] = key
            return future

        pending = as_completed([submit(key, 0) for key in keys])
        for future in pending:
            key = futures.pop(future)
            outcome: Any = None
            if future.status == "finished":
                try:
                    outcome = future.result()
                except Exception:  # the result died with its worker before it came
                    outcome = None
            elif future.status == "error":
                outcome = LostCase(key, _lost_reason(future.exception()))
            future.release()
            if outcome is None:  # no result and no error: the case is run again, once
                if key in resubmitted:
                    outcome = LostCase(key, "its result was lost twice with its worker")
                else:
                    resubmitted.add(key)
                    pending.add(submit(key, 1))
                    continue
            finished(key, outcome)
        return results


def _lost_reason(error: BaseException | None) -> str:
    """Why a future gave no result, in a line."""
    name = type(error).__name__ if error is not None else "cancelled"
    if name == "KilledWorker":
        return (f"its worker died {RETRIES + 1} times while running it (the scheduler's "
                f"allowed_failures = {RETRIES})")
    return f"{name}: {error}"
