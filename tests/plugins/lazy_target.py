"""A module a registry names lazily (tests/test_registry.py): importing it is observable."""


class Spec: ...


class Build: ...
