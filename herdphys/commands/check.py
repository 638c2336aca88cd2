"""``herdphys check WORLD...``: validate world files without running them."""

from __future__ import annotations

import argparse

from herdphys.commands.common import add_world_arguments, load_from_args, world_warnings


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
    from herdphys.world import World

    assert isinstance(world, World)
    return (f"{world.name}: {world.herd.size} cows, {world.robots.size} robots, "
            f"{world.controller.method}, {world.mode} mode, seed {world.seed}")
