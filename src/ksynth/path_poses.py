"""Poses of a path: a start and a rigid transform checked, the exact flow of a segment."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .controls import System
from .errors import DomainError, ShapeError
from .geometry import se2, se3

Array = NDArray[np.float64]


def _check_start(system: System, start: ArrayLike) -> Array:
    if system.dim == 2:
        s = _validate.finite(start, "start")
        if s.shape != (3,):
            raise ShapeError(f"start of a planar path must have shape (3,), got {s.shape}")
        return s.copy()
    s = _validate.finite(start, "start")
    if s.shape != (4, 4):
        raise ShapeError(f"start of a spatial path must be a (4, 4) pose, got shape {s.shape}")
    _check_rigid(s, "start")
    return s.copy()


def _check_rigid(m: Array, name: str) -> None:
    r = m[..., :3, :3]
    defect = np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)).max(initial=0.0)
    det = np.linalg.det(r)
    bottom = np.abs(m[..., 3, :] - [0, 0, 0, 1]).max(initial=0.0)
    if defect > 1e-9 or np.any(det <= 0) or bottom > 0:
        raise DomainError(
            f"{name} must be a rigid transform (orthonormal R with det +1, last row 0 0 0 1); "
            f"orthonormality defect {defect:.3g}"
        )


def _flow(dim: int, pose: Array, twist: Array, t: Array) -> Array:
    if dim == 2:
        return se2._flow(pose, twist, t)
    return np.matmul(pose, se3._exp(twist, t))
