"""The search: every word up to a length, insertion where the maximum condition fails,
refinement of seeds. Imports every other module of the package.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .chain import _log_so3
from .common import INSERT_FROM, INSERT_GAIN, KEEP, MAXN, TOL_INSERT
from .extremal import sample_stage
from .newton import violation
from .words import _compact, _inserted, _push, _uniform, solve_word, tidy


@njit(cache=True)
def insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts):  # pragma: no cover  # fmt: skip
    """Lengthen the ``INSERT_FROM`` shortest candidates where the maximum condition fails:
    the control with the largest ``H_u - 1`` is inserted where it peaks (three trial
    durations) and the longer word solved again, while that shortens the path."""
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    mu = np.zeros(6)
    out = np.zeros(3)
    w2 = np.zeros(MAXN, np.int64)
    t2 = np.zeros(MAXN)
    mu2 = np.zeros(6)
    first_len = keep_len.copy()
    first_n = keep_n.copy()
    first_w = keep_w.copy()
    first_t = keep_t.copy()
    first_mu = keep_mu.copy()
    for c in range(INSERT_FROM):
        if first_len[c] == np.inf:
            break
        n = first_n[c]
        word[:] = first_w[c]
        t[:] = first_t[c]
        mu[:] = first_mu[c]
        L = first_len[c]
        for _rounds in range(12):
            v = violation(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, out)
            if v <= TOL_INSERT or n + 2 > MAXN:
                break
            i = int(out[0])
            tau = out[1]
            u = int(out[2])
            better = False
            nn = 0
            L2 = np.inf
            for eps in (1e-3, 3e-2, 1e-1):
                nn, L2 = _inserted(word, n, t, i, tau, u, eps * (1.0 + L), w2, t2, mu2,
                                   R0, p0, V, W, RATE, AX, CEN, free)  # fmt: skip
                counts[2] += 1
                if L2 < L - INSERT_GAIN * (1.0 + L):
                    better = True
                    break
            if not better:
                # the peak sits on a sliver or a segment the word cannot lengthen: try
                # the violating control in that segment's place
                for j in range(n):
                    w2[j] = word[j]
                    t2[j] = t[j]
                w2[i] = u
                nn = _compact(w2, n, t2, 0.0)
                L2 = solve_word(w2, nn, t2[:nn], mu2, R0, p0, V, W, RATE, AX, CEN, free)
                counts[2] += 1
                better = L2 < L - INSERT_GAIN * (1.0 + L)
            if not better:
                break
            n = nn
            L = L2
            word[:] = w2
            t[:] = t2
            mu[:] = mu2
            _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L, word, n, t, mu)


@njit(cache=True)
def refine(R0, p0, V, W, RATE, AX, CEN, free, seed_n, seed_w, seed_t):  # pragma: no cover
    """Solve the given seed words from their durations, then :func:`insert_stage`; returns
    the keep list as :func:`search` does (with zero counters but the insertions)."""
    keep_len = np.full(KEEP, np.inf)
    keep_n = np.zeros(KEEP, np.int64)
    keep_w = np.full((KEEP, MAXN), -1, np.int64)
    keep_t = np.zeros((KEEP, MAXN))
    keep_mu = np.zeros((KEEP, 6))
    counts = np.zeros(4, np.int64)
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    mu = np.zeros(6)
    for k in range(seed_n.shape[0]):
        n = seed_n[k]
        word[:] = seed_w[k]
        t[:] = seed_t[k]
        L = solve_word(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free)
        if L < np.inf:
            counts[1] += 1
            nn = tidy(word, n, t, RATE)
            L2 = solve_word(word, nn, t[:nn], mu, R0, p0, V, W, RATE, AX, CEN, free)
            if L2 < np.inf:
                _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L2, word, nn, t, mu)
    insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts)  # fmt: skip
    return keep_len, keep_n, keep_w, keep_t, keep_mu, counts


#: Seeds drawn, then solved, then kept, a block at a time (bounds the scratch of :func:`search`).
BLOCK = 4096
#: Interleaved stripes of a block (the unit a parallel loop would split between threads).
STRIPES = 64


@njit(cache=True)
def _solve_block(nb, bn, bw, bt, R0, p0, V, W, RATE, AX, CEN, free, rL, rn, rw, rt, rmu,
                 rok):  # pragma: no cover  # fmt: skip
    """Solve seeds ``0 .. nb - 1`` of a block, each on its own (in interleaved stripes):
    :func:`solve_word`, then :func:`tidy` and solved again where that changed the word.
    ``rok``: 0 failed, 1 solved but the tidied word failed, 2 kept (``rL``, ``rn``, ``rw``,
    ``rt``, ``rmu``). Serial: a ``prange`` over the stripes gives the same answers but was
    no faster on a shared 2-core machine, and numba's OpenMP layer then kills forked
    children that search again (docs/spatial_search.md, "Speed")."""
    for s in range(STRIPES):
        word = np.zeros(MAXN, np.int64)
        t = np.zeros(MAXN)
        mu = np.zeros(6)
        for k in range(s, nb, STRIPES):
            n = bn[k]
            for j in range(MAXN):
                word[j] = bw[k, j]
                t[j] = bt[k, j]
            rok[k] = 0
            L = solve_word(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free)
            if L < np.inf:
                rok[k] = 1
                nn = tidy(word, n, t, RATE)
                L2 = 0.0
                for j in range(nn):
                    L2 += t[j]
                if nn != n or abs(L2 - L) > 1e-14:
                    L2 = solve_word(word, nn, t[:nn], mu, R0, p0, V, W, RATE, AX, CEN, free)
                if L2 < np.inf:
                    rok[k] = 2
                    rL[k] = L2
                    rn[k] = nn
                    for j in range(MAXN):
                        rw[k, j] = word[j]
                        rt[k, j] = t[j]
                    for a in range(6):
                        rmu[k, a] = mu[a]


@njit(cache=True)
def _flush(nb, bn, bw, bt, R0, p0, V, W, RATE, AX, CEN, free, rL, rn, rw, rt, rmu, rok,
           keep_len, keep_n, keep_w, keep_t, keep_mu, counts):  # pragma: no cover  # fmt: skip
    """Solve a block of seeds (:func:`_solve_block`) and keep its results in seed order."""
    if nb == 0:
        return
    _solve_block(nb, bn, bw, bt, R0, p0, V, W, RATE, AX, CEN, free, rL, rn, rw, rt, rmu, rok)
    for k in range(nb):
        if rok[k] >= 1:
            counts[1] += 1
        if rok[k] == 2:
            _push(keep_len, keep_n, keep_w, keep_t, keep_mu, rL[k], rw[k], rn[k], rt[k], rmu[k])


@njit(cache=True)
def search(
    R0, p0, V, W, RATE, AX, CEN, OPP, free, nmax, starts, dof, tscale, seed, nsamp, nseeds
):  # pragma: no cover
    """All words of up to ``nmax`` segments (no control twice in a row, no control next to
    its reverse ``OPP``), ``starts`` seeds each (4 for words longer than ``dof``, the
    dimension of the reachable set: their solutions form families that Levenberg–Marquardt
    lands on from anywhere, and the Lagrange step then slides along them), then insertion
    where the maximum condition fails on the best candidates; with ``nsamp > 0`` the
    extremals of ``nsamp`` sampled multipliers seed the Lagrange system too
    (:func:`sample_stage`, up to the shortest time found so far). Returns the keep list
    ``(len, n, word, t, mu)`` sorted by length and counters ``(words tried, words
    solved, insertions, extremals integrated)``."""
    m = V.shape[0]
    keep_len = np.full(KEEP, np.inf)
    keep_n = np.zeros(KEEP, np.int64)
    keep_w = np.full((KEEP, MAXN), -1, np.int64)
    keep_t = np.zeros((KEEP, MAXN))
    keep_mu = np.zeros((KEEP, 6))
    state = np.array([seed], np.uint64)
    counts = np.zeros(4, np.int64)
    perm = np.zeros((MAXN, max(starts, 1)), np.int64)
    # the seeds of a block of words are drawn in order, solved (each on its own), and their
    # results kept in the order drawn: the same keep list as one seed after another
    bn = np.zeros(BLOCK, np.int64)
    bw = np.zeros((BLOCK, MAXN), np.int64)
    bt = np.zeros((BLOCK, MAXN))
    rL = np.full(BLOCK, np.inf)
    rn = np.zeros(BLOCK, np.int64)
    rw = np.zeros((BLOCK, MAXN), np.int64)
    rt = np.zeros((BLOCK, MAXN))
    rmu = np.zeros((BLOCK, 6))
    rok = np.zeros(BLOCK, np.int64)
    nb = 0
    for n in range(1, nmax + 1):
        idx = np.zeros(n, np.int64)
        done = False
        while not done:
            okw = True
            for j in range(1, n):
                if idx[j] == idx[j - 1] or OPP[idx[j]] == idx[j - 1]:
                    okw = False
                    break
            if okw:
                counts[0] += 1
                # a Latin hypercube of seeds: each duration visits every 1/starts band once
                for j in range(n):
                    for s_ in range(starts):
                        perm[j, s_] = s_
                    for s_ in range(starts - 1, 0, -1):
                        r_ = int(_uniform(state) * (s_ + 1))
                        tmp = perm[j, s_]
                        perm[j, s_] = perm[j, r_]
                        perm[j, r_] = tmp
                ns = starts if n <= dof else min(starts, 4)
                for s_ in range(ns):
                    bn[nb] = n
                    for j in range(n):
                        bw[nb, j] = idx[j]
                        r = RATE[idx[j]]
                        hi = tscale if r == 0.0 else min(tscale, 2.0 * math.pi / r)
                        bt[nb, j] = hi * (perm[j, s_] + 0.1 + 0.8 * _uniform(state)) / starts
                    nb += 1
                    if nb == BLOCK:
                        _flush(nb, bn, bw, bt, R0, p0, V, W, RATE, AX, CEN, free, rL, rn, rw, rt,
                               rmu, rok, keep_len, keep_n, keep_w, keep_t, keep_mu, counts)  # fmt: skip
                        nb = 0
            # next word (odometer)
            j = n - 1
            while j >= 0:
                idx[j] += 1
                if idx[j] < m:
                    break
                idx[j] = 0
                j -= 1
            if j < 0:
                done = True
    _flush(nb, bn, bw, bt, R0, p0, V, W, RATE, AX, CEN, free, rL, rn, rw, rt, rmu, rok,
           keep_len, keep_n, keep_w, keep_t, keep_mu, counts)  # fmt: skip
    if nsamp > 0:
        # the time bound of the extremals: the best time so far, else a multiple of the
        # lower bound max(distance / fastest speed, angle / fastest rate), growing
        vmax = 0.0
        wmax = 0.0
        for u in range(m):
            vmax = max(vmax, math.sqrt(V[u, 0] ** 2 + V[u, 1] ** 2 + V[u, 2] ** 2))
            wmax = max(wmax, RATE[u])
        r = np.empty(3)
        ang = 0.0 if free else _log_so3(R0, r)
        dist = math.sqrt(p0[0] ** 2 + p0[1] ** 2 + p0[2] ** 2)
        lb = max(dist / vmax if vmax > 0 else 0.0, ang / wmax if wmax > 0 else 0.0)
        lb = max(lb, 1e-3 * tscale)
        for rnd in range(3):
            Tmax = keep_len[0] if keep_len[0] < np.inf else (1.3 + rnd) * lb
            sample_stage(R0, p0, V, W, RATE, AX, CEN, free, nsamp // 3, nseeds, Tmax,
                         seed + np.uint64(rnd), keep_len, keep_n, keep_w, keep_t, keep_mu,
                         counts)  # fmt: skip
    insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts)  # fmt: skip
    return keep_len, keep_n, keep_w, keep_t, keep_mu, counts
