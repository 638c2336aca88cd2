"""The mathematics: geometry, the herd models (:mod:`herdphys.model.herd_models`: the paper's
Schwager model and its exact and far-field kernels, and the registry for others), the closest
pair of cows, the spread and split estimates, the herd-trajectory prediction, potential
fields, terrain, unicycle maths, and the state arrays a controller reads
(:mod:`herdphys.model.state`).

May import: :mod:`herdphys.schema`; numpy and numba. Never pymunk, pygame or matplotlib.
"""

from herdphys.schema.registries import HERD_MODELS

__all__ = ["HERD_MODELS"]

# herdphys's own herd models, imported on first use (each module also registers itself when
# imported). Here, in the package every model module sits in, so that they are known whenever
# any of the model is, and the loader (which imports this package) knows them before it
# validates a world.
HERD_MODELS.add_lazy("schwager", "herdphys.schema.world:HerdModelSpec",
                     "herdphys.model.herd_models.schwager:Schwager")
HERD_MODELS.add_lazy("strombom", "herdphys.model.herd_models.strombom:StrombomSpec",
                     "herdphys.model.herd_models.strombom:Strombom")
