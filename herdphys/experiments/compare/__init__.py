"""The compare room: is a variant better than the baseline, on which worlds, by how much.

Variants files (:mod:`.variants`), the compare plan (:mod:`.plan`), pairing by seed
(:mod:`.paired`), the report and figures (:mod:`.report`, :mod:`.plots`), the run itself
(:mod:`.run`) and the shipped studies (``studies/``).

``herdphys.experiments.compare`` was once the module :mod:`.run` is now: its names are still
answered here, with a DeprecationWarning the first time.
"""

from __future__ import annotations

from herdphys.experiments import old_names

_OLD = frozenset({
    "COMPARE_FILE", "RUNS_FILE", "PAIRED_FILE", "REPORT_FILE", "FIGURES_DIR", "SWEEPS_DIR",
    "OUTPUTS", "FOLDERS", "CompareResult", "folder_names", "check_compare_folder",
    "variants_dropped", "prepare_folder", "run_compare", "paired_table", "runs_header",
    "write_runs", "write_paired", "read_paired"})
"""The names the old module ``herdphys.experiments.compare`` had."""


__getattr__ = old_names(__name__, _OLD)
