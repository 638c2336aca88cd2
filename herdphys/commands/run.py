"""``herdphys WORLD [--headless] [--out DIR] ...``: run one world and write its run folder."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from herdphys.commands.common import add_world_arguments, load_from_args
from herdphys.io.world_warnings import world_warnings
from herdphys.render.observers import render_observers
from herdphys.render.options import add_render_arguments
from herdphys.schema.errors import ControllerError, UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_world_arguments(parser)
    parser.add_argument("--headless", action="store_true",
                        help="no window: simulate as fast as possible and write the numbers")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="run folder (default runs/<name>-<UTC time>/)")
    parser.add_argument("--force", action="store_true",
                        help="write into a non-empty --out; replace --video and --frames")
    parser.add_argument("--quiet", action="store_true",
                        help="print nothing on success (no summary, no progress bar)")
    add_render_arguments(parser)


def main(args: argparse.Namespace) -> int:
    world = load_from_args(args.world, args)
    if not args.headless and not display_available():
        raise UsageError("no display found to open a window; add --headless to run without one")
    for warning in world_warnings(world, args.world):
        print(f"warning: {warning}", file=sys.stderr)
    out = args.out if args.out is not None else default_run_folder(world.name)

    from herdphys.run import run_world

    observers: list[Any] = render_observers(world, args)
    with progress_bar(world.max_steps, enabled=sys.stdout.isatty() and not args.quiet) as bar:
        result = run_world(world, args.world, out, force=args.force, observers=observers,
                           progress=bar)
    for obs in observers:
        close = getattr(obs, "close", None)
        if close is not None:
            close()
    if isinstance(result.error, ControllerError):
        print(result.error.traceback_text.rstrip(), file=sys.stderr)
    if result.error is not None:
        print(f"error: {result.error} (recorded so far is in {out})", file=sys.stderr)
    elif result.interrupted:
        print(f"interrupted: what was recorded is in {out}", file=sys.stderr)
    if not args.quiet:
        compiling = result.timing.compiling if result.timing is not None else 0.0
        telemetry = result.recorder.telemetry_names if result.recorder is not None else ()
        print(summary_table(result.metrics, out, compiling, telemetry))
    return result.exit_code


def display_available() -> bool:
    """Whether a window can open: a desktop OS, an X or Wayland display, or SDL told otherwise."""
    if os.environ.get("SDL_VIDEODRIVER"):
        return True
    if sys.platform in ("win32", "darwin"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def default_run_folder(name: str) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    base = Path("runs") / f"{name}-{stamp}"
    candidate, n = base, 1
    while candidate.exists():
        n += 1
        candidate = base.with_name(f"{base.name}-{n}")
    return candidate


class progress_bar:
    """A tqdm bar over simulation steps when enabled; a no-op callable otherwise."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total = total
        self.enabled = enabled
        self._bar: Any = None
        self._done = 0

    def __enter__(self) -> progress_bar:
        if self.enabled:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, unit="step", dynamic_ncols=True, leave=False)
        return self

    def __call__(self, steps: int) -> None:
        if self._bar is not None:
            self._bar.update(steps - self._done)
            self._done = steps

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.close()


def summary_table(metrics: dict[str, Any], out: Path, compiling: float = 0.0,
                  telemetry: Sequence[str] = ()) -> str:
    """The run's headline numbers, one per line, for a person reading the terminal: each
    metric's own lines (:meth:`herdphys.engine.reporter.Reporter.terminal_rows`: its label and
    unit as it declares them, a plugin's too), the contact ones in contact mode only, then
    the means of the controller's ``telemetry`` in the units it declares
    (:class:`~herdphys.schema.rows.Telemetry`). ``compiling`` is the seconds of the wall time
    numba spent compiling kernels (a cold cache), which the speed leaves out and the line
    says."""
    from herdphys.engine.reporter import RESERVED
    from herdphys.engine.reporter import format_value as fmt
    from herdphys.engine.run_metrics import reporter_classes
    from herdphys.schema.rows import declared

    contact = metrics["mode"] == "contact"
    rows = [
        ("world", f"{metrics['world']} ({metrics['method']}, {metrics['mode']} mode, "
                  f"seed {metrics['seed']})"),
    ]
    named = set(RESERVED)
    for reporter in reporter_classes():
        named.add(reporter.name)
        if reporter.name in metrics and (contact or not reporter.contact_only):
            rows += reporter.terminal_rows(metrics)
    # The telemetry means (a controller's or layer's ``mean_<value>``), under their keys.
    units = {f"mean_{t}": t.unit for t in declared(telemetry)}
    rows += [(key.replace("_", " "), fmt(value, units.get(key, "")))
             for key, value in metrics.items() if key not in named]
    rows += [
        ("speed", speed_line(metrics, compiling)),
        ("complete", f"{fmt(metrics['complete'])} ({metrics['end_reason']})"),
        ("run folder", str(out)),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def speed_line(metrics: dict[str, Any], compiling: float) -> str:
    """``N steps/s (W s wall)``; with ``, C s of it compiling kernels`` when numba compiled
    during the run: the steps per second are the run's own, without the compiling."""
    from herdphys.engine.reporter import format_value as fmt

    wall = f"{fmt(metrics['wall_time_s'], 's')} wall"
    if compiling > 0:
        wall += f", {fmt(compiling, 's')} of it compiling kernels, not counted in the speed"
    return f"{fmt(metrics['steps_per_second'])} steps/s ({wall})"
