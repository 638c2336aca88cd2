"""The one place pygame is imported, with its import banner silenced.

Headless callers run :func:`herdphys.render.use_dummy_drivers` before importing this module.
"""

from __future__ import annotations

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame

__all__ = ["pygame"]
