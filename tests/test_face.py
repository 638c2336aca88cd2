"""``import herdphys``: the public names, each imported from its module when first asked for."""

from __future__ import annotations

import ast
import importlib
import re
import subprocess
import sys

import pytest

import herdphys
from tests.conftest import ROOT


def loaded_by(code: str) -> set[str]:
    """Top-level package names in sys.modules after running ``code`` in a fresh interpreter."""
    script = code + "\nimport sys\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT, check=True)
    return set(done.stdout.split())


def test_importing_herdphys_imports_none_of_its_heavy_dependencies():
    assert not loaded_by("import herdphys") & {"numpy", "pymunk", "numba", "pydantic", "yaml"}


def test_asking_for_one_name_imports_its_module_and_not_the_engine():
    loaded = loaded_by("from herdphys import ControllerSpec")
    assert "pydantic" in loaded and "pymunk" not in loaded


@pytest.mark.parametrize("name", sorted(herdphys._PUBLIC))
def test_every_public_name_resolves_to_the_object_of_its_module(name):
    module = importlib.import_module(herdphys._PUBLIC[name])
    assert getattr(herdphys, name) is getattr(module, name)


def test_the_version_is_there_without_importing_anything():
    assert herdphys.__version__.count(".") == 2


def test_all_dir_and_the_names_for_type_checkers_say_the_same():
    assert set(herdphys.__all__) == {"__version__", *herdphys._PUBLIC}
    assert dir(herdphys) == sorted(herdphys.__all__)
    tree = ast.parse((ROOT / "herdphys" / "__init__.py").read_text())
    typed = {alias.name: node.module for node in ast.walk(tree)
             if isinstance(node, ast.ImportFrom) for alias in node.names
             if node.module and node.module.startswith("herdphys.")}
    assert typed == {**herdphys._PUBLIC, "__version__": "herdphys.schema.version"}


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'Wander'"):
        herdphys.Wander  # noqa: B018


PLUGIN_NEEDS = {"Controller", "ControllerSpec", "Layer", "LayerSpec", "register", "register_layer",
                "Reporter", "MetricState", "register_metric", "HerdModel", "HerdModelSpec",
                "register_herd_model", "Dynamics", "register_dynamics", "Positive",
                "NonNegative", "Number", "Vec2"}


def test_everything_a_plugin_needs_comes_from_herdphys():
    assert set(herdphys.__all__) >= PLUGIN_NEEDS


def test_dir_shows_only_public_names_even_after_the_subpackages_load():
    import herdphys.schema.world

    assert all(not name.startswith("_") or name == "__version__" for name in dir(herdphys))
    assert {"schema", "importlib", "annotations", "Any", "TYPE_CHECKING"} & set(dir(herdphys)) \
        == set()


def test_the_docs_and_examples_take_what_a_plugin_needs_from_herdphys_only():
    """No page, example or shipped plugin teaches an old path or a module path for the names
    of the public face."""
    texts = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "examples").rglob("*.py")]
    taught = []
    for path in texts:
        for line in path.read_text().splitlines():
            found = re.match(r"\s*from (herdphys\.[\w.]+) import (.+)", line)
            if found is None:
                continue
            names = {n.strip(" ()#").split(" as ")[0] for n in found[2].split(",")} - {""}
            if found[1] in OLD_PATHS or names & set(herdphys._PUBLIC):
                taught.append(f"{path.relative_to(ROOT)}: {line.strip()}")
    assert taught == []


OLD_PATHS = ("herdphys.world", "herdphys.state", "herdphys.sim", "herdphys.loading")


@pytest.mark.parametrize("old", OLD_PATHS)
def test_an_old_path_warns_once_and_keeps_working(old):
    code = f"""
import warnings
warnings.simplefilter("always")
with warnings.catch_warnings(record=True) as caught:
    import {old}
    import {old}
    from {old} import *
assert [w.category for w in caught] == [DeprecationWarning], caught
assert caught[0].filename == "<string>", caught[0].filename
assert "import from herdphys" in str(caught[0].message)
"""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_the_paths_plugins_were_written_against_keep_working():
    code = """
from herdphys.controllers import Controller, Layer, register, register_layer
from herdphys.world import ControllerSpec, LayerSpec, Positive
from herdphys.loading import load_world
from herdphys.sim import Simulation
from herdphys.state import COW, ROBOT
from herdphys.io.loading import SET_SOURCE, apply_override, dump_world, parse_world, read_yaml
from herdphys.io.loading import plan_for, read_world_file
import herdphys
assert herdphys.Controller is Controller and herdphys.ControllerSpec is ControllerSpec
assert herdphys.load_world is load_world and herdphys.Simulation is Simulation
"""
    loaded_by(code)


def test_the_names_that_now_say_which_plan_they_are_keep_their_old_names_with_a_warning():
    import herdphys.io.loading as loading
    import herdphys.planning as planning

    for module, old, new in ((planning, "PlanResult", "PathPlan"),
                             (planning, "resolved_plan", "resolved_path_plan"),
                             (loading, "plan_for", "path_plan_for")):
        vars(module).pop(old, None)          # as if no earlier test had asked for it
        with pytest.warns(DeprecationWarning, match=f"{old} is now .*{new}"):
            assert getattr(module, old) is getattr(module, new)
    with pytest.raises(AttributeError):
        planning.plan_result  # noqa: B018
