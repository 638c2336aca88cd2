"""Summary statistics of a sweep's runs: mean, standard deviation and a 95% interval.

A number's interval is Student's t interval for the mean, ``mean ± t(0.975, n-1) s / sqrt(n)``,
the usual choice for a few dozen seeds. A yes/no metric (``reached_goal``) is a proportion, for
which that interval is wrong at the ends (all 50 runs reach the goal: a zero-width interval),
so it gets the Wilson score interval instead. Everything is plain Python (no scipy) and computed
in one process in a fixed order, so ``summary.csv`` is the same bits whichever executor ran the
runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from statistics import NormalDist
from typing import Any

Z_975 = NormalDist().inv_cdf(0.975)


@dataclass(frozen=True)
class Estimate:
    """The summary of one metric over one combination's runs (None where undefined)."""

    n: int
    mean: float | None
    std: float | None
    low: float | None
    high: float | None

    def as_json(self) -> dict[str, float | int | None]:
        """The estimate as a study's ``report.json`` holds it."""
        return {"n": self.n, "mean": self.mean, "low": self.low, "high": self.high}


def row_number(row: Mapping[str, Any], key: str) -> float | None:
    """One run's metric as a number; None where the run has none (an empty cell)."""
    value = row.get(key)
    if value is None or value == "":
        return None
    return float(value)


def summarize(values: Sequence[float]) -> Estimate:
    """Mean, sample standard deviation and t interval of numbers (std needs n >= 2)."""
    n = len(values)
    if n == 0:
        return Estimate(0, None, None, None, None)
    mean = math.fsum(values) / n
    if n == 1:
        return Estimate(1, mean, None, None, None)
    std = math.sqrt(math.fsum((x - mean) ** 2 for x in values) / (n - 1))
    half = t_quantile_975(n - 1) * std / math.sqrt(n)
    return Estimate(n, mean, std, mean - half, mean + half)


def summarize_proportion(values: Sequence[bool]) -> Estimate:
    """Share of true values, its sample standard deviation, and the Wilson 95% interval."""
    n = len(values)
    if n == 0:
        return Estimate(0, None, None, None, None)
    k = sum(1 for v in values if v)
    p = k / n
    std = math.sqrt(p * (1.0 - p) * n / (n - 1)) if n > 1 else None
    z2 = Z_975 * Z_975
    denom = 1.0 + z2 / n
    center = (p + z2 / (2 * n)) / denom
    half = Z_975 * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n)) / denom
    return Estimate(n, p, std, max(0.0, center - half), min(1.0, center + half))


@lru_cache(maxsize=512)
def t_quantile_975(df: int) -> float:
    """The 0.975 quantile of Student's t with ``df`` degrees of freedom (bisection on the cdf)."""
    if df < 1:
        raise ValueError("df must be >= 1")
    lo, hi = 0.0, 16.0
    while t_cdf(hi, df) < 0.975:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if t_cdf(mid, df) < 0.975:
            lo = mid
        else:
            hi = mid
    return hi


def t_cdf(t: float, df: float) -> float:
    """Student's t cumulative distribution, through the regularized incomplete beta."""
    x = df / (df + t * t)
    tail = 0.5 * _betainc(df / 2.0, 0.5, x)
    return 1.0 - tail if t > 0 else tail


def _betainc(a: float, b: float, x: float) -> float:
    """Regularized incomplete beta I_x(a, b) (continued fraction, Numerical Recipes 6.4)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = (math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                 + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(log_front) * _betacf(a, b, x) / a
    return 1.0 - math.exp(log_front) * _betacf(b, a, 1.0 - x) / b


def _betacf(a: float, b: float, x: float) -> float:
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 10_000):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-16:
            break
    return h
