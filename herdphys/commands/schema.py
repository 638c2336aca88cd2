"""``herdphys schema``: the world file schema as JSON Schema (for editors and validators)."""

from __future__ import annotations

import argparse
import json

from herdphys.controllers import CONTROLLERS
from herdphys.schema.world import World


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--controller", choices=CONTROLLERS.names(),
                        help="print the parameters of one controller instead")


def main(args: argparse.Namespace) -> int:
    model = CONTROLLERS[args.controller].spec if args.controller else World
    print(json.dumps(model.model_json_schema(), indent=2))
    return 0
