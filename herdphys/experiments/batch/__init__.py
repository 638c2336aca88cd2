"""The batch room: many runs (or many tasks) through one runner.

What a sweep will run (:mod:`.plan`: grids, seeds), where it runs (:mod:`.executors`: this
process, a pool, Dask), how tasks go through it and are kept as they finish so that a stopped
batch goes on (:mod:`.runner`), the one check of an ``--out`` folder (:mod:`.folder`), the
rows and their summary (:mod:`.results`, :mod:`.stats`) and the sweep itself (:mod:`.sweep`).
"""
