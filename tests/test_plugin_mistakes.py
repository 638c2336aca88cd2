"""A plugin author's usual mistakes: each is one line that names the controller or layer, the
step and what was expected, with the author's own traceback only when their code raised; the
schema shows a plugin's spec; check-controller stacks a layer on the world's method."""

from __future__ import annotations

import contextlib
import io
import json
import textwrap

import pytest

from herdphys.cli import main as cli_main
from herdphys.model.kernels import COLD_COMPILE_SECONDS, CompileNotice
from tests.conftest import ROOT, WORLDS

CROSSING = WORLDS / "crossing.yaml"

MISTAKES = textwrap.dedent('''
    from typing import Literal
    import numpy as np
    from herdphys import Controller, ControllerSpec, Layer, LayerSpec, register, register_layer

    class ReturnsSpec(ControllerSpec):
        method: Literal["mistake_returns"] = "mistake_returns"
    class Returns(Controller):
        def command(self, state, out):
            return np.ones_like(out)
    register(ReturnsSpec, Returns)

    class HalfSpec(ControllerSpec):
        method: Literal["mistake_half"] = "mistake_half"
    class Half(Controller):
        def command(self, state, out):
            out[:2] = 0.0
    register(HalfSpec, Half)

    class ThreeSpec(ControllerSpec):
        method: Literal["mistake_three"] = "mistake_three"
    class Three(Controller):
        def leader_velocity(self, state):
            return (0.1, 0.0, 0.0)
    register(ThreeSpec, Three)

    class BoxSpec(ControllerSpec):
        method: Literal["mistake_box"] = "mistake_box"
    class Box(Controller):
        def leader_velocity(self, state):
            return np.zeros((2, 2))
    register(BoxSpec, Box)

    class SilentSpec(LayerSpec):
        name: Literal["mistake_silent"] = "mistake_silent"
    class Silent(Layer):
        def adjust(self, state, commands):
            raise NotImplementedError
    register_layer(SilentSpec, Silent)
''')


def cli(*args: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli_main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def mistakes(tmp_path_factory):
    path = tmp_path_factory.mktemp("plugins") / "mistakes.py"
    path.write_text(MISTAKES)
    return path


def run_briefly(tmp_path, plugin, *sets: str) -> tuple[int, list[str], str]:
    args = ["run", CROSSING, "--headless", "--quiet", "--plugin", plugin, "--out",
            tmp_path / "run", "--set", "time.duration=3"]
    for text in sets:
        args += ["--set", text]
    code, _, err = cli(*args)
    return code, [line for line in err.splitlines() if line.startswith("error:")], err


@pytest.mark.parametrize(("method", "expected"), [
    ("mistake_returns", "controller 'mistake_returns': command() returned a ndarray but left "
                        "out unfilled; it must fill out (n, 2) in place"),
    ("mistake_half", "controller 'mistake_half': command() left robot 2, 3, 4's command NaN "
                     "(unfilled, or computed as NaN)"),
    ("mistake_three", "controller 'mistake_three': leader_velocity() must return two numbers "
                      "(vx, vy) in m/s; it returned a tuple of 3 values"),
    ("mistake_box", "controller 'mistake_box': leader_velocity() must return two numbers "
                    "(vx, vy) in m/s; it returned an array of shape (2, 2)"),
])
def test_a_controller_that_breaks_the_interface_is_a_fault_saying_what_was_expected(
        tmp_path, mistakes, method, expected):
    code, errors, err = run_briefly(tmp_path, mistakes, f"controller.method={method}")
    assert code == 1
    assert len(errors) == 1 and errors[0].startswith("error: simulation fault at step 0: ")
    assert expected in errors[0]
    assert "Traceback" not in err          # herdphys found it: the author's code did not raise


def test_a_layer_that_raises_is_named_with_the_authors_own_traceback_only(tmp_path, mistakes):
    code, errors, err = run_briefly(tmp_path, mistakes,
                                    "controller.collision_aware=[mistake_silent]")
    assert code == 1
    assert errors == ["error: simulation fault at step 0: controller 'fixed_gain + "
                      "mistake_silent' layer 'mistake_silent' raised in adjust(): "
                      f"NotImplementedError (recorded so far is in {tmp_path / 'run'})"]
    trace = err[err.index("Traceback"):err.index("error:")]
    assert str(mistakes) in trace and "herdphys/engine" not in trace


@pytest.mark.parametrize(("source", "message"), [
    ("class NoneSpec(ControllerSpec):\n    method: Literal['mistake_none'] = 'mistake_none'\n"
     "class Neither(Controller):\n    pass\nregister(NoneSpec, Neither)\n",
     "Neither defines neither leader_velocity(state) nor command(state, out); a controller "
     "needs one of them"),
    ("class NoAdjustSpec(LayerSpec):\n    name: Literal['mistake_noadjust'] = "
     "'mistake_noadjust'\nclass NoAdjust(Layer):\n    pass\n"
     "register_layer(NoAdjustSpec, NoAdjust)\n",
     "NoAdjust does not define adjust(state, commands); a layer needs it"),
])
def test_a_class_without_the_method_it_needs_is_refused_when_it_registers(tmp_path, source,
                                                                          message):
    plugin = tmp_path / "incomplete.py"
    plugin.write_text("from typing import Literal\nfrom herdphys import Controller, "
                      "ControllerSpec, Layer, LayerSpec, register, register_layer\n" + source)
    code, _, err = cli("check", CROSSING, "--plugin", plugin)
    assert code == 2
    assert err.splitlines()[-1] == f"error: --plugin: plugin {plugin}: {message}"


def test_check_controller_stacks_a_layer_on_the_check_worlds_fixed_gain():
    code, out, _ = cli("check-controller", "ease", "--steps", "5", "--plugin",
                       ROOT / "examples" / "plugins" / "my_layer.py")
    assert code == 0
    assert out.splitlines()[0] == "check-controller fixed_gain + ease on the check world"


def test_the_schema_holds_a_plugins_layer_and_shows_its_parameters(mistakes):
    my_layer = ROOT / "examples" / "plugins" / "my_layer.py"
    code, out, _ = cli("schema", "--plugin", my_layer)
    assert code == 0
    defs = json.loads(out)["$defs"]
    assert {"$ref": "#/$defs/layer ease"} in defs["LayerSpec"]["oneOf"]
    assert {"near", "speed"} <= set(defs["layer ease"]["properties"])
    assert {"$ref": "#/$defs/controller fixed_gain"} in defs["ControllerSpec"]["oneOf"]
    assert "k_L" in defs["controller fixed_gain"]["properties"]
    code, out, _ = cli("schema", "--controller", "ease", "--plugin", my_layer)
    assert code == 0 and json.loads(out)["properties"]["name"]["const"] == "ease"
    code, out, _ = cli("schema", "--controller", "mistake_three", "--plugin", mistakes)
    assert code == 0 and json.loads(out)["properties"]["method"]["const"] == "mistake_three"


def test_the_schema_of_an_unknown_controller_is_one_line_with_the_nearest_name():
    code, _, err = cli("schema", "--controller", "fixd_gain")
    assert code == 2
    assert err.startswith("error: --controller fixd_gain: unknown controller 'fixd_gain'; "
                          "did you mean 'fixed_gain'?")


class Terminal(io.StringIO):
    def __init__(self, tty: bool) -> None:
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


def test_the_first_compile_says_so_once_on_a_terminal_and_in_a_pipe_alike():
    terminal, pipe = Terminal(True), Terminal(False)
    for stream in (terminal, pipe):
        notice = CompileNotice(stream)
        notice.say()
        notice.say()
    said = (f"compiling kernels once (about {COLD_COMPILE_SECONDS} s; "
            "later runs load them from the cache)\n")
    assert terminal.getvalue() == said
    assert pipe.getvalue() == said
