"""The seed paper's 10-step switching-curve test, implemented as written.

Wang & Li, *Finding Control Synthesis for Kinematic Shortest Paths*, §6 (end), steps 1–10,
for planar systems and, as the paper states it for 3-D (Eqs. nc_generic, grad_k,
joint_deltas with ``k, c ∈ R³``), for spatial ones. The procedure assumes the start lies on a switching curve between two first controls
``u_i``, ``u_j`` with the last control ``u_k``, solves for a multiplier from the three
Lagrange conditions, and tests whether some ``Δk`` raises every control moment.

**It does not discriminate** (references §5.5, §7 items 16–20): on the Dubins θ = 0 slice
the triple (first L, first R, last R) has determinant ``-2x``, so step 2 succeeds at every
``x ≠ 0`` with ``k = (1, y/x)``, ``c = 0``; and the three moments always lie in an open
half-plane, so step 6 always finds a raising ``Δk``. The paper's own arithmetic is
reproduced here (``k = (1, 0.8, 0)`` at ``(0.5, 0.4, 0)``, ``β = -7/3 α``), but the verdicts
are not those the paper states, and the multiplier is not that of the optimal path. Use
:func:`ksynth.classify` for the correct answer.

In 3-D it discriminates even less: three Lagrange rows ``(m, ω) · (k, c) = 1`` in six
unknowns leave a family of dimension ``6 − rank`` (at least 3), so step 3 rejects only
where the rows are dependent and inconsistent; and three moments in ``R³`` that are
linearly independent always admit a raising ``Δk`` (``M Δk = 1`` has a solution), so step 6
answers "inside a region" at every generic pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import DomainError, UnknownControlError

Array = NDArray[np.float64]

__all__ = ["SeedProcedure", "seed_procedure"]


@dataclass(frozen=True)
class SeedProcedure:
    """Every intermediate value of the seed paper's 10-step procedure.

    Shapes are given as planar / spatial (3-D) where they differ.

    Attributes
    ----------
    pose, goal : ndarray, shape (3,) / (4, 4)
        Start ``q`` and goal ``g``.
    controls : tuple of str
        ``(u_i, u_j, u_k)``: the two switching first controls and the last control.
    moments : ndarray, shape (3, 2) / (3, 3)
        Control moments ``ω̂ × (g − r)`` (rotations; ``r`` the rotation centre, in 3-D any
        point of the world axis) or world velocities (translations); ``u_i`` and ``u_j`` at
        the start, ``u_k`` at the goal (seed Eq. grad_k: these are also ``∇_k h``), world
        frame.
    omegas : ndarray, shape (3,) / (3, 3)
        The rates ``ω`` (planar) or world angular velocities ``ω̂`` (3-D; ``u_k``'s at the
        goal), zero for translations.
    matrix : ndarray, shape (3, 3) / (3, 6)
        Step 2's system (seed Eq. nc_generic with ``H = 1``), rows ``(moment, ω)``,
        unknowns ``(k1, k2, c)`` / ``(k, c)`` with ``k, c ∈ R³``, right side 1.
    det : float
        Planar: the determinant of ``matrix``. 3-D: the product of its three singular
        values (the volume the rows span, ``≥ 0``; 0 when they are dependent).
    feasible : bool
        Step 3: whether the system has a solution (planar: a unique one; 3-D: any, the
        rows' rank equal to the rank with the right side appended).
    k : ndarray, shape (2,) / (3,), or None
    c : float / ndarray of shape (3,), or None
        The Lagrange multiplier of step 2 (with the goal at the origin, also PMP's ``c``;
        3-D: the seed paper's Lagrange ``c``, ``J = c + g × k``). In 3-D the solution is
        not unique (see ``null_space``): the least-norm one, ``pinv(matrix) · 1``.
    raising_dk : ndarray, shape (2,) / (3,), or None
        Step 6: a unit ``Δk`` with ``Δk · m > 0`` for all three moments, when one exists
        (an exact test: the open half-plane test in 2-D; in 3-D ``M Δk = 1`` for
        independent moments, the half-plane test in their plane for coplanar ones).
    verdict : str
        ``"not on a switching curve"`` (step 3), ``"inside a region"`` (step 7) or
        ``"potentially on a switching curve"`` (steps 8–10).
    beta_over_alpha : float or None
        Step 8: with ``Δk = α m_i + β m_j`` and ``Δk · m_k = 0``, the ratio ``β/α``.
    joint_deltas : tuple (a of shape (2,) / (3,), b) or None
        Step 9: seed Eq. joint_deltas ``Δ · a = b`` with ``a = (k + Δk) × (ω̂_i - ω̂_j)`` and
        ``b = Δk · (m_i - m_j)``, for the unit ``Δk`` of step 8.
    delta_direction : ndarray, shape (2,) / (2, 3), or None
        Step 10: the direction of the line of feasible ``Δ`` (planar); in 3-D the feasible
        ``Δ`` form a plane, and this is an orthonormal basis (rows) of its directions
        (``⟂ a``).
    steps : tuple of (int, str)
        A readable log, one entry per step reached.
    rank : int or None
        The numerical rank of ``matrix`` (singular values above ``1e-12`` of the largest).
    null_space : ndarray, shape (d, 3) / (d, 6), or None
        An orthonormal basis (rows) of the null space of ``matrix``: every ``(k, c)`` of
        the form ``(k, c) + zᵀ null_space`` also solves step 2. In 3-D ``d = 6 − rank ≥ 3``.
    """

    pose: Array
    goal: Array
    controls: tuple[str, str, str]
    moments: Array = field(repr=False)
    omegas: Array = field(repr=False)
    matrix: Array = field(repr=False)
    det: float
    feasible: bool
    k: Array | None
    c: float | Array | None
    raising_dk: Array | None
    verdict: str
    beta_over_alpha: float | None = None
    joint_deltas: tuple[Array, float] | None = field(default=None, repr=False)
    delta_direction: Array | None = None
    steps: tuple[tuple[int, str], ...] = field(default=(), repr=False)
    rank: int | None = None
    null_space: Array | None = field(default=None, repr=False)


def _moment(system: System, name: str, pose: Array, goal: Array) -> tuple[Array, float]:
    from ..pmp import moment

    c = system[name]
    return np.asarray(moment(c, pose, goal), dtype=float), float(c.twist[2])


def _t(v: Array) -> str:
    return "(" + ", ".join(f"{float(x):.12g}" for x in np.asarray(v).ravel()) + ")"


def _steps_3_to_7(
    steps: list[tuple[int, str]], names: tuple[str, str, str], ms: Array, dk: Array | None
) -> tuple[Array | None, str]:
    """Log steps 3–7 (a feasible k; the Δk basis; the raising test's result ``dk``) and
    return ``(dk, verdict)``; shared by the planar and the spatial procedure."""
    ui, uj, uk = names
    mi, mj, mk = ms
    steps.append((3, "a feasible k exists: test further"))
    steps.append((4, f"Δk basis from ∇_k h: {ui} {_t(mi)}, {uj} {_t(mj)}, {uk} {_t(mk)}"))
    steps.append((5, "Δk = Σ α_i ∇_k h(u_i)"))
    if dk is not None:
        steps.append((6, f"Δk = {_t(dk)} raises every control moment"))
        steps.append((7, "not on a switching curve: inside a control synthesis region"))
        return dk, "inside a region"
    steps.append((6, "no Δk raises every control moment"))
    return None, "potentially on a switching curve"


def _raising(ms: Array) -> Array | None:
    """A unit ``d`` with ``d·m > 0`` for every row of ``ms``, or None (exact 2-D test).

    Such a ``d`` exists iff the nonzero moments lie in an open half-plane: sort their
    angles; the largest circular gap must exceed π; ``d`` is normal to the gap's bisector.
    """
    if np.any(np.linalg.norm(ms, axis=1) == 0):
        return None  # a zero moment cannot be raised (seed §6: R centre at the goal)
    ang = np.sort(np.arctan2(ms[:, 1], ms[:, 0]))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))
    g = int(np.argmax(gaps))
    if gaps[g] <= np.pi + 1e-12:
        return None
    mid = ang[g] + 0.5 * gaps[g] + np.pi  # opposite the gap's middle: inside the cone
    d = np.array([np.cos(mid), np.sin(mid)])
    return d if np.all(ms @ d > 0) else None


def _rank_null(a: Array) -> tuple[int, Array]:
    """Numerical rank of ``a`` (singular values above ``1e-12`` of the largest) and an
    orthonormal basis (rows) of its null space."""
    _, sv, vt = np.linalg.svd(a)
    rank = int(np.sum(sv > 1e-12 * max(float(sv[0]), 1e-300))) if sv.size else 0
    return rank, vt[rank:].copy()


def _raising_3d(ms: Array) -> Array | None:
    """A unit ``d ∈ R³`` with ``d·m > 0`` for every row of ``ms`` (3, 3), or None (exact).

    By Gordan's theorem no such ``d`` exists iff some ``y ≥ 0, y ≠ 0`` has ``yᵀ ms = 0``.
    Independent moments (rank 3): ``ms d = 1`` has a solution, so ``d`` always exists.
    Coplanar ones (rank 2): ``d`` may be taken in their plane, where the planar half-plane
    test decides. Parallel ones (rank 1): all must point the same way. A zero moment
    cannot be raised.
    """
    if np.any(np.linalg.norm(ms, axis=1) == 0):
        return None
    _, sv, vt = np.linalg.svd(ms)
    rank = int(np.sum(sv > 1e-12 * float(sv[0])))
    if rank == 3:
        d = np.linalg.solve(ms, np.ones(3))
    elif rank == 2:
        d2 = _raising(ms @ vt[:2].T)  # coordinates in the moments' plane
        if d2 is None:
            return None
        d = d2 @ vt[:2]
    else:
        d = vt[0] if ms[0] @ vt[0] > 0 else -vt[0]
    out: Array = np.asarray(d / np.linalg.norm(d), dtype=np.float64)
    return out if np.all(ms @ out > 0) else None


def _seed_3d(
    system: System, pose: ArrayLike, goal: ArrayLike | None, controls: tuple[str, str, str]
) -> SeedProcedure:
    """The 10 steps with ``k, c ∈ R³`` (seed Eqs. nc_generic, grad_k, joint_deltas)."""
    from ..pmp import moment
    from ..spatial_search import spatial_query

    query = spatial_query(system, pose, np.eye(4) if goal is None else goal,
                          names=("pose", "goal"))  # fmt: skip
    q, g = query.start, query.goal
    steps: list[tuple[int, str]] = []
    ui, uj, uk = controls
    steps.append((1, f"assume q = {_t(q[:3, 3])} (position) is on a switching curve between "
                     f"{ui} and {uj}, last control {uk}"))  # fmt: skip
    ms = np.stack([
        np.asarray(moment(system[ui], q, g), dtype=float),
        np.asarray(moment(system[uj], q, g), dtype=float),
        np.asarray(moment(system[uk], g, g), dtype=float),  # the last control acts at the goal
    ]) + 0.0  # fmt: skip
    om = np.stack([q[:3, :3] @ np.asarray(system[ui].twist[3:], float),
                   q[:3, :3] @ np.asarray(system[uj].twist[3:], float),
                   g[:3, :3] @ np.asarray(system[uk].twist[3:], float)]) + 0.0  # fmt: skip
    a = np.column_stack([ms, om])
    sv = np.linalg.svd(a, compute_uv=False)
    det = float(np.prod(sv))
    rank, null = _rank_null(a)
    sol = np.linalg.pinv(a) @ np.ones(3)
    res = float(np.abs(a @ sol - 1.0).max())
    feasible = res <= 1e-9
    if not feasible:
        steps.append((2, f"no (k, c): the rows have rank {rank} and the system is inconsistent "
                         f"(least-squares residual {res:.3g})"))  # fmt: skip
        steps.append((3, "no feasible k: not on a switching curve"))
        return SeedProcedure(q, g, controls, ms, om, a, det, False, None, None, None,
                             "not on a switching curve", steps=tuple(steps), rank=rank,
                             null_space=null)  # fmt: skip
    k = sol[:3] + 0.0
    cval = sol[3:] + 0.0
    steps.append((2, f"k·m + ω̂·c = 1 for all three, rank {rank}: a {6 - rank}-dimensional "
                     f"family; least-norm k = {_t(k)}, c = {_t(cval)}"))  # fmt: skip
    mi, mj, mk = ms
    dk, verdict = _steps_3_to_7(steps, (ui, uj, uk), ms, _raising_3d(ms))
    den = float(mj @ mk)
    # m_j ⟂ m_k (to rounding): no Δk in span(m_i, m_j) keeps Δk·m_k = 0 but m_j itself
    orth = abs(den) <= 1e-12 * float(np.linalg.norm(mj) * np.linalg.norm(mk))
    beta = None if orth else -float(mi @ mk) / den
    jd = None
    ddir = None
    if beta is not None:
        steps.append((8, f"Δk = α m_{ui} + β m_{uj} with Δk·m_{uk} = 0: β = {beta:.12g} α"))
        d = mi + beta * mj
        nd = float(np.linalg.norm(d))
        if nd > 0:
            d = d / nd
            aa = np.cross(k + d, om[0] - om[1]) + 0.0  # (k + Δk) × (ω̂_i - ω̂_j)
            bb = float(d @ (mi - mj))
            jd = (aa, bb)
            steps.append((9, f"Eq. joint_deltas: Δ·{_t(aa)} = {bb:.12g}"))
            if np.linalg.norm(aa) > 0:
                ddir = np.linalg.svd(aa[None, :])[2][1:].copy()  # rows spanning a⟂
                steps.append((10, f"Δ in the plane spanned by {_t(ddir[0])} and "
                                  f"{_t(ddir[1])} keeps all three dot products"))  # fmt: skip
    return SeedProcedure(q, g, controls, ms, om, a, det, True, k, cval, dk, verdict,
                         beta, jd, ddir, tuple(steps), rank, null)  # fmt: skip


def seed_procedure(
    system: System,
    pose: ArrayLike,
    goal: ArrayLike | None = None,
    controls: tuple[str, str, str] = ("L", "R", "R"),
) -> SeedProcedure:
    """Run the seed paper's 10-step procedure at ``pose`` (seed paper §6), as written.

    Parameters
    ----------
    system : System
        A planar or a spatial system.
    pose : array_like, shape (3,); or (4, 4) or an ``(R, p)`` pair (3-D)
        The configuration tested (the start; the paper's slice has the goal at the origin).
        Spatial poses are taken as :func:`ksynth.shortest_path` takes them
        (:func:`ksynth.se3.pose` builds one).
    goal : array_like, optional
        Default: the origin ``(0, 0, 0)`` (planar) or the identity (3-D).
    controls : (str, str, str)
        ``(u_i, u_j, u_k)``: the two first controls assumed to switch and the last control;
        the paper's Dubins example uses ``("L", "R", "R")`` (LSR against RSR).

    Returns
    -------
    SeedProcedure

    Raises
    ------
    UnknownControlError
        If a name of ``controls`` is not a control of ``system``.
    DomainError
        If ``controls`` is not three names.
    ShapeError, NonFiniteError, DimensionMismatchError, DomainError
        If ``pose`` or ``goal`` is not a finite pose of the system's dimension (3-D: a
        rotation block that is not a rotation, a last row other than ``(0, 0, 0, 1)``).

    Notes
    -----
    **3-D** (the paper's Eqs. nc_generic, grad_k, delta_relation and joint_deltas with
    ``k, c ∈ R³``): step 2 is three equations ``k · m + ω̂ · c = 1`` in six unknowns.
    With independent rows (rank 3, the generic case) they are always solvable and leave a
    3-dimensional family of ``(k, c)``: step 3 never rejects. The code reports the rank,
    the null space and the least-norm solution, and runs steps 8–10 with that ``k``. In a
    planar control set written in 3-D (every ``ω̂ ∥ z``, moments in the ``xy`` plane) the
    columns ``k_z, c_x, c_y`` vanish, so the least-norm solution is the planar one,
    ``(k1, k2, 0)`` and ``c = (0, 0, c)``. Step 6 (some ``Δk`` with ``Δk · m > 0`` for all
    three moments) is exact: three independent moments always admit one (``M Δk = 1``),
    coplanar ones get the planar half-plane test in their plane. Step 10's feasible ``Δ``
    form a plane (``Δ · a = b``), whose two directions are returned.

    Examples
    --------
    >>> from ksynth import seed_procedure, systems
    >>> r = seed_procedure(systems.dubins(), (0.5, 0.4, 0.0))
    >>> r.k.round(12).tolist(), r.c, r.moments[:2].round(12).tolist()
    ([1.0, 0.8], 0.0, [[1.4, -0.5], [0.6, 0.5]])
    >>> r.verdict, round(r.beta_over_alpha, 12)
    ('inside a region', -2.333333333333)

    In 3-D (the airplane's yaw ``L``, pitch ``U`` at the start, yaw ``R`` at the goal):

    >>> import numpy as np
    >>> from ksynth import se3
    >>> q = se3.pose(1.0, 2.0, 0.5, yaw=np.pi / 2)
    >>> r3 = seed_procedure(systems.airplane(), q, controls=("L", "U", "R"))
    >>> r3.moments.round(12).tolist(), r3.rank, r3.null_space.shape
    ([[2.0, 0.0, 0.0], [0.0, 1.5, -2.0], [1.0, 0.0, 0.0]], 3, (3, 6))
    >>> (r3.k * 29).round(9).tolist(), r3.verdict
    ([19.333333333, 6.0, -8.0], 'inside a region')
    """
    if not isinstance(system, System):
        raise UnknownControlError(f"system must be a ksynth.System, got {system!r}")
    if (
        isinstance(controls, str)
        or not isinstance(controls, tuple | list)
        or len(controls) != 3
        or not all(isinstance(n, str) for n in controls)
    ):
        raise DomainError(f"controls must be three control names (u_i, u_j, u_k), got {controls!r}")
    for n in controls:
        if n not in system.names:
            raise UnknownControlError(
                f"controls: {n!r} is not a control of system {system.name!r} "
                f"(controls {', '.join(system.names)})"
            )
    controls = (str(controls[0]), str(controls[1]), str(controls[2]))
    if system.dim == 3:
        return _seed_3d(system, pose, goal, controls)
    q = _validate.finite(pose, "pose", (3,))
    g = _validate.finite((0.0, 0.0, 0.0) if goal is None else goal, "goal", (3,))
    if q.shape != (3,) or g.shape != (3,):
        raise _validate.ShapeError("pose and goal must each be one pose of shape (3,)")
    steps: list[tuple[int, str]] = []
    ui, uj, uk = controls
    steps.append((1, f"assume q = {_t(q)} is on a switching curve between {ui} and {uj}, "
                     f"last control {uk}"))  # fmt: skip
    mi, wi = _moment(system, ui, q, g)
    mj, wj = _moment(system, uj, q, g)
    mk, wk = _moment(system, uk, g, g)  # the last control acts at the goal
    ms = np.stack([mi, mj, mk])
    om = np.array([wi, wj, wk])
    a = np.column_stack([ms, om])
    det = float(np.linalg.det(a))
    scale = float(np.prod(np.linalg.norm(a, axis=1)))
    feasible = abs(det) > 1e-12 * max(scale, 1e-300)
    rank, null = _rank_null(a)
    k: Array | None = None
    cval: float | None = None
    if feasible:
        sol = np.linalg.solve(a, np.ones(3))
        k, cval = sol[:2] + 0.0, float(sol[2]) + 0.0
        steps.append(
            (2, f"k·m + ω c = 1 for all three: k = {_t(k)}, c = {cval:.12g} (det {det:.6g})")
        )
    else:
        steps.append((2, f"no unique k: the 3×3 system is singular (det {det:.3g})"))
        steps.append((3, "no feasible k: not on a switching curve"))
        return SeedProcedure(q, g, controls, ms, om, a, det, False, None, None, None,
                             "not on a switching curve", steps=tuple(steps), rank=rank,
                             null_space=null)  # fmt: skip
    dk, verdict = _steps_3_to_7(steps, (ui, uj, uk), ms, _raising(ms))
    # Steps 8–10 are computed in both cases, so every intermediate value is reported.
    den = float(mj @ mk)
    beta = -float(mi @ mk) / den if den != 0 else None
    jd = None
    ddir = None
    if beta is not None:
        steps.append((8, f"Δk = α m_{ui} + β m_{uj} with Δk·m_{uk} = 0: β = {beta:.12g} α"))
        d = mi + beta * mj
        d = d / np.linalg.norm(d)
        kp = k + d
        dw = wi - wj  # ω̂_i - ω̂_j along z
        aa = dw * np.array([kp[1], -kp[0]])  # (k + Δk) × (ω̂_i - ω̂_j)
        bb = float(d @ (mi - mj))
        jd = (aa, bb)
        steps.append((9, f"Eq. joint_deltas: Δ·{_t(aa)} = {bb:.12g}"))
        if np.linalg.norm(aa) > 0:
            ddir = np.array([-aa[1], aa[0]]) / np.linalg.norm(aa)
            steps.append((10, f"Δ along {_t(ddir)} keeps all three dot products"))
    return SeedProcedure(q, g, controls, ms, om, a, det, True, k, cval, dk, verdict,
                         beta, jd, ddir, tuple(steps), rank, null)  # fmt: skip
