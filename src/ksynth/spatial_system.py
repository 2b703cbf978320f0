"""A spatial control set as the search sees it: Lie dimension, arrays, unit, relaxed pairs."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .controls import Control, System

Array = NDArray[np.float64]


def _bracket(a: Array, b: Array) -> Array:
    """Lie bracket of twists ``(v, ω)``: ``(ω_a × v_b - ω_b × v_a, ω_a × ω_b)``."""
    return np.concatenate([np.cross(a[3:], b[:3]) - np.cross(b[3:], a[:3]), np.cross(a[3:], b[3:])])


def lie_dimension(system: System, tol: float = 1e-9) -> int:
    """Dimension of the Lie algebra the controls' twists generate (brackets included).

    By the orbit theorem (Sussmann 1973) the set reachable from a pose is a manifold of this
    dimension: 6 for a body that can reach every nearby pose (the airplane), 3 for a planar
    control set written in 3-D, 3 for translations in three directions.
    """
    basis: list[Array] = []

    def add(x: Array) -> bool:
        M = np.array([*basis, x])
        s = np.linalg.svd(M, compute_uv=False)
        if s[-1] > tol * max(1.0, s[0]):
            basis.append(x)
            return True
        return False

    for x in system.twists:
        if np.abs(x).max() > 0:
            add(np.asarray(x, float))
    grew = True
    while grew and len(basis) < 6:
        grew = False
        for a, b in itertools.combinations(list(basis), 2):
            if add(_bracket(a, b)):
                grew = True
            if len(basis) == 6:
                break
    return len(basis)


def kernel_arrays(system: System, ell: float) -> tuple[Any, ...]:
    """The kernel's control arrays (lengths in units of ``ell``) and reverse indices."""
    tw = np.asarray(system.twists, float)
    V = np.ascontiguousarray(tw[:, :3] / ell)
    W = np.ascontiguousarray(tw[:, 3:])
    rate = np.linalg.norm(W, axis=1)
    ax = np.zeros_like(W)
    cen = np.zeros_like(W)
    rot = rate > 0
    ax[rot] = W[rot] / rate[rot, None]
    cen[rot] = np.cross(W[rot], V[rot]) / (rate[rot, None] ** 2)
    opp = np.full(len(tw), -1, np.int64)
    for i, j in itertools.permutations(range(len(tw)), 2):
        if np.allclose(tw[i], -tw[j], rtol=0.0, atol=1e-14 * (1.0 + np.abs(tw[i]).max())):
            opp[i] = j
    return V, W, rate, ax, cen, opp


def relaxed_pairs(system: System, tol: float = 1e-9) -> list[tuple[str, str]]:
    """Pairs of rotations whose axes meet at one point without being parallel.

    Their convex combinations are rotations about that point with axes between theirs:
    relaxed controls that no control of the set is, reached only by chattering between the
    pair (the airplane's ``L`` and ``U`` average to a turn of radius ``√2 ρ`` about the
    diagonal axis through ``(0, ρ, ρ)``). Where an optimum needs one, the shortest time
    is an infimum that no path attains.
    """
    out = []
    cs = system.controls
    for i, j in itertools.combinations(range(len(cs)), 2):
        a, b = cs[i], cs[j]
        if not (a.is_rotation and b.is_rotation):
            continue
        wa, wb = np.asarray(a.omega, float), np.asarray(b.omega, float)
        n = np.cross(wa, wb)
        if np.linalg.norm(n) <= tol * np.linalg.norm(wa) * np.linalg.norm(wb):
            continue
        d = np.asarray(a.center, float) - np.asarray(b.center, float)
        if abs(float(d @ n)) <= tol * (1.0 + float(np.linalg.norm(d))) * float(np.linalg.norm(n)):
            out.append((a.name, b.name))
    return out


def relaxed_system(system: System) -> System:
    """``system`` with the relaxed rotation of every :func:`relaxed_pair` added.

    For rotations ``a``, ``b`` about one point ``P``, a singular arc on which ``H_a = H_b``
    stays the maximum needs the momentum about ``P`` (in the body) to stay put, so the
    relaxed control turns about it: ``Ω = λ ω_a + (1 - λ) ω_b`` with ``Ω ⟂ ω_a - ω_b``,
    ``λ = (|ω_b|² - ω_a·ω_b) / |ω_a - ω_b|²`` (½ for equal rates: the airplane's ``L`` and
    ``U`` give a turn of rate ``1/√2`` about the diagonal through ``(0, ρ, ρ)``). Its twist
    is ``λ ξ_a + (1 - λ) ξ_b``; its name is ``"a+b"``. By the relaxation theorem
    (Filippov 1962; Ważewski 1962) paths of ``system`` approach any path of the relaxed
    one arbitrarily closely in time.
    """
    extra = []
    for a, b in relaxed_pairs(system):
        ca, cb = system[a], system[b]
        wa, wb = np.asarray(ca.omega, float), np.asarray(cb.omega, float)
        lam = float((wb @ wb - wa @ wb) / ((wa - wb) @ (wa - wb)))
        tw = lam * np.asarray(ca.twist, float) + (1.0 - lam) * np.asarray(cb.twist, float)
        extra.append(Control(f"{a}+{b}", tuple(float(x) for x in tw)))
    return System(tuple(system.controls) + tuple(extra), name=f"relaxed {system.name}")


def length_unit(system: System) -> float:
    """``ℓ = max |v| / max |ω|`` over the controls (1 without rotations or translations)."""
    tw = system.twists
    v = float(np.linalg.norm(tw[:, :3], axis=1).max())
    w = float(np.linalg.norm(tw[:, 3:], axis=1).max())
    return v / w if v > 0 and w > 0 else 1.0
