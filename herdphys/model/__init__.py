"""The mathematics: geometry, the herd models (:mod:`herdphys.model.herd_models`: the paper's
Schwager model and its exact and far-field kernels, and the registry for others), the closest
pair of cows, the spread and split estimates, the herd-trajectory prediction, potential
fields, terrain, unicycle maths, and the state arrays a controller reads
(:mod:`herdphys.model.state`).

May import: :mod:`herdphys.schema`; numpy and numba. Never pymunk, pygame or matplotlib.
"""
