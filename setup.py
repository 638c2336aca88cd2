"""The wheel's packages: every package under herdphys/, and the repository's worlds/ folder as
``herdphys.worlds`` (so ``calibrate``, ``paper`` and the docs' commands find the shipped worlds
from any folder). Everything else is in pyproject.toml; this file only adds the mapping that
``[tool.setuptools.packages.find]`` cannot express next to a search."""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["herdphys", "herdphys.*"]), "herdphys.worlds"],
    package_dir={"herdphys.worlds": "worlds"},
)
