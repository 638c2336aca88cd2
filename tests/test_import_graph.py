"""The layers are a rule CI enforces: ``tools/dev/import_graph.py`` fails on any import that points
from a layer to one above it (at module level, in a function, under ``TYPE_CHECKING``, a
registry's ``module:attr`` string), and on a layer importing the face, naming file and line;
the tree as it stands passes, and the README's Layout lists the layers in the tool's order."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from tests.conftest import ROOT
from tools.dev import import_graph as graph


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of the package's sources, to plant imports in."""
    shutil.copytree(ROOT / "herdphys", tmp_path / "herdphys",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.so", "*.nbi",
                                                  "*.nbc"))
    return tmp_path


def plant(tree: Path, module: str, text: str) -> int:
    """Append ``text`` to a module of the copy; the line it starts on."""
    path = tree / module
    lines = path.read_text().splitlines()
    path.write_text("\n".join([*lines, text, ""]))
    return len(lines) + 1


def test_the_tree_as_it_stands_passes(capsys: pytest.CaptureFixture[str]) -> None:
    assert graph.main([]) == 0
    assert "imports against the layers: none" in capsys.readouterr().out


@pytest.mark.parametrize("text, line_offset", [
    ("from herdphys.render import video", 0),
    ("def later():\n    from herdphys.render.video import write_video\n    return write_video", 1),
    ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
     "    import herdphys.experiments.batch.sweep", 2),
    ('LAZY = "herdphys.commands.run:main"', 0),
    ('import importlib\nLATER = importlib.import_module("herdphys.envs")', 1),
])
def test_an_upward_import_fails_naming_its_file_and_line(
        tree: Path, text: str, line_offset: int, capsys: pytest.CaptureFixture[str]) -> None:
    line = plant(tree, "herdphys/run/contract.py", text) + line_offset
    assert graph.main(["--root", str(tree)]) == 1
    out = capsys.readouterr().out
    assert f"herdphys/run/contract.py:{line}: run imports herdphys." in out
    assert "is above run" in out


def test_parts_on_one_level_may_import_each_other(tree: Path) -> None:
    plant(tree, "herdphys/planning/obstacles.py", "def later():\n"
                                                  "    from herdphys.controllers import base\n"
                                                  "    return base")
    assert graph.wrong_way(tree) == []


def test_no_layer_imports_the_face(tree: Path) -> None:
    line = plant(tree, "herdphys/schema/limits.py", "from herdphys.world import World as Old")
    assert graph.wrong_way(tree) == [
        f"herdphys/schema/limits.py:{line}: schema imports herdphys.world, the face; no layer "
        "imports the face"]


def test_a_new_part_must_be_placed_in_a_layer(tree: Path) -> None:
    (tree / "herdphys" / "extras").mkdir()
    (tree / "herdphys" / "extras" / "__init__.py").write_text('"""Somewhere."""\n')
    assert [w for w in graph.wrong_way(tree) if "extras" in w] == [
        "herdphys/extras/__init__.py: extras is in no layer (add it to the README's Layout and "
        "to tools/dev/import_graph.py's LAYERS)"]


def test_the_face_may_name_any_layer(tree: Path) -> None:
    plant(tree, "herdphys/cli.py", "from herdphys.commands import run as _run")
    assert graph.wrong_way(tree) == []


def test_the_readme_lists_the_layers_in_the_tools_order() -> None:
    readme = (ROOT / "README.md").read_text()
    layout = readme.split("## Layout", 1)[1].split("```", 2)[1]
    listed = re.findall(r"^  ([a-z_]+)/", layout, flags=re.MULTILINE)
    assert listed == [part for level in graph.LAYERS for part in level]
