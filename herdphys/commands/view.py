"""``herdphys view RUN_DIR [--save FILE.rrd] [--every N] [--web]``: a saved run in Rerun.

The run is read from its folder, never simulated again, and logged to the Rerun viewer on the
simulation's clock: drag the time line to a strike, zoom onto the robot and the cow, and read
the commanded and achieved speeds and the contact's impulse at that moment
(:mod:`herdphys.render.rerun_log` says what is logged). Needs the ``viewer`` extra.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from pathlib import Path

from herdphys.schema.errors import UsageError

EXTRA = "pip install 'herdphys[viewer]'"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                        help="a run folder (world.yaml, trajectory.npz; events.npz if any)")
    parser.add_argument("--save", type=Path, default=None, metavar="FILE.rrd",
                        help="write the recording to FILE.rrd and open nothing (works headless; "
                             "open it later with `rerun FILE.rrd`)")
    parser.add_argument("--every", type=int, default=1, metavar="N",
                        help="log every N-th recorded row (events are always all logged)")
    parser.add_argument("--web", action="store_true",
                        help="serve Rerun's web viewer on this machine instead of spawning the "
                             "native one (open the printed address in a browser)")
    parser.add_argument("--force", action="store_true", help="replace an existing --save file")


def _has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
                or sys.platform in ("darwin", "win32"))


def main(args: argparse.Namespace) -> int:
    if importlib.util.find_spec("rerun") is None:
        raise UsageError(f"herdphys view needs the viewer extra (rerun-sdk): {EXTRA}")
    if args.every < 1:
        raise UsageError(f"--every {args.every}: must be at least 1")
    if args.save is not None:
        if args.save.suffix != ".rrd":
            raise UsageError(f"--save {args.save}: give a file name ending in .rrd")
        if args.save.exists() and not args.force:
            raise UsageError(f"--save {args.save}: exists (use --force to replace it)")
        if not args.save.parent.is_dir():
            raise UsageError(f"--save {args.save}: no such folder {args.save.parent}")
    elif not args.web and not _has_display():
        raise UsageError("no display here to open the viewer on: save the recording with "
                         "--save run.rrd and open it with `rerun run.rrd` where there is one, "
                         "or serve it with --web")

    from herdphys.render import rerun_log

    if args.save is not None:
        tmp = args.save.with_name(f".{args.save.name}.tmp")
        try:
            run = rerun_log.save_recording(args.run_dir, tmp, args.every)
            os.replace(tmp, args.save)
        finally:
            tmp.unlink(missing_ok=True)
        print(f"recording of {run.world.name} ({len(run.trajectory['t'])} rows, "
              f"{len(run.events['t'])} contact events) saved to {args.save}")
        return 0
    return rerun_log.show(args.run_dir, args.every, web=args.web)
