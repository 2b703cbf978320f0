"""The candidate store: every path found lowers the time bound of the rest of the search."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .common import INF, internal
from .integrate import endpoint_error, endpoint_ok
from .polish import polish


@internal
def add_candidate(
    tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, dur, n, k1, k2, c, H, fam,
):  # pragma: no cover - compiled  # fmt: skip
    """Store a candidate (merging equal neighbours and dropping zero segments).

    Every candidate lowers the time bound of the rest of the search, so it is stored only
    when it reaches the goal as :func:`endpoint_ok` judges the final answer (position
    within ``1e-11`` of the query's size, goal distance plus path length; heading within
    ``1e-11`` rad): a looser test lets a near miss (a straight run 1e-8 beside the goal)
    lower the bound below the true optimum. A near miss within ``1e-3`` is first polished
    by Newton on its word's Lagrange system (:func:`polish`). Returns ``(ncand, T)``,
    ``T = inf`` for a rejected one.
    """
    perr, herr, size = endpoint_error(tw, word, dur, n, gx, gy, gth)
    if perr > 1e-11 * size + 1e-300 or herr > 1e-11:
        # a near miss: the multiplier of a root is known only to rounding of the scan (a
        # double root of the singular quadratic, a far goal that amplifies it); Newton on
        # the word's Lagrange system decides whether a path of this word reaches the goal
        if perr > 1e-3 * size or herr > 1e-3 or H <= 0.0:
            return ncand, INF
        word = word[:n].copy()
        dur = dur[:n].copy()
        mu = np.empty(3)
        mu[0] = k1 / H
        mu[1] = k2 / H
        mu[2] = c / H
        polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        if not endpoint_ok(tw, word, dur, n, gx, gy, gth):
            return ncand, INF
        k1 = mu[0]
        k2 = mu[1]
        c = mu[2]
        H = 1.0
    if ncand >= cw.shape[0]:
        # replace the worst candidate when full
        worst = np.int64(0)
        for q in range(ncand):
            if cT[q] > cT[worst]:
                worst = q
        slot = worst
    else:
        slot = ncand
        ncand += 1
    m = np.int64(0)
    T = 0.0
    for q in range(n):
        d = dur[q]
        if d <= 1e-14:
            continue
        if m > 0 and cw[slot, m - 1] == word[q]:
            cd[slot, m - 1] += d
        else:
            if m >= cw.shape[1]:
                break
            cw[slot, m] = word[q]
            cd[slot, m] = d
            m += 1
        T += d
    cn[slot] = m
    cmu[slot, 0] = k1 / H
    cmu[slot, 1] = k2 / H
    cmu[slot, 2] = c / H
    cT[slot] = T
    cfam[slot] = fam
    # the same endpoint by a shorter word: store it too (finish re-solves its multiplier)
    w2 = np.empty(m, np.int64)
    d2 = np.empty(m)
    for q in range(m):
        w2[q] = cw[slot, q]
        d2[q] = cd[slot, q]
    T2 = shortcut(tw, w2, d2, m)
    # judged again on its own size: a whole turn dropped from a near miss can leave a
    # shorter path that misses the goal by more than its (smaller) tolerance
    if T2 < T * (1.0 - 1e-12) and endpoint_ok(tw, w2, d2, m, gx, gy, gth):
        if ncand < cw.shape[0]:
            s2 = ncand
            ncand += 1
            for q in range(m):
                cw[s2, q] = w2[q]
                cd[s2, q] = d2[q]
            cn[s2] = m
            cmu[s2, 0] = cmu[slot, 0]
            cmu[s2, 1] = cmu[slot, 1]
            cmu[s2, 2] = cmu[slot, 2]
            cT[s2] = T2
            cfam[s2] = fam
            T = T2
    return ncand, T


@njit(cache=True)
def shortcut(tw, word, dur, n):  # pragma: no cover - compiled
    """Shorten rotation segments without moving any pose after them; returns the new time.

    A rotation about a body-fixed centre by a whole turn is the identity, and by an angle
    ``φ`` it equals the rotation about the same centre the other way by ``2π - |φ|``. So a
    segment of control ``u`` turning ``|φ| > 2π`` loses its whole turns, and one turning
    more than half a turn is replaced by a control ``v`` with the same body centre and
    the opposite sense when that is shorter in time (``(2π - |φ|)/|ω_v| < |φ|/|ω_u|``):
    the diff drive's and Reeds–Shepp's spins and reverse arcs. Both are exact identities
    of SE(2), so the endpoint is unchanged and the new path is strictly shorter; e.g. the
    far near-straight diff-drive goal ``(1e6, 1e-4, 0)`` reached by ``L F L`` with a final
    turn of ``2π - 1e-10`` becomes ``L F R`` with ``1e-10``. ``word``/``dur`` change in place.
    """
    T = 0.0
    for q in range(n):
        u = word[q]
        wu = tw[u, 2]
        if wu != 0.0:
            per = 2.0 * math.pi / abs(wu)
            if dur[q] >= per:
                dur[q] -= per * math.floor(dur[q] / per)
            phi = abs(wu) * dur[q]
            if phi > math.pi:
                cux = -tw[u, 1] / wu
                cuy = tw[u, 0] / wu
                best = dur[q]
                bv = u
                for v in range(tw.shape[0]):
                    wv = tw[v, 2]
                    if wv * wu >= 0.0:
                        continue
                    cvx = -tw[v, 1] / wv
                    cvy = tw[v, 0] / wv
                    if abs(cvx - cux) + abs(cvy - cuy) > 1e-12 * (1.0 + abs(cux) + abs(cuy)):
                        continue
                    t = (2.0 * math.pi - phi) / abs(wv)
                    if t < best:
                        best = t
                        bv = v
                word[q] = bv
                dur[q] = best
        T += dur[q]
    return T
