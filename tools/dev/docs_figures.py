"""Copy figures of a ``herdphys paper`` run into docs/images/, small enough for the repository.

    python tools/dev/docs_figures.py runs/paper [--names study_method1_gain ...] [--colors 128]

Each ``RUN/figures/<name>.png`` becomes ``docs/images/paper-<name>.png`` reduced to a palette
of ``--colors`` colours (the figures are flat-coloured line art, so this changes little but
shrinks the files three- to five-fold). The docs that show these images name the ``paper``
command that drew them; this script is the only step between.
"""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Sequence
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_NAMES = ("study_method1_gain", "study_method2_gain", "study_tradeoff",
                 "fig4_method1_paper", "fig10_method2_paper", "fig13_method3_contact")
LIMIT = 150_000


def shrink(source: Path, colors: int) -> bytes:
    with Image.open(source) as im:
        quantized = im.convert("RGB").quantize(colors=colors, method=Image.Quantize.MEDIANCUT)
    buffer = io.BytesIO()
    quantized.save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a finished `herdphys paper` output folder")
    parser.add_argument("--names", nargs="+", default=list(DEFAULT_NAMES),
                        help="figures to copy (file names without .png)")
    parser.add_argument("--colors", type=int, default=128, help="palette size (default 128)")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    args = parser.parse_args(argv)
    if not (args.run / "report.md").is_file():
        print(f"error: {args.run}: not a finished paper run (no report.md)", file=sys.stderr)
        return 2
    for name in args.names:
        source = args.run / "figures" / f"{name}.png"
        if not source.is_file():
            print(f"error: {source}: no such figure", file=sys.stderr)
            return 2
        data = shrink(source, args.colors)
        target = args.out / f"paper-{name}.png"
        target.write_bytes(data)
        flag = "" if len(data) < LIMIT else "  (over 150 KB: try fewer --colors)"
        print(f"{target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}: "
              f"{len(data) // 1000} KB{flag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
