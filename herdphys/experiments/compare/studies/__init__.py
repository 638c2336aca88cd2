"""The shipped variants files (``compare layers``, ``compare robots``,
``compare leading-vs-driving``, ``compare tameness``): package data, found by name from any
folder."""
