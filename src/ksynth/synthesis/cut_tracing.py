"""Tracing cut curves: the normal ``k_a - k_b`` and a Newton corrector on ``L_a - L_b = 0``.

A cut curve's tangent is perpendicular to ``k_a - k_b`` because ``∇_p T = -k`` on each
side (references §2.9); it is traced by a predictor along that tangent and a Newton
corrector on the two words' equal lengths.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..tolerances import MAP_TIE_TOL

Array = NDArray[np.float64]

__all__ = [
    "MIN_NORMAL",
    "cut_normal",
    "densify_cut",
    "fd_cut_normal",
    "newton_cut",
    "robust_cut_normal",
    "trace_cut",
    "unit_perp",
]


WordK = Callable[[Array, NDArray[np.intp]], Array]
Lengths = Callable[[Array], Array]


def cut_normal(word_k: WordK, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]) -> Array:
    """``k_a - k_b`` at start positions ``p (n, 2)``: the normal of a cut curve.

    ``∇_p L_w = -k_w`` for each word (references §2.9), so on ``L_a = L_b`` the normal is
    along ``k_a - k_b`` and the tangent perpendicular to it. NaN where a multiplier is not
    unique; see :func:`robust_cut_normal` for the normal with a fallback.
    """
    return word_k(p, wa) - word_k(p, wb)


#: A normal ``k_a - k_b`` shorter than this (1/length units) does not define a direction.
MIN_NORMAL = 1e-9


def fd_cut_normal(lengths: Lengths, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]) -> Array:
    """``-∇_p (L_a - L_b)`` by central differences at ``p (n, 2)``: ``k_a - k_b`` where it exists.

    The fallback of :func:`robust_cut_normal` where the multipliers are not unique (a
    path with fewer than three segments, or both words' ``k`` vanishing, as on the
    Reeds–Shepp slice θ = π where a whole family of turning paths ties). Step
    ``1e-6 (1 + |p|)``; NaN where a word does not exist next to the point.
    """
    n = len(p)
    h = 1e-6 * (1.0 + np.linalg.norm(p, axis=1))
    rows = np.arange(n)
    g = np.empty((n, 2))
    with np.errstate(invalid="ignore"):  # inf - inf where a word does not exist
        for d in range(2):
            e = np.zeros((n, 2))
            e[:, d] = h
            lp, lm = lengths(p + e), lengths(p - e)
            fp = lp[rows, wa] - lp[rows, wb]
            fm = lm[rows, wa] - lm[rows, wb]
            g[:, d] = -(fp - fm) / (2 * h)
    return g


def robust_cut_normal(
    lengths: Lengths, word_k: WordK, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]
) -> Array:
    """:func:`cut_normal`, by :func:`fd_cut_normal` where it is NaN or shorter than
    :data:`MIN_NORMAL`. Rows that have no normal either way are NaN (callers test them)."""
    g = cut_normal(word_k, p, wa, wb)
    bad = ~(np.linalg.norm(g, axis=1) >= MIN_NORMAL)  # NaN compares False
    if bad.any():
        g = g.copy()
        g[bad] = fd_cut_normal(lengths, p[bad], wa[bad], wb[bad])
    bad = ~(np.linalg.norm(g, axis=1) >= MIN_NORMAL)
    g[bad] = np.nan
    return g


def unit_perp(nrm: Array) -> Array:
    """Unit vectors perpendicular to ``nrm (n, 2)`` (rotated +90°); NaN where ``nrm`` is
    NaN or zero."""
    t = np.stack([-nrm[:, 1], nrm[:, 0]], -1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t / np.linalg.norm(t, axis=1, keepdims=True)


def newton_cut(
    lengths: Lengths,
    word_k: WordK,
    q: Array,
    wa: NDArray[np.intp],
    wb: NDArray[np.intp],
    iterations: int = 8,
) -> tuple[Array, NDArray[np.bool_]]:
    """Newton on ``f = L_a - L_b`` along the normal ``k_a - k_b`` (vectorized over points).

    ``∇f = -(k_a - k_b)``, so the step is ``q ← q + f (k_a - k_b)/|k_a - k_b|²``; where the
    multipliers do not give a normal, :func:`robust_cut_normal` differentiates ``f``
    numerically. Points that are not finite, or have no normal either way, do not move.
    Returns the corrected points and which converged to ``|f| <= 1e-12 (1 + L_a)``.
    """
    q = np.asarray(q, dtype=float)
    rows = np.arange(len(q))
    ok = np.zeros(len(q), dtype=bool)
    live = np.all(np.isfinite(q), axis=1)
    if not live.all():  # never evaluate lengths at a non-finite start
        q = np.where(live[:, None], q, 0.0)
    for _ in range(iterations):
        lens = lengths(q)
        la, lb = lens[rows, wa], lens[rows, wb]
        with np.errstate(invalid="ignore"):  # inf - inf: a word not found there
            f = la - lb
        ok = live & np.isfinite(f) & (np.abs(f) <= 1e-12 * (1 + np.abs(la)))
        if (ok | ~live).all():
            break
        move = live & ~ok & np.isfinite(f)
        g = np.full((len(q), 2), np.nan)
        if move.any():
            g[move] = robust_cut_normal(lengths, word_k, q[move], wa[move], wb[move])
        gg = np.einsum("ij,ij->i", g, g)
        usable = move & np.isfinite(gg) & (gg > 1e-18)
        step = np.where(usable, f / np.where(usable, gg, 1.0), 0.0)
        q = q + step[:, None] * np.where(usable[:, None], g, 0.0)
    q = np.where(live[:, None], q, np.nan)
    return q, ok & live


def densify_cut(
    lengths: Lengths, word_k: WordK, points: Array, wa: int, wb: int
) -> tuple[Array, NDArray[np.bool_]]:
    """Insert a traced point between consecutive points of a cut curve.

    From each point a predictor step of half the gap along the tangent ``⊥ (k_a - k_b)``,
    oriented toward the next point, then :func:`newton_cut`. Points that do not converge,
    or land where a third word is strictly shorter, are left out.

    Returns the interleaved points and a mask of which are traced (True) or grid-located.
    """
    n = len(points)
    if n < 2:
        return points, np.zeros(n, dtype=bool)
    p = points[:-1]
    gap = points[1:] - p
    ia = np.full(n - 1, wa, dtype=np.intp)
    ib = np.full(n - 1, wb, dtype=np.intp)
    t = unit_perp(robust_cut_normal(lengths, word_k, p, ia, ib))
    glen = np.linalg.norm(gap, axis=1)
    # no tangent there (multipliers not unique, no numerical gradient): predict along the chord
    chord = gap / np.where(glen > 0, glen, 1.0)[:, None]
    t = np.where(np.all(np.isfinite(t), axis=1)[:, None], t, chord)
    t *= np.where(np.einsum("ij,ij->i", t, gap) < 0, -1.0, 1.0)[:, None]
    q = p + 0.5 * glen[:, None] * t
    q, ok = newton_cut(lengths, word_k, q, ia, ib)
    q = np.where(ok[:, None], q, p)  # failed points are dropped; keep them finite
    lens = lengths(q)
    rows = np.arange(n - 1)
    pair = np.minimum(lens[rows, wa], lens[rows, wb])
    with np.errstate(invalid="ignore"):
        ok &= np.isfinite(pair) & (lens.min(axis=1) >= pair - 10 * MAP_TIE_TOL * (1 + pair))
    # keep a traced point only if it lies between its neighbours
    ok &= np.linalg.norm(q - p, axis=1) < np.linalg.norm(gap, axis=1)
    out = [points[:1]]
    traced = [np.zeros(1, dtype=bool)]
    for i in range(n - 1):
        if ok[i]:
            out.append(q[i : i + 1])
            traced.append(np.ones(1, dtype=bool))
        out.append(points[i + 1 : i + 2])
        traced.append(np.zeros(1, dtype=bool))
    return np.concatenate(out), np.concatenate(traced)


def trace_cut(
    lengths: Lengths,
    word_k: WordK,
    wa: int,
    wb: int,
    seed: Array,
    direction: Array,
    step: float,
    extent: tuple[float, float, float, float],
    max_points: int = 100_000,
) -> Array:
    """Follow the cut curve ``L_a = L_b`` from ``seed`` (on it) by predictor–corrector.

    Predictor: a step of ``step`` along the tangent ``⊥ (k_a - k_b)``, oriented like
    ``direction`` and then like the last step. Corrector: :func:`newton_cut`. Stops when
    the trace leaves ``extent``, when another word becomes strictly shorter than ``a`` and
    ``b`` (a triple point), or when Newton fails.

    Parameters
    ----------
    lengths : callable
        ``lengths(p (n, 2)) -> (n, W)``: word lengths at start positions ``p``.
    word_k : callable
        ``word_k(p (n, 2), w (n,)) -> k (n, 2)``: the multiplier ``k`` of word ``w``'s path.

    Returns
    -------
    ndarray, shape (N, 2)
        The traced points, ``seed`` first.
    """
    xmin, xmax, ymin, ymax = extent
    ia, ib = np.array([wa], dtype=np.intp), np.array([wb], dtype=np.intp)
    p = np.asarray(seed, dtype=float).reshape(1, 2)
    pts = [p[0]]
    d_prev = np.asarray(direction, dtype=float)
    for _ in range(max_points):
        t = unit_perp(robust_cut_normal(lengths, word_k, p, ia, ib))[0]
        if not np.all(np.isfinite(t)):  # no tangent here either way: stop at this point
            break
        if t @ d_prev < 0:
            t = -t
        q, ok = newton_cut(lengths, word_k, p + step * t, ia, ib)
        if not ok[0] or not (xmin <= q[0, 0] <= xmax and ymin <= q[0, 1] <= ymax):
            break
        lens = lengths(q)[0]
        if lens.min() < min(lens[wa], lens[wb]) - 10 * MAP_TIE_TOL * (1 + lens[wa]):
            break
        d_prev = q[0] - p[0]
        p = q
        pts.append(q[0])
    return np.array(pts)
