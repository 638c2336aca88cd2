"""``herdphys check WORLD...``: validate world files without running them.

Everything a world can get wrong is found by validation (:func:`herdphys.io.loading.load_world`):
the schema, the checks across sections, and what the machine can give (room to place the herd,
memory: :mod:`herdphys.schema.limits`). ``check`` builds no simulation and takes no step, so it
answers at once for any world, however large, and a world it passes starts: a body far outside
the map, say, is refused here by its key, never met as a fault at step 0.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_world_arguments, load_from_args
from herdphys.io.world_warnings import world_warnings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_world_arguments(parser, many=True)


def main(args: argparse.Namespace) -> int:
    for path in args.world:
        world = load_from_args(path, args)
        for warning in world_warnings(world, path):
            print(f"warning: {warning}")
        print(f"ok: {path} ({describe(world)})")
    return 0


def describe(world: object) -> str:
    from herdphys.schema.world import World

    assert isinstance(world, World)
    return (f"{world.name}: {world.herd.size} cows, {world.robots.size} robots, "
            f"{world.controller.stack_name}, {world.mode} mode, seed {world.seed}")
