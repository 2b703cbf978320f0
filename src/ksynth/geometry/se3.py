"""Spatial rigid motions SE(3), vectorized over leading dimensions.

A pose is a homogeneous matrix ``(..., 4, 4)``; :func:`from_rp` and :func:`as_rp` convert
to and from the ``(R, p)`` form (``R`` of shape ``(..., 3, 3)``, ``p`` of shape ``(..., 3)``).
A body twist is ``(v, ω)`` of shape ``(..., 6)``, linear part first, as in Murray, Li &
Sastry (1994) and Lynch & Park (2017): ``v`` is the body-frame velocity of the body
origin, ``ω`` the body-frame angular velocity.

Poses people type: :func:`pose` builds them from a position and roll, pitch, yaw, and
:func:`as_xyzrpy` reads them back. The angle convention, the same everywhere in ksynth:
**intrinsic z-y'-x''** (yaw ψ about z, then pitch θ about the new y, then roll φ about the
newest x), i.e. ``R = Rz(ψ) Ry(θ) Rx(φ)``, the aerospace (Tait–Bryan) and ROS convention;
scipy's ``Rotation.from_euler("ZYX", [yaw, pitch, roll])``.

The seed paper's *point form* describes a pose by three points ``(p_o, p_x, p_y)`` with
``p_x = p_o + R e_x`` and ``p_y = p_o + R e_y`` (references §6.1); see :func:`to_points`
and :func:`from_points`.

Examples
--------
>>> import numpy as np
>>> from ksynth import se3
>>> T = se3.flow(np.eye(4), [1, 0, 0, 0, 0, 1], np.pi / 2)   # planar unit-circle quarter turn
>>> np.round(T[:3, 3], 12)
array([1., 1., 0.])
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import broadcast, finite
from ..errors import DomainError

__all__ = [
    "as_rp",
    "as_xyzrpy",
    "compose",
    "exp",
    "flow",
    "from_points",
    "from_rp",
    "from_se2",
    "hat",
    "identity",
    "inverse",
    "pose",
    "relative",
    "rotation_angle",
    "to_points",
]

Array = NDArray[np.float64]


def identity(shape: tuple[int, ...] = ()) -> Array:
    """Identity poses ``(*shape, 4, 4)``."""
    return np.broadcast_to(np.eye(4), (*shape, 4, 4)).copy()


def hat(w: ArrayLike) -> Array:
    """Skew matrices ``(..., 3, 3)`` with ``hat(w) @ a == cross(w, a)``."""
    w_ = finite(w, "w", (3,))
    return _hat(w_)


def _hat(w: Array) -> Array:
    z = np.zeros(w.shape[:-1])
    return np.stack(
        [
            np.stack([z, -w[..., 2], w[..., 1]], axis=-1),
            np.stack([w[..., 2], z, -w[..., 0]], axis=-1),
            np.stack([-w[..., 1], w[..., 0], z], axis=-1),
        ],
        axis=-2,
    )


def pose(
    x: ArrayLike = 0.0, y: ArrayLike = 0.0, z: ArrayLike = 0.0,
    roll: ArrayLike = 0.0, pitch: ArrayLike = 0.0, yaw: ArrayLike = 0.0,
) -> Array:  # fmt: skip
    """Homogeneous poses ``(..., 4, 4)`` from positions and roll, pitch, yaw (radians).

    ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (intrinsic z-y'-x'', see the module docstring); all
    six arguments broadcast.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import se3
    >>> T = se3.pose(1.0, 2.0, 3.0, yaw=np.pi / 2)          # a quarter turn about z
    >>> np.round(T, 12) + 0.0                            # (+ 0.0: no negative zeros)
    array([[ 0., -1.,  0.,  1.],
           [ 1.,  0.,  0.,  2.],
           [ 0.,  0.,  1.,  3.],
           [ 0.,  0.,  0.,  1.]])
    >>> se3.pose([0.0, 1.0], 0, 0, pitch=[0.1, 0.2]).shape   # a stack of two
    (2, 4, 4)
    """
    vals = [finite(v, n) for v, n in ((x, "x"), (y, "y"), (z, "z"), (roll, "roll"),
                                      (pitch, "pitch"), (yaw, "yaw"))]  # fmt: skip
    lead = broadcast(
        *((n, v, 0) for n, v in zip(("x", "y", "z", "roll", "pitch", "yaw"), vals, strict=True))
    )
    x_, y_, z_, r, p, w = (np.broadcast_to(v, lead) for v in vals)
    cr, sr, cp, sp, cw, sw = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(w), np.sin(w)
    out = np.zeros((*lead, 4, 4))
    out[..., 0, 0] = cw * cp
    out[..., 0, 1] = cw * sp * sr - sw * cr
    out[..., 0, 2] = cw * sp * cr + sw * sr
    out[..., 1, 0] = sw * cp
    out[..., 1, 1] = sw * sp * sr + cw * cr
    out[..., 1, 2] = sw * sp * cr - cw * sr
    out[..., 2, 0] = -sp
    out[..., 2, 1] = cp * sr
    out[..., 2, 2] = cp * cr
    out[..., 0, 3] = x_
    out[..., 1, 3] = y_
    out[..., 2, 3] = z_
    out[..., 3, 3] = 1.0
    return out


def as_xyzrpy(pose: ArrayLike) -> Array:
    """``(x, y, z, roll, pitch, yaw)`` of poses ``(..., 4, 4)``, shape ``(..., 6)``.

    The inverse of :func:`pose`, with roll and yaw in ``(-π, π]`` and pitch in
    ``[-π/2, π/2]``. At pitch ``±π/2`` (gimbal lock) only ``yaw ∓ roll`` is defined; roll is
    then 0.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import se3
    >>> np.round(se3.as_xyzrpy(se3.pose(1, 2, 3, 0.1, -0.2, 0.3)), 12)
    array([ 1. ,  2. ,  3. ,  0.1, -0.2,  0.3])
    """
    m = finite(pose, "pose", (4, 4))
    R = m[..., :3, :3]
    sp = np.clip(-R[..., 2, 0], -1.0, 1.0)
    pitch = np.arcsin(sp)
    cp = np.hypot(R[..., 0, 0], R[..., 1, 0])
    lock = cp < 1e-12
    roll = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    yaw = np.where(
        lock,
        np.arctan2(-R[..., 0, 1], R[..., 1, 1]),
        np.arctan2(R[..., 1, 0], R[..., 0, 0]),
    )
    pitch = np.where(lock, np.copysign(np.pi / 2, sp), np.arctan2(sp, cp))
    return np.stack([m[..., 0, 3], m[..., 1, 3], m[..., 2, 3], roll, pitch, yaw], axis=-1)


def from_rp(rotation: ArrayLike, position: ArrayLike) -> Array:
    """Homogeneous matrices from rotations ``(..., 3, 3)`` and positions ``(..., 3)``."""
    r = finite(rotation, "rotation", (3, 3))
    p = finite(position, "position", (3,))
    lead = broadcast(("rotation", r, 2), ("position", p, 1))
    m = np.zeros((*lead, 4, 4))
    m[..., :3, :3] = r
    m[..., :3, 3] = p
    m[..., 3, 3] = 1.0
    return m


def as_rp(pose: ArrayLike) -> tuple[Array, Array]:
    """Split homogeneous matrices ``(..., 4, 4)`` into ``(R (..., 3, 3), p (..., 3))``."""
    m = finite(pose, "pose", (4, 4))
    return m[..., :3, :3].copy(), m[..., :3, 3].copy()


def compose(a: ArrayLike, b: ArrayLike) -> Array:
    """Group product ``a @ b`` of poses ``(..., 4, 4)``."""
    a_ = finite(a, "a", (4, 4))
    b_ = finite(b, "b", (4, 4))
    broadcast(("a", a_, 2), ("b", b_, 2))
    return np.matmul(a_, b_)


def inverse(pose: ArrayLike) -> Array:
    """Group inverse ``(Rᵀ, -Rᵀ p)`` of poses ``(..., 4, 4)``."""
    return _inverse(finite(pose, "pose", (4, 4)))


def _inverse(m: Array) -> Array:
    rt = np.swapaxes(m[..., :3, :3], -1, -2)
    out = np.zeros_like(m)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, m[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def relative(a: ArrayLike, b: ArrayLike) -> Array:
    """``a⁻¹ b``: the pose of ``b`` in the frame of ``a``."""
    a_ = finite(a, "a", (4, 4))
    b_ = finite(b, "b", (4, 4))
    broadcast(("a", a_, 2), ("b", b_, 2))
    return np.matmul(_inverse(a_), b_)


def _series(theta2: Array) -> tuple[Array, Array, Array]:
    """``A = sin θ/θ``, ``B = (1-cos θ)/θ²``, ``C = (θ - sin θ)/θ³`` stable for small θ."""
    theta = np.sqrt(theta2)
    small = theta < 1e-3
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1 - theta2 / 6 + theta2**2 / 120, np.sin(safe) / safe)
    half = 0.5 * safe
    b = np.where(small, 0.5 - theta2 / 24 + theta2**2 / 720, 0.5 * (np.sin(half) / half) ** 2)
    c = np.where(small, 1 / 6 - theta2 / 120 + theta2**2 / 5040, (safe - np.sin(safe)) / safe**3)
    return a, b, c


def exp(twist: ArrayLike, duration: ArrayLike = 1.0) -> Array:
    """Exponential ``exp(t ξ̂)`` of body twists ``(..., 6)`` as matrices ``(..., 4, 4)``.

    Rodrigues' formula for the rotation and the matching ``V`` matrix for the
    translation (Murray, Li & Sastry 1994, Prop. 2.9; Lynch & Park 2017, eq. 3.88), with
    Taylor series below θ = 1e-3 so the result is accurate to rounding as ω → 0.
    """
    u = finite(twist, "twist", (6,))
    t = finite(duration, "duration")
    broadcast(("twist", u, 1), ("duration", t, 0))
    return _exp(u, t)


def _exp(u: Array, t: Array) -> Array:
    lead = np.broadcast_shapes(u.shape[:-1], np.shape(t))
    tt = np.broadcast_to(t, lead)[..., None]
    v = np.broadcast_to(u[..., :3], (*lead, 3)) * tt
    w = np.broadcast_to(u[..., 3:], (*lead, 3)) * tt
    theta2 = np.einsum("...i,...i->...", w, w)
    a, b, c = _series(theta2)
    k = _hat(w)
    k2 = np.matmul(k, k)
    eye = np.eye(3)
    rot = eye + a[..., None, None] * k + b[..., None, None] * k2
    vmat = eye + b[..., None, None] * k + c[..., None, None] * k2
    m = np.zeros((*lead, 4, 4))
    m[..., :3, :3] = rot
    m[..., :3, 3] = np.einsum("...ij,...j->...i", vmat, v)
    m[..., 3, 3] = 1.0
    return m


def flow(pose: ArrayLike, twist: ArrayLike, duration: ArrayLike) -> Array:
    """The exact pose after applying a constant body twist for a duration.

    ``pose @ exp(t ξ̂)`` with ``ξ = (v, ω)`` in the body frame (references §6.1).

    Parameters
    ----------
    pose : array_like, shape (..., 4, 4)
    twist : array_like, shape (..., 6)
        Body twists ``(vx, vy, vz, wx, wy, wz)``.
    duration : array_like, shape (...)

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    m = finite(pose, "pose", (4, 4))
    u = finite(twist, "twist", (6,))
    t = finite(duration, "duration")
    broadcast(("pose", m, 2), ("twist", u, 1), ("duration", t, 0))
    return np.matmul(m, _exp(u, t))


def from_se2(pose: ArrayLike, z: ArrayLike = 0.0) -> Array:
    """Embed planar poses ``(..., 3)`` as spatial poses ``(..., 4, 4)`` at height ``z``.

    The planar heading becomes a rotation about +z, so planar twists ``(vx, vy, ω)``
    correspond to spatial twists ``(vx, vy, 0, 0, 0, ω)``.
    """
    q = finite(pose, "pose", (3,))
    zz = finite(z, "z")
    lead = broadcast(("pose", q, 1), ("z", zz, 0))
    c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
    m = np.zeros((*lead, 4, 4))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 3] = c, -s, q[..., 0]
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 3] = s, c, q[..., 1]
    m[..., 2, 2], m[..., 2, 3], m[..., 3, 3] = 1.0, zz, 1.0
    return m


def to_points(pose: ArrayLike) -> Array:
    """The seed paper's point form: rows ``(p_o, p_x, p_y)`` of shape ``(..., 3, 3)``.

    ``p_x = p_o + R e_x`` and ``p_y = p_o + R e_y`` (references §6.1).
    """
    m = finite(pose, "pose", (4, 4))
    po = m[..., :3, 3]
    return np.stack([po, po + m[..., :3, 0], po + m[..., :3, 1]], axis=-2)


def from_points(points: ArrayLike, tol: float = 1e-9) -> Array:
    """Poses ``(..., 4, 4)`` from the point form ``(..., 3, 3)`` (rows ``p_o, p_x, p_y``).

    ``d_x = p_x - p_o`` and ``d_y = p_y - p_o`` must be orthonormal to ``tol``; then
    ``R = [d_x, d_y, d_x × d_y]``.

    Raises
    ------
    DomainError
        If the three points are not a rigid image of ``(0, e_x, e_y)``.
    """
    pts = finite(points, "points", (3, 3))
    po = pts[..., 0, :]
    dx = pts[..., 1, :] - po
    dy = pts[..., 2, :] - po
    err = np.maximum.reduce(
        [
            np.abs(np.einsum("...i,...i->...", dx, dx) - 1),
            np.abs(np.einsum("...i,...i->...", dy, dy) - 1),
            np.abs(np.einsum("...i,...i->...", dx, dy)),
        ]
    )
    if np.any(err > tol):
        raise DomainError(
            f"points are not a rigid frame: |d_x|, |d_y| must be 1 and d_x ⟂ d_y, "
            f"worst defect {float(np.max(err)):.3g} > tol={tol}"
        )
    rot = np.stack([dx, dy, np.cross(dx, dy)], axis=-1)
    m = np.zeros((*po.shape[:-1], 4, 4))
    m[..., :3, :3] = rot
    m[..., :3, 3] = po
    m[..., 3, 3] = 1.0
    return m


def rotation_angle(pose: ArrayLike) -> Array:
    """The rotation angle ``arccos((tr R - 1)/2)`` in [0, π] of poses ``(..., 4, 4)``."""
    m = finite(pose, "pose", (4, 4))
    tr = np.trace(m[..., :3, :3], axis1=-2, axis2=-1)
    return np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0))
