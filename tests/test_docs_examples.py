"""The code in the README and the docs runs as written."""

from __future__ import annotations

import ast
import importlib.util
import re
import subprocess
import sys
import textwrap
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


PAGES = sorted(p.name for p in (ROOT / "docs").glob("*.md") if python_blocks(p))


def installed(block: str) -> bool:
    """Whether every module the block imports is installed (an optional library such as
    SuperSuit may not be: its block is then left out)."""
    for node in ast.walk(ast.parse(block)):
        names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                 else [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
        if any(importlib.util.find_spec(name.partition(".")[0]) is None for name in names):
            return False
    return True


def prepare(doc: str, folder: Path) -> None:
    """What the page's blocks read that the page makes with a shell command above them, made
    small: a sweep's folder, a paper study's recorded runs."""
    if doc == "sweeps.md":
        from herdphys.experiments.batch.sweep import run_sweep

        run_sweep("worlds/paper-fixed-gain.yaml",
                  {"controller.k_L": [1, 2], "physics.collisions": [False, True]}, seeds=2,
                  out=folder / "sweeps" / "gain", overrides=["time.duration=50"],
                  executor="serial")
    if doc == "paper.md":
        from herdphys.io.loading import load_world
        from herdphys.run import run_world

        for mode in ("paper", "contact"):
            world = load_world("worlds/paper-fixed-gain.yaml",
                               ["controller.k_L=3", "time.duration=30",
                                f"physics.collisions={mode == 'contact'}"])
            run_world(world, out=folder / "runs" / "paper" / "runs" / f"fig4-kL3-{mode}")


def test_every_page_with_python_blocks_is_tested():
    assert {"compare.md", "controllers.md", "paper.md", "rendering.md", "rl.md",
            "sweeps.md"} <= set(PAGES)


@pytest.mark.parametrize("doc", PAGES)
def test_the_docs_python_blocks_run_as_pasted(doc, tmp_path):
    """A page's blocks, in order, as one script run from a folder outside the repository
    (so the docs' ``worlds/NAME.yaml`` are the shipped worlds, and the script is imported
    again by any worker process it starts)."""
    blocks = [b for b in map(textwrap.dedent, python_blocks(ROOT / "docs" / doc))
              if installed(b)]
    assert blocks
    prepare(doc, tmp_path)
    script = tmp_path / "page.py"
    script.write_text("\n\n".join(blocks))
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, env={"SDL_VIDEODRIVER": "dummy", "PATH": ""})
    assert done.returncode == 0, done.stderr


def test_the_run_folder_page_explains_every_metric_a_run_reports():
    from herdphys.engine.metrics import SHIPPED

    text = (ROOT / "docs" / "run-folder.md").read_text()
    missing = [r.name for r in SHIPPED if f"`{r.name}`" not in text
               and f"`{r.name}.<name>." not in text]
    assert not missing, f"docs/run-folder.md lacks {missing}"


IMAGE = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)#]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("page", sorted(p.name for p in (ROOT / "docs").glob("*.md")))
def test_a_page_shows_each_image_once_and_never_links_to_itself(page):
    text = (ROOT / "docs" / page).read_text()
    images = IMAGE.findall(text)
    assert len(images) == len(set(images)), sorted(i for i in images if images.count(i) > 1)
    assert page not in [Path(link).name for link in LINK.findall(text)
                        if not link.startswith(("http:", "https:"))]
