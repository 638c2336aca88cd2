"""herdphys's version, written once (pyproject.toml reads it from here, and ``herdphys``
re-exports it). In the bottom layer so that any module may read it without importing the
package's face; asking the installed package's metadata instead costs an import of
importlib.metadata at every start."""

__version__ = "0.1.0"
