"""The simulation core never imports pygame or matplotlib, not even through another module."""

from __future__ import annotations

import subprocess
import sys
import textwrap

from tests.conftest import PAPER_WORLD, ROOT

DRAWING = ("pygame", "matplotlib")
# The only modules allowed to draw (each imported lazily by the command that draws);
# render/__init__ and render/options stay light so the run command can take rendering options
# without paying for them.
DRAWING_MODULES = ("herdphys.render.", "herdphys.commands.render", "herdphys.commands.plot",
                   "herdphys.experiments.paper.study_plots")
LIGHT = ("herdphys.render", "herdphys.render.options")


def loaded_after(code: str) -> set[str]:
    """Top-level package names imported by running ``code`` in a fresh interpreter."""
    script = code + "\nimport sys\nprint(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return set(done.stdout.split())


def test_every_core_module_imports_without_pygame_or_matplotlib():
    code = textwrap.dedent(f"""
        import importlib, pkgutil, herdphys
        drawing = {DRAWING_MODULES!r}
        light = {LIGHT!r}
        for info in pkgutil.walk_packages(herdphys.__path__, "herdphys."):
            name = info.name
            if name == "herdphys.__main__" or (name.startswith(drawing) and name not in light):
                continue
            importlib.import_module(name)
    """)
    assert not loaded_after(code) & set(DRAWING)


def test_a_headless_run_through_the_command_line_imports_neither(tmp_path):
    code = textwrap.dedent(f"""
        from herdphys.cli import main
        assert main([{str(PAPER_WORLD)!r}, "--headless", "--quiet", "--out",
                     {str(tmp_path / "run")!r}, "--set", "time.duration=50"]) == 0
    """)
    assert not loaded_after(code) & set(DRAWING)


def test_the_check_of_the_test_itself_sees_a_drawing_import():
    assert "pygame" in loaded_after("import herdphys.render.scene")
