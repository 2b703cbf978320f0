"""The Lagrange family of multipliers and the search for its best member.

The solutions of the Lagrange equations ``A μ = H 1`` form an affine :class:`Family`
``mu0 + span(basis)``. When it has free directions, the certificate looks for the member
that minimises ``max(margin, |residual|)``, a convex function of the family coordinates:
``_objective`` gives its value and a subgradient from the closed-form extremes of the
per-path model, ``_minimize`` minimises it (bisection in one dimension, the central-cut
ellipsoid method in more) and ``_normal_member`` does so over a normal family.

Imports: numpy and :mod:`ksynth.pmp.model`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .model import PathModel, _hvals, _xi_at

__all__ = ["Family"]

Array = NDArray[np.float64]

# radius of the family search ball, relative to max(1, |μ0|) in nondimensional units
_SEARCH_RADIUS = 100.0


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


def _objective(model: PathModel, mu: Array, H: float) -> tuple[float, Array]:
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


def _normal_member(
    model: PathModel, mu0: Array, N: Array, target: float, tol: float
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
