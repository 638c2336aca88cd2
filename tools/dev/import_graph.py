"""herdphys's import graph: its layers, enforced, and its circles (there should be none).

Every import counts, wherever it stands: at module level, inside a function, under
``TYPE_CHECKING``, a literal ``importlib.import_module("herdphys...")`` and a registry's lazy
``"herdphys.module:attr"`` string. A module's part is its top-level folder (or a module at the
top of ``herdphys/``); the parts stand in :data:`LAYERS`, the README's "Layout" order written
bottom-up, and an import may point only down or across (to a part on the same level). The face
(the package's ``__init__``, ``cli``, ``__main__`` and the old paths ``world``, ``state``,
``sim``, ``loading``) stands above every layer and may name any; no layer imports the face.

    python tools/dev/import_graph.py            # upward imports, circles, then the layers
    python tools/dev/import_graph.py --edges    # also every module's imports

Exit status 1 on an upward import, an import of the face, a part in no layer or a circle, each
named with its file and line, so that CI can run it.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "herdphys"

LAYERS: tuple[tuple[str, ...], ...] = (
    ("schema",),
    ("model",),
    ("controllers", "planning"),
    ("engine",),
    ("io",),
    ("run",),
    ("render", "envs", "experiments"),
    ("commands",),
)
"""The layers, bottom first, as README.md's "Layout" lists them; parts on one level may import
each other (a circle between them still fails)."""
FACE = frozenset({"", "cli", "__main__", "world", "state", "sim", "loading"})
"""The parts above every layer: ``import herdphys`` and the command line, and the old import
paths kept for plugins (``""`` is the package's own ``__init__``)."""
LEVEL = {part: height for height, parts in enumerate(LAYERS) for part in parts}


@dataclass(frozen=True)
class Site:
    """One import: the module imported (resolved to the nearest known one) and where."""

    target: str
    line: int
    deferred: bool = False
    """A name in a string (a registry's lazy entry, ``import_module``): it counts against the
    layers, but not in the circles, since nothing is imported until the name is asked for."""


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the package, by dotted name (a package by its ``__init__``)."""
    found: dict[str, Path] = {}
    for path in sorted((root / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _nearest(target: str, known: set[str]) -> str:
    while target and target not in known:
        target = target.rpartition(".")[0]
    return target


def _named_in_string(node: ast.AST, known: set[str]) -> str | None:
    """The module a ``"herdphys.module:attr"`` string names (a registry's lazy entry)."""
    if not (isinstance(node, ast.Constant) and isinstance(node.value, str)):
        return None
    module, colon, attr = node.value.partition(":")
    if colon and attr and module in known and module.startswith(f"{PACKAGE}."):
        return module
    return None


def _import_module_call(node: ast.AST, known: set[str]) -> str | None:
    """The module of ``importlib.import_module("herdphys.x")`` (a literal name only)."""
    if not (isinstance(node, ast.Call) and node.args):
        return None
    func = node.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
    arg = node.args[0]
    if name != "import_module" or not isinstance(arg, ast.Constant):
        return None
    value = arg.value
    return value if isinstance(value, str) and value in known else None


def import_sites(name: str, path: Path, known: Iterable[str]) -> list[Site]:
    """Every import of the package's modules in module ``name``, with its line."""
    known = set(known)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: list[Site] = []
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([base] if base else []))
            targets = [f"{base}.{alias.name}" for alias in node.names] or [base]
        deferred = not targets
        if deferred:
            named = _named_in_string(node, known) or _import_module_call(node, known)
            targets = [named] if named else []
        for target in targets:
            resolved = _nearest(target, known)
            if resolved and resolved != name:
                found.append(Site(resolved, getattr(node, "lineno", 0), deferred))
    return found


def imports(name: str, path: Path, known: Iterable[str]) -> set[str]:
    """The package's modules that ``name`` imports by an import statement."""
    return {site.target for site in import_sites(name, path, known) if not site.deferred}


Sites = dict[str, tuple[Path, list[Site]]]
"""Every module's file and imports, read once."""


def every_site(root: Path = ROOT) -> Sites:
    """Every module of the tree at ``root`` with its file and its imports."""
    mods = modules(root)
    return {name: (path, import_sites(name, path, mods)) for name, path in mods.items()}


def part_of(module: str) -> str:
    """A module's top-level part: ``herdphys.engine.sim`` -> ``engine``; ``herdphys`` -> ``""``."""
    rest = module.split(".")[1:]
    return rest[0] if rest else ""


def _shown(part: str) -> str:
    return "the face (herdphys/__init__.py)" if part == "" else part


def wrong_way(root: Path = ROOT, sites: Sites | None = None) -> list[str]:
    """Every import against the layers, as ``file:line: what is wrong``: one that points up,
    one of the face from a layer, and every part that stands in no layer."""
    sites = every_site(root) if sites is None else sites
    found: list[str] = []
    strays = sorted({part_of(m) for m in sites} - FACE - set(LEVEL))
    for part in strays:
        entry = sites.get(f"{PACKAGE}.{part}")
        shown = entry[0].relative_to(root) if entry else f"{PACKAGE}/{part}"
        found.append(f"{shown}: {part} is in no layer (add it to the README's Layout and to "
                     "tools/dev/import_graph.py's LAYERS)")
    for name, (path, module_sites) in sites.items():
        source = part_of(name)
        if source in FACE or source not in LEVEL:
            continue
        for site in module_sites:
            target = part_of(site.target)
            where = f"{path.relative_to(root)}:{site.line}"
            if target in FACE:
                found.append(f"{where}: {source} imports {site.target}, the face; no layer "
                             "imports the face")
            elif target in LEVEL and LEVEL[target] > LEVEL[source]:
                found.append(f"{where}: {source} imports {site.target}, but {target} is "
                             f"above {source}")
    return found


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    counter = 0
    for start in edges:
        if start in index:
            continue
        work = [(start, iter(sorted(edges[start])))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    top = stack.pop()
                    on_stack.discard(top)
                    component.append(top)
                    if top == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def graph(root: Path = ROOT, sites: Sites | None = None
          ) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module edges, part edges). The package's own ``__init__`` (its lazy face) is left out of
    the part graph: it names everything, and imports nothing until asked. In the module graph
    it counts like any module, so a layer importing the face is a circle as well as wrong."""
    sites = every_site(root) if sites is None else sites
    edges = {name: {site.target for site in found if not site.deferred}
             for name, (_, found) in sites.items()}
    parts: dict[str, set[str]] = {}
    for name, targets in edges.items():
        if name == PACKAGE:
            continue
        source = part_of(name)
        parts.setdefault(source, set())
        parts[source] |= {part_of(t) for t in targets if t != PACKAGE} - {source}
    return edges, parts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edges", action="store_true", help="print every module's imports")
    parser.add_argument("--root", type=Path, default=ROOT, help="the tree to check (default: "
                        "this repository)")
    args = parser.parse_args(argv)
    sites = every_site(args.root)
    edges, parts = graph(args.root, sites)
    wrong = wrong_way(args.root, sites)
    module_circles = circles(edges)
    part_circles = circles(parts)
    print(f"{len(edges)} modules in {len(parts)} parts")
    print(f"imports against the layers: {len(wrong) or 'none'}")
    for line in wrong:
        print(f"  {line}")
    print(f"circles among modules: {len(module_circles) or 'none'}")
    for c in module_circles:
        print(f"  {len(c)}: {', '.join(c)}")
    print(f"circles among parts: {len(part_circles) or 'none'}")
    for c in part_circles:
        print(f"  {len(c)}: {', '.join(c)}")
    print("layers, bottom first (a part imports only parts on its level or below):")
    for height, group in enumerate(LAYERS):
        for part in group:
            below = ", ".join(sorted(parts.get(part, ()))) or "-"
            print(f"  {height}  {part:<14} imports {below}")
    face = sorted(p for p in parts if p in FACE)
    print(f"  {len(LAYERS)}  the face: {', '.join(_shown(p) for p in face)}")
    if args.edges:
        for name in sorted(edges):
            print(f"{name}: {', '.join(sorted(edges[name]))}")
    return 1 if wrong or module_circles or part_circles else 0


if __name__ == "__main__":
    sys.exit(main())
