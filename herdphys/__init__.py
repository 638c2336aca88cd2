"""herdphys: robots leading a herd of cows, in a 2-D rigid-body physics engine.

The simulation core (this package without :mod:`herdphys.render`) never imports pygame or
matplotlib.
"""

__version__ = "0.1.0"
"""The one place the version is written (pyproject.toml reads it from here): asking the
installed package's metadata for it costs an import of importlib.metadata at every start."""
