"""The ready-made world files, installed as the package ``herdphys.worlds``.

``setup.py`` maps this folder to ``herdphys/worlds`` in the wheel, so ``herdphys paper``,
``herdphys calibrate`` and the commands in the docs find them from any folder; see
:func:`herdphys.world_paths.shipped_worlds`.
"""
