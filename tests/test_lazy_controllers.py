"""herdphys's controllers and layers are registered by name and imported when a world names them."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from herdphys import controllers
from herdphys.schema import registry
from tests.conftest import PAPER_WORLD, ROOT

SHIPPED_CONTROLLERS = ["adaptive_gain", "collect_drive", "fixed_gain", "hold", "lead_herd",
                       "potential_field", "stockman"]
SHIPPED_LAYERS = ["gentle", "slide", "unblock"]


def shipped_modules_after(code: str) -> set[str]:
    """The shipped controllers' and layers' module names imported by ``code``, in a fresh
    interpreter."""
    names = [*SHIPPED_CONTROLLERS, *(f"layers.{name}" for name in SHIPPED_LAYERS)]
    script = textwrap.dedent(code) + textwrap.dedent(f"""
        import sys
        print(" ".join(n for n in {names!r} if "herdphys.controllers." + n in sys.modules))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return set(done.stdout.split())


def test_the_registries_know_every_shipped_name_before_importing_any():
    assert shipped_modules_after("""
        from herdphys.controllers import CONTROLLERS, LAYERS
        assert CONTROLLERS.names() == ["adaptive_gain", "collect_drive", "fixed_gain", "hold",
                                       "lead_herd", "potential_field", "stockman"]
        assert LAYERS.names() == ["gentle", "slide", "unblock"]
    """) == set()


def test_a_world_imports_only_the_method_and_layers_it_names():
    assert shipped_modules_after(f"""
        from herdphys.io.loading import load_world
        load_world({str(PAPER_WORLD)!r})
    """) == {"fixed_gain"}
    assert shipped_modules_after(f"""
        from herdphys.io.loading import load_world
        load_world({str(PAPER_WORLD)!r}, ["controller.collision_aware=[gentle]"])
    """) == {"fixed_gain", "layers.gentle"}


def test_an_unknown_method_lists_every_shipped_one_without_importing_them():
    assert shipped_modules_after(f"""
        from herdphys.io.loading import load_world
        from herdphys.schema.errors import WorldError
        try:
            load_world({str(PAPER_WORLD)!r}, ["controller.method=fixed_gane"])
        except WorldError as exc:
            known = str(exc).partition("known: ")[2]
            assert "did you mean 'fixed_gain'?" in str(exc), exc
            assert all(name in known for name in {SHIPPED_CONTROLLERS!r}), exc
        else:
            raise AssertionError("an unknown method loaded")
    """) <= {"hold"}    # the stand-in the other sections are checked against


@pytest.mark.parametrize("name", SHIPPED_CONTROLLERS)
def test_each_shipped_controller_is_its_modules_own_class(name):
    found = controllers.CONTROLLERS.get(name)
    assert found is not None
    assert found.build.__module__ == f"herdphys.controllers.{name}"
    assert found.spec.model_fields["method"].default == name


@pytest.mark.parametrize("name", SHIPPED_LAYERS)
def test_each_shipped_layer_is_its_modules_own_class(name):
    found = controllers.LAYERS.get(name)
    assert found is not None
    assert found.build.__module__ == f"herdphys.controllers.layers.{name}"


def test_the_modules_stay_reachable_as_attributes_of_the_package():
    assert controllers.fixed_gain.FixedGainSpec is controllers.CONTROLLERS["fixed_gain"].spec
    assert controllers.layers.gentle.GentleSpec is controllers.LAYERS["gentle"].spec


def test_a_registration_error_is_the_registrys_own():
    assert controllers.RegistrationError is registry.RegistrationError


def test_a_plugin_taking_a_shipped_name_first_is_refused_naming_the_shipped_module():
    script = textwrap.dedent("""
        from typing import Literal
        from herdphys import Controller, ControllerSpec, register
        from herdphys.controllers import RegistrationError

        class Mine(ControllerSpec):
            method: Literal["adaptive_gain"] = "adaptive_gain"

        class Still(Controller):
            def leader_velocity(self, state):
                return 0.0, 0.0

        try:
            register(Mine, Still)
        except RegistrationError as exc:
            print(exc)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT, check=True)
    assert done.stdout.startswith("controller 'adaptive_gain' is already registered (by ")
    assert "herdphys/controllers/adaptive_gain.py)" in done.stdout
