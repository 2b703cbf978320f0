"""Rigid-body geometry: SE(2) poses ``(..., 3)`` and SE(3) poses ``(..., 4, 4)``."""

from . import se2, se3

__all__ = ["se2", "se3"]
