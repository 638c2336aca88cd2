"""YAML, safely: world files and ``--set`` values in, resolved worlds out.

A world file is data that people share, so it is read with a safe loader (YAML's ``!!python``
tags are refused) that also refuses what YAML allows but a world never needs: a key given twice
in one mapping, a list as a key, an alias inside itself, nesting deeper than
:data:`MAX_DEPTH`, aliases that expand beyond :data:`MAX_VALUES` values. Every problem is one
:class:`~herdphys.schema.errors.WorldError` naming the file.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path as FilePath
from typing import TYPE_CHECKING, Any

import yaml

from herdphys.schema.errors import WorldError
from herdphys.schema.paths import missing_world_hint

if TYPE_CHECKING:
    from herdphys.schema.world import World

__all__ = ["MAX_DEPTH", "MAX_VALUES", "dump_world", "read_world_file", "read_yaml"]


class _UniqueKeyLoader(yaml.SafeLoader):
    """safe_load that rejects a key given twice in one mapping (YAML would keep the last)."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False
                       ) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, typing.Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, "a key must be a name, not a list or mapping", key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"key '{key}' appears twice in one mapping", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_FastLoader: Any = None
"""The same loader on libyaml's parser (when PyYAML was built with it): the pure-Python scanner
takes several milliseconds over a world file, a noticeable share of ``check``'s start."""
if yaml.__with_libyaml__:

    class _FastUniqueKeyLoader(yaml.CSafeLoader):
        """:class:`_UniqueKeyLoader` on libyaml's parser."""

    _FastLoader = _FastUniqueKeyLoader

for _loader in (_UniqueKeyLoader, _FastLoader):
    if _loader is None:
        continue
    _loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
    # YAML 1.1 (PyYAML) reads 1e6 and 3E-2 as text; as in YAML 1.2 and JSON they are numbers.
    _loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
        list("-+0123456789"),
    )


MAX_DEPTH = 32
"""Deepest nesting of lists and mappings a world may have (a world file needs about six)."""
MAX_VALUES = 2_000_000
"""Most values a world may hold once YAML aliases are expanded (each alias is a full copy)."""


def read_yaml(text: str, source: str) -> Any:
    try:
        data = _load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        where = f"line {mark.line + 1}: " if mark is not None else ""
        raise WorldError(source, None, f"{where}invalid YAML: {problem}") from None
    except RecursionError:
        raise WorldError(source, None, f"nested more than {MAX_DEPTH} levels deep") from None
    _check_shape(data, source)
    return data


PYYAML_ONLY = ("\t", "?", "!", "\ufeff")
"""Characters around which libyaml reads what PyYAML refuses or reads otherwise (a tab as a
space, ``?`` inside a flow scalar, a bare ``!`` tag, a byte-order mark past the start): a
text with any of them is read by PyYAML's parser alone, so that it loads as it always did."""


def _load(text: str) -> Any:
    """The text's data, read by libyaml's parser if there is one; a text it refuses is read
    again by PyYAML's own, so that every problem is worded (and found) as PyYAML words it."""
    if _FastLoader is not None and not any(char in text for char in PYYAML_ONLY):
        try:
            return yaml.load(text, Loader=_FastLoader)
        except (yaml.YAMLError, RecursionError):
            pass
    return yaml.load(text, Loader=_UniqueKeyLoader)


def _check_shape(data: Any, source: str) -> None:
    """Refuse what YAML allows but a world never needs: an alias that contains itself, very
    deep nesting, or aliases that expand to millions of copies (each costs time to check)."""
    sizes: dict[int, int] = {}

    def size(value: Any, depth: int) -> int:
        if not isinstance(value, dict | list):
            return 1
        known = sizes.get(id(value))
        if known is not None:
            return known
        if depth >= MAX_DEPTH:
            raise WorldError(source, None, f"nested more than {MAX_DEPTH} levels deep (or an "
                                           "alias refers to a mapping or list it is inside)")
        items = value.values() if isinstance(value, dict) else value
        total = 1 + sum(size(item, depth + 1) for item in items)
        if total > MAX_VALUES:
            raise WorldError(source, None, f"holds more than {MAX_VALUES} values once its "
                                           "YAML aliases are expanded")
        sizes[id(value)] = total
        return total

    size(data, 0)


def read_world_file(path: str | FilePath) -> dict[str, Any]:
    source = str(path)
    try:
        text = FilePath(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise WorldError(source, None, f"no such file{missing_world_hint(source)}") from None
    except IsADirectoryError:
        raise WorldError(source, None, "is a folder, not a world file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise WorldError(source, None, f"cannot read: {exc}") from None
    raw = read_yaml(text, source)
    if not isinstance(raw, dict):
        raise WorldError(source, None,
                         "a world file must be a mapping of sections (name, herd, ...)")
    return raw


def dump_world(world: World) -> str:
    """The resolved world as YAML: every default filled in, so it runs the same again."""
    data = world.model_dump(mode="json")
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
