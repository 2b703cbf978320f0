"""The candidate store: every path found lowers the time bound of the rest of the search."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...geometry._kernels import wrap
from .common import INF
from .integrate import endpoint_ok, forward
from .polish import polish


@njit(cache=True)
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
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    TH = np.empty(n + 1)
    forward(tw, word, dur, n, X, Y, TH)
    Tsum = 0.0
    for q in range(n):
        Tsum += dur[q]
    size = math.hypot(gx, gy) + Tsum
    perr = max(abs(X[n] - gx), abs(Y[n] - gy))
    herr = abs(wrap(TH[n] - gth))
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
    return ncand, T
