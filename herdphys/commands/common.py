"""Arguments and helpers shared by the commands that take a world file."""

from __future__ import annotations

import argparse
from collections.abc import Iterator

from herdphys.loading import load_world
from herdphys.world import World


def add_world_arguments(parser: argparse.ArgumentParser, many: bool = False) -> None:
    parser.add_argument("world", nargs="+" if many else None, metavar="WORLD",
                        help="world file (YAML)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                        dest="overrides",
                        help="override a world key; the value is read as YAML (repeatable)")
    parser.add_argument("--seed", type=int, default=None, help="override the world's seed")


def load_from_args(path: str, args: argparse.Namespace) -> World:
    return load_world(path, args.overrides, args.seed)


def world_warnings(world: World, source: str) -> Iterator[str]:
    if world.fences and not world.physics.collisions:
        yield (f"{source}: fences are not enforced in paper mode (physics.collisions: false); "
               "cows and robots pass through them")
    for text in world.controller.world_warnings(world):
        yield f"{source}: {text}"
