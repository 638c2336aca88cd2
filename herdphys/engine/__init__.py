"""The physics engine: pymunk spaces, the two regimes (paper and contact:
:mod:`~herdphys.engine.regime`), the robots' dynamics (:mod:`~herdphys.engine.dynamics`, a
registry), the ground (:mod:`~herdphys.engine.ground`), contact sensing, bulk reads, the
metrics (declared reporters: :mod:`.reporter` the interface, :mod:`.metrics` the shipped ones,
:mod:`.run_metrics` a run's) and :class:`~herdphys.engine.sim.Simulation`, which composes them.

May import: :mod:`herdphys.schema`, :mod:`herdphys.model`, :mod:`herdphys.controllers`;
pymunk. Never pygame, matplotlib or Dask.
"""
