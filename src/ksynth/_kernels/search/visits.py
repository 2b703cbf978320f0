"""The extremal of one sampled multiplier on an arc, read as visits of the goal's control:
each visit's residual, start time, word-prefix hash and near misses (references §3.4)."""

from __future__ import annotations

import math

import numpy as np

from .common import INF, TWO_PI, internal, mod2pi
from .integrate import coef, integrate, select, visit


@internal
def argsort(a, n, out):  # pragma: no cover - compiled
    """Indices sorting ``a[:n]`` ascending into ``out[:n]`` (Shell's sort with Ciura's gaps;
    a few lines that compile in milliseconds, where ``np.argsort`` costs seconds)."""
    for q in range(n):
        out[q] = q
    for gap in (701, 301, 132, 57, 23, 10, 4, 1):
        for q in range(gap, n):
            v = out[q]
            r = q
            while r >= gap and a[out[r - gap]] > a[v]:
                out[r] = out[r - gap]
                r -= gap
            out[r] = v


@internal
def settled(P_nv, P_h, P_def, P_e, a, b, c):  # pragma: no cover - compiled
    """Whether three consecutive geometric samples ``a, b, c`` (towards a focus) show every
    visit converging to a value away from zero, with one word structure.

    The residuals of an analytic family converge geometrically as the samples approach the
    focus (the step shrinks by 0.3 each time): when each visit's last change is at most half
    the one before and its value exceeds four times that change, the rest of the descent
    moves it by less than its distance from zero, and no root lies closer to the focus. A
    change of structure (a segment appearing or vanishing near the focus, the far and
    near-straight goals' roots) or a residual that does not settle keeps the descent going.
    """
    n = P_nv[a]
    if P_nv[b] != n or P_nv[c] != n:
        return False
    for q in range(n):
        if P_h[a, q] != P_h[b, q] or P_h[b, q] != P_h[c, q]:
            return False
        if P_def[a, q] != P_def[b, q] or P_def[b, q] != P_def[c, q]:
            return False
        if not P_def[c, q]:
            continue
        d1 = abs(P_e[b, q] - P_e[a, q])
        d2 = abs(P_e[c, q] - P_e[b, q])
        if d2 > 0.5 * d1 or abs(P_e[c, q]) <= 4.0 * d2 or P_e[c, q] == 0.0:
            return False
        if (P_e[c, q] > 0.0) != (P_e[a, q] > 0.0):
            return False
    return True


@internal
def near_miss(k1, k2, c, H, tw, cb, rot, u, x, y, th, dur, nxt):  # pragma: no cover
    """How close another control comes to overtaking inside a rotation segment.

    The largest ``peak - H`` over the controls ``j != u, nxt`` whose switching function
    ``C + R cos(...)`` peaks strictly inside the segment (a negative number: they do not
    switch). Where it rises to 0 between two samples, a window of multipliers (an *island*)
    has an extra switch there that the samples on both sides do not show.
    """
    if not rot[u]:
        return -INF
    m = tw.shape[0]
    cth = math.cos(th)
    sth = math.sin(th)
    w = tw[u, 2]
    a = abs(w)
    s = 1.0 if w > 0 else -1.0
    g = -INF
    for j in range(m):
        if j == u or j == nxt:
            continue
        A, B, C = coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
        R = math.hypot(A, B)
        gap = C + R - H
        if gap <= g or gap > 0.0:
            continue
        tp = mod2pi(math.atan2(s * B, A)) / a
        if tp > 1e-9 and tp < dur - 1e-9:
            g = gap
    return g


@internal
def sample(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tmax, nmax, force, near,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, out_e, out_t0, out_def, out_h, out_k,
):  # pragma: no cover - compiled  # fmt: skip
    """Integrate the extremal of ``μ(ψ)`` and record the visits of ``j``.

    Returns ``(nv, G, hash)``: the number of visits, the closest near miss
    (:func:`near_miss`, when ``near``) and the hash of the whole word; ``out_*[q]`` hold
    the residual, the start time of the visit, whether the residual is defined, the hash of
    the word up to the visit and the number of segments up to and including it.
    """
    cp = math.cos(psi)
    sp = math.sin(psi)
    k1 = cp * basis[0, 0] + sp * basis[1, 0]
    k2 = cp * basis[0, 1] + sp * basis[1, 1]
    c = cp * basis[0, 2] + sp * basis[1, 2]
    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
    h = np.uint64(1469598103934665603)
    if H <= 1e-12 or math.hypot(k1, k2) < 1e-12:
        return 0, -INF, h
    dummy = np.zeros(1)
    u0 = i if force else select(k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, i, cand)
    n, _st, _x, _y, _th, _t, _u = integrate(
        k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, 0.0, u0, Tmax, nmax,
        np.int64(0), dummy, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
    )  # fmt: skip
    nv = np.int64(0)
    G = -INF
    for q in range(n):
        h = (h ^ np.uint64(seg_u[q] + 1)) * np.uint64(1099511628211)
        if near:
            nxt = seg_u[q + 1] if q + 1 < n else -1
            g = near_miss(
                k1, k2, c, H, tw, cb, rot, seg_u[q], seg_x[q], seg_y[q], seg_th[q], seg_d[q], nxt
            )
            if g > G:
                G = g
        if seg_u[q] != j:
            continue
        if nv >= out_e.shape[0]:
            break
        ok, e, _tg = visit(
            k1, k2, tw, cb, rot, j, seg_x[q], seg_y[q], seg_th[q], seg_d[q], gx, gy, gth, rgx, rgy
        )
        out_e[nv] = e
        out_t0[nv] = seg_t0[q]
        out_def[nv] = ok
        out_h[nv] = h
        out_k[nv] = q + 1
        nv += 1
    return nv, G, h


@internal
def whirl_angle(basis, wi, lo, hi):  # pragma: no cover - compiled
    """The angle ψ in ``(lo, hi)`` of the whirl multiplier ``μ = (0, 0, sign ω_i)`` on the
    arc's great circle, or NaN when the circle misses it (the two controls' rates differ)
    or the arc does not contain it."""
    a = basis[0, 2]
    b = basis[1, 2]
    if wi == 0.0 or abs(a * a + b * b - 1.0) > 1e-12:
        return math.nan
    pw = math.atan2(b, a) if wi > 0.0 else math.atan2(-b, -a)
    while pw <= lo:
        pw += TWO_PI
    while pw - TWO_PI > lo:
        pw -= TWO_PI
    return pw if pw < hi else math.nan


@internal
def visit_at(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
):  # pragma: no cover - compiled  # fmt: skip
    """Residual of the visit that ends the first ``nseg`` segments at ``μ(ψ)``.

    Returns ``(ok, e, tau_goal, hash, k1, k2, c, H)``; ``ok`` is False when the extremal
    does not have ``nseg`` segments ending in ``j``.
    """
    cp = math.cos(psi)
    sp = math.sin(psi)
    k1 = cp * basis[0, 0] + sp * basis[1, 0]
    k2 = cp * basis[0, 1] + sp * basis[1, 1]
    c = cp * basis[0, 2] + sp * basis[1, 2]
    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
    h = np.uint64(1469598103934665603)
    if H <= 1e-12 or math.hypot(k1, k2) < 1e-12:
        return False, 0.0, 0.0, h, k1, k2, c, H
    dummy = np.zeros(1)
    u0 = i if force else select(k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, i, cand)
    n, _st, _x, _y, _th, _t, _u = integrate(
        k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, 0.0, u0, Tbig, nseg,
        np.int64(0), dummy, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
    )  # fmt: skip
    if n < nseg or seg_u[nseg - 1] != j:
        return False, 0.0, 0.0, h, k1, k2, c, H
    for q in range(n):
        h = (h ^ np.uint64(seg_u[q] + 1)) * np.uint64(1099511628211)
    q = nseg - 1
    ok, e, tg = visit(
        k1, k2, tw, cb, rot, j, seg_x[q], seg_y[q], seg_th[q], seg_d[q], gx, gy, gth, rgx, rgy
    )
    return ok, e, tg, h, k1, k2, c, H


@internal
def e_at(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
):  # pragma: no cover - compiled  # fmt: skip
    """``(ok, e, hash)`` of :func:`visit_at`."""
    ok, e, _tg, h, _k1, _k2, _c, _H = visit_at(
        psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    return ok, e, h
