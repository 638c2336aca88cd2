"""The mathematics: geometry, the herd and far-field kernels, the spread and split estimates,
the herd-trajectory prediction, potential fields, terrain, unicycle maths, and the state arrays
a controller reads (:mod:`herdphys.model.state`).

May import: :mod:`herdphys.schema`; numpy and numba. Never pymunk, pygame or matplotlib.
"""
