"""Planar poses as plain floats: wrapping, composing, relative poses, the goal frame."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import DomainError, NonFiniteError, ShapeError

Array = NDArray[np.float64]


# ---------------------------------------------------------------------------------------
# small pose helpers (plain floats: these run on every call)
# ---------------------------------------------------------------------------------------
def _wrap(a: float) -> float:
    if -math.pi < a <= math.pi:
        return a
    a = math.pi - ((math.pi - a) % (2.0 * math.pi))
    return a + 2.0 * math.pi if a <= -math.pi else a


def _relative(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> tuple[float, float, float]:
    """``a⁻¹ ∘ b``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, _wrap(b[2] - a[2]))


def _compose(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> tuple[float, float, float]:
    """``a ∘ b``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def _pose(x: Any, name: str) -> tuple[float, float, float]:
    """A planar pose as three finite floats, or a clear error naming ``name``."""
    if isinstance(x, np.ndarray):
        if x.shape != (3,):
            raise ShapeError(f"{name} must be a planar pose of shape (3,), got shape {x.shape}")
        x = x.tolist()
    if isinstance(x, str | bytes):
        raise ShapeError(f"{name} must be a planar pose (x, y, θ), got {x!r}")
    try:
        a, b, c = x
        q = (float(a), float(b), float(c))
    except (TypeError, ValueError):
        arr = np.asarray(x, dtype=object)
        raise ShapeError(
            f"{name} must be a planar pose of three numbers (x, y, θ), got {x!r} "
            f"(shape {arr.shape})"
        ) from None
    t = q[0] + q[1] + q[2]
    if t - t != 0.0:
        for v in q:
            if not math.isfinite(v):
                raise NonFiniteError(f"{name} must be finite, got {v!r} in {list(q)}")
        if not all(abs(v) < 1e300 for v in q):  # pragma: no cover - overflowing sum
            raise DomainError(f"{name} is too large: {list(q)}")
    return q


def _to_goal_frame(st: Array, d: Array, gl: Array) -> tuple[Array, Array]:
    """Start and direction in the goal frame (goal at the origin with heading 0)."""
    c, s = math.cos(gl[2]), math.sin(gl[2])
    dx, dy = st[0] - gl[0], st[1] - gl[1]
    p0 = np.array([c * dx + s * dy, -s * dx + c * dy, st[2] - gl[2]])
    d0 = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
    return p0, d0


def _from_goal_frame_vec(v: Array, gl: Array) -> Array:
    c, s = math.cos(gl[2]), math.sin(gl[2])
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])
