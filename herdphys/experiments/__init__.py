"""Experiments built from many runs, in three rooms over one batch runner.

* :mod:`~herdphys.experiments.batch`: many runs of one world or many tasks: plans and seeds,
  executors (this process, a pool, Dask), resume, the out-folder check, results and progress;
* :mod:`~herdphys.experiments.compare`: variants files, the compare plan, pairing by seed,
  the report and figures, and the shipped studies;
* :mod:`~herdphys.experiments.paper`: the paper's study, methods, calibration, findings and
  figures.

The modules' old paths (``herdphys.experiments.sweep``, ``...compare_plan``, ...) keep
working: importing one warns once (DeprecationWarning) and gives the module at its new path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from collections.abc import Callable
from types import ModuleType
from typing import Any

MOVED = {f"{__name__}.{old}": f"{__name__}.{new}" for old, new in {
    "sweep": "batch.sweep", "plan": "batch.plan", "executors": "batch.executors",
    "lifeline": "batch.lifeline", "results": "batch.results", "columns": "batch.columns",
    "stats": "batch.stats",
    "variants": "compare.variants", "compare_plan": "compare.plan",
    "paired": "compare.paired", "compare_report": "compare.report",
    "compare_plots": "compare.plots", "studies": "compare.studies",
    "study": "paper.study", "methods": "paper.methods", "calibration": "paper.calibration",
    "calibration_plots": "paper.calibration_plots", "findings": "paper.findings",
    "study_plots": "paper.study_plots", "report": "paper.report",
    "trajectory_metrics": "paper.trajectory_metrics",
}.items()}
"""Each old module path and where the module lives now (``compare`` and ``paper`` are the
rooms' own names: their packages answer the old modules' names, see their ``__init__``)."""


def moved(old: str, new: str, stacklevel: int = 3) -> None:
    """Warn that ``old`` is an old path, on the line that used it (warnings skips the import
    machinery's frames)."""
    warnings.warn(f"{old} is an old import path: import from {new}", DeprecationWarning,
                  stacklevel=stacklevel)


def old_names(package: str, names: frozenset[str]) -> Callable[[str], Any]:
    """A room package's ``__getattr__`` for the names of the old module it replaced: each is
    the name in the room's ``run`` module, with a DeprecationWarning the first time."""

    def answer(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = sys.modules[package]
        value = getattr(importlib.import_module(f"{package}.run"), name)
        moved(f"{package}.{name}", f"{package}.run.{name}", stacklevel=3)
        setattr(module, name, value)
        return value

    return answer


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old path in :data:`MOVED` and hands back the module at its new path (the same
    module object, so what a caller patches or reads is the real thing)."""

    def find_spec(self, fullname: str, path: object = None, target: object = None
                  ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return None

    def exec_module(self, module: ModuleType) -> None:
        new = MOVED[module.__name__]
        sys.modules[module.__name__] = importlib.import_module(new)
        moved(module.__name__, new)


if not any(isinstance(finder, _OldPaths) for finder in sys.meta_path):
    sys.meta_path.append(_OldPaths())
