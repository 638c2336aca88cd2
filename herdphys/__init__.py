"""herdphys: robots leading a herd of cows, in a 2-D rigid-body physics engine.

The simulation core (this package without :mod:`herdphys.render`) never imports pygame or
matplotlib.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("herdphys")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"
