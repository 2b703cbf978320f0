"""Planar rigid motions SE(2), vectorized over leading dimensions.

A pose is a float array ``(..., 3)`` holding ``(x, y, theta)``: the position of the body
origin and the heading, in radians counter-clockwise from +x. A body twist is
``(vx, vy, omega)``: the body-frame velocity of the body origin and the rotation rate.
Every function broadcasts over leading dimensions and returns headings wrapped to
(-pi, pi].

The group law and the exact flow are those of references §1.1–1.2 (the product of
exponentials of the arm analogy, Balkcom, Furtuna & Wang 2018).

Examples
--------
>>> import numpy as np
>>> from ksynth import se2
>>> se2.flow([0, 0, 0], [1, 0, 1], np.pi / 2)        # a quarter of the unit circle
array([1.        , 1.        , 1.57079633])
>>> se2.flow(np.zeros((4, 3)), [1, 0, 0], [1, 2, 3, 4])[:, 0]
array([1., 2., 3., 4.])
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import broadcast, finite

__all__ = [
    "compose",
    "flow",
    "from_matrix",
    "identity",
    "inverse",
    "relative",
    "rotation_center",
    "to_matrix",
    "wrap",
]

Array = NDArray[np.float64]


def wrap(angle: ArrayLike) -> Array:
    """Wrap angles to (-pi, pi].

    Values already in (-pi, pi] are returned unchanged (bit for bit), so ``wrap`` is
    idempotent.

    Parameters
    ----------
    angle : array_like
        Angles in radians, any shape, finite.

    Returns
    -------
    ndarray
        Same shape, in (-pi, pi].
    """
    a = finite(angle, "angle")
    return _wrap(a)


def _wrap(a: Array) -> Array:
    inside = (a > -np.pi) & (a <= np.pi)
    w = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    w = np.where(w <= -np.pi, w + 2.0 * np.pi, w)
    return np.where(inside, a, w)


def identity(shape: tuple[int, ...] = ()) -> Array:
    """The identity pose ``(0, 0, 0)`` with leading shape ``shape``."""
    return np.zeros((*shape, 3))


def compose(a: ArrayLike, b: ArrayLike) -> Array:
    """Group product ``a ∘ b = (p_a + R(θ_a) p_b, θ_a + θ_b)``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Poses; leading dimensions broadcast.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    a_ = finite(a, "a", (3,))
    b_ = finite(b, "b", (3,))
    broadcast(("a", a_, 1), ("b", b_, 1))
    return _compose(a_, b_)


def _compose(a: Array, b: Array) -> Array:
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + c * b[..., 0] - s * b[..., 1]
    y = a[..., 1] + s * b[..., 0] + c * b[..., 1]
    return np.stack([x, y, _wrap(a[..., 2] + b[..., 2])], axis=-1)


def inverse(q: ArrayLike) -> Array:
    """Group inverse ``q⁻¹ = (-R(-θ) p, -θ)``.

    Parameters
    ----------
    q : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    return _inverse(finite(q, "q", (3,)))


def _inverse(q: Array) -> Array:
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    x = -(c * q[..., 0] + s * q[..., 1])
    y = -(-s * q[..., 0] + c * q[..., 1])
    return np.stack([x, y, _wrap(-q[..., 2])], axis=-1)


def relative(a: ArrayLike, b: ArrayLike) -> Array:
    """``a⁻¹ ∘ b``: the pose of ``b`` in the frame of ``a``.

    By left-invariance, a path from ``a`` to ``b`` has the same word and time as a path
    from the identity to ``relative(a, b)`` (references §1.1).

    Parameters
    ----------
    a, b : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    a_ = finite(a, "a", (3,))
    b_ = finite(b, "b", (3,))
    broadcast(("a", a_, 1), ("b", b_, 1))
    return _relative(a_, b_)


def _relative(a: Array, b: Array) -> Array:
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    x = c * dx + s * dy
    y = -s * dx + c * dy
    return np.stack([x, y, _wrap(b[..., 2] - a[..., 2])], axis=-1)


def _sinc_terms(phi: Array) -> tuple[Array, Array]:
    """``sin(φ)/φ`` and ``(1 - cos φ)/φ``, exact as φ → 0 (no branch, no cancellation)."""
    s1 = np.sinc(phi / np.pi)
    half = 0.5 * phi
    s2 = np.sin(half) * np.sinc(half / np.pi)
    return s1, s2


def flow(pose: ArrayLike, twist: ArrayLike, duration: ArrayLike) -> Array:
    """The exact pose after applying a constant body twist for a duration.

    ``pose · exp(t u)`` with ``u = (vx, vy, ω)`` (references §1.2). With ``φ = ω t`` the body
    displacement is ``t (vx S - vy C, vx C + vy S)``, ``S = sin φ / φ``,
    ``C = (1 - cos φ)/φ``; both are evaluated without cancellation, so the formula is
    stable as ω → 0 and exact for ω = 0.

    Parameters
    ----------
    pose : array_like, shape (..., 3)
        Start poses.
    twist : array_like, shape (..., 3)
        Body twists ``(vx, vy, omega)``.
    duration : array_like, shape (...)
        Durations (any sign: a negative duration runs the control backwards).

    Returns
    -------
    ndarray, shape (..., 3)
        The broadcast end poses.

    Examples
    --------
    >>> flow([1, 2, 0], [0, 0, 1], np.pi)      # spin in place
    array([1.        , 2.        , 3.14159265])
    """
    q = finite(pose, "pose", (3,))
    u = finite(twist, "twist", (3,))
    t = finite(duration, "duration")
    broadcast(("pose", q, 1), ("twist", u, 1), ("duration", t, 0))
    return _flow(q, u, t)


def _flow(q: Array, u: Array, t: Array) -> Array:
    phi = u[..., 2] * t
    s1, s2 = _sinc_terms(phi)
    bx = t * (u[..., 0] * s1 - u[..., 1] * s2)
    by = t * (u[..., 0] * s2 + u[..., 1] * s1)
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    x = q[..., 0] + c * bx - s * by
    y = q[..., 1] + s * bx + c * by
    return np.stack(np.broadcast_arrays(x, y, _wrap(q[..., 2] + phi)), axis=-1)


def rotation_center(pose: ArrayLike, twist: ArrayLike) -> Array:
    """World rotation centre of a body twist at a pose: ``p + R(θ) (-vy/ω, vx/ω)``.

    Returns NaN rows where ω = 0 (a translation has no centre).

    Parameters
    ----------
    pose, twist : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 2)
    """
    q = finite(pose, "pose", (3,))
    u = finite(twist, "twist", (3,))
    broadcast(("pose", q, 1), ("twist", u, 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(u[..., 2] == 0, np.nan, u[..., 2])
        rx, ry = -u[..., 1] / w, u[..., 0] / w
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    return np.stack([q[..., 0] + c * rx - s * ry, q[..., 1] + s * rx + c * ry], axis=-1)


def to_matrix(pose: ArrayLike) -> Array:
    """Homogeneous 3×3 matrices ``(..., 3, 3)`` of poses ``(..., 3)``."""
    q = finite(pose, "pose", (3,))
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    m = np.zeros((*q.shape[:-1], 3, 3))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 2] = c, -s, q[..., 0]
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 2] = s, c, q[..., 1]
    m[..., 2, 2] = 1.0
    return m


def from_matrix(matrix: ArrayLike) -> Array:
    """Poses ``(..., 3)`` of homogeneous 3×3 matrices ``(..., 3, 3)`` (rotation part read by atan2)."""
    m: Any = finite(matrix, "matrix", (3, 3))
    theta = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    return np.stack([m[..., 0, 2], m[..., 1, 2], _wrap(theta)], axis=-1)
