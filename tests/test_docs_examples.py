"""The code in the README and the docs runs as written."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

BLOCK = re.compile(r"```python\n(.*?)```", re.S)


def python_blocks(path: Path, section: str | None = None) -> list[str]:
    text = path.read_text()
    if section is not None:
        start = text.index(section)
        end = text.find("\n## ", start + len(section))
        text = text[start:end if end >= 0 else None]
    return BLOCK.findall(text)


def run(code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True,
                          text=True, env={"SDL_VIDEODRIVER": "dummy", "PATH": ""})


def test_the_readmes_own_controller_is_a_plugin_that_runs_and_conforms(tmp_path):
    (block,) = python_blocks(ROOT / "README.md", "### Write a variant, check it, compare it")
    (tmp_path / "wander.py").write_text(block)
    for args in (
        [str(ROOT / "worlds" / "crossing.yaml"), "--headless", "--quiet", "--plugin",
         "wander.py", "--set", "controller={method: wander, collision_aware: [gentle]}",
         "--set", "time.duration=50", "--out", str(tmp_path / "run")],
        ["check-controller", "wander", "--plugin", "wander.py", "--steps", "20"],
    ):
        done = subprocess.run([sys.executable, "-m", "herdphys", *args], cwd=tmp_path,
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr + done.stdout
    assert (tmp_path / "run" / "metrics.json").is_file()


@pytest.mark.parametrize("doc", ["controllers.md"])
def test_the_docs_code_blocks_run_in_order(doc):
    blocks = python_blocks(ROOT / "docs" / doc)
    assert blocks
    done = run("\n\n".join(blocks), ROOT)
    assert done.returncode == 0, done.stderr


def test_the_run_folder_page_explains_every_metric_a_run_reports():
    from herdphys.engine.metrics import SHIPPED

    text = (ROOT / "docs" / "run-folder.md").read_text()
    missing = [r.name for r in SHIPPED if f"`{r.name}`" not in text
               and f"`{r.name}.<name>." not in text]
    assert not missing, f"docs/run-folder.md lacks {missing}"
