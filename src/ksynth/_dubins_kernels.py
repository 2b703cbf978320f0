"""Numba kernels of :mod:`ksynth.dubins` (internal).

This module imports numba, so :mod:`ksynth.dubins` imports it only on the first call that
needs a kernel; ``import ksynth`` stays fast. Every kernel is ``@njit(cache=True)``.

Geometry (derived from the tangent-circle construction of Shkel & Lumelsky 2001 and
LaValle 2006 §15.3.1; references §4.1). A query is first expressed in the start frame
with unit radius: start ``(0, 0, 0)``, goal ``(x, y, θ)``. The start's turning circles
have centres ``(0, ±1)``; the goal's have centres ``(x ∓ sin θ, y ± cos θ)`` (upper sign:
L). For a straight segment of heading ψ leaving circle ``c1`` for circle ``c2``, with
``w = c2 - c1``:

* outer tangents (LSL, RSR): ``w = p (cos ψ, sin ψ)``;
* inner tangents: LSR ``w = R(ψ) (p, -2)``, RSL ``w = R(ψ) (p, 2)``, so
  ``p = sqrt(|w|² - 4)`` and ψ = arg(w · (p ± 2i));
* CCC (RLR, LRL): the middle circle touches both, ``|w| <= 4``; with
  ``A = acos(|w|/4)`` and ``γ = arg w`` the middle arc is ``π + 2A`` (the root longer
  than π, the only one that can be optimal).

Arc lengths are headings differences reduced to ``[0, 2π)``; a reduced angle within
``ANG_TOL`` of 0 or of 2π is snapped to 0, and a straight segment between two circles
that coincide to ``LEN_TOL`` (relative to the query's size) is treated as absent. These
two rules make the degenerate queries exact (start = goal, goal on a turning circle,
goal straight ahead) at an endpoint error of order ``1e-12`` radius.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
PI = math.pi
#: Angles (radians) within this of 0 or 2π count as 0.
ANG_TOL = 1e-12
#: Lengths (in radii, relative to ``1 + max(|x|, |y|)``) below this count as 0.
LEN_TOL = 1e-12
#: Relative tie tolerance on normalised lengths: ``|L_w - L*| <= TIE_RTOL (1 + L*)``.
TIE_RTOL = 1e-10
#: Safety margin (radii) of the lower-bound pruning in :func:`distance_kernel`.
_PRUNE_MARGIN = 1e-9
INF = math.inf


@njit(cache=True)
def _mod(a):  # pragma: no cover - compiled
    """``a`` reduced to ``[0, 2π)``, snapped to 0 within ANG_TOL of 0 or 2π."""
    r = a - TWO_PI * math.floor(a / TWO_PI)
    if r < ANG_TOL or r > TWO_PI - ANG_TOL:
        return 0.0
    return r


@njit(cache=True)
def _local(x0, y0, t0, x1, y1, t1, rho):  # pragma: no cover - compiled
    """Goal in the start frame, unit radius: ``(x, y, θ)``, θ in [0, 2π)."""
    c = math.cos(t0)
    s = math.sin(t0)
    dx = x1 - x0
    dy = y1 - y0
    x = (c * dx + s * dy) / rho
    y = (c * dy - s * dx) / rho
    th = _mod(t1 - t0)
    return x, y, th


@njit(cache=True)
def _lsl(vx, vy, dl, th, tol):  # pragma: no cover - compiled
    if dl <= tol:  # goal on the start's L circle, heading tangent: one arc
        return th, 0.0, 0.0
    psi = math.atan2(vy, vx)
    return _mod(psi), dl, _mod(th - psi)


@njit(cache=True)
def _rsr(vx, vy, dr, th, tol):  # pragma: no cover - compiled
    if dr <= tol:
        return _mod(-th), 0.0, 0.0
    psi = math.atan2(vy, vx)
    return _mod(-psi), dr, _mod(psi - th)


@njit(cache=True)
def _inner_p(d):  # pragma: no cover - compiled
    p2 = (d - 2.0) * (d + 2.0)
    return math.sqrt(p2) if p2 > 0.0 else 0.0


@njit(cache=True)
def _lsr(wx, wy, d, th):  # pragma: no cover - compiled
    p = _inner_p(d)
    psi = math.atan2(wy * p + 2.0 * wx, wx * p - 2.0 * wy)
    return _mod(psi), p, _mod(psi - th)


@njit(cache=True)
def _rsl(wx, wy, d, th):  # pragma: no cover - compiled
    p = _inner_p(d)
    psi = math.atan2(wy * p - 2.0 * wx, wx * p + 2.0 * wy)
    return _mod(-psi), p, _mod(th - psi)


@njit(cache=True)
def _rlr(gamma, d, th):  # pragma: no cover - compiled
    a = math.acos(min(d * 0.25, 1.0))
    return _mod(HALF_PI + a - gamma), PI + 2.0 * a, _mod(gamma + a + HALF_PI - th)


@njit(cache=True)
def _lrl(gamma, d, th):  # pragma: no cover - compiled
    a = math.acos(min(d * 0.25, 1.0))
    return _mod(gamma + a + HALF_PI), PI + 2.0 * a, _mod(th - gamma + a + HALF_PI)


@njit(cache=True)
def _all(x, y, th, lens, segs):  # pragma: no cover - compiled
    """All six words (unit radius) into ``lens[6]`` (inf if infeasible) and ``segs[6, 3]``."""
    st = math.sin(th)
    ct = math.cos(th)
    tol = LEN_TOL * (1.0 + max(abs(x), abs(y)))
    vlx = x - st  # goal L centre - start L centre (0, 1)
    vly = y + ct - 1.0
    vrx = x + st  # goal R centre - start R centre (0, -1)
    vry = y - ct + 1.0
    dl = math.hypot(vlx, vly)
    dr = math.hypot(vrx, vry)
    wlry = y - ct - 1.0  # goal R centre - start L centre
    wrly = y + ct + 1.0  # goal L centre - start R centre
    dlr = math.hypot(vrx, wlry)
    drl = math.hypot(vlx, wrly)

    t, p, q = _lsl(vlx, vly, dl, th, tol)
    segs[0, 0], segs[0, 1], segs[0, 2] = t, p, q
    lens[0] = t + p + q
    t, p, q = _rsr(vrx, vry, dr, th, tol)
    segs[1, 0], segs[1, 1], segs[1, 2] = t, p, q
    lens[1] = t + p + q
    if dlr >= 2.0 - tol:
        t, p, q = _lsr(vrx, wlry, dlr, th)
        segs[2, 0], segs[2, 1], segs[2, 2] = t, p, q
        lens[2] = t + p + q
    else:
        segs[2, 0], segs[2, 1], segs[2, 2] = 0.0, 0.0, 0.0
        lens[2] = INF
    if drl >= 2.0 - tol:
        t, p, q = _rsl(vlx, wrly, drl, th)
        segs[3, 0], segs[3, 1], segs[3, 2] = t, p, q
        lens[3] = t + p + q
    else:
        segs[3, 0], segs[3, 1], segs[3, 2] = 0.0, 0.0, 0.0
        lens[3] = INF
    if dr <= 4.0 + tol:
        t, p, q = _rlr(math.atan2(vry, vrx), dr, th)
        segs[4, 0], segs[4, 1], segs[4, 2] = t, p, q
        lens[4] = t + p + q
    else:
        segs[4, 0], segs[4, 1], segs[4, 2] = 0.0, 0.0, 0.0
        lens[4] = INF
    if dl <= 4.0 + tol:
        t, p, q = _lrl(math.atan2(vly, vlx), dl, th)
        segs[5, 0], segs[5, 1], segs[5, 2] = t, p, q
        lens[5] = t + p + q
    else:
        segs[5, 0], segs[5, 1], segs[5, 2] = 0.0, 0.0, 0.0
        lens[5] = INF


@njit(cache=True)
def all_words_kernel(start, goal, rho, lens, segs):  # pragma: no cover - compiled
    """Lengths ``lens[n, 6]`` and segments ``segs[n, 6, 3]`` (length units) of every word."""
    for i in range(rho.shape[0]):
        r = rho[i]
        x, y, th = _local(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        _all(x, y, th, lens[i], segs[i])
        for w in range(6):
            lens[i, w] *= r
            for k in range(3):
                segs[i, w, k] *= r


@njit(cache=True)
def _pick(lens, ties):  # pragma: no cover - compiled
    """Best normalised length, tie mask, representative (first tied word)."""
    best = lens[0]
    for w in range(1, 6):
        if lens[w] < best:
            best = lens[w]
    lim = best + TIE_RTOL * (1.0 + best)
    rep = -1
    for w in range(6):
        ties[w] = lens[w] <= lim
        if ties[w] and rep < 0:
            rep = w
    return best, rep


@njit(cache=True)
def shortest_kernel(start, goal, rho, word, segs, length, ties):  # pragma: no cover - compiled
    """Optimal word, its segments (length units), the optimal length and the tie mask."""
    lens = np.empty(6)
    allseg = np.empty((6, 3))
    for i in range(rho.shape[0]):
        r = rho[i]
        x, y, th = _local(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        _all(x, y, th, lens, allseg)
        best, rep = _pick(lens, ties[i])
        word[i] = rep
        for k in range(3):
            segs[i, k] = allseg[rep, k] * r
        length[i] = best * r


@njit(cache=True)
def shortest_scalar(x0, y0, t0, x1, y1, t1, r):  # pragma: no cover - compiled
    """One query: ``(word, t, p, q, length, tie_bits)``, lengths in length units."""
    lens = np.empty(6)
    allseg = np.empty((6, 3))
    ties = np.empty(6, dtype=np.bool_)
    x, y, th = _local(x0, y0, t0, x1, y1, t1, r)
    _all(x, y, th, lens, allseg)
    best, rep = _pick(lens, ties)
    bits = 0
    for w in range(6):
        if ties[w]:
            bits |= 1 << w
    return rep, allseg[rep, 0] * r, allseg[rep, 1] * r, allseg[rep, 2] * r, best * r, bits


@njit(cache=True)
def _distance1(x, y, th):  # pragma: no cover - compiled
    """Optimal normalised length, with lower-bound pruning of words that cannot win.

    Bounds (exact arithmetic): LSL ``t + q ≡ θ`` so ``L >= p + θ``; RSR ``L >= p + (2π - θ)``;
    LSR, RSL ``t - q ≡ ±θ`` so ``L >= p + min(θ, 2π - θ)``; CCC ``L >= π + 2A >= 2π - π|w|/4``
    (``acos`` is concave on [0, 1]). A word is evaluated, with the same code as
    :func:`_all`, unless its bound exceeds the best length found by ``_PRUNE_MARGIN``; so
    the minimum is the same number :func:`_all` gives.
    """
    st = math.sin(th)
    ct = math.cos(th)
    tol = LEN_TOL * (1.0 + max(abs(x), abs(y)))
    vlx = x - st
    vly = y + ct - 1.0
    vrx = x + st
    vry = y - ct + 1.0
    dl = math.hypot(vlx, vly)
    dr = math.hypot(vrx, vry)
    wlry = y - ct - 1.0
    wrly = y + ct + 1.0
    dlr = math.hypot(vrx, wlry)
    drl = math.hypot(vlx, wrly)
    rth = TWO_PI - th if th > 0.0 else 0.0  # mod(-θ)
    turn = min(th, rth)
    margin = _PRUNE_MARGIN + 4.0 * tol
    # the outer-tangent word with the smaller bound first
    if dl + th <= dr + rth:
        t, p, q = _lsl(vlx, vly, dl, th, tol)
        best = t + p + q
        if dr + rth - margin < best:
            t, p, q = _rsr(vrx, vry, dr, th, tol)
            best = min(best, t + p + q)
    else:
        t, p, q = _rsr(vrx, vry, dr, th, tol)
        best = t + p + q
        if dl + th - margin < best:
            t, p, q = _lsl(vlx, vly, dl, th, tol)
            best = min(best, t + p + q)
    if dlr >= 2.0 - tol and _inner_p(dlr) + turn - margin < best:
        t, p, q = _lsr(vrx, wlry, dlr, th)
        best = min(best, t + p + q)
    if drl >= 2.0 - tol and _inner_p(drl) + turn - margin < best:
        t, p, q = _rsl(vlx, wrly, drl, th)
        best = min(best, t + p + q)
    if dr <= 4.0 + tol and TWO_PI - 0.25 * PI * dr - margin < best:
        t, p, q = _rlr(math.atan2(vry, vrx), dr, th)
        best = min(best, t + p + q)
    if dl <= 4.0 + tol and TWO_PI - 0.25 * PI * dl - margin < best:
        t, p, q = _lrl(math.atan2(vly, vlx), dl, th)
        best = min(best, t + p + q)
    return best


@njit(cache=True)
def distance_kernel(start, goal, rho, out):  # pragma: no cover - compiled
    """Optimal lengths ``out[n]`` (length units)."""
    for i in range(rho.shape[0]):
        r = rho[i]
        x, y, th = _local(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        out[i] = _distance1(x, y, th) * r


@njit(cache=True)
def distance_scalar(x0, y0, t0, x1, y1, t1, r):  # pragma: no cover - compiled
    x, y, th = _local(x0, y0, t0, x1, y1, t1, r)
    return _distance1(x, y, th) * r
