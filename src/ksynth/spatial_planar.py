"""Spatial control sets that move the body in parallel planes, reduced to a planar system.

If every rotation axis of a spatial control set is parallel to one body direction ``n``
and every linear velocity is perpendicular to it, each control keeps every body point in
its plane perpendicular to ``n``: the body moves in parallel planes, and its reachable set
from a start is the 3-dimensional orbit ``{start · embed(x, y, θ)}`` (Sussmann 1973; the
Lie algebra the controls generate is se(2) written in the basis ``(e1, e2, n)``). The
time-optimal problem on that orbit *is* a planar one: the planar control of ``u`` is
``(v_u · e1, v_u · e2, ω_u · n)``, and the spatial path of a planar answer uses the same
controls for the same durations. So ``ksynth.shortest_path`` solves such a set with the
planar closed form (exact) or the planar search (whose bounds ``docs/generic_search.md``
states; the spatial word search has weaker ones: ``docs/spatial_search.md``, "Planar
sets"), and reports a goal off the
start's plane as unreachable instead of failing a search.

The detection is to rounding: axes parallel and velocities perpendicular to ``1e-13`` of
the twists' size. A set tilted by more than that has a 6-dimensional orbit and is left to
the spatial search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .controls import Control, PerSystem, System

Array = NDArray[np.float64]

__all__ = ["PlanarReduction", "planar_reduction"]

#: Relative tolerance of the detection (to rounding of the twists).
PLANAR_TOL = 1e-13
#: Relative tolerance on a goal's distance from the start's plane and its tilt.
GOAL_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class PlanarReduction:
    """A spatial control set written as a planar one.

    Attributes
    ----------
    system : System
        The spatial system (controls ``(vx, vy, vz, wx, wy, wz)``, body frame).
    planar : System
        The planar system, same control names in the same order, twists
        ``(v · e1, v · e2, ω · n)``.
    basis : ndarray, shape (3, 3)
        Columns ``e1, e2, n``: a right-handed orthonormal body basis, ``n`` the common
        direction of the rotation axes.
    """

    system: System
    planar: System
    basis: Array

    @property
    def normal(self) -> Array:
        """The body direction ``n`` of the rotation axes, shape (3,)."""
        return self.basis[:, 2].copy()

    def planar_goal(self, start: Array, goal: Array) -> tuple[float, float, float] | None:
        """The goal as a planar pose ``(x, y, θ)`` relative to the start, or ``None``.

        Parameters
        ----------
        start, goal : ndarray, shape (4, 4)
            Checked homogeneous poses.

        Returns
        -------
        tuple of float or None
            ``(x, y, θ)`` with ``start⁻¹ · goal = embed(x, y, θ)`` in the body basis;
            ``None`` where the goal is off the start's plane (distance along ``n`` over
            ``1e-12 (1 + |Δp|)``) or tilted (``R n ≠ n`` by over ``1e-12``), i.e. off
            the start's orbit.
        """
        if np.array_equal(start, goal):
            return 0.0, 0.0, 0.0  # exactly: the rounding of start⁻¹ · goal is no heading
        R_rel, p_rel = _relative(start, goal)
        E = self.basis
        M = E.T @ R_rel @ E
        d = E.T @ p_rel
        th = math.atan2(float(M[1, 0]), float(M[0, 0]))
        c, s = math.cos(th), math.sin(th)
        tilt = float(np.abs(M - np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])).max())
        off = abs(float(d[2])) / (1.0 + float(np.abs(d).max()))
        if tilt > GOAL_TOL or off > GOAL_TOL:
            return None
        return float(d[0]), float(d[1]), th

    def lift(self, control: Control) -> Control:
        """The spatial control of a planar one (any planar control, e.g. a relaxed average)."""
        vx, vy, w = (float(a) for a in control.twist)
        E = self.basis
        v = E @ np.array([vx, vy, 0.0])
        om = E @ np.array([0.0, 0.0, w])
        return Control(control.name, (*v.tolist(), *om.tolist()))

    def off_plane(self, start: Array, goal: Array) -> str:
        """Why :meth:`planar_goal` rejected ``goal``, in words (for the error message)."""
        R_rel, p_rel = _relative(start, goal)
        E = self.basis
        d = E.T @ p_rel
        n_goal = R_rel @ E[:, 2]
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(n_goal @ E[:, 2])))))
        return (
            f"the goal lies {abs(float(d[2])):.6g} off the start's plane along the body "
            f"axis n = {np.round(E[:, 2], 12).tolist()} and its n is tilted by {tilt:.6g}°"
        )


def _relative(start: Array, goal: Array) -> tuple[Array, Array]:
    """``start⁻¹ · goal`` as ``(R, p)``, by the rigid inverse (no linear solve)."""
    Rs = start[:3, :3]
    return Rs.T @ goal[:3, :3], Rs.T @ (goal[:3, 3] - start[:3, 3])


def planar_reduction(system: System) -> PlanarReduction | None:
    """The planar reduction of a spatial system, or ``None`` if it has none.

    Parameters
    ----------
    system : System
        A spatial system (``system.dim == 3``).

    Returns
    -------
    PlanarReduction or None
        Where every rotation axis is parallel to one body direction ``n`` and every linear
        velocity (of the body origin) perpendicular to it, to ``1e-13`` of the twists'
        size; ``None`` otherwise (no rotation, or axes in several directions, or a
        velocity along ``n``). Cached per System object.

    Examples
    --------
    >>> from ksynth import Control, System, systems
    >>> car3d = System([Control(u.name, (u.twist[0], u.twist[1], 0, 0, 0, u.twist[2]))
    ...                 for u in systems.dubins().controls])
    >>> red = planar_reduction(car3d)
    >>> red.normal.tolist(), [u.twist for u in red.planar.controls]
    ([0.0, 0.0, 1.0], [(1.0, 0.0, 1.0), (1.0, 0.0, 0.0), (1.0, 0.0, -1.0)])
    >>> planar_reduction(systems.airplane()) is None
    True
    """
    return _DETECTED(system)


def _detect(system: System) -> PlanarReduction | None:
    if system.dim != 3:
        return None
    tw = system.twists
    v, w = tw[:, :3], tw[:, 3:]
    rates = np.linalg.norm(w, axis=1)
    scale = float(np.abs(tw).max())
    if scale == 0.0 or not (rates > PLANAR_TOL * scale).any():
        return None
    n = w[int(np.argmax(rates))] / float(rates.max())
    if float(np.abs(np.cross(w, n)).max()) > PLANAR_TOL * scale:
        return None
    if float(np.abs(v @ n).max()) > PLANAR_TOL * scale:
        return None
    # a right-handed basis (e1, e2, n): e1 from the body axis least aligned with n
    a = np.zeros(3)
    a[int(np.argmin(np.abs(n)))] = 1.0
    e1 = a - (a @ n) * n
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    E = np.column_stack([e1, e2, n])
    if np.allclose(n, (0.0, 0.0, 1.0), rtol=0.0, atol=1e-15):
        E = np.eye(3)  # the common case, exactly: body x, y stay the planar axes
    planar = System(
        tuple(
            Control(u.name, (float(v[i] @ E[:, 0]), float(v[i] @ E[:, 1]), float(w[i] @ E[:, 2])))
            for i, u in enumerate(system.controls)
        ),
        name=f"{system.name} (planar)",
    )
    return PlanarReduction(system, planar, E)


_DETECTED = PerSystem(_detect)
