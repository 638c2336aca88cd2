"""``herdphys map random --seed N [--regions K] [--fences] [--edge fence] [--size WxH] --out
world.yaml``.

Writes a generated, solvable world (see :mod:`herdphys.io.maps`): the same bytes for the same
options. Without ``--out`` the world goes to standard output.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from herdphys.schema.errors import UsageError
from herdphys.schema.world import MODE_HAS_CONTACTS

KINDS = ("random",)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from herdphys.io.maps import EDGES, METHODS, MapOptions

    d = MapOptions()
    parser.add_argument("kind", choices=KINDS, help="what kind of map (random)")
    parser.add_argument("--seed", type=int, default=d.seed,
                        help="the map's seed, also the world's (default 0)")
    parser.add_argument("--regions", type=int, default=d.regions, metavar="K",
                        help=f"danger regions (default {d.regions})")
    parser.add_argument("--fences", action="store_true",
                        help="add one or two fences across the map, each with a gate "
                             "(the world is then in contact mode)")
    parser.add_argument("--edge", choices=EDGES, default=d.edge,
                        help="the map's border: open (a line, default) or fence (four fences "
                             "on it, solid in contact mode)")
    parser.add_argument("--size", default=f"{d.width:g}x{d.height:g}", metavar="WxH",
                        help=f"map size in metres (default {d.width:g}x{d.height:g})")
    parser.add_argument("--method", default=d.method, choices=METHODS,
                        help=f"controller (default {d.method})")
    parser.add_argument("--cows", type=int, default=d.cows, help=f"herd size (default {d.cows})")
    parser.add_argument("--robots", type=int, default=d.robots,
                        help=f"robots (default {d.robots})")
    parser.add_argument("--bound", type=float, default=d.bound, metavar="D",
                        help=f"the path's bound d in metres (default {d.bound:g})")
    parser.add_argument("--mode", choices=("paper", "contact"), default=None,
                        help="physics mode of the world (default: contact with --fences, "
                             "paper without)")
    parser.add_argument("--out", type=Path, default=None, metavar="FILE",
                        help="world file to write (default: standard output)")
    parser.add_argument("--force", action="store_true", help="replace an existing --out")


def main(args: argparse.Namespace) -> int:
    from herdphys.io.maps import MapError, MapOptions, parse_size, random_map
    from herdphys.io.record import atomic_write_text

    out: Path | None = args.out
    if out is not None:
        if out.is_dir():
            raise UsageError(f"--out {out}: is a folder; give a file name such as world.yaml")
        if out.exists() and not args.force:
            raise UsageError(f"--out {out}: exists; add --force to replace it")
        if not out.parent.is_dir():
            raise UsageError(f"--out {out}: folder {out.parent} does not exist")
    if args.seed < 0:
        raise UsageError(f"--seed {args.seed}: must be >= 0")
    try:
        width, height = parse_size(args.size)
        options = MapOptions(seed=args.seed, regions=args.regions, fences=args.fences,
                             width=width, height=height, method=args.method, cows=args.cows,
                             robots=args.robots, bound=float(args.bound), edge=args.edge,
                             contact=None if args.mode is None else MODE_HAS_CONTACTS[args.mode])
        made = random_map(options)
    except MapError as exc:
        raise UsageError(str(exc)) from None
    text = made.yaml(options)
    if out is None:
        sys.stdout.write(text)
        return 0
    atomic_write_text(out, text)
    path = made.world.path
    assert path is not None and path.planned is not None
    print(f"wrote {out}: {made.world.name}, {len(made.world.danger)} danger regions, "
          f"{len(made.world.fences)} fences, {made.world.mode} mode, planned path "
          f"{path.planned.length:.0f} m ({made.attempts} candidate"
          f"{'s' if made.attempts > 1 else ''} drawn)")
    return 0
