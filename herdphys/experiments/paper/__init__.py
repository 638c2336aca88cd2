"""The paper room: the paper's study, its methods, the calibration, the findings, figures.

The paper in one call is :mod:`.run`; its stages are the calibration (:mod:`.calibration`,
:mod:`.calibration_plots`), the figure runs, the study (:mod:`.study`, :mod:`.study_plots`,
:mod:`.trajectory_metrics`, on the setups of :mod:`.methods`), then the findings and report
(:mod:`.findings`, :mod:`.report`).

``herdphys.experiments.paper`` was once the module :mod:`.run` is now: its names are still
answered here, with a DeprecationWarning the first time.
"""

from __future__ import annotations

from herdphys.experiments import old_names

_OLD = frozenset({
    "FULL_GAINS", "FULL_ALPHAS", "QUICK_GAINS", "QUICK_ALPHAS", "FORMAT", "StudyFailed",
    "PaperSettings", "FigureRun", "figure_runs", "record_figure_run", "calibration_worlds",
    "Log", "Stages", "PaperPlan", "plan_paper", "run_paper", "draw_figures", "write_report",
    "clear_report"})
"""The names the old module ``herdphys.experiments.paper`` had."""


__getattr__ = old_names(__name__, _OLD)
