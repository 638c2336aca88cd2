"""``herdphys render RUN_DIR [--video FILE] [--frames DIR]``: a saved run to video, no simulating.

The frames are drawn from the run folder's ``trajectory.npz`` and ``world.yaml`` and are the
same, bit for bit, as those ``herdphys WORLD --video`` draws while the run happens.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from herdphys.render.options import add_output_arguments, add_view_arguments, options_from_args
from herdphys.schema.errors import UsageError

DEFAULT_VIDEO = "video.mp4"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                        help="a run folder (world.yaml, trajectory.npz)")
    add_output_arguments(parser)
    add_view_arguments(parser)
    parser.add_argument("--start", type=float, default=None, metavar="T",
                        help="first frame at sim time T seconds (trails still from the start)")
    parser.add_argument("--end", type=float, default=None, metavar="T",
                        help="last frame at or before sim time T seconds (--start T --end T: "
                             "the one frame at T)")
    parser.add_argument("--force", action="store_true",
                        help="replace an existing video or frames")
    parser.add_argument("--quiet", action="store_true",
                        help="print nothing on success (no progress bar)")
    parser.epilog = f"Without --video or --frames, writes RUN_DIR/{DEFAULT_VIDEO}."


class _Bar:
    """A tqdm bar over recorded rows, opened at the first report (when the total is known)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=total, unit="row", dynamic_ncols=True, leave=False)
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def main(args: argparse.Namespace) -> int:
    from herdphys.render import use_dummy_drivers

    use_dummy_drivers()
    if args.video is None and args.frames is None:
        args.video = args.run_dir / DEFAULT_VIDEO
    options = options_from_args(args)
    if args.start is not None and args.end is not None and args.end < args.start:
        raise UsageError(f"--end {args.end:g}: must not be before --start {args.start:g} "
                         "(the same time gives one frame)")

    from herdphys.render.movie import render_run

    bar = _Bar(enabled=sys.stdout.isatty() and not args.quiet)
    try:
        movie = render_run(args.run_dir, args.video, args.frames, options, force=args.force,
                           progress=bar, start=args.start, end=args.end)
    finally:
        bar.close()
    if not args.quiet:
        print(movie.report())
    return 0
