"""The whole search for one query (whirls, singular multipliers, the regular scan) and the
final polish of the candidates."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .arcs import arc, goal_twists
from .common import INF, MAXC, MAXN, MAXSEG, NJ
from .integrate import endpoint_ok
from .polish import margin, polish
from .regular import scan_arc
from .singular import singular_family, singular_points
from .whirls import whirls

__all__ = ["MAXC", "MAXN", "MAXSEG", "finish", "search"]


@njit(cache=True)
def search(
    tw, cb, rot, speed, classes, gx, gy, gth, Tub, dpsi, maxdepth, maxev, maxrev, do_regular,
    nseg_max, cw, cd, cn, cmu, cT, cfam, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """All candidate extremals from the identity to ``g = (gx, gy, gth)`` up to time ``Tub``.

    Order: whirls (closed form), singular multipliers on every arc (exact), then the
    regular scan of every arc with the bound lowered to the best candidate so far.

    Parameters
    ----------
    classes : ndarray, shape (nc,)
        Distinct speeds of the translations (the critical ``H/|k|``).
    counters : ndarray of int64, shape (8,)
        Receives: extremals sampled, bisection steps, candidates, singular runs, arcs.

    Returns
    -------
    (ncand, Tub)
    """
    m = tw.shape[0]
    xg = np.empty((m, 3))
    goal_twists(tw, gx, gy, gth, xg)
    cgt = math.cos(gth)
    sgt = math.sin(gth)
    rg = np.zeros((m, 2))
    for j in range(m):
        rg[j, 0] = gx + cgt * cb[j, 0] - sgt * cb[j, 1]
        rg[j, 1] = gy + sgt * cb[j, 0] + cgt * cb[j, 1]
    skip0 = np.zeros(m, np.bool_)
    ncand = np.int64(0)
    ncand, Tub = whirls(tw, cb, rot, gx, gy, gth, Tub, maxrev, cw, cd, cn, cmu, cT, cfam, ncand)
    basis = np.empty((2, 3))
    arcs_b = np.empty((m * m, 2, 3))
    arcs_lo = np.empty(m * m)
    arcs_hi = np.empty(m * m)
    arcs_i = np.empty(m * m, np.int64)
    arcs_j = np.empty(m * m, np.int64)
    na = np.int64(0)
    for i in range(m):
        for j in range(m):
            ok, lo, hi = arc(tw, xg, i, j, basis)
            if not ok:
                continue
            for r in range(2):  # element-wise: an array store compiles shape-error code
                for cc in range(3):
                    arcs_b[na, r, cc] = basis[r, cc]
            arcs_lo[na] = lo
            arcs_hi[na] = hi
            arcs_i[na] = i
            arcs_j[na] = j
            na += 1
    counters[4] = na
    arcs_sp = np.empty((na, 16))
    arcs_nsp = np.zeros(na, np.int64)
    # singular multipliers: a first pass with the free arc at the first encounter only
    # (cheap; usually finds the optimum and lowers the bound), then the full depth
    pts = np.empty(16)
    SMAX = 512
    S_f = np.empty((SMAX, 6))
    S_i = np.empty((SMAX, 5), np.int64)
    S_su = np.empty((SMAX, MAXSEG + 4), np.int64)
    S_sf = np.empty((SMAX, MAXSEG + 4, 5))
    for depth in (1, maxev):
        if depth <= 1 and maxev <= 1 and depth != maxev:
            continue
        for q in range(na):
            i = arcs_i[q]
            j = arcs_j[q]
            for cl in range(classes.shape[0]):
                sigma = classes[cl]
                npt = singular_points(
                    arcs_b[q], arcs_lo[q], arcs_hi[q], i, j, tw, xg, gth, sigma, pts
                )
                if depth == maxev:
                    for r in range(npt):
                        if arcs_nsp[q] < arcs_sp.shape[1]:
                            arcs_sp[q, arcs_nsp[q]] = pts[r]
                            arcs_nsp[q] += 1
                for r in range(npt):
                    psi = pts[r]
                    cp = math.cos(psi)
                    sp = math.sin(psi)
                    k1 = cp * arcs_b[q, 0, 0] + sp * arcs_b[q, 1, 0]
                    k2 = cp * arcs_b[q, 0, 1] + sp * arcs_b[q, 1, 1]
                    c = cp * arcs_b[q, 0, 2] + sp * arcs_b[q, 1, 2]
                    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
                    ncand, Tub = singular_family(
                        k1, k2, c, H, i, j, sigma, tw, cb, rot, speed, gx, gy, gth,
                        rg[j, 0], rg[j, 1], Tub, depth, nseg_max, cw, cd, cn, cmu, cT, cfam,
                        ncand, counters, S_f, S_i, S_su, S_sf,
                    )  # fmt: skip
        if maxev <= 1:
            break
    if do_regular:
        POOL = 2048
        P_psi = np.empty(POOL)
        P_nv = np.zeros(POOL, np.int64)
        P_e = np.empty((POOL, NJ))
        P_t0 = np.empty((POOL, NJ))
        P_def = np.empty((POOL, NJ), np.bool_)
        P_h = np.empty((POOL, NJ), np.uint64)
        P_k = np.empty((POOL, NJ), np.int64)
        SA = np.empty(POOL, np.int64)
        SB = np.empty(POOL, np.int64)
        SD = np.empty(POOL, np.int64)
        for q in range(na):
            i = arcs_i[q]
            j = arcs_j[q]
            ncand, Tub = scan_arc(
                arcs_b[q], arcs_lo[q], arcs_hi[q], i, j, tw, cb, rot, skip0, gx, gy, gth,
                rg[j, 0], rg[j, 1], Tub, dpsi, maxdepth, min(nseg_max, MAXSEG), cw, cd, cn,
                cmu, cT, cfam, ncand,
                counters, P_psi, P_nv, P_e, P_t0, P_def, P_h, P_k, SA, SB, SD,
                arcs_sp[q], arcs_nsp[q],
            )  # fmt: skip
    return ncand, Tub


@njit(cache=True)
def finish(
    tw, cb, rot, gx, gy, gth, cw, cd, cn, cmu, cT, ncand, rel, out_ok, out_res, out_marg
):  # pragma: no cover
    """Polish (Newton) and check (maximum condition) every candidate within ``rel`` of the
    best length; results in place, lengths updated in ``cT``."""
    Tmin = INF
    for q in range(ncand):
        if cT[q] < Tmin:
            Tmin = cT[q]
    for q in range(ncand):
        out_ok[q] = False
        if cT[q] > Tmin * (1.0 + rel) + rel:
            continue
        n = cn[q]
        word = cw[q, :n].copy()
        dur = cd[q, :n].copy()
        mu = cmu[q].copy()
        res = polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        # drop segments that Newton drove to zero and polish again
        m2 = np.int64(0)
        for r in range(n):
            if dur[r] > 1e-13:
                if m2 > 0 and word[m2 - 1] == word[r]:
                    dur[m2 - 1] += dur[r]
                else:
                    word[m2] = word[r]
                    dur[m2] = dur[r]
                    m2 += 1
        if m2 != n:
            n = m2
            res = polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        marg, lag = margin(tw, cb, rot, word, dur, n, mu)
        T = 0.0
        for r in range(n):
            T += dur[r]
            cw[q, r] = word[r]
            cd[q, r] = dur[r]
        cn[q] = n
        for r in range(3):
            cmu[q, r] = mu[r]
        cT[q] = T
        out_res[q] = res
        out_marg[q] = max(marg, lag)
        out_ok[q] = endpoint_ok(tw, word, dur, n, gx, gy, gth)
