"""The one loop of many runs: tasks through an executor, kept as they finish, in task order.

Every job of many runs (a sweep, compare's sweeps, the calibration, the paper's figure runs,
the tools' tables) calls :func:`run_tasks`: it starts the executor the caller names (or uses
the one it is given and leaves it open), hands it the tasks, gives each value to ``each`` as
it comes back (to save it, to move a bar), stops the workers on an error or Ctrl-C, and
returns the values **in the tasks' order**, whatever order they finished in, so that what is
computed from them (a fit, a table) is the same bits on any executor.

:class:`Kept` keeps finished values in a file, one JSON line each, so that a stopped batch
started again with the same tasks runs only the rest.
"""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Hashable, Iterator, Sequence
from pathlib import Path
from typing import Any, Generic, TypeVar

from herdphys.experiments.batch.executors import Executor, make_executor
from herdphys.schema.errors import UsageError

T = TypeVar("T")
R = TypeVar("R")


@contextlib.contextmanager
def executor_for(spec: str | Executor | None = None, workers: int | None = None
                 ) -> Iterator[Executor]:
    """The executor ``spec`` names (``processes``, ``serial``, ``dask-local``,
    ``dask://HOST:PORT``), closed afterwards and stopped at once on an error or Ctrl-C; an
    :class:`Executor` given is used as it is and left open (its owner closes it)."""
    owned = spec is None or isinstance(spec, str)
    ex = make_executor(spec, workers)
    try:
        yield ex
    except BaseException:
        if owned:
            ex.close(abort=True)
        raise
    if owned:
        ex.close()


def run_tasks(function: Callable[[T], R], tasks: Sequence[T], *,
              executor: str | Executor | None = None, workers: int | None = None,
              each: Callable[[T, R], None] | None = None,
              failed: Callable[[T, BaseException], R] | None = None) -> list[R]:
    """``function`` of every task on the executor; the values in the tasks' order.

    ``function`` and the tasks must be picklable for a pool or Dask. A task that raises stops
    the batch with its exception, unless ``failed`` turns the exception into the task's value
    (a sweep's failed row). ``each(task, value)`` is called in this process as each task
    finishes, in the order they finish."""
    if not tasks:
        return []
    places: dict[int, list[int]] = {}   # by identity: a task may be in the list twice
    for k, task in enumerate(tasks):
        places.setdefault(id(task), []).append(k)
    values: list[Any] = [None] * len(tasks)
    with executor_for(executor, workers) as ex:
        for task, value, error in ex.map_unordered(function, tasks):
            if error is not None:
                if failed is None:
                    raise error
                value = failed(task, error)
            values[places[id(task)].pop(0)] = value
            if each is not None:
                each(task, value)
    return values


class Kept(Generic[R]):
    """Finished values of a batch in ``path``, one JSON line each after a first line that
    says which batch it is (``identity``): started again on the same batch, :meth:`get` has
    the finished ones and the rest run; another batch's file is refused.

    ``encode`` turns a value into JSON data and ``decode`` back, exactly (floats go through
    JSON as their shortest repr, which reads back to the same bits). A line cut short by a
    killed process is dropped, and its task runs again."""

    def __init__(self, path: Path, identity: dict[str, Any], encode: Callable[[R], Any],
                 decode: Callable[[Any], R]) -> None:
        self.path = path
        self.identity = identity
        self.encode = encode
        self.decode = decode
        self.values: dict[str, R] = {}
        self.opened = False

    @staticmethod
    def key(task: Hashable) -> str:
        return json.dumps(task)

    def load(self, what: str) -> None:
        """Read what an earlier start finished; refuse a file of another batch."""
        if not self.path.exists():
            return
        lines = self.path.read_text(encoding="utf-8").splitlines()
        try:
            head = json.loads(lines[0]) if lines else None
        except ValueError:
            head = None
        if head != self.identity:
            raise UsageError(f"--out {self.path.parent} holds {what} with other arguments "
                             f"({self.path.name}); give the same arguments to resume it, "
                             "another --out, or --force to start over")
        for line in lines[1:]:
            try:
                entry = json.loads(line)
            except ValueError:
                continue   # cut short when the process was killed: it runs again
            self.values[entry["key"]] = self.decode(entry["value"])

    def get(self, key: str) -> R | None:
        return self.values.get(key)

    def open(self) -> None:
        """Start the file afresh (and its folder) with its identity, then what :meth:`load`
        read; the first :meth:`add` does it, so a batch that fails before any task finishes
        writes nothing."""
        from herdphys.io.out_folder import make_out_folder

        make_out_folder(self.path.parent)
        self.opened = True
        with self.path.open("w", encoding="utf-8") as fh:
            fh.write(json.dumps(self.identity) + "\n")
            for key, value in self.values.items():
                fh.write(json.dumps({"key": key, "value": self.encode(value)}) + "\n")

    def add(self, key: str, value: R) -> None:
        """Keep one finished value (appended and flushed at once)."""
        if not self.opened:
            self.open()
        self.values[key] = value
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps({"key": key, "value": self.encode(value)}) + "\n")
