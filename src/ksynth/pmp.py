"""Pontryagin necessary conditions as a public certificate, in 2-D and 3-D.

A time-optimal path of a rigid body whose controls are a finite set ``U`` of constant
body twists satisfies the Pontryagin Maximum Principle (PMP) with a *constant* momentum
``μ`` (references §2.1, §6.2):

* **2-D** ``μ = (k1, k2, c)``. The Hamiltonian of control ``u`` at pose ``q = (p, θ)`` is
  ``H_u(q) = k·R(θ)v_u + ω_u (k × p + c)`` (seed paper Eq. 2d_generic). For a rotation it
  equals ``ω_u (k × r_u + c)`` with ``r_u`` the world rotation centre: ``ω |k|`` times the
  signed distance from ``r_u`` to the *control line* ``{z : k × z + c = 0}``
  (Furtuna & Balkcom 2011).
* **3-D** ``μ = (k, J) ∈ R⁶`` and ``H_u = k·v_w + ω_w·(k × p_o) + ω_w·J``.

Both are the pairing ``H_u = ⟨μ, ξ_u(q)⟩`` of the constant wrench ``μ`` with the *spatial
twist* of ``u`` at ``q`` (the velocity of the material point at the world origin, then
``ω``; references §2.2), which is the form every function here computes with.

``c`` here is always the **PMP constant**, which does not depend on the goal. The seed
paper's Lagrange form ``k·(ω̂ × r g) + ω̂·c_L = 1`` uses ``c_L = c + k × g`` (references
§0.2 item 2, §6.2; in 3-D ``J = c_L + g × k``); convert with :func:`lagrange_c` and
:func:`pmp_c`.

Necessary conditions checked by :func:`certify` (references §2.3–2.7):

1. **Lagrange/stationarity** (seed paper §3; Balkcom, Furtuna & Wang 2018, "equal joint
   torques"): ``H_{u_i} = H`` on every segment ``i`` of positive duration, with ``H = 1``
   (normal) or ``H = 0`` (abnormal, ``μ ≠ 0``). Row ``i`` of the linear system
   ``A μ = H 1`` is the spatial twist of segment ``i`` (constant along the segment).
2. **Maximum condition**: no control of ``U`` has a larger Hamiltonian at any instant.
   Along a segment the Hamiltonian of every control is ``C + A cos φ + B sin φ`` in the
   segment's rotation angle (or linear in time along a translation), references §2.5, so
   the largest value over the segment is found in closed form, never by sampling.

The certificate is **necessary, not sufficient** (references §2.3: every Dubins CSC path
passes it; a continued LSR path beyond its region passes it while 0.09 too long).

Multipliers and families
------------------------
The solution set of the Lagrange equations ``A μ = 1`` is an affine *family*
``mu0 + span(basis)``, returned as :class:`Family`; it is a single point when the active
segments' twists span the whole space (3 in 2-D, 6 in 3-D), i.e. generically with >= 3
segments in 2-D and >= 6 in 3-D. With more segments than the dimension the system is
overdetermined and its residual is a real test. When the family has positive dimension
(a single arc; two segments; any planar path embedded in 3-D), :func:`certify` reports
the member that minimises ``max(margin, |residual|)`` — a convex function of the family
coordinates, minimised by bisection (one free dimension) or the central-cut ellipsoid
method (more) — and flags ``unique = False``. That member is *a* multiplier that proves
the conditions hold, not *the* multiplier; the whole family is in ``Certificate.family``.
The least-squares minimum-norm solution is only the starting point of that search. When
the search fails it stops as soon as its lower bound proves that no member (within a
ball of radius ``100 max(1, |mu0|)`` in the nondimensional units below) reaches ``tol``, so the margin then reported is that
of the best member found: an upper bound on the least violation.

When no member of the normal family satisfies the conditions and the twists leave a
null space, an **abnormal** multiplier (``H = 0``, ``|μ| = 1`` in the nondimensional units of :func:`certify`) is searched in that null
space the same way (references §2.7). A normal certificate is preferred when both exist.

Singular arcs and chattering
----------------------------
A control ``u' ≠ u_i`` whose Hamiltonian stays within ``tol`` of ``H`` over the whole of
segment ``i`` is *tied* with it there: the segment is a **singular arc** (references §2.6),
recorded with its type (``translation-rotation`` for a straight segment along the control
line with the rotations tied, e.g. Dubins ``S``; ``translation-translation``; ``whirl``
for ``k = 0``, where all rotations with the same ``ω`` tie, e.g. Reeds–Shepp C|C|C).
:func:`certify` accepts a control set ``controls`` other than the path's own system; a
segment whose control is not in that set is allowed only as the *average of tied
controls of the set* (a relaxed control). Such a singular arc means **chattering**: the
path is a relaxed extremal whose time no path of the control set attains (Dubins with
only ``L`` and ``R``: chattering between them approximates ``S``; seed paper §1,
Furtuna's thesis). A chattering certificate is not ``ok``.

Segments, tolerance, speed
--------------------------
Only *active* segments count: duration ``> min_duration`` (default ``tol`` times the
length unit ``ℓ`` below), so zero segments and rounding-level slivers are dropped (they
still move the pose). ``tol`` bounds the residuals and the margin in units of ``H``
(``H = 1``), on top of the rounding floor of the multiplier's size.

**Scale invariance.** Scaling positions and radii by ``s`` scales durations by ``s``,
leaves ``k`` and ``H`` unchanged and scales ``c`` (3-D ``J``) by ``s``. :func:`certify`
works in the units of the length ``ℓ = max |v| / max |ω|`` over the controls (the
turning radius of a car): twists ``(v, ω ℓ)``, times and lengths ``/ ℓ``, multiplier
``(k, c / ℓ)``; rank decisions, the family search and the tests are made there, so the
verdict does not depend on the scale. Planar models and the
closed-form extremes run in numba kernels (:mod:`ksynth._kernels.pmp`, loaded on the first
certificate, so ``import ksynth.pmp`` needs numpy only); the numpy reference formulas are
kept beside them and tested against them. :func:`certify_batch` is numpy over the path
axis.

Sources: references §2 (PMP for finite control sets), §4.6 (worked multipliers), §6.2–6.3
(3-D momentum, gradients); the seed paper (Wang & Li) Eqs. 2d_generic, nc_generic,
grad_q, grad_k, delta_relation; Furtuna & Balkcom 2011 (control line); Lyu & Balkcom 2016
(critical ``H`` values of translations along the control line).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._kernels import load
from .controls import Control, System
from .errors import (
    DimensionMismatchError,
    DomainError,
    NonPositiveError,
    ShapeError,
    UnknownControlError,
)
from .path import Path, PathBatch

__all__ = [
    "BatchCertificate",
    "Certificate",
    "Family",
    "SingularArc",
    "certify",
    "certify_batch",
    "grad_k",
    "grad_q",
    "hamiltonian",
    "lagrange_c",
    "moment",
    "pmp_c",
    "spatial_twist",
    "value_gradient",
]

Array = NDArray[np.float64]

_TWO_PI = 2.0 * math.pi
# Rank decisions are made on the nondimensional rows (see :func:`_scaled`). Singular
# values below ``_RANK_RTOL`` of the largest count as free directions of the Lagrange
# family: solving along a direction with relative singular value s moves μ by ~eps/s
# under rounding, so such directions are not determined to tol = 1e-9, and the family
# search (whose objective keeps the residual) decides them. Singular values above
# ``_RANK_NUM`` of the largest are above the rounding of the rows: the least-squares
# solution along them is still meaningful, and it is the second starting point of the
# search when the first fails (a weakly determined but large multiplier: a path much
# shorter than the turning radius, references §4.6).
_RANK_RTOL = 1e-7
_RANK_NUM = 1e-12
# radius of the family search ball, relative to max(1, |μ0|) in nondimensional units
_SEARCH_RADIUS = 100.0


def _cross(a: Array, b: Array) -> Array:
    """``a × b`` over the last axis (length 3), broadcasting; faster than ``np.cross``."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack(
        np.broadcast_arrays(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1
    )


# ---------------------------------------------------------------------------------------
# Spatial twists, Hamiltonian, control moments
# ---------------------------------------------------------------------------------------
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


def _spatial_2d(tw: Array, pose: Array) -> Array:
    """Spatial twists ``(..., m, 3)`` of body twists ``tw (m, 3)`` at poses ``(..., 3)``.

    ``ξ = (R(θ) v + ω (p_y, -p_x), ω)`` (references §2.2).
    """
    c = np.cos(pose[..., 2])[..., None]
    s = np.sin(pose[..., 2])[..., None]
    px = pose[..., 0][..., None]
    py = pose[..., 1][..., None]
    vx, vy, w = tw[:, 0], tw[:, 1], tw[:, 2]
    lx = c * vx - s * vy + w * py
    ly = s * vx + c * vy - w * px
    return np.stack(np.broadcast_arrays(lx, ly, w + 0.0 * lx), axis=-1)


def _spatial_3d(tw: Array, pose: Array) -> Array:
    """Spatial twists ``(..., m, 6)`` of body twists ``tw (m, 6)`` at poses ``(..., 4, 4)``.

    ``ξ = (R v + p × R ω, R ω)``: the velocity of the material point at the world origin,
    then the world angular velocity (references §6.2).
    """
    rot = pose[..., None, :3, :3]
    p = pose[..., None, :3, 3]
    vw = np.einsum("...ij,...j->...i", rot, tw[:, :3])
    ww = np.einsum("...ij,...j->...i", rot, tw[:, 3:])
    return np.concatenate([vw + _cross(p, ww), ww], axis=-1)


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
    system = _check_system(system)
    d = 3 if system.dim == 2 else 6
    m = _validate.finite(mu, "mu", (d,))
    q = _poses(pose, system.dim)
    _validate.broadcast(("mu", m, 1), ("pose", q, 1 if system.dim == 2 else 2))
    xi = _spatial_2d(system.twists, q) if system.dim == 2 else _spatial_3d(system.twists, q)
    return np.einsum("...mj,...j->...m", xi, m)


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


def grad_k(control: Control, pose: ArrayLike, goal: ArrayLike) -> Array:
    """Seed paper Eq. grad_k: ``∇_k h = ω × r g`` (references §6.3).

    ``h(q) = k·(ω × (g - r(q))) + ω·c - 1`` is linear in ``k``, so its gradient is the
    control moment (:func:`moment`); for a translation it is the world velocity.

    Parameters
    ----------
    control : Control
    pose : array_like, shape (..., 3) or (..., 4, 4)
    goal : array_like, a pose or a point (see :func:`moment`)

    Returns
    -------
    ndarray, shape (..., 2) or (..., 3)
    """
    return moment(control, pose, goal)


def grad_q(control: Control, pose: ArrayLike, k: ArrayLike) -> Array:
    """Seed paper Eq. grad_q: ``∇_p h = ω × k`` with the orientation held fixed (references §6.3).

    In 2-D ``ω ẑ × k = ω (-k2, k1)``; in 3-D ``ω_w × k`` with ``ω_w = R ω_b`` the world
    angular velocity at ``pose``. A translation's constraint ``k·v = 1`` does not depend on
    the position: the gradient is 0 (seed paper §5).

    Parameters
    ----------
    control : Control
    pose : array_like, shape (..., 3) or (..., 4, 4)
    k : array_like, shape (..., 2) or (..., 3)

    Returns
    -------
    ndarray, shape (..., 2) or (..., 3)
        The gradient of ``h`` with respect to the body position ``p`` (which moves the
        rotation centre ``r = p + R r_b`` by the same amount).
    """
    control = _check_control(control)
    q = _poses(pose, control.dim)
    if control.dim == 2:
        kk = _validate.finite(k, "k", (2,))
        w = control.twist[2]
        out = np.stack([-w * kk[..., 1], w * kk[..., 0]], axis=-1)
        return out + 0.0 * q[..., :2]
    kk = _validate.finite(k, "k", (3,))
    ww = np.einsum("...ij,j->...i", q[..., :3, :3], np.array(control.twist[3:]))
    return np.asarray(_cross(ww, kk))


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


# ---------------------------------------------------------------------------------------
# The per-path model: twists and closed-form switching-function coefficients
# ---------------------------------------------------------------------------------------
@dataclass
class _Model:
    """Everything :func:`certify` needs, in a frame translated to the path's start.

    For active segment ``i`` and control ``j`` of ``U``, the spatial twist of ``j`` along
    segment ``i`` is ``a + b cos s + e sin s`` for ``s ∈ [0, span_i]`` (rotation segments,
    ``s`` the rotation angle) or ``a + e τ`` for ``τ ∈ [0, span_i]`` (translations).
    """

    dim: int
    rows: Array  # (n, D) spatial twists of the active segments' own controls
    a: Array  # (n, m, D)
    b: Array
    e: Array
    rot: NDArray[np.bool_]  # (n,)
    span: Array  # (n,)
    rate: Array  # (n,) |ω| of rotation segments, 1 for translations
    t0: Array  # (n,) start time of each active segment
    seg: tuple[int, ...]  # path index of each active segment
    own: NDArray[np.intp]  # (n,) index in U of the segment's control, -1 if not in U
    shift: Array  # start position (the model's origin in world coordinates)
    U: System
    path: Path
    goal: Array  # the end pose of the path (world frame)


def _index_in(U: System, c: Control) -> int:
    for j, u in enumerate(U.controls):
        if u.twist == c.twist:
            return j
    tw = U.twists
    d = np.abs(tw - np.asarray(c.twist)).max(axis=1)
    j = int(np.argmin(d))
    return j if d[j] <= 1e-12 * max(1.0, float(np.abs(tw).max())) else -1


_kernels: Any = None


def _kern() -> Any:
    """The numba kernels (:mod:`ksynth._kernels.pmp`), imported on first use."""
    global _kernels
    if _kernels is None:
        _kernels = load("pmp")
    return _kernels


def _model_2d(path: Path, U: System, min_dur: float) -> _Model:
    """The planar model, built by the compiled kernel (see :func:`_model_2d_ref`)."""
    K, m = len(path.controls), len(U)
    tw = np.array([c.twist for c in path.controls]).reshape(K, 3)
    rows = np.empty((K, 3))
    a = np.empty((K, m, 3))
    b = np.empty((K, m, 3))
    e = np.empty((K, m, 3))
    rot = np.empty(K, dtype=np.bool_)
    span = np.empty(K)
    rate = np.empty(K)
    t0 = np.empty(K)
    seg = np.empty(K, dtype=np.intp)
    own = np.empty(K, dtype=np.intp)
    goal = np.empty(3)
    st = np.array(path.start)  # writeable copies: one compiled signature
    n = _kern().model2d(
        st, tw, np.array(path.durations), U.twists, min_dur, rows, a, b, e, rot, span, rate, t0, seg,
        own, goal,
    )  # fmt: skip
    own = own[:n]
    for i in np.flatnonzero(own < 0):
        own[i] = _index_in(U, path.controls[int(seg[i])])
    return _Model(
        2, rows[:n], a[:n], b[:n], e[:n], rot[:n], span[:n], rate[:n], t0[:n],
        tuple(int(v) for v in seg[:n]), own, st[:2].copy(), U, path, goal,
    )  # fmt: skip


def _model_2d_ref(path: Path, U: System, min_dur: float) -> _Model:
    """Numpy reference of :func:`_model_2d` (same formulas; kept for tests)."""
    st = path.start
    sx, sy = float(st[0]), float(st[1])
    x, y, th = 0.0, 0.0, float(st[2])
    t_now = 0.0
    P: list[tuple[float, float, float]] = []
    TW: list[tuple[float, ...]] = []
    T: list[float] = []
    T0: list[float] = []
    seg: list[int] = []
    own: list[int] = []
    for i, (ctrl, t) in enumerate(zip(path.controls, path.durations.tolist(), strict=True)):
        vx, vy, w = ctrl.twist
        if t > min_dur:
            P.append((x, y, th))
            TW.append(ctrl.twist)
            T.append(t)
            T0.append(t_now)
            seg.append(i)
            own.append(_index_in(U, ctrl))
        c, s = math.cos(th), math.sin(th)
        if w != 0.0:
            rx = x + c * (-vy / w) - s * (vx / w)
            ry = y + s * (-vy / w) + c * (vx / w)
            phi = w * t
            cp, sp = math.cos(phi), math.sin(phi)
            dx, dy = x - rx, y - ry
            x, y = rx + cp * dx - sp * dy, ry + sp * dx + cp * dy
            th += phi
        else:
            x += t * (c * vx - s * vy)
            y += t * (s * vx + c * vy)
        t_now += t
    thw = th - _TWO_PI * round(th / _TWO_PI)
    goal = np.array([x + sx, y + sy, thw + _TWO_PI if thw <= -math.pi else thw])
    n, m = len(P), len(U)
    Uw = U.twists
    if n == 0:
        z = np.zeros((0, m, 3))
        return _Model(
            2, np.zeros((0, 3)), z, z, z, np.zeros(0, bool), np.zeros(0), np.zeros(0),
            np.zeros(0), (), np.zeros(0, np.intp), np.array([sx, sy]), U, path, goal,
        )  # fmt: skip
    q = np.array(P)
    tw = np.array(TW)
    dur = np.array(T)
    cth, sth = np.cos(q[:, 2]), np.sin(q[:, 2])
    px, py = q[:, 0], q[:, 1]
    om = tw[:, 2]
    isrot = om != 0.0
    wsafe = np.where(isrot, om, 1.0)
    # own rows
    vwx = cth * tw[:, 0] - sth * tw[:, 1]
    vwy = sth * tw[:, 0] + cth * tw[:, 1]
    rows = np.stack([vwx + om * py, vwy - om * px, om], axis=-1)
    # world rotation centres of rotation segments
    rbx, rby = -tw[:, 1] / wsafe, tw[:, 0] / wsafe
    crx = np.where(isrot, px + cth * rbx - sth * rby, 0.0)
    cry = np.where(isrot, py + sth * rbx + cth * rby, 0.0)
    # spatial twists of all controls of U at each segment start, (n, m)
    c_, s_ = cth[:, None], sth[:, None]
    wU = Uw[:, 2][None, :]
    lx = c_ * Uw[:, 0] - s_ * Uw[:, 1] + wU * py[:, None]
    ly = s_ * Uw[:, 0] + c_ * Uw[:, 1] - wU * px[:, None]
    ang = np.broadcast_to(wU, lx.shape)
    sig = np.sign(om)[:, None]
    # rotation segment: a = (ω' J(r), ω'), w = lin - ω' J(r), b = (w, 0), e = σ (ẑ × w, 0)
    ar_x, ar_y = wU * cry[:, None], -wU * crx[:, None]
    wvx, wvy = lx - ar_x, ly - ar_y
    # translation segment (world velocity V): a = ξ0, e = (ω' J(V), 0)
    Vx, Vy = vwx[:, None], vwy[:, None]
    R = isrot[:, None]
    zero = np.zeros_like(lx)
    a = np.stack([np.where(R, ar_x, lx), np.where(R, ar_y, ly), ang], axis=-1)
    b = np.stack([np.where(R, wvx, 0.0), np.where(R, wvy, 0.0), zero], axis=-1)
    e = np.stack(
        [np.where(R, -sig * wvy, wU * Vy), np.where(R, sig * wvx, -wU * Vx), zero], axis=-1
    )
    span = np.where(isrot, np.abs(om) * dur, dur)
    rate = np.where(isrot, np.abs(om), 1.0)
    return _Model(
        2, rows, a, b, e, isrot, span, rate, np.array(T0), tuple(seg),
        np.array(own, dtype=np.intp), np.array([sx, sy]), U, path, goal,
    )  # fmt: skip


def _rodrigues(n: Array, ang: float) -> Array:
    k = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + math.sin(ang) * k + (1.0 - math.cos(ang)) * (k @ k)


def _model_3d(path: Path, U: System, min_dur: float) -> _Model:
    """The spatial model, built by the compiled kernel (see :func:`_model_3d_ref`)."""
    K, m = len(path.controls), len(U)
    tw = np.array([c.twist for c in path.controls]).reshape(K, 6)
    rows = np.empty((K, 6))
    a = np.empty((K, m, 6))
    b = np.empty((K, m, 6))
    e = np.empty((K, m, 6))
    rot = np.empty(K, dtype=np.bool_)
    span = np.empty(K)
    rate = np.empty(K)
    t0 = np.empty(K)
    seg = np.empty(K, dtype=np.intp)
    own = np.empty(K, dtype=np.intp)
    goal = np.eye(4)
    st = np.array(path.start)
    n = _kern().model3d(
        st[:3, :3].copy(), tw, np.array(path.durations), U.twists, min_dur, rows, a, b, e,
        rot, span, rate, t0, seg, own, goal,
    )  # fmt: skip
    goal[:3, 3] += st[:3, 3]
    own = own[:n]
    for i in np.flatnonzero(own < 0):
        own[i] = _index_in(U, path.controls[int(seg[i])])
    return _Model(
        3, rows[:n], a[:n], b[:n], e[:n], rot[:n], span[:n], rate[:n], t0[:n],
        tuple(int(v) for v in seg[:n]), own, st[:3, 3].copy(), U, path, goal,
    )  # fmt: skip


def _model_3d_ref(path: Path, U: System, min_dur: float) -> _Model:
    """Numpy reference of :func:`_model_3d` (same formulas; kept for tests)."""
    st = path.start
    shift = st[:3, 3].copy()
    R = st[:3, :3].copy()
    p = np.zeros(3)
    t_now = 0.0
    Rs: list[Array] = []
    Ps: list[Array] = []
    TW: list[tuple[float, ...]] = []
    T: list[float] = []
    T0: list[float] = []
    seg: list[int] = []
    own: list[int] = []
    for i, (ctrl, t) in enumerate(zip(path.controls, path.durations.tolist(), strict=True)):
        vb, wb = np.array(ctrl.twist[:3]), np.array(ctrl.twist[3:])
        if t > min_dur:
            Rs.append(R)
            Ps.append(p)
            TW.append(ctrl.twist)
            T.append(t)
            T0.append(t_now)
            seg.append(i)
            own.append(_index_in(U, ctrl))
        ww = R @ wb
        rate = float(np.linalg.norm(ww))
        if rate > 0:
            r = p + R @ (_cross(wb, vb) / float(wb @ wb))
            rot = _rodrigues(ww / rate, rate * t)
            R = rot @ R
            p = r + rot @ (p - r)
        else:
            p = p + t * (R @ vb)
        t_now += t
    goal = np.eye(4)
    goal[:3, :3] = R
    goal[:3, 3] = p + shift
    n, m = len(Rs), len(U)
    if n == 0:
        z = np.zeros((0, m, 6))
        return _Model(
            3, np.zeros((0, 6)), z, z, z, np.zeros(0, bool), np.zeros(0), np.zeros(0),
            np.zeros(0), (), np.zeros(0, np.intp), shift, U, path, goal,
        )  # fmt: skip
    Rm = np.array(Rs)  # (n, 3, 3)
    pm = np.array(Ps)  # (n, 3)
    tw = np.array(TW)
    dur = np.array(T)
    Uw = U.twists
    vw = np.einsum("nij,nj->ni", Rm, tw[:, :3])
    ww = np.einsum("nij,nj->ni", Rm, tw[:, 3:])
    rows = np.concatenate([vw + _cross(pm, ww), ww], axis=-1)
    rate = np.linalg.norm(ww, axis=-1)
    rot = rate > 0
    rsafe = np.where(rot, rate, 1.0)
    nhat = ww / rsafe[:, None]
    wb = tw[:, 3:]
    wb2 = np.where(rot, np.einsum("ni,ni->n", wb, wb), 1.0)
    rb = _cross(wb, tw[:, :3]) / wb2[:, None]
    r = np.where(rot[:, None], pm + np.einsum("nij,nj->ni", Rm, rb), 0.0)
    # spatial twists of U at each segment start, (n, m, 3) each
    lin = np.einsum("nij,mj->nmi", Rm, Uw[:, :3])
    angv = np.einsum("nij,mj->nmi", Rm, Uw[:, 3:])
    lin = lin + _cross(pm[:, None, :], angv)
    # rotation segments: ξ(s) = (Rot x1 + r × Rot x2, Rot x2), x1 = lin - r × ang, x2 = ang,
    # Rot = P + cos s Q + sin s N (P = n nᵀ, Q = I - n nᵀ, N = n×).
    rr = r[:, None, :]
    nn = nhat[:, None, :]
    x1 = lin - _cross(rr, angv)
    x2 = angv

    def split(x: Array) -> tuple[Array, Array, Array]:
        nb = np.broadcast_to(nn, x.shape)
        px_ = nb * np.einsum("nmi,nmi->nm", nb, x)[..., None]
        return px_, x - px_, _cross(nn, x)

    p1, q1, n1 = split(x1)
    p2, q2, n2 = split(x2)
    ar = np.concatenate([p1 + _cross(rr, p2), p2], axis=-1)
    br = np.concatenate([q1 + _cross(rr, q2), q2], axis=-1)
    er = np.concatenate([n1 + _cross(rr, n2), n2], axis=-1)
    # translation segments: ξ(τ) = (lin + τ V × ang, ang)
    V = vw[:, None, :]
    at = np.concatenate([lin, angv], axis=-1)
    et = np.concatenate(
        [_cross(np.broadcast_to(V, angv.shape), angv), np.zeros_like(angv)], axis=-1
    )
    Rk = rot[:, None, None]
    a = np.where(Rk, ar, at)
    b = np.where(Rk, br, 0.0)
    e = np.where(Rk, er, et)
    span = np.where(rot, rate * dur, dur)
    return _Model(
        3, rows, a, b, e, rot, span, np.where(rot, rate, 1.0), np.array(T0), tuple(seg),
        np.array(own, dtype=np.intp), shift, U, path, goal,
    )  # fmt: skip


_SPEEDS: dict[int, tuple[System, float, float]] = {}


def _speeds(U: System) -> tuple[float, float]:
    """``(max |v|, max |ω|)`` over the body twists of ``U`` (cached per System object)."""
    hit = _SPEEDS.get(id(U))
    if hit is not None and hit[0] is U:
        return hit[1], hit[2]
    nl = 2 if U.dim == 2 else 3
    tw = U.twists
    # norms without overflow: rates of 1e300 (radii of 1e-300) square to inf
    v = float(max((math.hypot(*row) for row in tw[:, :nl].tolist()), default=0.0))
    w = float(max((math.hypot(*row) for row in tw[:, nl:].tolist()), default=0.0))
    if len(_SPEEDS) >= 256:
        _SPEEDS.clear()
    _SPEEDS[id(U)] = (U, v, w)  # the reference keeps the id from being reused
    return v, w


def _length_scale(U: System, path: Path) -> float:
    """The length unit of :func:`certify`: ``max |v| / max |ω|`` over the controls.

    Over the controls of ``U`` and of the path's system. For a car it is the turning
    radius ρ (Dubins, Reeds–Shepp, the airplane); for a differential drive the ratio of
    its speed to its spin rate. Scaling positions and radii by ``s`` scales it by ``s``,
    which makes the nondimensional problem of :func:`_scaled` the same at every scale.
    1 when the controls have no rotation or no translation (then the controls define no
    length).
    """
    v, w = _speeds(U)
    if path.system != U:
        v2, w2 = _speeds(path.system)
        v, w = max(v, v2), max(w, w2)
    if v > 0.0 and w > 0.0:
        ell = v / w
        if math.isfinite(ell) and ell > 0.0:
            return ell
    return 1.0


def _twist_len(dim: int) -> int:
    """Length of a body twist: 3 in 2-D, 6 in 3-D."""
    return 3 if dim == 2 else 6


def _col_scale(dim: int, ell: float) -> Array:
    """``cs`` with ``μ = cs μ'``: the angular columns of the rows scale by the length ``ell``."""
    cs = np.ones(_twist_len(dim))
    cs[2 if dim == 2 else 3 :] = ell
    return cs


def _scaled(model: _Model, ell: float) -> _Model:
    """The model in units of the length ``ell``: lengths ``/ ell``, times ``/ ell``.

    Angular rates become ``ω ell``, so a spatial twist ``(lin, ω)`` becomes
    ``(lin, ω ell)`` (``lin = R v + ω J(p)`` is unchanged: ``ω J(p) = ω ell J(p / ell)``),
    the multiplier ``(k, c)`` becomes ``(k, c / ell)`` and every Hamiltonian is the same
    number. Along a translation the time ``τ`` becomes ``τ / ell``, so its slope ``e``
    is multiplied by ``ell``; rotation angles do not change. ``rate`` becomes span per
    *original* time, so ``t0 + arg / rate`` is still the original path time.
    """
    if ell == 1.0:
        return model
    cs = _col_scale(model.dim, ell)
    tr = np.where(model.rot, 1.0, ell)
    return _Model(
        model.dim, model.rows * cs, model.a * cs, model.b * cs,
        model.e * cs * tr[:, None, None], model.rot, model.span / tr, model.rate / tr,
        model.t0, model.seg, model.own, model.shift, model.U, model.path, model.goal,
    )  # fmt: skip


def _extreme(
    C: Array, A: Array, B: Array, rot: NDArray[np.bool_], span: Array
) -> tuple[Array, Array]:
    """Closed-form max of ``C + A cos s + B sin s`` over ``[0, S]`` (rotation rows) or of
    ``C + B τ`` over ``[0, T]`` (translation rows); returns the values and the arguments.

    References §2.5: the interior maximum of ``A cos s + B sin s`` is ``hypot(A, B)`` at
    ``s* = atan2(B, A)``; it counts when ``s*`` lies in the interval. Along a translation
    ``A = 0`` and the function is linear, so an end point is the maximum.
    """
    S = span[:, None]
    R = rot[:, None]
    v_end = np.where(R, C + A * np.cos(S) + B * np.sin(S), C + B * S)
    v_beg = C + A
    ss = np.mod(np.arctan2(B, A), _TWO_PI)
    v_in = np.where(R & ((ss <= S) | (S >= _TWO_PI)), C + np.hypot(A, B), -np.inf)
    end_better = v_end > v_beg
    val = np.where(end_better, v_end, v_beg)
    arg = np.where(end_better, S, 0.0)
    in_better = v_in > val
    return np.where(in_better, v_in, val), np.where(in_better, ss, arg)


def _hvals(model: _Model, mu: Array) -> tuple[Array, Array]:
    """Largest Hamiltonian of every control over every active segment, ``(n, m)``, and
    where it is reached (angle or time within the segment)."""
    vmax, amax, _ = _hext(model, mu)
    return vmax, amax


def _hext(model: _Model, mu: Array) -> tuple[Array, Array, Array]:
    """Max, its argument, and min of every control's Hamiltonian over every segment."""
    n, m = model.a.shape[:2]
    vmax = np.empty((n, m))
    amax = np.empty((n, m))
    vmin = np.empty((n, m))
    _kern().extreme(model.a, model.b, model.e, model.rot, model.span, mu, vmax, amax, vmin)
    return vmax, amax, vmin


def _hext_ref(model: _Model, mu: Array) -> tuple[Array, Array, Array]:
    """Numpy reference of :func:`_hext` (kept for tests)."""
    C, A, B = model.a @ mu, model.b @ mu, model.e @ mu
    vmax, amax = _extreme(C, A, B, model.rot, model.span)
    vmin, _ = _extreme(-C, -A, -B, model.rot, model.span)
    return vmax, amax, -vmin


def _xi_at(model: _Model, i: int, j: int, par: float) -> Array:
    if model.rot[i]:
        return model.a[i, j] + model.b[i, j] * math.cos(par) + model.e[i, j] * math.sin(par)
    return model.a[i, j] + model.e[i, j] * par


def _objective(model: _Model, mu: Array, H: float) -> tuple[float, Array]:
    """``max(max_{u,t} H_u - H, max_i |H_{u_i} - H|)`` and a subgradient in ``μ``."""
    val, arg = _hvals(model, mu)
    flat = int(np.argmax(val))
    i, j = divmod(flat, val.shape[1])
    best = float(val[i, j]) - H
    grad = _xi_at(model, i, j, float(arg[i, j]))
    res = model.rows @ mu - H
    r = int(np.argmax(np.abs(res)))
    if abs(float(res[r])) > best:
        best = abs(float(res[r]))
        grad = model.rows[r] * (1.0 if res[r] > 0 else -1.0)
    return best, grad


def _minimize(
    fun: Any, d: int, radius: float, target: float, give_up: float = math.inf
) -> tuple[Array, float]:
    """Minimise a convex function of ``z ∈ R^d`` (value and subgradient from ``fun``).

    Bisection when ``d = 1``, the central-cut ellipsoid method otherwise, started from
    the ball of the given radius about 0. Stops once the value is ``<= target``, or once
    the method's lower bound on the minimum over the ball (``f(z) - sqrt(gᵀ P g)`` for the
    current ellipsoid ``P``, which contains the ball's minimiser) exceeds ``give_up``.
    Returns the best point seen and its value.
    """
    z = np.zeros(d)
    v, g = fun(z)
    best_v, best_z = v, z.copy()
    if best_v <= target or not np.any(g):
        return best_z, best_v
    if d == 1:
        lo, hi = -radius, radius
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            v, g = fun(np.array([mid]))
            if v < best_v:
                best_v, best_z = v, np.array([mid])
            if v <= target or g[0] == 0.0 or hi - lo <= 1e-15 * max(radius, abs(mid)):
                break
            if v - abs(float(g[0])) * 0.5 * (hi - lo) > give_up:
                break
            if g[0] > 0:
                hi = mid
            else:
                lo = mid
        return best_z, best_v
    P = np.eye(d) * radius**2
    max_iter = 70 * d * (d + 1) + 50
    f1 = d * d / (d * d - 1.0)
    f2 = 2.0 / (d + 1.0)
    for _ in range(max_iter):
        Pg = P @ g
        gpg = float(g @ Pg)
        tr = float(np.trace(P))  # rounding can make the shrinking ellipsoid indefinite
        if not gpg > 0 or not tr > 0 or math.sqrt(tr) <= 1e-15 * radius:
            break
        if v - math.sqrt(gpg) > give_up:
            break
        gt = Pg / math.sqrt(gpg)
        z = z - gt / (d + 1.0)
        P = f1 * (P - f2 * np.outer(gt, gt))
        P = 0.5 * (P + P.T)
        v, g = fun(z)
        if v < best_v:
            best_v, best_z = v, z.copy()
        if best_v <= target or not np.any(g):
            break
    return best_z, best_v


# ---------------------------------------------------------------------------------------
# Certificate
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Family:
    """The multipliers allowed by the Lagrange conditions: ``mu0 + span(basis)``.

    Attributes
    ----------
    mu0 : ndarray, shape (D,)
        A particular solution of ``A μ = H 1`` (``D = 3`` in 2-D, 6 in 3-D; world frame,
        PMP ``c``). For an abnormal family (``H = 0``) it is 0 and the multipliers are the
        non-zero elements of ``span(basis)``.
    basis : ndarray, shape (d, D)
        Orthonormal rows spanning the free directions; ``d = 0`` when the multiplier is
        unique.
    """

    mu0: Array
    basis: Array

    @property
    def dim(self) -> int:
        """Number of free directions ``d``."""
        return int(self.basis.shape[0])

    def contains(self, mu: ArrayLike, tol: float = 1e-9) -> bool:
        """True when ``mu`` lies in the family to ``tol`` (Euclidean distance)."""
        m = np.asarray(mu, dtype=np.float64) - self.mu0
        if self.dim:
            m = m - self.basis.T @ (self.basis @ m)
        return bool(np.linalg.norm(m) <= tol)


@dataclass(frozen=True)
class SingularArc:
    """A segment on which other controls tie with the segment's control (references §2.6).

    Attributes
    ----------
    segment : int
        Index of the segment in the path.
    control : str
        The segment's control.
    tied : tuple of str
        Controls of the control set whose Hamiltonian equals ``H`` (to ``tol``) over the
        whole segment, other than the segment's own control.
    kind : str
        ``"translation-rotation"`` (a translation along the control line, rotations tied:
        Dubins/RS ``S``), ``"translation-translation"``, ``"whirl"`` (``k = 0``: rotations
        with the same rate tie, e.g. Reeds–Shepp C|C|C), ``"rotation-rotation"`` (same
        centre, only when abnormal), ``"rotation-translation"`` or ``"*-mixed"``.
    in_set : bool
        Whether the segment's control belongs to the control set. When it does not, the
        segment is an average of the tied controls and the arc is **chattering**.
    """

    segment: int
    control: str
    tied: tuple[str, ...]
    kind: str
    in_set: bool

    @property
    def chattering(self) -> bool:
        """True when the averaged control is not in the control set."""
        return not self.in_set


@dataclass(frozen=True)
class Certificate:
    """The PMP certificate of a path (see the module docstring and :func:`certify`).

    Attributes
    ----------
    k : ndarray, shape (2,) or (3,)
        The force part of the multiplier.
    c : float (2-D) or ndarray, shape (3,) (3-D)
        The PMP constant (2-D ``c``, 3-D ``J``), goal-independent; see :attr:`c_lagrange`.
    H : float
        1.0 (normal) or 0.0 (abnormal).
    normal : bool
        True for ``H = 1``.
    unique : bool
        True when the Lagrange conditions determine the multiplier (``family.dim == 0``).
    family : Family
        All multipliers consistent with the Lagrange conditions. When not unique, ``k, c``
        is the member that minimises ``max(margin, |residual|)``.
    residuals : ndarray, shape (n,)
        ``H_{u_i} - H`` on each active segment (Lagrange residuals).
    segments : tuple of int
        Path indices of the active segments (duration above ``min_duration``).
    margin : float
        ``max over controls and instants of H_u - H`` for the reported multiplier: > 0
        means the maximum condition fails; found exactly from the closed-form switching
        functions (references §2.5), never by sampling.
    margin_at : tuple (int, str, float)
        Where the margin is reached: path segment index, control name, path time.
    singular_arcs : tuple of SingularArc
    chattering : bool
        True when a singular arc's averaged control is not in the control set.
    ok : bool
        All conditions hold to ``tol`` and nothing chatters.
    reason : str
        One sentence: which condition failed, where, and by how much (or why it passed).
    tol : float
    """

    k: Array
    c: Any
    H: float
    normal: bool
    unique: bool
    family: Family
    residuals: Array
    segments: tuple[int, ...]
    margin: float
    margin_at: tuple[int, str, float]
    singular_arcs: tuple[SingularArc, ...]
    chattering: bool
    ok: bool
    reason: str
    tol: float
    goal: Array = field(repr=False)

    @property
    def mu(self) -> Array:
        """``(k, c)`` as one array, shape (3,) or (6,)."""
        return np.concatenate([self.k, np.atleast_1d(self.c)])

    @property
    def residual(self) -> float:
        """Largest absolute Lagrange residual."""
        return float(np.abs(self.residuals).max(initial=0.0))

    @property
    def c_lagrange(self) -> Any:
        """The seed paper's Lagrange constant for this path's goal: ``c + k × g``."""
        out = lagrange_c(self.mu, self.goal)
        return float(out) if out.ndim == 0 else out

    def __str__(self) -> str:
        return f"Certificate(ok={self.ok}): {self.reason}"


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def _to_world(mu: Array, shift: Array, dim: int) -> Array:
    """Multiplier in the world frame from one in the frame translated by ``shift``.

    ``λ3 = k × (p - s) + c_local = k × p + (c_local - k × s)``; in 3-D likewise for ``J``.
    """
    out = mu.copy()
    if dim == 2:
        out[2] = mu[2] - (mu[0] * shift[1] - mu[1] * shift[0])
    else:
        out[3:] = mu[3:] - _cross(mu[:3], shift)
    return out


def _convex_combination(target: Array, pts: Array) -> bool:
    """Whether ``target`` is a convex combination of the rows of ``pts`` (to 1e-9)."""
    k = pts.shape[0]
    scale = max(1.0, float(np.abs(pts).max(initial=0.0)), float(np.abs(target).max()))
    for size in range(1, min(k, target.shape[0] + 1) + 1):
        for sub in combinations(range(k), size):
            M = np.vstack([pts[list(sub)].T, np.ones(size)])
            rhs = np.concatenate([target, [1.0]])
            w, *_ = np.linalg.lstsq(M, rhs, rcond=None)
            if np.all(w >= -1e-12) and np.abs(M @ w - rhs).max() <= 1e-9 * scale:
                return True
    return False


def _seg_kind(rot: bool) -> str:
    return "rotation" if rot else "translation"


def certify(
    path: Path,
    tol: float = 1e-9,
    *,
    controls: System | None = None,
    min_duration: float | None = None,
) -> Certificate:
    """Check the Pontryagin necessary conditions on a path; return the certificate.

    Parameters
    ----------
    path : Path
        A planar or spatial path.
    tol : float
        Tolerance (> 0) on the Lagrange residuals and the margin, in units of ``H``
        (``H = 1`` for a normal extremal; ``H`` is dimensionless, so ``tol`` is relative
        and the same at every scale). A Hamiltonian is compared with ``H`` to ``tol`` plus
        its rounding floor ``(n + 1) eps (|k|_1 size_lin + |c'|_1 size_ang)`` (``n``
        active segments, ``c' = c / ℓ``, sizes of the nondimensional twists along the
        path, at least 1 for the linear part): about ``1e-14`` for a path of the size of
        its turning radius, and larger only where the multiplier is huge (a path ``1e7``
        times shorter than its radius has ``|k| ~ 1e7``; the floor is then ``~1e-8``).
        Also the tie tolerance for singular arcs.
    controls : System, optional
        The control set ``U`` of the maximum condition; default ``path.system``. A path
        segment whose control is not in ``U`` must be an average of controls of ``U``
        tied with it (a relaxed, chattering arc).
    min_duration : float, optional
        Segments with duration ``<= min_duration`` do not count (they still move the
        pose). Default ``tol ℓ`` (``ℓ`` the length unit of the Notes; ``tol`` for unit
        speed and radius): zero-duration segments, and rounding-level ones such as the
        ``~1e-10`` slivers a closed form leaves when it clamps a degenerate segment, whose
        removal moves the path by less than ``tol ℓ``. Pass 0 to count every segment of
        positive duration.

    Returns
    -------
    Certificate

    Raises
    ------
    UnknownControlError
        If ``path`` is not a :class:`~ksynth.Path` or ``controls`` not a System.
    DimensionMismatchError
        If ``controls`` and the path differ in dimension.
    NonPositiveError
        If ``tol <= 0``.
    NegativeDurationError, NonFiniteError
        For a bad ``min_duration``.

    Notes
    -----
    How the multiplier is found (references §2.3, §6.2):

    0. **Units.** Everything is nondimensional: with the length unit
       ``ℓ = max |v| / max |ω|`` over the controls (the turning radius of a car, 1 when
       the controls lack rotation or translation), a row ``(lin, ω)`` becomes
       ``(lin, ω ℓ)``, times along translations ``τ / ℓ``, and the multiplier
       ``(k, c / ℓ)``; the Hamiltonians are the same numbers. Scaling the problem by
       ``s`` scales ``ℓ`` by ``s``, so the nondimensional problem, hence every decision
       below, is the same at every scale; ``c`` is mapped back (``c = ℓ c'``).
    1. The rows of ``A`` are the spatial twists of the active segments, computed in a
       frame translated to the path's start (for accuracy far from the origin; ``c`` is
       converted back to the world frame). An SVD of the nondimensional rows gives the
       rank, with singular values below ``1e-7`` of the largest treated as free: rounding
       (``~1e-16``) then moves the multiplier by at most ``~1e-9`` along the directions
       kept, and a nearly dependent direction is left to the family search below, which
       still enforces its row through the residual.
    2. **Normal**: a particular solution of ``A μ = 1`` (least squares) and the null-space
       basis give the family. With a null space, the member minimising
       ``max(margin, |residual|)`` is found by bisection or the ellipsoid method (convex)
       in a ball of radius ``100 max(1, |μ0|)``. When that fails and some singular values
       lie between rounding (``1e-12`` of the largest) and ``1e-7``, the search starts
       again from the least-squares solution that keeps those weakly determined
       directions; its norm sets the radius, so a large multiplier (``|k| ~ 1e7`` for a
       path ``1e7`` times shorter than its radius) is reached. The better member is kept;
       when it is the second, the family reported is that solution plus the directions
       below rounding.
    3. **Abnormal**: if no normal member passes and a null space exists, ``μ`` with
       ``|μ'| = 1`` (nondimensional: ``|k|² + |c / ℓ|² = 1``) in the null space and ``max H <= 0`` is searched the same way (the cone
       is met on the faces ``z_j = ±1`` of the null-space coordinates).
    4. The margin is the largest ``H_u - H`` over all controls and active segments, from
       the closed form of references §2.5 (in 3-D, the Hamiltonian along a rotation is
       ``C + A cos φ + B sin φ`` because the spatial twist is transported by the adjoint of
       a rotation about a fixed axis).

    Known limit: a path that reaches ``~1e12 ℓ`` or more from its start carries moments
    ``ω (k × p)`` that many times larger than its other rows; the rank decisions of step 1
    then lose its smaller rows and a true optimum can be rejected (a Dubins ``LSL`` to a
    goal ``2e32`` radii away fails). Up to ``1e12 ℓ`` the tests find no such rejection.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import Path, pmp, systems
    >>> lsl = Path(systems.dubins(), (1, 1, 0),
    ...            [("L", 5 * np.pi / 4), ("S", np.sqrt(2)), ("L", 3 * np.pi / 4)])
    >>> cert = pmp.certify(lsl)
    >>> cert.ok, cert.k.round(4).tolist(), round(cert.c, 4)
    (True, [-0.7071, -0.7071], 1.7071)
    """
    if not isinstance(path, Path):
        raise UnknownControlError(f"path must be a ksynth.Path, got {path!r}")
    tol_a = _validate.finite(tol, "tol")
    if tol_a.shape != () or not tol_a > 0:
        raise NonPositiveError(f"tol must be a scalar > 0, got {tol!r}")
    tol = float(tol_a)
    U = path.system if controls is None else _check_system(controls, "controls")
    if U.dim != path.dim:
        raise DimensionMismatchError(
            f"controls are {U.dim}-D but the path is {path.dim}-D (system {path.system.name!r})"
        )
    ell = _length_scale(U, path)
    min_dur = (
        tol * ell
        if min_duration is None
        else float(_validate.durations(min_duration, "min_duration"))
    )
    model = _model_2d(path, U, min_dur) if path.dim == 2 else _model_3d(path, U, min_dur)
    return _certify_model(model, tol, ell)


def _rounding(model: _Model) -> tuple[float, float]:
    """Rounding floor of the Hamiltonians: ``(f_k, f_c)`` per unit of ``|k|_1``, ``|c|_1``.

    The coefficients of the rows and of the switching functions are computed from poses
    and twists whose entries have absolute rounding ``~eps`` times their size: ``~eps (1 +
    |lin|)`` for the linear parts (``|lin|`` grows with the path's extent in units of the
    length scale) and ``~eps |ω|`` for the angular parts, and they accumulate over the
    segments. A Hamiltonian ``k·lin + c·ω`` is therefore known only to
    ``f_k |k|_1 + f_c |c|_1`` with ``f = (n + 1) eps × size``. It is ~1e-14 for a path
    of the size of its turning radius with ``|μ| ~ 1``; it matters only for a multiplier
    that is huge in nondimensional units (a path much shorter than its radius: its
    ``|k|`` grows like radius / length) or for a path very far from its start.
    """
    nl = 2 if model.dim == 2 else 3
    if not model.rows.shape[0]:
        return 0.0, 0.0
    tr = np.where(model.rot, 1.0, model.span)[:, None, None]
    lin = np.abs(model.a[..., :nl]) + np.abs(model.b[..., :nl]) + np.abs(model.e[..., :nl]) * tr
    ang = np.abs(model.a[..., nl:]) + np.abs(model.b[..., nl:]) + np.abs(model.e[..., nl:])
    f = (model.rows.shape[0] + 1) * np.finfo(np.float64).eps
    return f * max(1.0, float(lin.max())), f * float(ang.max())


def _normal_member(
    model: _Model, mu0: Array, N: Array, target: float, tol: float
) -> tuple[Array, float]:
    """The member of ``mu0 + span(N)`` minimising ``max(margin, |residual|)`` (normal)."""
    if not N.shape[0]:
        return mu0, math.inf  # unique: the caller evaluates it
    radius = _SEARCH_RADIUS * max(1.0, float(np.linalg.norm(mu0)))

    def fun_n(z: Array) -> tuple[float, Array]:
        v, g = _objective(model, mu0 + z @ N, 1.0)
        return v, N @ g

    z, v = _minimize(fun_n, N.shape[0], radius, target, give_up=tol)
    return mu0 + z @ N, v


def _certify_model(model_w: _Model, tol: float, ell: float = 1.0) -> Certificate:
    # every number below is nondimensional (lengths in units of ell, _scaled); the
    # multiplier is mapped back with mu = cs * mu' at the end
    model = _scaled(model_w, ell)
    cs = _col_scale(model.dim, ell)
    dim = model.dim
    D = 3 if dim == 2 else 6
    n, m = model.rows.shape[0], len(model.U)
    path = model.path
    goal = model.goal
    if n == 0:
        return Certificate(
            k=np.zeros(dim), c=0.0 if dim == 2 else np.zeros(3), H=0.0, normal=False,
            unique=False, family=Family(np.zeros(D), np.eye(D)), residuals=np.zeros(0),
            segments=(), margin=0.0, margin_at=(-1, "", 0.0), singular_arcs=(),
            chattering=False, ok=True, tol=tol, goal=goal,
            reason="no segment of positive duration: the path stays at its start, which "
            "is trivially optimal (every multiplier is allowed)",
        )  # fmt: skip
    A = model.rows
    Uf, s, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(s > _RANK_RTOL * s[0])) if s.size and s[0] > 0 else 0
    rank_num = int(np.sum(s > _RANK_NUM * s[0])) if s.size and s[0] > 0 else 0
    N = Vt[rank:]
    d = N.shape[0]
    target = min(1e-3 * tol, 1e-13)

    # --- normal: A μ = 1 --------------------------------------------------------------
    ones = np.ones(n)
    proj = Uf[:, :rank_num].T @ ones

    def pinv(r: int) -> Array:
        # truncated pseudo-inverse: μ0 = V_r diag(1/s_r) U_rᵀ 1
        return Vt[:r].T @ (proj[:r] / s[:r]) if r else np.zeros(D)

    mu0 = pinv(rank)
    # rounding floor of the Hamiltonians (see _rounding): tol is met on top of it;
    # computed only when a value exceeds tol itself (it is ~1e-14 for most paths)
    floor: list[tuple[float, float]] = []

    def tol_at(mu: Array, value: float = math.inf) -> float:
        if value <= tol:
            return tol
        if not floor:
            floor.append(_rounding(model))
        f_lin, f_ang = floor[0]
        ml = mu.tolist()
        return tol + f_lin * sum(map(abs, ml[:dim])) + f_ang * sum(map(abs, ml[dim:]))

    normal_mu, n_obj = _normal_member(model, mu0, N, target, tol_at(mu0) if d else tol)
    fam_basis = N
    if rank_num > rank and n_obj > tol_at(normal_mu, n_obj):
        # weakly determined directions (rounding < s < _RANK_RTOL): start again from the
        # least-squares solution that keeps them (its norm sets the search radius), and
        # keep whichever member is better
        mu1 = pinv(rank_num)
        mu1_b, obj1 = _normal_member(model, mu1, N, target, tol_at(mu1))
        if obj1 < n_obj:
            mu0, normal_mu, n_obj, fam_basis = mu1, mu1_b, obj1, Vt[rank_num:]
    n_val, n_arg, n_lo = _hext(model, normal_mu)
    n_res = A @ normal_mu - 1.0
    n_margin = float(n_val.max()) - 1.0
    n_tol = tol_at(normal_mu, max(float(np.abs(n_res).max()), n_margin))
    n_pass = float(np.abs(n_res).max()) <= n_tol and n_margin <= n_tol

    chosen_mu, H, res, val, arg, lo = normal_mu, 1.0, n_res, n_val, n_arg, n_lo
    abnormal_note = ""
    if not n_pass and d:
        # --- abnormal: μ in null(A), |μ| = 1, max H <= 0 ---------------------------------
        def fun_a(zz: Array, fixed: int, sign: float) -> tuple[float, Array]:
            full = np.insert(zz, fixed, sign)
            v, g = _objective(model, full @ N, 0.0)
            return v, np.delete(N @ g, fixed)

        best: tuple[float, Array] | None = None
        faces = [(0, 1.0), (0, -1.0)] if d == 1 else [(f, sg) for f in range(d) for sg in (1, -1)]
        for fixed, sign in faces:
            if d == 1:
                full = np.array([sign])
            else:
                zz, _ = _minimize(
                    lambda q, f=fixed, sg=float(sign): fun_a(q, f, sg),
                    d - 1,
                    math.sqrt(d - 1.0),
                    target,
                    give_up=tol,
                )
                full = np.insert(zz, fixed, float(sign))
            mu_a = full @ N
            mu_a = mu_a / np.linalg.norm(mu_a)
            v, _ = _objective(model, mu_a, 0.0)
            if best is None or v < best[0]:
                best = (v, mu_a)
            if v <= target:
                break
        assert best is not None
        a_mu = best[1]
        a_val, a_arg, a_lo = _hext(model, a_mu)
        a_res = A @ a_mu
        a_margin = float(a_val.max())
        a_tol = tol_at(a_mu, max(float(np.abs(a_res).max()), a_margin))
        if float(np.abs(a_res).max()) <= a_tol and a_margin <= a_tol:
            chosen_mu, H, res, val, arg, lo = a_mu, 0.0, a_res, a_val, a_arg, a_lo
        else:
            abnormal_note = (
                f"; no abnormal multiplier either (best max H = {_fmt(a_margin)} > 0 with |μ| = 1)"
            )

    normal = H == 1.0
    margin = float(val.max()) - H
    flat = int(np.argmax(val))
    mi, mj = divmod(flat, m)
    m_time = float(model.t0[mi] + arg[mi, mj] / model.rate[mi])
    margin_at = (model.seg[mi], model.U.controls[mj].name, m_time)

    # --- singular arcs, foreign controls -------------------------------------------------
    # tol on top of the rounding floor of this multiplier (where anything exceeds tol)
    tol_e = tol_at(chosen_mu, max(float(np.abs(res).max()), float(val.max()) - H))
    tied = (val - H <= tol_e) & (H - lo <= tol_e)
    kvec = chosen_mu[:dim]
    arcs: list[SingularArc] = []
    foreign: list[str] = []
    Utw = model.U.twists * cs  # nondimensional twists (ω ell), as the rows
    for i in range(n):
        oi = int(model.own[i])
        ctrl = path.controls[model.seg[i]]
        idx = [j for j in range(m) if tied[i, j] and j != oi]
        if oi < 0:
            pts = Utw[idx] if idx else np.zeros((0, Utw.shape[1]))
            if not idx or not _convex_combination(np.asarray(ctrl.twist) * cs, pts):
                foreign.append(
                    f"segment {model.seg[i]} uses control {ctrl.name!r}, which is not in the "
                    f"control set {model.U.name!r} and is not an average of controls tied "
                    "with it"
                )
                continue
        if not idx:
            continue
        tk = {bool(model.U.controls[j].is_rotation) for j in idx}
        seg_rot = bool(model.rot[i])
        if seg_rot and True in tk and float(np.linalg.norm(kvec)) <= tol:
            kind = "whirl"
        else:
            other = "mixed" if len(tk) == 2 else _seg_kind(tk.pop())
            kind = f"{_seg_kind(seg_rot)}-{other}"
        arcs.append(
            SingularArc(
                segment=model.seg[i],
                control=ctrl.name,
                tied=tuple(model.U.controls[j].name for j in idx),
                kind=kind,
                in_set=oi >= 0,
            )
        )
    chattering = any(a.chattering for a in arcs)

    # --- world frame, original units, family ----------------------------------------------
    mu_w = _to_world(cs * chosen_mu, model.shift, dim)
    if normal:
        fam_mu0 = _to_world(cs * mu0, model.shift, dim)
        basis_l = fam_basis
    else:
        fam_mu0 = np.zeros(D)
        basis_l = N
    d = basis_l.shape[0]
    if basis_l.shape[0]:
        B = np.array([_to_world(cs * b, model.shift, dim) for b in basis_l])
        qm, _ = np.linalg.qr(B.T)
        basis_w = qm.T.copy()
    else:
        basis_w = np.zeros((0, D))
    family = Family(fam_mu0, basis_w)

    # --- verdict ---------------------------------------------------------------------------
    res_abs = np.abs(res)
    ri = int(np.argmax(res_abs))
    worst_res = float(res_abs[ri])
    kind_word = "normal (H = 1)" if normal else "abnormal (H = 0, |μ| = 1)"
    uniq = "a unique multiplier" if d == 0 else f"a {d}-dimensional family of multipliers"
    seg_i = model.seg[ri]
    floor_note = (
        f" + rounding floor {_fmt(tol_e - tol)} of the multiplier's size"
        if tol_e - tol > 1e-3 * tol
        else ""
    )
    if foreign:
        ok, reason = False, foreign[0]
    elif worst_res > tol_e:
        ok = False
        shape = f"the {n} segment rows (rank {rank} of {D})"
        reason = (
            f"Lagrange condition fails: no multiplier gives H = 1 on every segment; the best "
            f"fit of {shape} leaves a residual of {_fmt(float(res[ri]))} on segment {seg_i} "
            f"({path.controls[seg_i].name}){abnormal_note}"
        )
    elif margin > tol_e:
        ok = False
        seg_m, name_m, t_m = margin_at
        within = t_m - float(model.t0[mi])
        reason = (
            f"maximum condition fails: control {name_m} has H = {H:g} + {_fmt(margin)} > "
            f"H = {H:g} at time {_fmt(t_m)}, {_fmt(within)} into "
            f"segment {seg_m} ({path.controls[seg_m].name}), with {kind_word} "
            f"{'' if d == 0 else 'best '}multiplier k = {np.round(mu_w[:dim], 4).tolist()}"
            f"{abnormal_note}"
        )
    elif chattering:
        ok = False
        a0 = next(a for a in arcs if a.chattering)
        reason = (
            f"chattering: segment {a0.segment} ({a0.control}) is a singular arc on which "
            f"{' and '.join(a0.tied)} tie with H = {_fmt(H)}; their average {a0.control} is "
            f"not in the control set {model.U.name!r}, so the path is a relaxed extremal whose "
            "time no path of the set attains"
        )
    else:
        ok = True
        sing = ""
        if arcs:
            sing = "; singular arcs: " + ", ".join(
                f"segment {a.segment} ({a.control}: {a.kind}, tied {'/'.join(a.tied)})"
                for a in arcs
            )
        reason = (
            f"{kind_word} extremal with {uniq}: Lagrange residual {_fmt(worst_res)} on "
            f"{n} segment{'s' if n != 1 else ''}, maximum condition holds (margin "
            f"{_fmt(margin)} <= tol {_fmt(tol)}{floor_note}){sing}"
        )
    return Certificate(
        k=mu_w[:dim].copy(),
        c=float(mu_w[2]) if dim == 2 else mu_w[3:].copy(),
        H=H,
        normal=normal,
        unique=d == 0,
        family=family,
        residuals=res.copy(),
        segments=model.seg,
        margin=margin,
        margin_at=margin_at,
        singular_arcs=tuple(arcs),
        chattering=chattering,
        ok=ok,
        reason=reason,
        tol=tol,
        goal=goal,
    )


def value_gradient(path: Path, tol: float = 1e-9) -> Array:
    """``-λ(0)``: the gradient of the optimal time with respect to the start pose.

    Where the value function ``T*`` is differentiable and ``path`` is optimal, HJB gives
    ``λ(t) = -∇T*(q(t))`` (references §0.2 item 3, §2.9), so

    * 2-D: ``∇_p T = -k`` and ``∂_θ T = -(k × p_s + c)``, returned as shape (3,)
      ``(∂T/∂x, ∂T/∂y, ∂T/∂θ)`` of the start ``(x, y, θ)``, goal fixed;
    * 3-D: ``-μ = -(k, J)``, shape (6,), the derivative of ``T`` along a *spatial* (world
      frame) twist perturbation ``ξ`` of the start: ``dT = -⟨μ, ξ⟩ dε``.

    Parameters
    ----------
    path : Path
        An optimal path (the multiplier must be unique and the certificate pass).
    tol : float
        Passed to :func:`certify`.

    Raises
    ------
    DomainError
        If the certificate fails, or the path is abnormal or its multiplier not unique
        (then ``T*`` has no gradient from this path alone).

    Notes
    -----
    This is the gradient of the time *of this extremal's word*; it equals ``∇T*`` only
    away from switching and jump curves (references §2.9).
    """
    cert = path.certificate(tol) if isinstance(path, Path) else certify(path, tol)
    if not cert.ok:
        raise DomainError(f"value_gradient needs a certified path: {cert.reason}")
    if not cert.normal or not cert.unique:
        raise DomainError(
            "value_gradient needs a normal extremal with a unique multiplier; this path "
            f"has {'an abnormal' if not cert.normal else 'a non-unique'} multiplier "
            f"(family of dimension {cert.family.dim})"
        )
    if path.dim == 2:
        k = cert.k
        ps = path.start
        lam3 = float(k[0] * ps[1] - k[1] * ps[0]) + float(cert.c)
        return -np.array([k[0], k[1], lam3])
    return -cert.mu


# ---------------------------------------------------------------------------------------
# Batched certification (planar)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BatchCertificate:
    """Certificates of many planar paths, as arrays of the batch's leading shape ``(...)``.

    Attributes
    ----------
    ok : ndarray of bool, shape (...)
    margin : ndarray, shape (...)
        Largest ``H_u - H`` along each path (closed form), as :attr:`Certificate.margin`.
    residual : ndarray, shape (...)
        Largest absolute Lagrange residual.
    k : ndarray, shape (..., 2)
    c : ndarray, shape (...)
        PMP ``c`` (world frame).
    H : ndarray, shape (...)
        1 (normal) or 0 (abnormal).
    unique : ndarray of bool, shape (...)
    fallback : ndarray of bool, shape (...)
        Paths that the vectorized solver did not handle (active twists not spanning R³:
        fewer than 3 independent segments, so the multiplier is a family or abnormal) and
        that were certified one by one with :func:`certify` instead.
    tol : float
    """

    ok: NDArray[np.bool_]
    margin: Array
    residual: Array
    k: Array
    c: Array
    H: Array
    unique: NDArray[np.bool_]
    fallback: NDArray[np.bool_]
    tol: float


def _det3(a: Array, b: Array, c: Array) -> Array:
    return (
        a[..., 0] * (b[..., 1] * c[..., 2] - b[..., 2] * c[..., 1])
        - a[..., 1] * (b[..., 0] * c[..., 2] - b[..., 2] * c[..., 0])
        + a[..., 2] * (b[..., 0] * c[..., 1] - b[..., 1] * c[..., 0])
    )


def _solve3(M: Array, r: Array) -> tuple[Array, Array]:
    """Solve stacked 3x3 systems ``M x = r`` by Cramer's rule; also return ``det``."""
    c0, c1, c2 = M[..., :, 0], M[..., :, 1], M[..., :, 2]
    det = _det3(c0, c1, c2)
    safe = np.where(det == 0, 1.0, det)
    x = np.stack(
        [_det3(r, c1, c2) / safe, _det3(c0, r, c2) / safe, _det3(c0, c1, r) / safe], axis=-1
    )
    return x, det


def certify_batch(
    batch: PathBatch, tol: float = 1e-9, *, min_duration: float | None = None
) -> BatchCertificate:
    """Certify many paths of one planar system at once (vectorized over paths).

    Parameters
    ----------
    batch : PathBatch
        Planar paths, leading shape ``(...)``, ``K`` slots.
    tol : float
        As :func:`certify`.
    min_duration : float
        As :func:`certify`.

    Returns
    -------
    BatchCertificate

    Raises
    ------
    DimensionMismatchError
        For a spatial batch.
    NonPositiveError
        If ``tol <= 0``.

    Notes
    -----
    Numpy over the path axis: segment-start poses slot by slot, the rows of ``A``, the
    normal equations ``AᵀA μ = Aᵀ1`` solved by Cramer's rule with one step of iterative
    refinement (the residual ``A μ - 1`` itself is then computed exactly from the rows),
    and the closed-form margin of references §2.5 over every (path, slot, control).
    Paths whose active twists do not span R³ (``det AᵀA <= 1e-12 (tr AᵀA)³``) are
    certified one by one with :func:`certify` (which searches families and abnormal
    multipliers) and marked in ``fallback``; for the others the multiplier is unique and
    the verdict is that of :func:`certify`. Singular arcs are not
    reported here; use :func:`certify` on a single path for them.
    """
    if not isinstance(batch, PathBatch):
        raise UnknownControlError(f"batch must be a ksynth.PathBatch, got {batch!r}")
    system = batch.system
    if system.dim != 2:
        raise DimensionMismatchError(
            f"certify_batch handles planar systems; {system.name!r} is {system.dim}-D "
            "(use certify on each path)"
        )
    tol_a = _validate.finite(tol, "tol")
    if tol_a.shape != () or not tol_a > 0:
        raise NonPositiveError(f"tol must be a scalar > 0, got {tol!r}")
    tol = float(tol_a)
    min_dur = (
        tol if min_duration is None else float(_validate.durations(min_duration, "min_duration"))
    )
    lead = batch.shape
    K = batch.controls.shape[-1]
    idx = np.ascontiguousarray(batch.controls).reshape(-1, K)
    dur = np.ascontiguousarray(batch.durations).reshape(-1, K)
    st = np.ascontiguousarray(batch.start).reshape(-1, 3)
    N = idx.shape[0]
    tw_all = np.vstack([system.twists, np.zeros((1, 3))])
    tw = tw_all[idx]  # (N, K, 3); unused slots (-1) get the zero twist
    active = (idx >= 0) & (dur > min_dur)
    # segment-start poses in the frame translated to each start
    X = np.zeros((N, K))
    Y = np.zeros((N, K))
    TH = np.zeros((N, K))
    x = np.zeros(N)
    y = np.zeros(N)
    th = st[:, 2].copy()
    for j in range(K):
        X[:, j], Y[:, j], TH[:, j] = x, y, th
        vx, vy, w = tw[:, j, 0], tw[:, j, 1], tw[:, j, 2]
        t = dur[:, j]
        c, s = np.cos(th), np.sin(th)
        rotj = w != 0
        ws = np.where(rotj, w, 1.0)
        rx = x + c * (-vy / ws) - s * (vx / ws)
        ry = y + s * (-vy / ws) + c * (vx / ws)
        phi = w * t
        cp, sp = np.cos(phi), np.sin(phi)
        dx, dy = x - rx, y - ry
        x = np.where(rotj, rx + cp * dx - sp * dy, x + t * (c * vx - s * vy))
        y = np.where(rotj, ry + sp * dx + cp * dy, y + t * (s * vx + c * vy))
        th = th + phi
    cth, sth = np.cos(TH), np.sin(TH)
    vx, vy, w = tw[..., 0], tw[..., 1], tw[..., 2]
    vwx = cth * vx - sth * vy
    vwy = sth * vx + cth * vy
    rows = np.stack([vwx + w * Y, vwy - w * X, w], axis=-1) * active[..., None]
    # normal equations + one refinement step
    M = np.einsum("nki,nkj->nij", rows, rows)
    act_f = active.astype(np.float64)
    rhs = np.einsum("nki,nk->ni", rows, act_f)
    mu, det = _solve3(M, rhs)
    r1 = act_f - np.einsum("nki,ni->nk", rows, mu)
    d_mu, _ = _solve3(M, np.einsum("nki,nk->ni", rows, r1))
    mu = mu + d_mu
    scale = np.einsum("nii->n", M)
    good = np.abs(det) > 1e-12 * np.maximum(scale, 1e-300) ** 3
    res = (np.einsum("nki,ni->nk", rows, mu) - 1.0) * act_f
    residual = np.abs(res).max(axis=1)
    # closed-form margin over every (path, slot, control)
    k1, k2, cc = mu[:, 0][:, None, None], mu[:, 1][:, None, None], mu[:, 2][:, None, None]
    Uw = system.twists
    vxU, vyU, wU = Uw[:, 0], Uw[:, 1], Uw[:, 2]
    C3, S3 = cth[..., None], sth[..., None]
    X3, Y3 = X[..., None], Y[..., None]
    lx = C3 * vxU - S3 * vyU + wU * Y3
    ly = S3 * vxU + C3 * vyU - wU * X3
    H0 = k1 * lx + k2 * ly + cc * wU  # H of every control at every slot start
    rot = (w != 0)[..., None]
    ws = np.where(w != 0, w, 1.0)
    rbx, rby = -vy / ws, vx / ws
    RX = (X + cth * rbx - sth * rby)[..., None]
    RY = (Y + sth * rbx + cth * rby)[..., None]
    sig = np.sign(w)[..., None]
    # rotation slot: C = ω'(k × r + c), A = k·w, B = -σ k × w with w = lin - ω' J(r)
    Crot = wU * (k1 * RY - k2 * RX + cc)
    wx = lx - wU * RY
    wy = ly + wU * RX
    Arot = k1 * wx + k2 * wy
    Brot = -sig * (k1 * wy - k2 * wx)
    # translation slot: C = H0, slope = ω' (k × V)
    Btr = wU * (k1 * vwy[..., None] - k2 * vwx[..., None])
    span = np.where(w != 0, np.abs(w) * dur, dur)[..., None] * np.ones_like(H0)
    Cm = np.where(rot, Crot, H0)
    Am = np.where(rot, Arot, 0.0)
    Bm = np.where(rot, Brot, Btr)
    Rm = rot & np.ones_like(H0, dtype=bool)
    cS, sS = np.cos(span), np.sin(span)
    v_end = np.where(Rm, Cm + Am * cS + Bm * sS, Cm + Bm * span)
    v_beg = Cm + Am
    ss = np.mod(np.arctan2(Bm, Am), _TWO_PI)
    v_in = np.where(Rm & ((ss <= span) | (span >= _TWO_PI)), Cm + np.hypot(Am, Bm), -np.inf)
    vmax = np.maximum(np.maximum(v_beg, v_end), v_in)
    vmax = np.where(active[..., None], vmax, -np.inf)
    margin = vmax.max(axis=(1, 2)) - 1.0
    ok = good & (residual <= tol) & (margin <= tol)
    kx = mu[:, 0]
    ky = mu[:, 1]
    c_w = mu[:, 2] - (kx * st[:, 1] - ky * st[:, 0])
    H = np.ones(N)
    unique = good.copy()
    # Paths whose twists span R³ have a unique multiplier: the scalar certificate would
    # reach the same verdict, so only the rank-deficient ones go through it.
    fallback = ~good
    margin = np.where(good, margin, np.nan)
    k_out = np.stack([kx, ky], axis=-1)
    for i in np.flatnonzero(fallback):
        cert = certify(batch.path(_unflat(int(i), lead)), tol, min_duration=min_dur)
        ok[i] = cert.ok
        margin[i] = cert.margin
        residual[i] = cert.residual
        k_out[i] = cert.k
        c_w[i] = float(cert.c)
        H[i] = cert.H
        unique[i] = cert.unique
    return BatchCertificate(
        ok=ok.reshape(lead),
        margin=margin.reshape(lead),
        residual=residual.reshape(lead),
        k=k_out.reshape((*lead, 2)),
        c=c_w.reshape(lead),
        H=H.reshape(lead),
        unique=unique.reshape(lead),
        fallback=fallback.reshape(lead),
        tol=tol,
    )


def _unflat(i: int, lead: tuple[int, ...]) -> Any:
    if not lead:
        return ()
    return tuple(int(v) for v in np.unravel_index(i, lead)) if len(lead) > 1 else i
