"""``herdphys check WORLD...``: validate world files without running them.

Besides the schema this builds each world's simulation (no step is taken), which catches what
only placement can tell, such as a start disc too small for the herd.
"""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_world_arguments, load_from_args, world_warnings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_world_arguments(parser, many=True)


def main(args: argparse.Namespace) -> int:
    from herdphys.engine.sim import Simulation

    for path in args.world:
        world = load_from_args(path, args)
        Simulation(world, path, jit=False)   # placing the bodies can still reject a world
        for warning in world_warnings(world, path):
            print(f"warning: {warning}")
        print(f"ok: {path} ({describe(world)})")
    return 0


def describe(world: object) -> str:
    from herdphys.schema.world import World

    assert isinstance(world, World)
    return (f"{world.name}: {world.herd.size} cows, {world.robots.size} robots, "
            f"{world.controller.stack_name}, {world.mode} mode, seed {world.seed}")
