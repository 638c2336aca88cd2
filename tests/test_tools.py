"""Every script in tools/ imports (without running its main), none imports tests/, and
tools/README.md names every one: a tool that no longer loads, or that no reader can find, is
found here rather than by the next person who needs its numbers."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

from tests.conftest import ROOT

TOOLS = ROOT / "tools"
SCRIPTS = sorted(p for p in TOOLS.rglob("*.py") if "__pycache__" not in p.parts)
OURS = ("herdphys", "tools", "tests")


def module_of(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts)


def test_tools_are_sorted_into_their_folders():
    assert {p.parent.name for p in SCRIPTS} == {"benchmarks", "studies", "dev", "shared"}


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: str(p.relative_to(TOOLS)))
def test_every_tool_imports_without_running(path: Path) -> None:
    """Imported as a module, a tool defines its functions and runs nothing (its work is under
    ``if __name__ == "__main__"``); a third-party package it needs that is not installed (torch
    for the PPO study, say) skips it, naming the package."""
    try:
        module = importlib.import_module(module_of(path))
    except ModuleNotFoundError as exc:
        if exc.name is None or exc.name.split(".")[0] in OURS:
            raise
        pytest.skip(f"needs {exc.name}")
    assert module.__doc__, f"{path.name} does not say what it is for"


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: str(p.relative_to(TOOLS)))
def test_no_tool_imports_the_tests(path: Path) -> None:
    tree = ast.parse(path.read_text())
    names = [alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
             for alias in node.names]
    names += [node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)]
    assert [n for n in names if n == "tests" or n.startswith("tests.")] == []


def test_the_index_names_every_tool_under_its_folder():
    index = (TOOLS / "README.md").read_text()
    named: dict[str, str] = {}
    folder = ""
    for line in index.splitlines():
        heading = re.match(r"## (\w+)/", line)
        if heading:
            folder = heading[1]
        row = re.match(r"\| `([\w.]+\.py)` \|", line)
        if row:
            named[row[1]] = folder
    assert named == {p.name: p.parent.name for p in SCRIPTS}
