"""What the study tables share: a compare folder's runs.csv by world and variant, and numbers
written as the docs write them."""

from __future__ import annotations

import csv
from pathlib import Path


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
