"""Numba kernels of :mod:`ksynth.reeds_shepp` (internal; imported on first use).

Everything here works in *normalised* units: the goal is expressed in the start frame and
divided by the turning radius, so the car turns on unit circles. The base formulas are
Reeds & Shepp (1990) §8, equations 8.1–8.11, as restated in references §4.2; the other 36
words come from the timeflip, reflect and backwards symmetries. The slot order of the 48
words is the table :data:`ksynth.reeds_shepp.WORDS`; it is fixed by the constants ``_LSL``
... ``_CCSCC`` below, and the tests check every slot's signs against that table.

Feasibility tests of the formulas (``t >= 0``, ``u <= 0``, ...) accept ``ANG_TOL`` for
angles and the rounding error ``eps`` of the circle-centre vectors for distances, and clamp,
so exactly degenerate goals (a straight line, a single arc, the start itself) are not lost
to rounding. The CSC word ``L+S+L+`` treats the direction of its straight segment as
uncertain by ``eps/u`` when the segment is short: turning that direction by ``δ`` moves the
end point by only ``u δ``; a segment below ``eps`` is dropped, so a goal on a turning circle
gives exactly one arc.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

PI = math.pi
HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi
INF = math.inf

#: Angular tolerance of the feasibility tests (radians; lengths in units of the radius).
ANG_TOL = 1e-12
#: Two words tie when their lengths differ by at most ``TIE_RTOL * (1 + L*)`` (units of ρ).
TIE_RTOL = 1e-10
#: A lower bound prunes a word only when it exceeds the best length by this (relative) margin.
PRUNE_RTOL = 1e-8

NWORDS = 48
NSEG = 5

# First slot of each family; the variant k = 0..3 (identity, timeflip, reflect, both) adds k.
_LSL = 0  # 8.1   L+ S+ L+
_LSR = 4  # 8.2   L+ S+ R+
_CCC = 8  # 8.3   L+ R- L+      (C|C|C, forward and backwards formula)
_CCCM = 12  # 8.4 L+ R- L-      (C|CC)
_CCCB = 16  # 8.4 backwards: L- R- L+ (CC|C)
_CCCCA = 20  # 8.7  L+ R+ L- R-  (CC_u|C_uC)
_CCCCB = 24  # 8.8  L+ R- L- R+  (C|C_uC_u|C)
_CCSCA = 28  # 8.9  L+ R- S- L-  (C|C_{π/2}SC)
_CCSCB = 32  # 8.10 L+ R- S- R-
_CCSCC_ = 36  # 8.9 backwards:  L- S- R- L+  (CSC_{π/2}|C)
_CCSCD = 40  # 8.10 backwards: R- S- R- L+
_CCSCC = 44  # 8.11 L+ R- S- L- R+ (C|C_{π/2}SC_{π/2}|C)


@njit(cache=True, inline="always")
def _wrap(a: float) -> float:
    """Angle in (-π, π] for ``-3π < a <= 3π`` (the sums of a few angles met here); values
    already in (-π, π] are returned unchanged. Branch-free (two selects)."""
    return a - (TWO_PI if a > PI else 0.0) + (TWO_PI if a <= -PI else 0.0)


@njit(cache=True, inline="always")
def _wrap_any(a: float) -> float:
    """Angle in (-π, π] for any finite ``a`` (input headings)."""
    r = a - TWO_PI * math.floor((a + PI) * (1.0 / TWO_PI))
    return PI if r <= -PI else r


@njit(cache=True, inline="always")
def _mod2pi(a: float) -> float:
    """Angle in [0, 2π)."""
    r = _wrap(a)
    if r < 0.0:
        r += TWO_PI
    return r


# --- base formulas ----------------------------------------------------------------------
# Start at the origin, goal (X, Y, P) (one of the symmetric variants of the query). The
# circle-centre vector of the formula, ``(X - sin P, Y - 1 + cos P)`` (the start's left
# circle to the goal's left circle) or ``(X + sin P, Y - 1 - cos P)`` (left to right), is
# given by its norm ``n`` and angle ``th``; :func:`_solve` derives all of them from four
# atan2 calls. Each formula returns (ok, t, u, v); ``cut`` is the length above which the
# word is not wanted (inf: compute everything); a pruned word returns ok = False.


@njit(cache=True, inline="always")
def _lsl(n, th, P, eps, cut):
    """8.1 L+ S+ L+ (t, u, v): t, v >= 0, so t + v = mod2π(P) and the length is u + mod2π(P)."""
    u = n
    m = _mod2pi(P)
    if u + m > cut:
        return False, 0.0, 0.0, 0.0
    # feasible first arcs: t in [lo, hi] (t and v = m - t both in [0, π])
    lo = max(0.0, m - PI)
    hi = min(PI, m)
    if th < lo:
        d = lo - th
        t = lo
        if th < 0.0:
            d2 = th + TWO_PI - hi
            if d2 < d:
                d = d2
                t = hi
    elif th > hi:
        d = th - hi
        t = hi
        d2 = lo - th + TWO_PI
        if d2 < d:
            d = d2
            t = lo
    else:
        d = 0.0
        t = th
    if u <= eps:
        # a straight segment below the rounding error of the centres is no segment, and
        # the two arcs are one (the first is 0 unless the turn exceeds π)
        return True, lo, 0.0, m - lo
    if d > 0.0:
        # the direction of a straight segment of length u is only known to about eps / u,
        # and turning it by d moves the end point by u d
        tol = ANG_TOL + eps / u
        if d > tol:
            return False, 0.0, 0.0, 0.0
    return True, t, u, m - t


@njit(cache=True, inline="always")
def _lsr(n, th, P, eps, cut):
    """8.2 L+ S+ R+ (t, u, v): t, v >= 0."""
    u1sq = n * n
    if u1sq < 4.0 - 8.0 * eps:
        return False, 0.0, 0.0, 0.0
    u = math.sqrt(max(u1sq - 4.0, 0.0))
    if u + abs(_wrap(P)) > cut:  # t - v = M(P)
        return False, 0.0, 0.0, 0.0
    # atan2(2, u) = asin(2/n) = acos(u/n), each taken where it is well conditioned
    g = math.acos(u / n) if u < 0.7 * n else math.asin(2.0 / n)
    t = _wrap(th + g)
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, max(v, 0.0)


@njit(cache=True, inline="always")
def _lrl(n, th, P, eps, cut):
    """8.3/8.4 L+ R- L± (t, u, v): t >= 0, u <= 0, v of either sign."""
    if n > 4.0 + 2.0 * eps or 0.5 * n > cut:  # |u| = 2 asin(n/4) >= n/2
        return False, 0.0, 0.0, 0.0
    u = -2.0 * math.asin(min(0.25 * n, 1.0))
    if -u + abs(_wrap(P + u)) > cut:  # t - u + v = P, so |t| + |v| >= |M(P + u)|
        return False, 0.0, 0.0, 0.0
    t = _wrap(th + 0.5 * u + PI)
    if t < -ANG_TOL:
        return False, 0.0, 0.0, 0.0
    t = max(t, 0.0)
    v = _wrap(P - t + u)
    return True, t, u, v


@njit(cache=True, inline="always")
def _lrlr_a(n, th, P, eps, cut):
    """8.7 L+ R+ L- R- (t, u, -u, v): t >= 0, 0 <= u <= π/3, v <= 0."""
    rho = 0.25 * (2.0 + n)
    if rho > 1.0 + eps:
        return False, 0.0, 0.0, 0.0
    cu = min(rho, 1.0)
    u = math.acos(cu)
    if 2.0 * u + abs(_wrap(P + 2.0 * u)) > cut:  # t - 2u - v = P
        return False, 0.0, 0.0, 0.0
    su = math.sqrt((1.0 - cu) * (1.0 + cu))
    # τω(u, -u) with δ = 2u: A = sin u - sin 2u, B = cos u - cos 2u - 1, and
    # atan2(ηA - ξB, ξA + ηB) = th + atan2(-B, A); its t2 = (2 cos u - 1)^2 is never
    # negative, so τ = M(t1)
    a = su - 2.0 * su * cu
    b = cu - (2.0 * cu * cu - 1.0) - 1.0
    t = _wrap(th + math.atan2(-b, a))
    v = _wrap(t - 2.0 * u - P)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrlr_b(n, th, P, eps, cut):
    """8.8 L+ R- L- R+ (t, u, u, v): t, v >= 0, -π/2 <= u <= 0."""
    rho = (20.0 - n * n) / 16.0
    if rho < -eps or rho > 1.0 + eps:
        return False, 0.0, 0.0, 0.0
    cu = min(max(rho, 0.0), 1.0)
    u = -math.acos(cu)
    if -2.0 * u + abs(_wrap(P)) > cut:  # t - v = P
        return False, 0.0, 0.0, 0.0
    su = -math.sqrt((1.0 - cu) * (1.0 + cu))
    # τω(u, u) with δ = 0: A = sin u, B = cos u - 2; t2 = 5 - 4 cos u > 0, so τ = M(t1)
    t = _wrap(th + math.atan2(2.0 - cu, su))
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, max(v, 0.0)


@njit(cache=True, inline="always")
def _lrsl(n, th, P, eps, cut):
    """8.9 L+ R- S- L- (t, -π/2, u, v): t >= 0, u <= 0, v <= 0."""
    rsq = n * n
    if rsq < 8.0 - 8.0 * eps:  # u = 2 - sqrt(n^2 - 4) <= 0
        return False, 0.0, 0.0, 0.0
    r = math.sqrt(rsq - 4.0)
    u = min(2.0 - r, 0.0)
    if HALF_PI - u + abs(_wrap(P - HALF_PI)) > cut:  # t + π/2 + v = P
        return False, 0.0, 0.0, 0.0
    # atan2(r, -2) = π - acos(2/n), with 2/n <= 1/√2 here
    t = _wrap(th + (PI - math.acos(min(2.0 / n, 1.0))))
    v = _wrap(P - HALF_PI - t)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrsr(n, th, P, eps, cut):
    """8.10 L+ R- S- R- (t, -π/2, u, v): t >= 0, u <= 0, v <= 0."""
    if n < 2.0 - 2.0 * eps:
        return False, 0.0, 0.0, 0.0
    u = min(2.0 - n, 0.0)
    if HALF_PI - u + abs(_wrap(P - HALF_PI)) > cut:  # t + π/2 - v = P
        return False, 0.0, 0.0, 0.0
    t = _wrap(th + HALF_PI)  # the angle of (-η, ξ)
    v = _wrap(t + HALF_PI - P)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrslr(n, th, P, eps, cut):
    """8.11 L+ R- S- L- R+ (t, -π/2, u, -π/2, v): t, v >= 0, u <= 0."""
    rsq = n * n
    if rsq < 20.0 - 10.0 * eps:  # u = 4 - sqrt(n^2 - 4) <= 0
        return False, 0.0, 0.0, 0.0
    w = math.sqrt(rsq - 4.0)
    u = min(4.0 - w, 0.0)
    if PI - u + abs(_wrap(P)) > cut:  # t - v = P
        return False, 0.0, 0.0, 0.0
    # atan2((4-u)ξ - 2η, -2ξ + (u-4)η) = th + atan2(4 - u, -2) = th + π/2 + atan(2/(4-u)),
    # and 2/(4-u) <= 1/2
    a = 4.0 - u
    t = _wrap(th + (HALF_PI + math.asin(2.0 / math.sqrt(a * a + 4.0))))
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, 0.0, 0.0, 0.0
    return True, max(t, 0.0), u, max(v, 0.0)


# --- storing a candidate ---------------------------------------------------------------


@njit(cache=True, inline="always")
def _put(lens, segs, k, sg, rev, n, a, b, c, d, e):
    """Store candidate ``sg * (a, b, c, d, e)[:n]`` (reversed if ``rev``) in slot ``k``.

    Keeps the shorter candidate when the slot already holds one (C|C|C comes from the
    forward and the backwards formula). Returns the slot's length.
    """
    length = abs(a) + abs(b) + abs(c)
    if n >= 4:
        length += abs(d)
    if n >= 5:
        length += abs(e)
    if length >= lens[k]:
        return lens[k]
    lens[k] = length
    row = segs[k]
    row[3] = 0.0
    row[4] = 0.0
    if not rev:
        row[0] = sg * a
        row[1] = sg * b
        row[2] = sg * c
        if n >= 4:
            row[3] = sg * d
        if n >= 5:
            row[4] = sg * e
    else:
        vals = (a, b, c, d, e)
        for i in range(n):
            row[i] = sg * vals[n - 1 - i]
    return length


@njit(cache=True)
def _solve(x, y, phi, eps, lens, segs, prune):
    """Fill ``lens[48]`` and ``segs[48, 5]`` for the normalised goal ``(x, y, phi)``.

    ``eps`` is the absolute rounding error of the goal's normalised coordinates (see
    :func:`_normalise`).

    With ``prune`` a word whose cheap lower bound exceeds the best length found so far by
    more than ``PRUNE_RTOL`` is skipped (its length stays inf); every word within the tie
    tolerance of the optimum is still computed. Returns the shortest length.

    Variant k of a base formula is evaluated at (timeflip ``(-x, y, -φ)``, reflect
    ``(x, -y, -φ)``): k = 0 identity, 1 timeflip, 2 reflect, 3 both. Its circle-centre
    vectors are those of the query, mirrored: with LL = (x - s, y - 1 + c) (start's left
    centre to the goal's left centre), RR = (x + s, y + 1 - c), LR = (x + s, y - 1 - c),
    RL = (x - s, y + 1 + c), the "left-left" vector of variant k is LL, (-LLx, LLy),
    (RRx, -RRy), -RR and the "left-right" one LR, (-LRx, LRy), (RLx, -RLy), -RL. The
    backwards goal ``(x c + y s, x s - y c, φ)`` has the same vectors rotated by -φ and
    mirrored: LL_b at angle φ - θ_LL, RR_b at φ - θ_RR, LR_b = |RL| at φ - θ_RL, RL_b = |LR|
    at φ - θ_LR.
    """
    for k in range(NWORDS):
        lens[k] = INF
    s = math.sin(phi)
    c = math.cos(phi)
    # absolute rounding error of the circle-centre vectors
    eps = eps + 1e-15 * (1.0 + abs(x) + abs(y))
    ax = x - s
    ay = y - 1.0 + c
    n_ll = math.sqrt(ax * ax + ay * ay)
    th_ll = math.atan2(ay, ax)
    ax = x + s
    ay = y + 1.0 - c
    n_rr = math.sqrt(ax * ax + ay * ay)
    th_rr = math.atan2(ay, ax)
    ax = x + s
    ay = y - 1.0 - c
    n_lr = math.sqrt(ax * ax + ay * ay)
    th_lr = math.atan2(ay, ax)
    ax = x - s
    ay = y + 1.0 + c
    n_rl = math.sqrt(ax * ax + ay * ay)
    th_rl = math.atan2(ay, ax)
    best = INF
    cut = INF
    for k in range(4):
        fx = 1.0 if (k & 1) == 0 else -1.0  # timeflip: x -> -x, negate lengths
        P = phi if (k == 0 or k == 3) else -phi
        if k < 2:
            na, ta, nb, tb = n_ll, th_ll, n_lr, th_lr
        else:
            na, ta, nb, tb = n_rr, th_rr, n_rl, th_rl
        ta = _variant_angle(ta, k)
        tb = _variant_angle(tb, k)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, t, u, v = _lsl(na, ta, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _LSL + k, fx, False, 3, t, u, v, 0.0, 0.0))
            if prune:
                cut = best + PRUNE_RTOL * (1.0 + best)
        ok, t, u, v = _lsr(nb, tb, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _LSR + k, fx, False, 3, t, u, v, 0.0, 0.0))
    for k in range(4):
        fx = 1.0 if (k & 1) == 0 else -1.0
        P = phi if (k == 0 or k == 3) else -phi
        if k < 2:
            na, ta, nb, tb = n_ll, th_ll, n_lr, th_lr
            nab, tab, nbb, tbb = n_ll, phi - th_ll, n_rl, phi - th_rl
        else:
            na, ta, nb, tb = n_rr, th_rr, n_rl, th_rl
            nab, tab, nbb, tbb = n_rr, phi - th_rr, n_lr, phi - th_lr
        ta = _variant_angle(ta, k)
        tb = _variant_angle(tb, k)
        tab = _variant_angle(_wrap(tab), k)
        tbb = _variant_angle(_wrap(tbb), k)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        # C|C|C and C|CC, then CC|C from the backwards goal
        ok, t, u, v = _lrl(na, ta, P, eps, cut)
        if ok:
            slot = _CCC + k if v >= 0.0 else _CCCM + k
            best = min(best, _put(lens, segs, slot, fx, False, 3, t, u, v, 0.0, 0.0))
        ok, t, u, v = _lrl(nab, tab, P, eps, cut)
        if ok:
            slot = _CCC + k if v >= 0.0 else _CCCB + k
            best = min(best, _put(lens, segs, slot, fx, True, 3, t, u, v, 0.0, 0.0))
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, t, u, v = _lrlr_a(nb, tb, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCCCA + k, fx, False, 4, t, u, -u, v, 0.0))
        ok, t, u, v = _lrlr_b(nb, tb, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCCCB + k, fx, False, 4, t, u, u, v, 0.0))
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, t, u, v = _lrsl(na, ta, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCSCA + k, fx, False, 4, t, -HALF_PI, u, v, 0.0))
        ok, t, u, v = _lrsr(nb, tb, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCSCB + k, fx, False, 4, t, -HALF_PI, u, v, 0.0))
        ok, t, u, v = _lrsl(nab, tab, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCSCC_ + k, fx, True, 4, t, -HALF_PI, u, v, 0.0))
        ok, t, u, v = _lrsr(nbb, tbb, P, eps, cut)
        if ok:
            best = min(best, _put(lens, segs, _CCSCD + k, fx, True, 4, t, -HALF_PI, u, v, 0.0))
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, t, u, v = _lrslr(nb, tb, P, eps, cut)
        if ok:
            best = min(
                best, _put(lens, segs, _CCSCC + k, fx, False, 5, t, -HALF_PI, u, -HALF_PI, v)
            )
    return best


@njit(cache=True, inline="always")
def _variant_angle(th, k):
    """Angle of the centre vector of variant k, given the angle of its source vector:
    k = 0 (ξ, η), 1 (-ξ, η), 2 (ξ, -η), 3 (-ξ, -η)."""
    if k == 0:
        return th
    if k == 1:
        return _wrap(PI - th)
    if k == 2:
        return _wrap(-th)
    return _wrap(th + PI)


@njit(cache=True, inline="always")
def _normalise(sx, sy, st, gx, gy, gt, r):
    """The goal in the start frame, positions divided by the radius, and the absolute
    rounding error of those positions (from the size of the input coordinates)."""
    c = math.cos(st)
    s = math.sin(st)
    dx = gx - sx
    dy = gy - sy
    x = (c * dx + s * dy) / r
    y = (c * dy - s * dx) / r
    eps = 1e-15 * (abs(sx) + abs(sy) + abs(gx) + abs(gy)) / r
    return x, y, _wrap_any(gt - st), eps


@njit(cache=True, inline="always")
def _pick(lens, best, ties_row):
    """Mark ties in ``ties_row`` and return the representative (lowest tied slot)."""
    lim = best + TIE_RTOL * (1.0 + best)
    rep = -1
    for k in range(NWORDS):
        tied = lens[k] <= lim
        ties_row[k] = tied
        if tied and rep < 0:
            rep = k
    return rep


# Queries per parallel work item; a batch of at most one block runs serially (a parallel
# launch costs about 10 µs).
_BLOCK = 512


@njit(cache=True)
def _distance_rows(start, goal, radius, out, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        out[i] = r * _solve(x, y, p, e, lens, segs, True)


@njit(cache=True)
def _shortest_rows(start, goal, radius, length, word, segments, ties, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        best = _solve(x, y, p, e, lens, segs, True)
        rep = _pick(lens, best, ties[i])
        length[i] = r * best
        word[i] = rep
        for j in range(NSEG):
            segments[i, j] = r * segs[rep, j]


@njit(cache=True)
def _all_rows(start, goal, radius, lengths, segments, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.zeros((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        segs[:, :] = 0.0
        _solve(x, y, p, e, lens, segs, False)
        for k in range(NWORDS):
            lengths[i, k] = r * lens[k]
            for j in range(NSEG):
                segments[i, k, j] = r * segs[k, j]


@njit(cache=True, parallel=True)
def _distance_par(start, goal, radius, out):
    n = out.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _distance_rows(start, goal, radius, out, b * _BLOCK, min(n, (b + 1) * _BLOCK))


@njit(cache=True, parallel=True)
def _shortest_par(start, goal, radius, length, word, segments, ties):
    n = length.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _shortest_rows(
            start, goal, radius, length, word, segments, ties, b * _BLOCK, min(n, (b + 1) * _BLOCK)
        )


@njit(cache=True, parallel=True)
def _all_par(start, goal, radius, lengths, segments):
    n = lengths.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _all_rows(start, goal, radius, lengths, segments, b * _BLOCK, min(n, (b + 1) * _BLOCK))


def distance_kernel(start, goal, radius, out):
    """``out[i]`` = shortest length from ``start[i]`` to ``goal[i]``; flat contiguous
    ``(n, 3), (n, 3), (n,)`` inputs."""
    if out.shape[0] <= _BLOCK:
        _distance_rows(start, goal, radius, out, 0, out.shape[0])
    else:
        _distance_par(start, goal, radius, out)


def shortest_kernel(start, goal, radius, length, word, segments, ties):
    """Optimal length, representative word (first tied slot), its signed segments (length
    units) and the tie mask."""
    if length.shape[0] <= _BLOCK:
        _shortest_rows(start, goal, radius, length, word, segments, ties, 0, length.shape[0])
    else:
        _shortest_par(start, goal, radius, length, word, segments, ties)


def all_kernel(start, goal, radius, lengths, segments):
    """Every word's length ``(n, 48)`` (inf where infeasible) and signed segments
    ``(n, 48, 5)`` (0 where infeasible)."""
    if lengths.shape[0] <= _BLOCK:
        _all_rows(start, goal, radius, lengths, segments, 0, lengths.shape[0])
    else:
        _all_par(start, goal, radius, lengths, segments)


@njit(cache=True)
def shortest_scalar(sx, sy, st, gx, gy, gt, r):
    """One query: ``(word, length, s0, s1, s2, s3, s4)`` (segments in length units)."""
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    ties = np.empty(NWORDS, dtype=np.bool_)
    x, y, p, e = _normalise(sx, sy, st, gx, gy, gt, r)
    best = _solve(x, y, p, e, lens, segs, True)
    rep = _pick(lens, best, ties)
    row = segs[rep]
    return rep, r * best, r * row[0], r * row[1], r * row[2], r * row[3], r * row[4]
