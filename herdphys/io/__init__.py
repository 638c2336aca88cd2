"""Reading and writing: safe YAML, ``--set``, plugins, loading a world and planning its path,
generated maps and run folders.

May import: :mod:`herdphys.schema`, :mod:`herdphys.model`, :mod:`herdphys.controllers`,
:mod:`herdphys.planning`, :mod:`herdphys.engine`.
"""
