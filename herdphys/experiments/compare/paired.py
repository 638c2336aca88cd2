"""Paired differences: a variant against the baseline, seed by seed.

Every variant of a world runs on the same seeds as the baseline, so the question "is it
better, by how much, how sure" is asked of the per-seed differences ``variant - baseline``
(the herd's start and noise cancel out; only the variant's doing is left). For each world,
variant and metric:

* ``n``: the seeds where both runs finished and both have a value (``time_to_goal``: where
  both reached the goal); ``baseline_mean`` and ``variant_mean`` are over those seeds, so
  ``diff_mean`` is their difference;
* ``ci_low``, ``ci_high``: the 95% interval of the mean difference, Student's t
  (:func:`herdphys.experiments.batch.stats.summarize`, the studies' own). Not a bootstrap: at the
  few seeds a comparison runs (3 to 20) a percentile bootstrap's interval is too narrow (with
  4 seeds it cannot be wider than the range of the differences, so it says "sure" where t
  says "not yet"), and t needs no random draws, so the file is the same bits every time;
* ``sign_p``: the exact two-sided sign test on the non-zero differences: no assumption about
  their distribution, for a metric such as strikes whose differences are a few large counts;
* ``worst_seed``, ``worst_world``, ``worst_diff``: the run where the variant did worst against
  the baseline (largest difference in the worse direction, or the largest in size for a
  metric with no better direction), to rerun and look at.

A variant identical to the baseline runs the same worlds on the same seeds and so differs by
exactly 0 [0, 0] on every simulated metric (the timing columns are not simulated).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from herdphys.engine import metrics as _shipped  # noqa: F401  (registers the shipped metrics)
from herdphys.engine.reporter import Better, describe
from herdphys.experiments.batch.results import parse_cell
from herdphys.experiments.batch.stats import summarize

RUN_HEADER_BETTER: dict[str, Better] = {
    "timing.wall_time_s": "lower", "timing.steps_per_second": "higher"}
"""The run header's numbers that are no metric of their own (every metric says its own way,
:attr:`~herdphys.engine.reporter.Reporter.better`)."""


def better(metric: str) -> Better:
    """Which way a metric is better, ``lower`` or ``higher``, as its reporter declares (a
    plugin's too); None when it declares neither (lead distance), or for a controller's
    telemetry. ``danger.D1.entries`` asks the ``danger`` reporter about ``entries``."""
    if metric in RUN_HEADER_BETTER:
        return RUN_HEADER_BETTER[metric]
    found = describe(metric)
    return None if found is None else found.better


@dataclass(frozen=True)
class Pair:
    """One seed of one world: the baseline's value and the variant's."""

    world: str
    seed: int
    baseline: float
    variant: float

    @property
    def diff(self) -> float:
        return self.variant - self.baseline


@dataclass(frozen=True)
class Paired:
    """A variant against the baseline on one metric of one world (or ``all``, pooled)."""

    world: str
    variant: str
    metric: str
    n: int
    baseline_mean: float | None
    variant_mean: float | None
    diff_mean: float | None
    ci_low: float | None
    ci_high: float | None
    sign_p: float | None
    worst_seed: int | None
    worst_world: str | None
    worst_diff: float | None
    better: str | None
    unit: str = ""
    """The metric's unit, as its reporter declares it (a plugin's too)."""
    label: str = ""
    """The metric's name for people, as its reporter declares it (empty: none declares it)."""
    against: str | None = None
    """The variant this one is paired with: the baseline, or the other side of a contrast
    (``contrasts.csv`` has it as a column; ``paired.csv``, all against the baseline, not)."""

    @property
    def significant(self) -> bool:
        """The 95% interval excludes 0."""
        return self.ci_low is not None and self.ci_high is not None and (
            self.ci_low > 0 or self.ci_high < 0)

    @property
    def identical(self) -> bool:
        """Every paired difference is exactly 0 (a layer that never acted, say): a mean of
        0 whose interval is [0, 0] (or, with one seed, none) has no difference to spread."""
        return self.n > 0 and self.diff_mean == 0.0 and self.ci_low in (None, 0.0) \
            and self.ci_high in (None, 0.0)

    @property
    def verdict(self) -> str | None:
        """``better`` or ``worse`` for a significant difference of a metric with a better
        direction, ``higher`` or ``lower`` for one without; None when not significant."""
        if not self.significant or self.diff_mean is None:
            return None
        up = self.diff_mean > 0
        if self.better is None:
            return "higher" if up else "lower"
        return "better" if up == (self.better == "higher") else "worse"

    def row(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in COLUMNS}


COLUMNS = ("world", "variant", "metric", "n", "baseline_mean", "variant_mean", "diff_mean",
           "ci_low", "ci_high", "sign_p", "worst_seed", "worst_world", "worst_diff", "better",
           "unit", "label")
"""``paired.csv``'s columns, in order."""
CONTRAST_COLUMNS = ("world", "variant", "against", *COLUMNS[2:])
"""``contrasts.csv``'s columns: ``paired.csv``'s with ``against`` (its ``baseline_mean`` is
the mean of ``against``)."""


def paired(world: str, variant: str, metric: str, pairs: Sequence[Pair],
           against: str | None = None) -> Paired:
    """The paired difference of ``pairs`` (in seed order) with its interval and tests."""
    direction = better(metric)
    said = describe(metric)
    unit, label = ("", "") if said is None else (said.unit, said.label)
    if not pairs:
        return Paired(world, variant, metric, 0, None, None, None, None, None, None, None,
                      None, None, direction, unit, label, against)
    diffs = [p.diff for p in pairs]
    est = summarize(diffs)
    n = len(pairs)
    worst = max(pairs, key=lambda p: _badness(p.diff, direction))
    return Paired(world, variant, metric, n, math.fsum(p.baseline for p in pairs) / n,
                  math.fsum(p.variant for p in pairs) / n, est.mean, est.low, est.high,
                  sign_test(diffs), worst.seed, worst.world, worst.diff, direction, unit, label,
                  against)


def _badness(diff: float, direction: str | None) -> float:
    if direction == "lower":
        return diff
    if direction == "higher":
        return -diff
    return abs(diff)


def sign_test(diffs: Sequence[float]) -> float:
    """Exact two-sided sign test: the chance of a split of signs at least this lopsided
    among the non-zero differences if each sign were a fair coin (1 when all are zero)."""
    up = sum(1 for d in diffs if d > 0)
    down = sum(1 for d in diffs if d < 0)
    m = up + down
    if m == 0:
        return 1.0
    tail = math.fsum(math.comb(m, k) for k in range(min(up, down) + 1)) / 2.0 ** m
    return min(1.0, 2.0 * tail)


def value(row: Mapping[str, str], metric: str) -> float | None:
    """A run's metric (a ``results.csv`` cell) as a number, true/false as 1/0; None for a
    failed run or an empty cell."""
    if row.get("status") != "ok":
        return None
    cell = parse_cell(row.get(metric, ""))
    if cell is None or isinstance(cell, str):
        return None
    return float(cell)


def pairs_of(rows: Sequence[Mapping[str, str]], world: str, baseline: str, variant: str,
             metric: str, key: str = "variant") -> list[Pair]:
    """The seeds where the variant's run and the baseline's both have the metric (rows of
    text cells, as ``results.csv`` holds them)."""
    base = {r["seed_index"]: r for r in rows if r[key] == baseline}
    out = []
    for r in sorted((r for r in rows if r[key] == variant), key=lambda r: int(r["seed_index"])):
        b = base.get(r["seed_index"])
        if b is None:
            continue
        x, y = value(b, metric), value(r, metric)
        if x is not None and y is not None:
            out.append(Pair(world, int(r["seed"]), x, y))
    return out
