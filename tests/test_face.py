"""``import herdphys``: the public names, each imported from its module when first asked for."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys

import pytest

import herdphys
from tests.conftest import ROOT

BEING_WRITTEN = {"register_metric", "HerdModel", "register_herd_model", "Dynamics",
                 "register_dynamics"}
"""Names whose modules are being added to the package: checked once their modules give them."""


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
    module_name = herdphys._PUBLIC[name]
    if name in BEING_WRITTEN:
        module = pytest.importorskip(module_name)
        if not hasattr(module, name):
            pytest.skip(f"{module_name} does not give {name} yet")
    module = importlib.import_module(module_name)
    assert getattr(herdphys, name) is getattr(module, name)


def test_the_version_is_there_without_importing_anything():
    assert herdphys.__version__.count(".") == 2


def test_all_dir_and_the_names_for_type_checkers_say_the_same():
    assert set(herdphys.__all__) == {"__version__", *herdphys._PUBLIC}
    assert set(herdphys.__all__) <= set(dir(herdphys))
    tree = ast.parse((ROOT / "herdphys" / "__init__.py").read_text())
    typed = {alias.name: node.module for node in ast.walk(tree)
             if isinstance(node, ast.ImportFrom) for alias in node.names
             if node.module and node.module.startswith("herdphys.")}
    assert typed == {**herdphys._PUBLIC, "__version__": "herdphys.schema.version"}


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'Wander'"):
        herdphys.Wander  # noqa: B018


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
