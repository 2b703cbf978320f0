"""Words as data: whole turns and slivers tidied away, one word solved end to end, a control
inserted, and the sorted list of the best candidates. Imports ``newton`` and ``common``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .common import SLIVER
from .newton import lagrange, reach


@njit(cache=True)
def _period_reduce(word, n, t, RATE):  # pragma: no cover - compiled
    """Drop whole turns (they return every body point): shorter, same end."""
    for i in range(n):
        r = RATE[word[i]]
        if r > 0.0:
            per = 2.0 * math.pi / r
            if t[i] >= per:
                t[i] = t[i] - per * math.floor(t[i] / per)


@njit(cache=True)
def _compact(word, n, t, eps):  # pragma: no cover - compiled
    """Remove segments shorter than ``eps`` and merge equal neighbours; returns new n."""
    k = 0
    for i in range(n):
        if t[i] <= eps:
            continue
        if k > 0 and word[k - 1] == word[i]:
            t[k - 1] += t[i]
            continue
        word[k] = word[i]
        t[k] = t[i]
        k += 1
    return k


@njit(cache=True)
def tidy(word, n, t, RATE):  # pragma: no cover - compiled
    """Drop whole turns and slivers and merge equal neighbours until nothing changes (a
    merge can make a whole turn); returns the new segment count. The end pose moves by at
    most the slivers."""
    while True:
        _period_reduce(word, n, t, RATE)
        k = _compact(word, n, t, SLIVER)
        if k == n:
            return k
        n = k


@njit(cache=True)
def solve_word(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free):  # pragma: no cover
    """Reach, then minimise on the word; returns the length (inf if it fails)."""
    f = reach(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, 60)
    if f > 1e-6:
        return np.inf
    for a in range(6):
        mu[a] = 0.0
    g = lagrange(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, 40)
    if not g < 1e-9:
        return np.inf
    s = 0.0
    for j in range(n):
        s += t[j]
    return s


@njit(cache=True)
def _inserted(
    word, n, t, i, tau, u, eps, w2, t2, mu2, R0, p0, V, W, RATE, AX, CEN, free
):  # pragma: no cover
    """The word with control ``u`` inserted for ``eps`` at time ``tau`` of segment ``i``,
    solved (into ``w2``, ``t2``, ``mu2``); returns its segment count and length."""
    k = 0
    for j in range(i):
        w2[k] = word[j]
        t2[k] = t[j]
        k += 1
    w2[k] = word[i]
    t2[k] = tau
    k += 1
    w2[k] = u
    t2[k] = eps
    k += 1
    w2[k] = word[i]
    t2[k] = t[i] - tau
    k += 1
    for j in range(i + 1, n):
        w2[k] = word[j]
        t2[k] = t[j]
        k += 1
    nn = _compact(w2, k, t2, 0.0)
    L2 = solve_word(w2, nn, t2[:nn], mu2, R0, p0, V, W, RATE, AX, CEN, free)
    if L2 < np.inf:
        nn2 = tidy(w2, nn, t2, RATE)
        L3 = solve_word(w2, nn2, t2[:nn2], mu2, R0, p0, V, W, RATE, AX, CEN, free)
        if L3 < np.inf:
            return nn2, L3
    return nn, L2


@njit(cache=True)
def _uniform(state):  # pragma: no cover - compiled
    """A 64-bit LCG (Knuth's MMIX constants) in [0, 1): reproducible seeds."""
    state[0] = (state[0] * 6364136223846793005 + 1442695040888963407) & 0xFFFFFFFFFFFFFFFF
    return ((state[0] >> 11) & 0x1FFFFFFFFFFFFF) / 9007199254740992.0


@njit(cache=True)
def _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L, word, n, t, mu):  # pragma: no cover
    """Insert a candidate into the sorted keep list (duplicates of a word and length
    within 1e-12 are dropped)."""
    K = keep_len.shape[0]
    for c in range(K):
        if keep_n[c] == n and abs(keep_len[c] - L) <= 1e-12 * (1.0 + L):
            same = True
            for j in range(n):
                if keep_w[c, j] != word[j]:
                    same = False
                    break
            if same:
                return
    if L >= keep_len[K - 1]:
        return
    pos = K - 1
    while pos > 0 and keep_len[pos - 1] > L:
        keep_len[pos] = keep_len[pos - 1]
        keep_n[pos] = keep_n[pos - 1]
        keep_w[pos] = keep_w[pos - 1]
        keep_t[pos] = keep_t[pos - 1]
        keep_mu[pos] = keep_mu[pos - 1]
        pos -= 1
    keep_len[pos] = L
    keep_n[pos] = n
    keep_w[pos, :] = -1
    keep_t[pos, :] = 0.0
    for j in range(n):
        keep_w[pos, j] = word[j]
        keep_t[pos, j] = t[j]
    keep_mu[pos] = mu
