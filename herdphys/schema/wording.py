"""How messages write a key path (``danger[1].circle.radius``) and a value (one short line).

Every one-line error names its key and shows the value it got the same way, whether the
problem was found by pydantic (:mod:`herdphys.schema.messages`), by the checks across a world's
sections (:class:`herdphys.schema.world.World`) or by the loader.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import yaml

Loc = tuple[str | int, ...]
"""A key path as its parts: ``("danger", 1, "circle", "radius")``."""

SHOWN = 40
"""The longest a shown value gets (characters); a longer one is cut and ends in ``...``."""


def key_path(loc: Sequence[str | int]) -> str:
    """``("danger", 1, "name")`` as ``danger[1].name``."""
    out = ""
    for token in loc:
        if isinstance(token, int):
            out += f"[{token}]"
        else:
            out += ("." if out else "") + str(token)
    return out


def show(value: Any) -> str:
    """A value as a world file would write it, on one line: ``'herd'``, ``[1, 2]``."""
    if isinstance(value, list) and len(value) > 8:
        value = value[:8]          # only the start is shown: no need to write out all of it
    elif isinstance(value, dict) and len(value) > 8:
        value = dict(list(value.items())[:8])
    try:
        text = repr(value) if isinstance(value, str | bytes) else yaml.safe_dump(
            value, default_flow_style=True, width=1_000).strip().removesuffix("...").strip()
    except yaml.YAMLError:
        text = repr(value)
    text = " ".join(text.split())   # one line, whatever YAML made of it
    return text if len(text) <= SHOWN else text[:SHOWN - 3] + "..."
