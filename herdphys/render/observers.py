"""The ``run`` command's render observers, built from its arguments: the live window, the video
and the frame writer. Apart from :mod:`herdphys.render.options` so that the options stay cheap
to import and know nothing of the drawing modules."""

from __future__ import annotations

import argparse
from typing import Any

from herdphys.render.options import options_from_args
from herdphys.schema.world import World


def render_observers(world: World, args: argparse.Namespace) -> list[Any]:
    """The ``run`` command's observers: the live window unless ``--headless``, then the video
    and frame writer if asked for. Output paths are checked here, before any simulating."""
    options = options_from_args(args)
    observers: list[Any] = []
    if args.headless:
        from herdphys.render import use_dummy_drivers

        use_dummy_drivers()
    else:
        from herdphys.render.live import LiveWindow

        observers.append(LiveWindow(world, options))
    if args.video is not None or args.frames is not None:
        from herdphys.render.movie import Movie

        observers.append(Movie(world, args.video, args.frames, options, force=args.force,
                               announce=not args.quiet))
    return observers
