"""World files are read with libyaml's parser when PyYAML has it, and worded as PyYAML words."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from herdphys.io import safe_yaml
from herdphys.schema.errors import WorldError
from tests.conftest import WORLDS

needs_libyaml = pytest.mark.skipif(safe_yaml._FastLoader is None,
                                   reason="PyYAML was built without libyaml")


@needs_libyaml
@pytest.mark.parametrize("path", sorted(WORLDS.glob("*.yaml")), ids=lambda p: p.name)
def test_both_parsers_read_every_shipped_world_alike(path):
    text = path.read_text()
    fast = yaml.load(text, Loader=safe_yaml._FastLoader)
    assert fast == yaml.load(text, Loader=safe_yaml._UniqueKeyLoader)


@needs_libyaml
def test_both_parsers_read_numbers_as_yaml_1_2_does():
    text = "a: 1e6\nb: 3E-2\nc: 1.5\nd: '1e6'\ne: 0x10\n"
    fast = yaml.load(text, Loader=safe_yaml._FastLoader)
    assert fast == yaml.load(text, Loader=safe_yaml._UniqueKeyLoader)
    assert fast == {"a": 1e6, "b": 3e-2, "c": 1.5, "d": "1e6", "e": 16}


@pytest.mark.parametrize(("text", "message"), [
    ("a: 1\na: 2\n", "line 2: invalid YAML: key 'a' appears twice in one mapping"),
    ("a: [1, 2\n", "line 2: invalid YAML: expected ',' or ']', but got '<stream end>'"),
    ("a: !!python/object:os.system x\n", "could not determine a constructor for the tag"),
    ("a: " + "[" * 2000 + "]" * 2000 + "\n", "nested more than 32 levels deep"),
], ids=["duplicate key", "unclosed list", "python tag", "deeper than libyaml goes"])
def test_a_text_either_parser_refuses_is_worded_as_pyyaml_words_it(text, message):
    with pytest.raises(WorldError) as caught:
        safe_yaml.read_yaml(text, "w.yaml")
    assert message in str(caught.value)


BENDS = " \t\n:-[]{},#&*!|>'\"%@`?0123456789.eE+ab_\\\r\x85\u2028\u2029\ufeff\x00\x07\xa0é~="


@needs_libyaml
@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.data())
def test_a_bent_world_file_loads_the_same_as_with_pyyaml_alone(data):
    texts = [path.read_text() for path in sorted(WORLDS.glob("*.yaml"))]
    text = data.draw(st.sampled_from(texts))
    for _ in range(data.draw(st.integers(1, 4))):
        at = data.draw(st.integers(0, len(text) - 1))
        bend = data.draw(st.text(BENDS, max_size=2))
        text = text[:at] + bend + text[at + data.draw(st.integers(0, 2)):]

    def outcome(load: Callable[[str], Any]) -> tuple[str, Any]:
        try:
            return "read", load(text)
        except (yaml.YAMLError, RecursionError) as exc:
            return "refused", str(exc)

    assert outcome(safe_yaml._load) == outcome(
        lambda t: yaml.load(t, Loader=safe_yaml._UniqueKeyLoader))
