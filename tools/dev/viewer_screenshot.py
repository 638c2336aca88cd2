"""A picture of a saved run in the Rerun viewer, for docs/rendering.md (docs/images/viewer.png).

    python tools/dev/viewer_screenshot.py RUN_DIR --at 148.5 --box 50 100 62 98 \\
        [--size 1600x900] [--out docs/images/viewer.png] [--colors 128]

The run is logged as ``herdphys view`` logs it (same entities, same layout), with the map view
zoomed to ``--box X0 X1 Y0 Y1`` (world metres) and the side panels folded away, into a Rerun
viewer started headless (``rerun --headless``: it draws off screen with whatever Vulkan device
there is, Mesa's software llvmpipe on a machine without a GPU). The time cursor is put at
``--at`` seconds, paused, and the viewer's own screenshot is reduced to a palette (as
docs_figures.py does) and written to ``--out``. Needs the ``viewer`` extra.
"""

from __future__ import annotations

import argparse
import socket
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))                     # tools.dev.docs_figures

import rerun as rr  # noqa: E402

from herdphys.render import rerun_log  # noqa: E402
from tools.dev.docs_figures import shrink  # noqa: E402

LOAD_SECONDS = 8.0      # what the software rasterizer takes to load and draw a recording
LIMIT = 300_000


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def screenshot(run_dir: Path, at: float, box: Sequence[float], size: str, png: Path) -> None:
    """Save the viewer's picture of the run at ``at`` seconds to ``png`` (full colour)."""
    run = rerun_log.SavedRun.read(run_dir)
    zoom = rerun_log.MapBox((box[0], box[1]), (box[2], box[3]), run.world.map.height)
    with tempfile.TemporaryDirectory() as tmp:
        rrd = Path(tmp) / "run.rrd"
        rec = rerun_log.recording(run)
        rec.save(str(rrd), default_blueprint=rerun_log.blueprint(zoom, side_panels=False))
        rerun_log.log_run(run, rec)
        rec.flush()
        rec.disconnect()
        viewer = rr.Viewer.spawn(headless=True, port=_free_port(), hide_welcome_screen=True,
                                 extra_args=["--window-size", size])
        try:
            viewer.open(str(rrd))
            time.sleep(LOAD_SECONDS)
            viewer.set_time(rerun_log.TIMELINE, duration=at, play_state="paused")
            time.sleep(LOAD_SECONDS)
            viewer.save_screenshot(str(png.resolve()))
        finally:
            viewer.quit()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder (as `herdphys view` reads)")
    parser.add_argument("--at", type=float, required=True, help="the time cursor, seconds")
    parser.add_argument("--box", type=float, nargs=4, required=True,
                        metavar=("X0", "X1", "Y0", "Y1"), help="the map view's box, metres")
    parser.add_argument("--size", default="1600x900", help="the viewer's window, points")
    parser.add_argument("--colors", type=int, default=128, help="palette size (default 128)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "viewer.png")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        full = Path(tmp) / "viewer.png"
        screenshot(args.run, args.at, args.box, args.size, full)
        data = shrink(full, args.colors)
    args.out.write_bytes(data)
    flag = "" if len(data) < LIMIT else "  (over 300 KB: try fewer --colors or a smaller --size)"
    print(f"{args.out}: {len(data) // 1000} KB{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
