"""The physics engine: pymunk spaces, the two regimes (paper and contact:
:mod:`~herdphys.engine.regime`), the robots' dynamics (:mod:`~herdphys.engine.dynamics`, a
registry), the ground (:mod:`~herdphys.engine.ground`), contact sensing, bulk reads, the
metrics (declared reporters: :mod:`.reporter` the interface, :mod:`.metrics` the shipped ones,
:mod:`.run_metrics` a run's) and :class:`~herdphys.engine.sim.Simulation`, which composes them.

May import: :mod:`herdphys.schema`, :mod:`herdphys.model`, :mod:`herdphys.controllers`;
pymunk. Never pygame, matplotlib or Dask.
"""

from herdphys.schema.registries import ROBOT_DYNAMICS

__all__ = ["ROBOT_DYNAMICS"]

# herdphys's own robot dynamics, imported on first use, registered where the model's herd
# models are (herdphys.model's __init__) and for the same reason.
for _name, _ref in (("holonomic", "herdphys.engine.dynamics.holonomic:Holonomic"),
                    ("unicycle", "herdphys.engine.dynamics.unicycle:Unicycle")):
    ROBOT_DYNAMICS.add_lazy(_name, _ref, _ref)
