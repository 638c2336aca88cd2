"""What the study tables share: a compare folder's runs.csv by world and variant, and numbers
written as the docs write them."""

from __future__ import annotations

import csv
from pathlib import Path

from herdphys.engine.reporter import describe


def heading(short: str, metric: str) -> str:
    """A column's heading: ``short`` with the unit the metric's reporter declares,
    ``flight (cow s)``."""
    import herdphys.engine.metrics  # noqa: F401  (registers the shipped metrics)

    said = describe(metric)
    return f"{short} ({said.unit})" if said is not None and said.unit else short


def number(value: float, decimals: int) -> str:
    """``13 162``, ``0.0``: a space between thousands, as the docs write numbers."""
    return f"{value:,.{decimals}f}".replace(",", " ")


def groups(runs: Path) -> dict[tuple[str, str], list[dict[str, str]]]:
    """runs.csv's rows by (world, variant), in the file's order."""
    found: dict[tuple[str, str], list[dict[str, str]]] = {}
    with runs.open() as fh:
        for row in csv.DictReader(fh):
            found.setdefault((row["world"], row["variant"]), []).append(row)
    return found
