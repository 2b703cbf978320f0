"""Spatial twists and the Hamiltonian: what a multiplier makes of each control at a pose.

Every function here computes with the pairing ``H_u = ⟨μ, ξ_u(q)⟩`` of the constant
wrench ``μ`` with the *spatial twist* ``ξ_u(q)`` of control ``u`` at pose ``q`` (the
velocity of the material point at the world origin, then ``ω``; references §2.2):
:func:`spatial_twist`, :func:`hamiltonian`, the seed paper's control :func:`moment`, and
the conversions between the PMP constant ``c`` and the seed paper's Lagrange constant
(:func:`lagrange_c`, :func:`pmp_c`). The package-internal helpers ``_cross``,
``_check_system``, ``_check_control`` and ``_poses`` are shared with the other modules of
:mod:`ksynth.pmp`.

Imports: numpy, :mod:`ksynth._validate`, :mod:`ksynth.controls`, :mod:`ksynth.errors`,
:mod:`ksynth.geometry.twists` (the spatial twists themselves); nothing else of
:mod:`ksynth.pmp` (this is its bottom module).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import Control, System
from ..errors import ShapeError, UnknownControlError
from ..geometry.twists import _cross as _cross
from ..geometry.twists import _spatial_2d, _spatial_3d

__all__ = ["hamiltonian", "lagrange_c", "moment", "pmp_c", "spatial_twist"]

Array = NDArray[np.float64]


def _check_system(system: Any, name: str = "system") -> System:
    if not isinstance(system, System):
        raise UnknownControlError(f"{name} must be a ksynth.System, got {system!r}")
    return system


def _check_control(control: Any) -> Control:
    if not isinstance(control, Control):
        raise UnknownControlError(f"control must be a ksynth.Control, got {control!r}")
    return control


def _poses(pose: ArrayLike, dim: int) -> Array:
    if dim == 2:
        return _validate.finite(pose, "pose", (3,))
    m = _validate.finite(pose, "pose", (4, 4))
    return m


def spatial_twist(system: System | Control, pose: ArrayLike) -> Array:
    """Spatial twists of the controls at the given poses.

    Parameters
    ----------
    system : System or Control
        The controls (a single control counts as a set of one).
    pose : array_like, shape (..., 3) (2-D) or (..., 4, 4) (3-D)

    Returns
    -------
    ndarray, shape (..., m, 3) or (..., m, 6)
        ``ξ_u(q)``: in 2-D ``(R(θ) v + ω (p_y, -p_x), ω)``; in 3-D ``(R v + p × R ω, R ω)``
        (references §2.2, §6.2). ``H_u = μ · ξ_u``.
    """
    if isinstance(system, Control):
        dim, tw = system.dim, system.vector[None, :]
    else:
        _check_system(system)
        dim, tw = system.dim, system.twists
    q = _poses(pose, dim)
    return _spatial_2d(tw, q) if dim == 2 else _spatial_3d(tw, q)


def hamiltonian(system: System, mu: ArrayLike, pose: ArrayLike) -> Array:
    """Hamiltonian of every control of ``system`` at the given poses.

    Parameters
    ----------
    system : System
        A planar or spatial system with ``m`` controls.
    mu : array_like, shape (..., 3) (2-D) or (..., 6) (3-D)
        2-D ``(k1, k2, c)`` with the PMP ``c`` (goal-independent); 3-D ``(k, J)``.
    pose : array_like, shape (..., 3) (2-D) or (..., 4, 4) (3-D)
        Broadcasts with the leading shape of ``mu``.

    Returns
    -------
    ndarray, shape (..., m)
        :meth:`ksynth.System.hamiltonian` (this is its functional form).
        2-D: ``H_u = k·R(θ)v_u + ω_u (k × p + c)`` (seed paper Eq. 2d_generic,
        references §0.2 item 1). 3-D: ``H_u = k·v_w + ω_w·(k × p_o) + ω_w·J``
        (references §6.2).

    Raises
    ------
    ShapeError
        If ``mu`` or ``pose`` has the wrong trailing shape, or they do not broadcast.
    NonFiniteError
        On NaN or inf.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import pmp, systems
    >>> mu = (-np.sqrt(0.5), -np.sqrt(0.5), 1 + np.sqrt(0.5))   # LSL from (1, 1, 0)
    >>> pmp.hamiltonian(systems.dubins(), mu, (0, 0, 0)).round(6)     # L, S, R at the goal
    array([ 1.      , -0.707107, -2.414214])
    """
    return _check_system(system).hamiltonian(mu, pose)


def _goal_point(goal: ArrayLike, dim: int) -> Array:
    g = _validate.finite(goal, "goal")
    if dim == 2:
        if g.shape[-1:] == (3,):
            return g[..., :2]
        if g.shape[-1:] == (2,):
            return g
        raise ShapeError(f"a planar goal must have shape (..., 3) or (..., 2), got {g.shape}")
    if g.shape[-2:] == (4, 4):
        return g[..., :3, 3]
    if g.shape[-1:] == (3,):
        return g
    raise ShapeError(f"a spatial goal must have shape (..., 4, 4) or (..., 3), got {g.shape}")


def moment(control: Control, pose: ArrayLike, goal: ArrayLike) -> Array:
    """The seed paper's *control moment* of a control at a pose, toward a goal.

    For a rotation, ``ω̂ × r g``: in 2-D ``ω ẑ × (g - r)`` with ``r`` the world rotation
    centre at ``pose``; in 3-D ``ω_w × (g - r)`` with ``ω_w`` the world angular velocity and
    ``r`` any point of the world axis. For a translation, the world velocity ``R v``.
    It is the position part of the arm's geometric Jacobian column (seed paper §3), so the
    Lagrange condition of a segment reads ``k · moment + ω·c_L = 1`` (references §2.2).

    Parameters
    ----------
    control : Control
    pose : array_like, shape (..., 3) (2-D) or (..., 4, 4) (3-D)
    goal : array_like
        2-D: a pose ``(..., 3)`` or a point ``(..., 2)``; 3-D: a pose ``(..., 4, 4)`` or
        a point ``(..., 3)``. Broadcasts with ``pose``.

    Returns
    -------
    ndarray, shape (..., 2) or (..., 3)

    Examples
    --------
    >>> from ksynth import pmp, systems
    >>> L = systems.dubins()["L"]             # centre (0, 1) at the identity
    >>> pmp.moment(L, (0, 0, 0), (0, 0, 0))   # ẑ × (0 - (0, 1)) = (1, 0)
    array([1., 0.])
    """
    control = _check_control(control)
    q = _poses(pose, control.dim)
    g = _goal_point(goal, control.dim)
    if control.dim == 2:
        c, s = np.cos(q[..., 2]), np.sin(q[..., 2])
        vx, vy, w = control.twist
        if w == 0:
            return np.stack([c * vx - s * vy, s * vx + c * vy], axis=-1) + 0.0 * g
        rbx, rby = -vy / w, vx / w
        rx = q[..., 0] + c * rbx - s * rby
        ry = q[..., 1] + s * rbx + c * rby
        dx, dy = g[..., 0] - rx, g[..., 1] - ry
        return np.stack([-w * dy, w * dx], axis=-1)
    rot, p = q[..., :3, :3], q[..., :3, 3]
    vb, wb = np.array(control.twist[:3]), np.array(control.twist[3:])
    if not np.any(wb):
        return np.einsum("...ij,j->...i", rot, vb) + 0.0 * g
    rb = _cross(wb, vb) / float(wb @ wb)
    r = p + np.einsum("...ij,j->...i", rot, rb)
    ww = np.einsum("...ij,j->...i", rot, wb)
    return np.asarray(_cross(ww, g - r))


def lagrange_c(mu: ArrayLike, goal: ArrayLike, inverse: bool = False) -> Array:
    """Convert the PMP constant ``c`` to the seed paper's Lagrange constant, or back.

    ``c_L = c_PMP + k × g`` (references §0.2 item 2, §2.2), with ``g`` the goal position;
    in 3-D ``c_L = J + k × g`` (i.e. ``J = c_L + g × k``, references §6.2). With the goal at
    the origin the two coincide.

    Parameters
    ----------
    mu : array_like, shape (..., 3) or (..., 6)
        ``(k, c)``, with ``c`` the PMP constant (or, with ``inverse=True``, the Lagrange
        constant).
    goal : array_like
        Goal pose or point, as in :func:`moment`; the dimension is taken from ``mu``.
    inverse : bool
        False: return ``c_L`` from a PMP ``mu``. True: return ``c_PMP = c_L - k × g``
        from a Lagrange ``mu`` (the same as :func:`pmp_c`).

    Returns
    -------
    ndarray, shape (...) (2-D) or (..., 3) (3-D)
        The converted constant.

    Examples
    --------
    >>> from ksynth import pmp
    >>> float(pmp.lagrange_c((1.0, 0.0, 0.5), (0.0, 2.0, 0.0)))    # 0.5 + (1, 0) × (0, 2)
    2.5
    """
    m = _validate.finite(mu, "mu")
    if m.ndim == 0 or m.shape[-1] not in (3, 6):
        raise ShapeError(f"mu must have shape (..., 3) or (..., 6), got {m.shape}")
    dim = 2 if m.shape[-1] == 3 else 3
    g = _goal_point(goal, dim)
    sign = -1.0 if inverse else 1.0
    if dim == 2:
        kxg = m[..., 0] * g[..., 1] - m[..., 1] * g[..., 0]
        return np.asarray(m[..., 2] + sign * kxg)
    return np.asarray(m[..., 3:] + sign * _cross(m[..., :3], g))


def pmp_c(mu: ArrayLike, goal: ArrayLike) -> Array:
    """The PMP constant from a Lagrange ``mu = (k, c_L)``: ``c = c_L - k × g``.

    The inverse of :func:`lagrange_c` (references §0.2 item 2).
    """
    return lagrange_c(mu, goal, inverse=True)
