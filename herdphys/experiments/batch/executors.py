"""Where a sweep's runs execute: this process, a local process pool, or a Dask cluster.

Every executor does one thing, :meth:`Executor.map_unordered`: call a function on each task and
yield ``(task, value, error)`` as runs finish, in any order (the sweep sorts its rows). Only a
bounded number of tasks is in flight at a time, so a sweep of 100 000 runs does not queue
100 000 worlds, and Ctrl-C stops it quickly.

* ``serial``: in this process, one run after another (what ``--workers 1`` gives).
* ``processes``: a pool of ``--workers`` processes started with ``spawn`` on every platform
  (forking a process that holds threads, such as tqdm's or Dask's, can hang). A worker ignores
  Ctrl-C; the sweep stops the pool. A worker ends when its parent dies, however it dies
  (:mod:`herdphys.experiments.batch.lifeline`), so a killed sweep leaves nothing running.
* ``dask://HOST:PORT``: an existing Dask scheduler (``tcp://HOST:PORT``); ``dask-local`` starts a
  ``LocalCluster`` of ``--workers`` single-threaded worker processes (which Dask ends when
  their parent dies). Dask is imported only here, and only when asked for.

A run is a pure function of its world and seed, so which executor ran it, and where, does not
change its numbers.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from typing import Any, Protocol, TypeVar

from herdphys.experiments.batch.lifeline import die_with_parent
from herdphys.schema.errors import HerdphysError, UsageError
from herdphys.schema.version import __version__

T = TypeVar("T")
Finished = tuple[Any, Any, BaseException | None]
"""(task, value, error): error is None when the call returned ``value``."""

INSTALL_HINT = "pip install 'herdphys[cluster]'"


class WorkersLost(HerdphysError):
    """The executor lost its workers; the runs finished so far are kept."""

    exit_code = 1


class Executor(Protocol):
    """Runs tasks somewhere and yields them back as they finish."""

    description: str

    @property
    def slots(self) -> int:
        """How many runs can go at once (for the number of tasks kept in flight)."""
        ...

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]
                      ) -> Iterator[Finished]: ...

    def close(self, abort: bool = False) -> None: ...


def available_cores() -> int:
    """Cores this process may use (its affinity mask where the platform has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


class SerialExecutor:
    """Runs in this process, in order: no start-up cost, and the easiest to debug."""

    description = "this process"
    slots = 1

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]
                      ) -> Iterator[Finished]:
        for task in tasks:
            try:
                value = fn(task)
            except Exception as exc:
                yield task, None, exc
            else:
                yield task, value, None

    def close(self, abort: bool = False) -> None:
        pass


def lost_workers_advice(finished: int) -> str:
    """What to do about workers that died, after ``finished`` tasks came back. Workers are
    spawned, so each imports the script that started them: one that starts runs at its top
    level, unguarded, makes every worker try to start workers of its own and die before it
    runs anything, and running it again fails the same way."""
    main = sys.modules.get("__main__")
    script = getattr(main, "__file__", None)
    spec = getattr(main, "__spec__", None)
    ours = spec is not None and (spec.name or "").partition(".")[0] == "herdphys"
    if finished == 0 and script is not None and not ours:
        return (f"worker processes import {script} as they start, so a script must start "
                "runs under `if __name__ == \"__main__\":` (see docs/sweeps.md, From Python)")
    return "the finished runs are kept, run the same command again to go on"


def _start_worker(parent_pid: int, kernel_signal: bool) -> None:
    """First thing in each pool worker: Ctrl-C is the parent's to handle, and the worker ends
    when the parent does, however the parent dies (see
    :mod:`herdphys.experiments.batch.lifeline`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid, kernel_signal)


class ProcessExecutor:
    """A pool of ``workers`` processes on this machine."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or available_cores()
        if self.workers < 1:
            raise UsageError(f"--workers {self.workers}: must be >= 1")
        self.description = f"{self.workers} process{'es' if self.workers > 1 else ''}"
        self.slots = self.workers
        self._pool: cf.ProcessPoolExecutor | None = None

    def _get_pool(self) -> cf.ProcessPoolExecutor:
        if self._pool is None:
            # The workers start from this thread: the kernel's parent-death signal follows the
            # thread, so it is asked for only from the main one (whose end is the process's).
            main_thread = threading.current_thread() is threading.main_thread()
            self._pool = cf.ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("spawn"),
                initializer=_start_worker, initargs=(os.getpid(), main_thread))
        return self._pool

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]
                      ) -> Iterator[Finished]:
        pool = self._get_pool()
        todo = iter(tasks)
        pending: dict[cf.Future[Any], Any] = {}
        window = 4 * self.workers

        def fill() -> None:
            for task in todo:
                pending[pool.submit(fn, task)] = task
                if len(pending) >= window:
                    return

        finished = 0
        try:
            fill()
            while pending:
                done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                for future in done:
                    task = pending.pop(future)
                    try:
                        value = future.result()
                    except cf.process.BrokenProcessPool as exc:
                        raise WorkersLost(f"a worker process died ({exc}); "
                                          f"{lost_workers_advice(finished)}") from None
                    except Exception as exc:
                        yield task, None, exc
                    else:
                        yield task, value, None
                    finished += 1
                fill()
        finally:
            for future in pending:
                future.cancel()

    def close(self, abort: bool = False) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if abort:
            terminate = getattr(pool, "terminate_workers", None)   # Python 3.14+
            if terminate is not None:
                terminate()
            else:
                for process in list(getattr(pool, "_processes", {}).values()):
                    process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
        else:
            pool.shutdown(wait=True)


@contextlib.contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore Ctrl-C while starting worker processes (only the main thread may do this)."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:   # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _herdphys_version() -> str:
    """Run on each Dask worker: which herdphys it imports."""
    from herdphys.schema import version

    return version.__version__


class DaskExecutor:
    """Runs on a Dask distributed cluster: an existing scheduler, or a LocalCluster."""

    def __init__(self, address: str | None = None, workers: int | None = None,
                 processes: bool = True, client: Any = None, label: str | None = None) -> None:
        label = label or ("dask-local" if address is None else address)
        distributed = import_distributed(label)
        self._cluster: Any = None
        self._owns_client = client is None
        if client is not None:
            self.client = client
            self.description = f"Dask cluster {client.scheduler.address}"
        elif address is None:
            import logging

            n = workers or available_cores()
            with _sigint_ignored():   # inherited by the worker processes: Ctrl-C is ours
                self._cluster = distributed.LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=processes,
                    dashboard_address=None, silence_logs=logging.CRITICAL)
            self.client = distributed.Client(self._cluster)
            kind = "processes" if processes else "threads"
            self.description = f"Dask LocalCluster ({n} worker {kind})"
        else:
            try:
                self.client = distributed.Client(address, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise UsageError(f"--executor {label}: cannot reach the Dask scheduler "
                                 f"({_one_line(exc)})") from None
            self.description = f"Dask scheduler {address}"
        self._distributed = distributed
        self._check_workers()

    @property
    def slots(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def _check_workers(self) -> None:
        """Every worker must import the same herdphys as this process."""
        try:
            versions = self.client.run(_herdphys_version)
        except Exception as exc:
            self.close()
            raise UsageError(f"a Dask worker cannot run herdphys ({_one_line(exc)}); install "
                             "herdphys on every worker machine") from None
        wrong = {addr: v for addr, v in versions.items() if v != __version__}
        if wrong:
            self.close()
            listed = ", ".join(f"{addr} has {v}" for addr, v in sorted(wrong.items()))
            raise UsageError(f"Dask workers run another herdphys than this {__version__}: "
                             f"{listed}")

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]
                      ) -> Iterator[Finished]:
        distributed = self._distributed
        todo = iter(tasks)
        pending: dict[Any, Any] = {}
        done_queue = distributed.as_completed()

        window = max(64, 4 * self.slots)   # asks the scheduler: once, not per run

        def fill() -> None:
            for task in todo:
                future = self.client.submit(fn, task, pure=False)
                pending[future] = task
                done_queue.add(future)
                if len(pending) >= window:
                    return

        try:
            fill()
            for future in done_queue:
                task = pending.pop(future)
                if future.status == "cancelled":
                    raise WorkersLost("the Dask scheduler cancelled the runs; the finished "
                                      "runs are kept, run the same command again to go on")
                try:
                    value = future.result()
                except Exception as exc:   # KilledWorker: the run took its workers down
                    yield task, None, exc
                else:
                    yield task, value, None
                fill()
        finally:
            if pending:
                self.client.cancel(list(pending))

    def close(self, abort: bool = False) -> None:
        if self._owns_client:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def import_distributed(what: str) -> Any:
    """``dask.distributed``, or a one-line error saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise UsageError(f"--executor {what} needs Dask: {INSTALL_HINT}") from None
    return distributed


def check_executor_spec(spec: str | None) -> None:
    """Refuse ``--executor`` text that names no executor (before anything starts)."""
    spec = spec or "processes"
    if spec in ("serial", "processes", "dask-local"):
        return
    if spec.startswith("dask://") and spec.removeprefix("dask://"):
        return
    raise UsageError(f"--executor {spec}: expected processes, serial, dask-local or "
                     "dask://HOST:PORT")


def make_executor(spec: str | Executor | None = None, workers: int | None = None) -> Executor:
    """An executor from ``--executor`` text: ``processes`` (default), ``serial``,
    ``dask-local`` or ``dask://HOST:PORT``. ``processes`` with one worker runs serially."""
    if spec is not None and not isinstance(spec, str):
        return spec
    spec = spec or "processes"
    check_executor_spec(spec)
    if spec == "serial":
        return SerialExecutor()
    if spec == "processes":
        if workers == 1:
            return SerialExecutor()
        return ProcessExecutor(workers)
    if spec == "dask-local":
        return DaskExecutor(None, workers)
    rest = spec.removeprefix("dask://")
    return DaskExecutor(rest if "://" in rest else f"tcp://{rest}", label=spec)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
