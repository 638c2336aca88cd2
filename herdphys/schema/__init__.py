"""The file formats: the world file's typed models, their limits and messages, the rows of a
run's recordings, and where shipped worlds are found.

May import: nothing else of herdphys (pydantic, PyYAML to show a value in a message
(:mod:`herdphys.schema.wording`), and the standard library). The regime
facts every layer asks (``World.has_contacts``, ``World.enforces_fences``) live on the
validated world, so nobody has to build an engine to learn them.
"""
