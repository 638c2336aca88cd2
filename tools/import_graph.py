"""herdphys's import graph: its circles (there should be none) and its layers.

Every import counts, wherever it stands: at module level, inside a function or under
``TYPE_CHECKING``. A module's layer is its top-level part (a subpackage, or a module at the top of
``herdphys/``); the layers are printed bottom first, each with the parts it imports.

    python tools/import_graph.py            # circles among modules and among parts, then layers
    python tools/import_graph.py --edges    # also every module's imports

Exit status 1 when there is a circle, so CI can run it.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections.abc import Iterable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "herdphys"


def modules(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the package, by dotted name (a package by its ``__init__``)."""
    found: dict[str, Path] = {}
    for path in sorted((root / PACKAGE).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def imports(name: str, path: Path, known: Iterable[str]) -> set[str]:
    """The package's modules that ``name`` imports, resolved to the nearest known module."""
    known = set(known)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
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
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def part_of(module: str) -> str:
    """A module's top-level part: ``herdphys.engine.sim`` -> ``engine``; ``herdphys`` -> ``""``."""
    rest = module.split(".")[1:]
    return rest[0] if rest else ""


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


def graph(root: Path = ROOT) -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module edges, part edges). The package's own ``__init__`` (its lazy face) is left out of
    the part graph: it names everything, and imports nothing until asked. In the module graph
    it counts like any module, its imports for type checkers included, so no module may import
    the face (the version is read from :mod:`herdphys.schema.version`)."""
    mods = modules(root)
    edges = {name: imports(name, path, mods) for name, path in mods.items()}
    parts: dict[str, set[str]] = {}
    for name, targets in edges.items():
        if name == PACKAGE:
            continue
        source = part_of(name)
        parts.setdefault(source, set())
        parts[source] |= {part_of(t) for t in targets if t != PACKAGE} - {source}
    return edges, parts


def layers(parts: dict[str, set[str]]) -> list[list[str]]:
    """Parts grouped by height: a part's layer is one above the highest part it imports."""
    height: dict[str, int] = {}

    def depth(part: str, seen: tuple[str, ...] = ()) -> int:
        if part in height:
            return height[part]
        if part in seen:
            return 0                              # a circle: reported separately
        below = [depth(p, (*seen, part)) for p in parts.get(part, ())]
        height[part] = 1 + max(below, default=-1)
        return height[part]

    for part in parts:
        depth(part)
    grouped: dict[int, list[str]] = {}
    for part, h in height.items():
        grouped.setdefault(h, []).append(part)
    return [sorted(grouped[h]) for h in sorted(grouped)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--edges", action="store_true", help="print every module's imports")
    args = parser.parse_args(argv)
    edges, parts = graph()
    module_circles = circles(edges)
    part_circles = circles(parts)
    print(f"{len(edges)} modules in {len(parts)} parts")
    print(f"circles among modules: {len(module_circles) or 'none'}")
    for c in module_circles:
        print(f"  {len(c)}: {', '.join(c)}")
    print(f"circles among parts: {len(part_circles) or 'none'}")
    for c in part_circles:
        print(f"  {len(c)}: {', '.join(c)}")
    print("layers, bottom first (a part imports only parts below it):")
    for h, group in enumerate(layers(parts)):
        for part in group:
            below = ", ".join(sorted(parts[part])) or "-"
            print(f"  {h}  {part or '(top)':<14} imports {below}")
    if args.edges:
        for name in sorted(edges):
            print(f"{name}: {', '.join(sorted(edges[name]))}")
    return 1 if module_circles or part_circles else 0


if __name__ == "__main__":
    sys.exit(main())
