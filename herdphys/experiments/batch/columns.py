"""The metric columns of a sweep's rows: a run's nested metrics flattened to dotted names.

Its own module so that planning a sweep (which probes a run for its columns) and writing its
results both read it, neither importing the other."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

TIMING = ("timing.wall_time_s", "timing.steps_per_second")
TAIL = ("error", *TIMING)
OWN_METRICS = {"seed": None, "error": None, "wall_time_s": TIMING[0],
               "steps_per_second": TIMING[1]}
"""Metrics a run reports that the row has elsewhere: dropped, or renamed to a timing column."""

def flatten(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"danger": {"D1": {"entries": 2}}}`` -> ``{"danger.D1.entries": 2}``."""
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def metric_columns(metrics: Mapping[str, Any]) -> list[str]:
    """The metric columns a run's metrics fill, in the run's order."""
    return [name for name in flatten(metrics) if name not in OWN_METRICS]
