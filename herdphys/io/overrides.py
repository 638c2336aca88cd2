"""``--set key.path=value``: overrides applied to a raw world before it is validated.

The value is read as YAML; list entries are written ``danger[1].circle.radius``. A problem with
a key given by ``--set`` is reported as ``--set``'s, not the file's (:func:`source_of`).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from herdphys.io.safe_yaml import read_yaml
from herdphys.schema.errors import WorldError
from herdphys.schema.wording import Loc, key_path

SET_SOURCE = "--set"
"""What a message names as the source of a problem with a key given by ``--set``."""

__all__ = ["SET_SOURCE", "apply_override", "parse_key", "set_by", "set_paths_of", "source_of"]


def apply_override(raw: dict[str, Any], assignment: str) -> Loc:
    """Apply ``key.path=value`` (value read as YAML) to a raw world; returns the key path."""
    key, sep, text = assignment.partition("=")
    if not sep or not key.strip():
        raise WorldError(SET_SOURCE, None, f"'{assignment}' is not of the form key.path=value")
    tokens = parse_key(key.strip())
    value = read_yaml(text, f"{SET_SOURCE} {key}")
    node: Any = raw
    for depth, token in enumerate(tokens[:-1]):
        here = key_path(tokens[: depth + 1])
        nxt = tokens[depth + 1]
        if isinstance(token, int):
            if not isinstance(node, list) or not -len(node) <= token < len(node):
                raise WorldError(SET_SOURCE, here, "no such entry")
            node = node[token]
        else:
            if not isinstance(node, dict):
                raise WorldError(SET_SOURCE, here, "cannot set a key inside a value")
            if token not in node or node[token] is None:
                node[token] = [] if isinstance(nxt, int) else {}
            node = node[token]
    last = tokens[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or not -len(node) <= last < len(node):
            raise WorldError(SET_SOURCE, key_path(tokens), "no such entry")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise WorldError(SET_SOURCE, key_path(tokens), "cannot set a key inside a value")
        node[last] = value
    return tokens


_TOKEN = re.compile(r"([^.\[\]]+)|\[(-?\d+)\]")


def parse_key(key: str) -> Loc:
    """``danger[1].circle.radius`` as its parts; a WorldError naming ``--set`` if unreadable."""
    tokens: list[str | int] = []
    for part in key.split("."):
        if not part:
            raise WorldError(SET_SOURCE, key, "empty key in path")
        pos = 0
        for match in _TOKEN.finditer(part):
            if match.start() != pos:
                raise WorldError(SET_SOURCE, key, "cannot read this key path")
            name, index = match.groups()
            if index is not None:
                tokens.append(int(index))
            elif name.lstrip("-").isdigit():
                tokens.append(int(name))
            else:
                tokens.append(name)
            pos = match.end()
        if pos != len(part):
            raise WorldError(SET_SOURCE, key, "cannot read this key path")
    return tuple(tokens)


def set_paths_of(overrides: Sequence[str]) -> list[Loc]:
    """The key paths ``key.path=value`` overrides set (without applying them)."""
    return [parse_key(text.partition("=")[0].strip()) for text in overrides]


def set_by(loc: Loc, set_paths: Sequence[Loc]) -> bool:
    """Whether ``--set`` gave the key at ``loc``, or a key above it."""
    return any(loc[: len(p)] == p for p in set_paths)


def source_of(loc: Loc, source: str, set_paths: Sequence[Loc]) -> str:
    """Who to name for a problem at ``loc``: ``--set`` if it gave that key (:func:`set_by`),
    else ``source``, the world file."""
    return SET_SOURCE if set_by(loc, set_paths) else source
