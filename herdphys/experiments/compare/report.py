"""``report.md`` of a comparison: what holds on every world first, then a table per world.

Each table has a row per variant and a column per metric; the baseline's row gives its means,
each variant's cell its mean over the seeds paired with the baseline and, in brackets, the
paired difference with its 95% interval (:mod:`herdphys.experiments.compare.paired`). A difference
whose interval excludes 0 is bold, with ✓ where it is better and ✗ where worse (for a metric
that has a better direction). The file's contrasts (pairs of variants, such as a unicycle
against a holonomic robot on the same ground) follow, read the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from herdphys.engine.reporter import describe
from herdphys.experiments.batch.plan import shown_path
from herdphys.experiments.batch.stats import summarize
from herdphys.experiments.compare.paired import Paired, value
from herdphys.experiments.compare.variants import ALL, Partial

if TYPE_CHECKING:
    from herdphys.experiments.batch.results import Row
    from herdphys.experiments.compare.plan import ComparePlan

Rows = Mapping[str, Sequence["Row"]]
"""Each world's runs (``results.csv`` rows of text cells), by world name."""

MARK = {"better": " ✓", "worse": " ✗"}


def digits(x: float) -> int:
    """Decimal places for ``x``: about three figures, and never fewer than two significant
    ones (``0.000094``, not ``0.000``)."""
    size = abs(x)
    if 0 < size < 0.01:
        return min(1 - math.floor(math.log10(size)), 15)
    return 0 if size >= 100 else 1 if size >= 10 else 2 if size >= 1 else 3


def num(x: float | None, places: int | None = None, sign: bool = False) -> str:
    """A number for a table: three figures or so, thousands spaced (``12 680``, ``0.123``)."""
    if x is None or not math.isfinite(x):
        return "–"
    if x == 0 and not sign:
        return "0"
    places = digits(x) if places is None else places
    text = f"{x:+,.{places}f}" if sign else f"{x:,.{places}f}"
    return text.replace(",", " ")


def difference(p: Paired) -> str:
    """``-13.7 [-17.7, -9.6]``, bold when the interval excludes 0, with its mark."""
    if p.diff_mean is None:
        return "–"
    if p.identical:
        return "identical"
    scale = max(abs(v) for v in (p.diff_mean, p.ci_low or 0.0, p.ci_high or 0.0))
    places = digits(scale) if scale else 1
    if p.significant:   # a clear difference, however small, shows its own figures
        places = max(places, digits(p.diff_mean))
    text = num(p.diff_mean, places, sign=True)
    if p.ci_low is not None and p.ci_high is not None:
        text += f" [{num(p.ci_low, places, sign=True)}, {num(p.ci_high, places, sign=True)}]"
    if p.significant:
        text = f"**{text}**{MARK.get(p.verdict or '', '')}"
    return text


def _names(worlds: Sequence[str], most: int = 3) -> str:
    """``crossing, gate`` (or ``5 worlds`` when there are many)."""
    return ", ".join(worlds) if len(worlds) <= most else f"{len(worlds)} worlds"


def _sides(plan: ComparePlan, table: Sequence[Paired]) -> list[tuple[str, str]]:
    """The pairs ``(variant, against)`` of a table, in its order."""
    return list(dict.fromkeys((p.variant, p.against or plan.baseline) for p in table))


def everywhere(plan: ComparePlan, table: Sequence[Paired]) -> list[str]:
    """One sentence per variant (or contrast): what its paired differences agree on across
    the worlds."""
    by = {(p.world, p.variant, p.against or plan.baseline, p.metric): p for p in table}
    worlds = [w.name for w in plan.worlds]
    lines = []
    for variant, against in _sides(plan, table):
        agreed, unclear, mixed, identical = [], [], [], []
        for metric in plan.metrics:
            cells = [by[(w, variant, against, metric)] for w in worlds
                     if by[(w, variant, against, metric)].n >= 2]
            if not cells:
                continue
            verdicts = {c.verdict for c in cells}
            if all(c.identical for c in cells):
                identical.append(f"`{metric}`")
            elif verdicts == {None}:
                unclear.append(f"`{metric}`")
            elif len(verdicts) == 1:
                (verdict,) = verdicts
                word = "lower" if (cells[0].diff_mean or 0.0) < 0 else "higher"
                what = word if verdict in ("higher", "lower") else f"{word} ({verdict})"
                pooled = by[(ALL, variant, against, metric)]
                lines_where = "" if len(cells) == len(worlds) else \
                    f" on the {len(cells)} worlds where it has values"
                agreed.append(f"`{metric}` {what}{lines_where}, pooled {difference(pooled)}")
            else:
                counts = [f"{v} on {_names([c.world for c in cells if c.verdict == v])}"
                          for v in ("better", "worse", "higher", "lower")
                          if any(c.verdict == v for c in cells)]
                unsure = sum(1 for c in cells if c.verdict is None)
                if unsure:
                    counts.append(f"no clear difference on the other {unsure}")
                mixed.append(f"`{metric}` ({'; '.join(counts)})")
        where = "on every world" if len(worlds) > 1 else f"on {worlds[0]}"
        parts = []
        if agreed:
            parts.append(f"{where}, {'; '.join(agreed)}")
        if mixed:
            parts.append(f"it depends on the world for {', '.join(mixed)}")
        if unclear:
            parts.append(f"no difference the seeds can tell anywhere in {', '.join(unclear)}")
        if identical:
            parts.append(f"identical to {'the baseline' if against == plan.baseline else against}"
                         f" on every seed in {', '.join(identical)}")
        text = ". ".join(p[0].upper() + p[1:] for p in parts) if parts else \
            "No metric has paired values"
        same = [by[(w, variant, against, m)] for w in worlds for m in plan.metrics]
        if any(c.n for c in same) and all(c.n == 0 or c.identical for c in same):
            text = (f"Identical to {'the baseline' if against == plan.baseline else against} "
                    "on every seed of every world, 0 [0, 0] on every metric (the runs are "
                    "paired)")
        lines.append(f"**{variant}** against **{against}**: {text}.")
    return lines


def _sets(partial: Partial) -> list[str]:
    return [*partial.assignments, *(f"plugin {Path(ref).name}" for ref in partial.plugins)]


def variant_lines(plan: ComparePlan) -> list[str]:
    """What each variant sets on every world, as ``--set`` assignments (compare.json has them
    in full), and what the comparison sets on every world before them."""
    lines = []
    common = _sets(plan.spec.common)
    if common:
        lines += ["Every world first gets " + ", ".join(f"`{a}`" for a in common) + ".", ""]
    for variant in plan.spec.variants:
        role = " (baseline)" if variant.name == plan.baseline else ""
        sets = ", ".join(f"`{a}`" for a in _sets(variant.partial)) or "the world as it is"
        lines.append(f"- **{variant.name}**{role}: {sets}")
    return lines


def _baseline_mean(plan: ComparePlan, rows: Rows, world: str, metric: str) -> str:
    values = [value(r, metric) for r in rows[world] if r["variant"] == plan.baseline]
    est = summarize([v for v in values if v is not None])
    return num(est.mean)


def _unpaired(plan: ComparePlan, rows: Rows, world: str, variant: str, metric: str) -> str:
    """A metric only the variant has (its own layer's telemetry, say): its mean, unpaired."""
    worlds = [w.name for w in plan.worlds] if world == ALL else [world]
    values = [value(r, metric) for w in worlds for r in rows[w] if r["variant"] == variant]
    est = summarize([v for v in values if v is not None])
    return "–" if est.mean is None else f"{num(est.mean)} (the baseline has none)"


def heading(metric: str) -> str:
    """A metric's column heading: its key, with the unit its reporter declares."""
    said = describe(metric)
    return f"`{metric}` ({said.unit})" if said is not None and said.unit else f"`{metric}`"


def metric_lines(plan: ComparePlan) -> list[str]:
    """What each compared metric is, as its reporter declares it (a plugin's too): its label,
    unit, which way is better and what it measures; a key no reporter owns is left out."""
    lines = []
    for metric in plan.metrics:
        said = describe(metric)
        if said is None or "." in metric:
            continue
        facts = [f for f in (said.unit, said.better and f"{said.better} is better") if f]
        lines.append(f"- `{metric}`, {said.label}" + (f" ({', '.join(facts)})" if facts else "")
                     + (f": {said.meaning}" if said.meaning else ""))
    return lines


def world_table(plan: ComparePlan, rows: Rows, world: str, table: Sequence[Paired]
                ) -> list[str]:
    by = {(p.variant, p.metric): p for p in table if p.world == world}
    lines = ["| variant | " + " | ".join(heading(m) for m in plan.metrics) + " |",
             "|---|" + "---:|" * len(plan.metrics)]
    if world != ALL:
        lines.append(f"| {plan.baseline} (baseline) | " + " | ".join(
            _baseline_mean(plan, rows, world, m) for m in plan.metrics) + " |")
    seeds = plan.seeds * (len(plan.worlds) if world == ALL else 1)
    for variant in plan.variants:
        if variant == plan.baseline:
            continue
        cells = []
        for metric in plan.metrics:
            p = by[(variant, metric)]
            if p.n == 0:
                cells.append(_unpaired(plan, rows, world, variant, metric))
                continue
            cell = f"{num(p.variant_mean)}<br>{difference(p)}"
            if p.n != seeds:
                cell += f" (n = {p.n})"
            cells.append(cell)
        lines.append(f"| {variant} | " + " | ".join(cells) + " |")
    return lines


def contrast_table(plan: ComparePlan, world: str, contrasts: Sequence[Paired]) -> list[str]:
    """A row per contrast ``variant - against`` on one world: each metric's mean of
    ``against`` and of ``variant`` over their paired seeds, and the paired difference."""
    by = {(p.variant, p.against, p.metric): p for p in contrasts if p.world == world}
    lines = ["| variant - against | " + " | ".join(f"`{m}`" for m in plan.metrics) + " |",
             "|---|" + "---:|" * len(plan.metrics)]
    seeds = plan.seeds * (len(plan.worlds) if world == ALL else 1)
    for variant, against in plan.contrasts:
        cells = []
        for metric in plan.metrics:
            p = by[(variant, against, metric)]
            if p.n == 0:
                cells.append("–")
                continue
            cell = f"{num(p.baseline_mean)} → {num(p.variant_mean)}<br>{difference(p)}"
            if p.n != seeds:
                cell += f" (n = {p.n})"
            cells.append(cell)
        lines.append(f"| {variant} - {against} | " + " | ".join(cells) + " |")
    return lines


def contrast_lines(plan: ComparePlan, contrasts: Sequence[Paired]) -> list[str]:
    """The report's section on the file's contrasts (none when it names none)."""
    if not contrasts:
        return []
    lines = ["## Contrasts", "",
             "Pairs of variants the file names, paired by seed as every variant is with the "
             "baseline: each cell is the mean of `against` → the mean of `variant` over their "
             "paired seeds and, under it, the mean per-seed difference (variant - against) "
             "with its 95% interval (contrasts.csv has every column of paired.csv).", "",
             " ".join(everywhere(plan, contrasts)), ""]
    worlds = [*(w.name for w in plan.worlds), *([ALL] if len(plan.worlds) > 1 else [])]
    for world in worlds:
        lines += [f"### {'All worlds pooled' if world == ALL else world}", "",
                  *contrast_table(plan, world, contrasts), ""]
    return lines


def render(plan: ComparePlan, table: Sequence[Paired], rows: Rows, command: str,
           figures: str | None = "figures", contrasts: Sequence[Paired] = ()) -> str:
    """The whole report (see the module's docs) from the paired table and the runs, and the
    file's contrasts after the worlds' tables."""
    failed = {w: sum(1 for r in world_rows if r["status"] != "ok")
              for w, world_rows in rows.items()}
    n_worlds, n_variants = len(plan.worlds), len(plan.variants)
    lines = [
        f"# {plan.spec.title or 'Every variant against ' + plan.baseline}",
        "",
        f"Every variant against **{plan.baseline}**: "
        f"{n_worlds} world{'s' if n_worlds != 1 else ''} x {n_variants} variants x "
        f"{plan.seeds} seeds = {plan.size} runs ({sum(failed.values())} failed), paired by seed: "
        "every variant ran on the baseline's seeds of each world. Under each mean, the mean "
        "of the per-seed differences (variant - baseline) and its 95% interval (Student's t, "
        "see paired.csv for the sign test and the worst seed). **Bold**: the interval "
        "excludes 0, ✓ better, ✗ worse (for a metric with a better direction). A mean is over "
        "the seeds where both runs have a value; n says how many when some lack one "
        "(`time_to_goal` of a run that never arrived).",
        "",
    ]
    if plan.quick is not None:
        lines += [f"**{plan.quick.describe()}.**", ""]
    if command:
        lines += [f"    {command}", ""]
    lines += ["## The variants", "", *variant_lines(plan), ""]
    if metric_lines(plan):
        lines += ["## The metrics", "", *metric_lines(plan), ""]
    lines += ["## What holds everywhere", "", " ".join(everywhere(plan, table)), ""]
    for world in [*(w.name for w in plan.worlds), *([ALL] if n_worlds > 1 else [])]:
        if world == ALL:
            lines += ["## All worlds pooled", "",
                      "Every world's paired seeds together (worlds differ, so this mixes "
                      "their spreads: read it after the worlds' own tables).", ""]
        else:
            source = next(w for w in plan.worlds if w.name == world)
            lines += [f"## {world}", "", f"`{shown_path(source.plan.world_path)}`"
                      + (f" ({source.source.made_by})" if source.source.made_by else "")
                      + f", runs of up to {source.duration:g} s.", ""]
            if failed[world]:
                lines += [f"{failed[world]} runs failed (their rows in runs.csv say why).", ""]
        lines += [*world_table(plan, rows, world, table), ""]
    lines += contrast_lines(plan, contrasts)
    files = ["`runs.csv` (every run)", "`paired.csv` (every difference, with its sign test "
             "and worst seed)"]
    if contrasts:
        files.append("`contrasts.csv` (the contrasts' differences)")
    if figures is not None:
        files.append(f"`{figures}/` (a figure per metric)")
    lines += ["Files: " + ", ".join(files) + ".", ""]
    return "\n".join(lines)
