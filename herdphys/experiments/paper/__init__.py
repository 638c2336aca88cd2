"""The paper room: the paper's study, its methods, the calibration, the findings, figures.

The paper in one call is :mod:`.run`; its stages are the calibration (:mod:`.calibration`,
:mod:`.calibration_plots`), the figure runs, the study (:mod:`.study`, :mod:`.study_plots`,
:mod:`.trajectory_metrics`, on the setups of :mod:`.methods`), then the findings and report
(:mod:`.findings`, :mod:`.report`).

``herdphys.experiments.paper`` was once the module :mod:`.run` is now: its names are still
answered here, with a DeprecationWarning the first time.
"""

from __future__ import annotations

import importlib
from typing import Any

_OLD = frozenset({
    "FULL_GAINS", "FULL_ALPHAS", "QUICK_GAINS", "QUICK_ALPHAS", "FORMAT", "StudyFailed",
    "PaperSettings", "FigureRun", "figure_runs", "record_figure_run", "calibration_worlds",
    "Log", "Stages", "PaperPlan", "plan_paper", "run_paper", "draw_figures", "write_report",
    "clear_report"})
"""The names the old module ``herdphys.experiments.paper`` had."""


def __getattr__(name: str) -> Any:
    if name not in _OLD:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from herdphys.experiments import moved

    value = getattr(importlib.import_module(f"{__name__}.run"), name)
    moved(f"{__name__}.{name}", f"{__name__}.run.{name}", stacklevel=3)
    globals()[name] = value
    return value
