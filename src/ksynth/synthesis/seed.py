"""The seed paper's 10-step switching-curve test, implemented as written.

Wang & Li, *Finding Control Synthesis for Kinematic Shortest Paths*, §6 (end), steps 1–10.
The procedure assumes the start lies on a switching curve between two first controls
``u_i``, ``u_j`` with the last control ``u_k``, solves for a multiplier from the three
Lagrange conditions, and tests whether some ``Δk`` raises every control moment.

**It does not discriminate** (references §5.5, §7 items 16–20): on the Dubins θ = 0 slice
the triple (first L, first R, last R) has determinant ``-2x``, so step 2 succeeds at every
``x ≠ 0`` with ``k = (1, y/x)``, ``c = 0``; and the three moments always lie in an open
half-plane, so step 6 always finds a raising ``Δk``. The paper's own arithmetic is
reproduced here (``k = (1, 0.8, 0)`` at ``(0.5, 0.4, 0)``, ``β = -7/3 α``), but the verdicts
are not those the paper states, and the multiplier is not that of the optimal path. Use
:func:`ksynth.classify` for the correct answer.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import DimensionMismatchError, UnknownControlError

Array = NDArray[np.float64]

__all__ = ["SeedProcedure", "seed_procedure"]


@dataclass(frozen=True)
class SeedProcedure:
    """Every intermediate value of the seed paper's 10-step procedure.

    Attributes
    ----------
    pose, goal : ndarray, shape (3,)
        Start ``q`` and goal ``g``.
    controls : tuple of str
        ``(u_i, u_j, u_k)``: the two switching first controls and the last control.
    moments : ndarray, shape (3, 2)
        Control moments ``ω̂ × r g`` (rotations) or velocities (translations); ``u_i`` and
        ``u_j`` at the start, ``u_k`` at the goal (seed Eq. grad_k: these are also ``∇_k h``).
    omegas : ndarray, shape (3,)
    matrix : ndarray, shape (3, 3)
        Step 2's system, rows ``(moment, ω)``, unknowns ``(k1, k2, c)``, right side 1.
    det : float
    feasible : bool
        Step 3: whether the system has a solution.
    k : ndarray, shape (2,) or None
    c : float or None
        The Lagrange multiplier of step 2 (with the goal at the origin, also PMP's ``c``).
    raising_dk : ndarray, shape (2,) or None
        Step 6: a ``Δk`` with ``Δk · m > 0`` for all three moments, when one exists.
    verdict : str
        ``"not on a switching curve"`` (step 3), ``"inside a region"`` (step 7) or
        ``"potentially on a switching curve"`` (steps 8–10).
    beta_over_alpha : float or None
        Step 8: with ``Δk = α m_i + β m_j`` and ``Δk · m_k = 0``, the ratio ``β/α``.
    joint_deltas : tuple (a (2,), b) or None
        Step 9: seed Eq. joint_deltas ``Δ · a = b`` with ``a = (k + Δk) × (ω̂_i - ω̂_j)`` and
        ``b = Δk · (m_i - m_j)``, for the unit ``Δk`` of step 8.
    delta_direction : ndarray, shape (2,) or None
        Step 10: the direction of the line of feasible ``Δ``.
    steps : tuple of (int, str)
        A readable log, one entry per step reached.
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
    c: float | None
    raising_dk: Array | None
    verdict: str
    beta_over_alpha: float | None = None
    joint_deltas: tuple[Array, float] | None = field(default=None, repr=False)
    delta_direction: Array | None = None
    steps: tuple[tuple[int, str], ...] = field(default=(), repr=False)


def _moment(system: System, name: str, pose: Array, goal: Array) -> tuple[Array, float]:
    from ..pmp import moment

    c = system[name]
    return np.asarray(moment(c, pose, goal), dtype=float), float(c.twist[2])


def _t(v: Array) -> str:
    return "(" + ", ".join(f"{float(x):.12g}" for x in np.asarray(v).ravel()) + ")"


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


def seed_procedure(
    system: System,
    pose: ArrayLike,
    goal: ArrayLike = (0.0, 0.0, 0.0),
    controls: tuple[str, str, str] = ("L", "R", "R"),
) -> SeedProcedure:
    """Run the seed paper's 10-step procedure at ``pose`` (seed paper §6), as written.

    Parameters
    ----------
    system : System
        A planar system.
    pose : array_like, shape (3,)
        The configuration tested (the start; the paper's slice has the goal at the origin).
    goal : array_like, shape (3,)
    controls : (str, str, str)
        ``(u_i, u_j, u_k)``: the two first controls assumed to switch and the last control;
        the paper's Dubins example uses ``("L", "R", "R")`` (LSR against RSR).

    Returns
    -------
    SeedProcedure

    Examples
    --------
    >>> from ksynth import seed_procedure, systems
    >>> r = seed_procedure(systems.dubins(), (0.5, 0.4, 0.0))
    >>> r.k.round(12).tolist(), r.c, r.moments[:2].round(12).tolist()
    ([1.0, 0.8], 0.0, [[1.4, -0.5], [0.6, 0.5]])
    >>> r.verdict, round(r.beta_over_alpha, 12)
    ('inside a region', -2.333333333333)
    """
    if system.dim != 2:
        raise DimensionMismatchError(
            "seed_procedure is the paper's planar procedure; system is 3-D"
        )
    q = _validate.finite(pose, "pose", (3,))
    g = _validate.finite(goal, "goal", (3,))
    if q.shape != (3,) or g.shape != (3,):
        raise _validate.ShapeError("pose and goal must each be one pose of shape (3,)")
    for n in controls:
        if n not in system.names:
            raise UnknownControlError(f"control {n!r} is not in system {system.name!r}")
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
                             "not on a switching curve", steps=tuple(steps))  # fmt: skip
    steps.append((3, "a feasible k exists: test further"))
    steps.append((4, f"Δk basis from ∇_k h: {ui} {_t(mi)}, {uj} {_t(mj)}, {uk} {_t(mk)}"))
    steps.append((5, "Δk = Σ α_i ∇_k h(u_i)"))
    dk = _raising(ms)
    if dk is not None:
        steps.append((6, f"Δk = {_t(dk)} raises every control moment"))
        steps.append((7, "not on a switching curve: inside a control synthesis region"))
        verdict = "inside a region"
    else:
        steps.append((6, "no Δk raises every control moment"))
        verdict = "potentially on a switching curve"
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
                         beta, jd, ddir, tuple(steps))  # fmt: skip
