"""A line on stderr every so many finished runs, for the studies' ``run_tasks`` loops."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable


def every_runs(total: int, every: int = 20) -> Callable[[object, object], None]:
    """An ``each`` callback for :func:`herdphys.experiments.batch.runner.run_tasks` that prints
    ``done/total runs, seconds`` after every ``every`` runs and after the last."""
    began = time.perf_counter()
    finished = 0

    def each(_task: object, _value: object) -> None:
        nonlocal finished
        finished += 1
        if finished % every == 0 or finished == total:
            print(f"{finished}/{total} runs, {time.perf_counter() - began:.0f} s",
                  file=sys.stderr, flush=True)

    return each
