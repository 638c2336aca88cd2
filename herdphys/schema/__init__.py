"""The file formats: the world file's typed models, their limits and messages, the rows of a
run's recordings, and where shipped worlds are found.

May import: nothing else of herdphys (pydantic and the standard library only). The regime
facts every layer asks (``World.has_contacts``, ``World.enforces_fences``) live on the
validated world, so nobody has to build an engine to learn them.
"""
