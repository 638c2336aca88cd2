"""``results.csv`` and ``summary.csv``: one row per run, one row per combination.

``results.csv`` columns, in this order:

* ``combo`` (the combination's index), one column per grid key (its value as given),
  ``seed_index``, ``seed``, ``status`` (``ok`` or ``failed``);
* every metric of ``metrics.json``, nested keys joined with dots (``danger.D1.entries``), in
  the order a run reports them (empty when a run has no such value, as ``time_to_goal`` of a
  run that never reached the goal, or when the run failed);
* ``error``: the failure, one line (empty for an ``ok`` run);
* ``timing.wall_time_s`` and ``timing.steps_per_second``: how long the run took. These two
  are the only columns that differ between two sweeps with the same arguments: every other
  column is the same bits whichever executor ran the sweep and however often it was resumed.

Rows are appended as runs finish (flushed, so a crash loses at most the runs in flight) and the
file is rewritten sorted by (combination, seed index) at the end and on every restart.
Numbers are written so they read back to the same float (Python's shortest ``repr``).
"""

from __future__ import annotations

import csv
import io
import os
import re
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from herdphys.experiments.batch.columns import OWN_METRICS, TAIL, flatten
from herdphys.experiments.batch.stats import Estimate, summarize, summarize_proportion
from herdphys.io.record import atomic_write_text

if TYPE_CHECKING:
    from herdphys.experiments.batch.plan import RunSpec, SweepPlan

TEXT_COLUMNS = {"status", "error", "world", "method", "mode", "end_reason", "herdphys_version"}
SYNC_EVERY_S = 1.0
"""Rows are flushed at once and synced to disk at most this often (a sync is slow next to
writing a row)."""
STATS = ("n", "mean", "std", "ci95_low", "ci95_high")

Row = dict[str, str]
Key = tuple[tuple[str, ...], int]


def format_cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return " | ".join(str(value).splitlines())


_INT = re.compile(r"[+-]?\d+")


def parse_cell(text: str) -> Any:
    """A cell back to a value: empty -> None, true/false -> bool, then int, float or text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if _INT.fullmatch(text):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


def make_row(run: RunSpec, keys: Sequence[str], metrics: Mapping[str, Any] | None,
             error: str | None) -> Row:
    """The row of one finished run; a failed run keeps only its error."""
    row: Row = {"combo": str(run.combo)}
    row.update(zip(keys, run.values, strict=True))
    row["seed_index"] = str(run.seed_index)
    row["seed"] = str(run.seed)
    row["status"] = "failed" if error is not None else "ok"
    if error is None and metrics is not None:
        for name, value in flatten(metrics).items():
            column = OWN_METRICS.get(name, name)
            if column is not None:
                row[column] = format_cell(value)
    row["error"] = format_cell(error)
    return row


class ResultsFile:
    """The rows of a sweep, kept in memory and mirrored to ``results.csv`` (if a path is given).

    :meth:`load` takes the rows of this plan's runs from an existing file and drops the rest (a
    line cut short by a crash, a row of a run this plan does not have), saying so in
    ``warnings``.
    """

    def __init__(self, path: Path | None, plan: SweepPlan) -> None:
        self.path = path
        self.plan = plan
        self.keys = plan.keys
        self.header = ["combo", *self.keys, "seed_index", "seed", "status",
                       *plan.metric_columns, *TAIL]
        self.rows: dict[Key, Row] = {}
        self.warnings: list[str] = []
        self._index = {(combo.values, k): (combo.index, k, seed)
                       for combo in plan.combos for k, seed in enumerate(plan.seeds)}
        self._handle: io.TextIOWrapper | None = None
        self._synced = 0.0
        self._opened = False

    def load(self, retry_failed: bool = False) -> None:
        """Take the rows of an existing file (``retry_failed``: all but the failed ones)."""
        if self.path is None or not self.path.exists():
            return
        text = self.path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        if lines and not lines[-1].endswith("\n"):
            lines.pop()
            self.warnings.append("dropped a last line cut short (a run in flight at a crash)")
        reader = csv.reader(lines)
        header = next(reader, None)
        if header is None:
            return
        dropped = failed = 0
        for cells in reader:
            if len(cells) != len(header):
                dropped += 1
                continue
            row = dict(zip(header, cells, strict=True))
            key = self._key_of(row)
            if key is None or key in self.rows:
                dropped += 1
                continue
            if retry_failed and row.get("status") == "failed":
                failed += 1
                continue
            row["combo"] = str(self._index[key][0])   # a grown grid numbers them anew
            self.rows[key] = {name: row.get(name, "") for name in header}
        if dropped:
            self.warnings.append(f"dropped {dropped} row(s) of results.csv that are not runs "
                                 "of this sweep")
        if failed:
            self.warnings.append(f"running {failed} failed run(s) again (--retry-failed)")
        for name in header:
            if name not in self.header:
                self._add_column(name)

    def _key_of(self, row: Row) -> Key | None:
        try:
            key = (tuple(row[k] for k in self.keys), int(row["seed_index"]))
        except (KeyError, ValueError):
            return None
        expected = self._index.get(key)
        if expected is None or row.get("seed") != str(expected[2]):
            return None
        return key

    def __contains__(self, key: Key) -> bool:
        return key in self.rows

    @property
    def failed(self) -> int:
        return sum(1 for row in self.rows.values() if row["status"] == "failed")

    def open(self) -> None:
        """Write the kept rows in canonical order and get ready to append."""
        self._opened = True
        self._write_all()
        if self.path is not None:
            self._handle = open(self.path, "a", encoding="utf-8", newline="")  # noqa: SIM115

    def add(self, row: Row) -> None:
        key = (tuple(row[k] for k in self.keys), int(row["seed_index"]))
        self.rows[key] = row
        new = [name for name in row if name not in self.header]
        if new:
            for name in sorted(new):
                self._add_column(name)
            self._write_all()
            return
        if self._handle is not None:
            self._handle.write(_csv_line([row.get(name, "") for name in self.header]))
            self._handle.flush()   # a crash of this process loses nothing written
            now = time.monotonic()
            if now - self._synced > SYNC_EVERY_S:   # and a crash of the machine, little
                os.fsync(self._handle.fileno())
                self._synced = now

    def close(self) -> None:
        """Rewrite the file sorted by (combination, seed index) (if it was opened)."""
        if not self._opened:
            return
        if self._handle is not None:
            self._handle.close()
            self._handle = None
        self._write_all()

    def sorted_rows(self) -> list[Row]:
        order = sorted(self.rows, key=lambda key: self._index[key][:2])
        return [{name: self.rows[key].get(name, "") for name in self.header} for key in order]

    def _add_column(self, name: str) -> None:
        self.header.insert(len(self.header) - len(TAIL), name)

    def _write_all(self) -> None:
        if self.path is None:
            return
        reopen = self._handle is not None
        if self._handle is not None:
            self._handle.close()
        text = _csv_line(self.header) + "".join(
            _csv_line(list(row.values())) for row in self.sorted_rows())
        atomic_write_text(self.path, text)
        if reopen:
            self._handle = open(self.path, "a", encoding="utf-8", newline="")  # noqa: SIM115


def _csv_line(cells: Iterable[str]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(list(cells))
    return buffer.getvalue()


def summary_rows(plan: SweepPlan, rows: Sequence[Row]) -> tuple[list[str], list[Row]]:
    """Per combination: runs counted and failed, then n, mean, std, 95% interval per metric.

    A metric is summarised if every value it has in an ``ok`` run is a number (or true/false:
    a proportion). ``n`` is how many runs had a value (``time_to_goal``: those that arrived).
    """
    keys = plan.keys
    ok = [row for row in rows if row["status"] == "ok"]
    candidates = [name for name in rows[0] if name not in
                  {"combo", *keys, "seed_index", "seed", "status", *TAIL, *TEXT_COLUMNS}
                  ] if rows else list(plan.metric_columns)
    numeric, flags = [], set()
    for name in candidates:
        cells = [row.get(name, "") for row in ok]
        cells = [c for c in cells if c != ""]
        if all(c in ("true", "false") for c in cells) and cells:
            flags.add(name)
            numeric.append(name)
        elif all(type(parse_cell(c)) in (int, float) for c in cells):
            numeric.append(name)
    header = ["combo", *keys, "runs_ok", "runs_failed",
              *(f"{name}.{stat}" for name in numeric for stat in STATS)]
    by_combo: dict[str, list[Row]] = {str(c.index): [] for c in plan.combos}
    for row in rows:
        by_combo[row["combo"]].append(row)
    out: list[Row] = []
    for combo in plan.combos:
        mine = by_combo[str(combo.index)]
        good = [row for row in mine if row["status"] == "ok"]
        line: Row = {"combo": str(combo.index)}
        line.update(zip(keys, combo.values, strict=True))
        line["runs_ok"] = str(len(good))
        line["runs_failed"] = str(len(mine) - len(good))
        for name in numeric:
            cells = [row.get(name, "") for row in good if row.get(name, "") != ""]
            if name in flags:
                est = summarize_proportion([c == "true" for c in cells])
            else:
                est = summarize([float(c) for c in cells])
            line.update(_estimate_cells(name, est))
        out.append(line)
    return header, out


def _estimate_cells(name: str, est: Estimate) -> Row:
    values = (est.n, est.mean, est.std, est.low, est.high)
    return {f"{name}.{stat}": format_cell(v) for stat, v in zip(STATS, values, strict=True)}


def write_summary(path: Path, header: Sequence[str], rows: Sequence[Row]) -> None:
    text = _csv_line(header) + "".join(
        _csv_line([row.get(name, "") for name in header]) for row in rows)
    atomic_write_text(path, text)


def read_csv(path: Path) -> list[dict[str, str]]:
    """A results or summary file as rows of text cells."""
    with open(path, encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))
