"""Compiled scalar kernels of :mod:`ksynth.synthesis.nearby` (numba, loaded on first use).

Everything is in the start-at-identity frame of :mod:`ksynth.synthesis.continuation`: a
word ``word[:n]`` of control indices with durations ``dur[:n]`` runs from the identity to
the goal ``g = start⁻¹ ∘ goal``, and ``mu = (k1, k2, λ3)`` is its multiplier there
(``H_u(identity) = μ · tw[u]``). Newton's method (:func:`_polish`) and the exact maximum
condition (:func:`_margin`) are those of the continuation, reused through
:mod:`ksynth._kernels.search.polish`; this module only wraps them for one word
(or a few) at a time, without the parallel batch.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry import flow_step as _flow
from .search.polish import margin as _margin
from .search.polish import polish as _polish

#: Fields of the ``out`` row of :func:`continue_word`.
RES, MARGIN, LAG, LENGTH, SHORTEST, SLOT = range(6)


@njit(cache=True)
def lagrange_mu(tw, word, dur, n, mu):  # pragma: no cover - compiled
    """Least-squares ``μ`` of ``A(t) μ = 1`` (rows: segments of positive duration).

    Row ``i`` is the spatial twist of segment ``i`` at its start pose (references §2.3).
    Returns the largest residual ``|A_i μ - 1|`` (inf when fewer than three rows).
    """
    a = np.zeros((n, 3))
    b = np.ones(n)
    x = 0.0
    y = 0.0
    th = 0.0
    m = 0
    for q in range(n):
        u = word[q]
        if dur[q] > 0.0:
            c = math.cos(th)
            s = math.sin(th)
            w = tw[u, 2]
            a[m, 0] = c * tw[u, 0] - s * tw[u, 1] + w * y
            a[m, 1] = s * tw[u, 0] + c * tw[u, 1] - w * x
            a[m, 2] = w
            m += 1
        x, y, th = _flow(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    if m < 3:
        mu[:] = np.nan
        return np.inf
    sol = np.linalg.lstsq(a[:m], b[:m])[0]
    worst = 0.0
    for r in range(m):
        v = abs(a[r, 0] * sol[0] + a[r, 1] * sol[1] + a[r, 2] * sol[2] - 1.0)
        if v > worst:
            worst = v
    for r in range(3):
        mu[r] = sol[r]
    return worst


@njit(cache=True)
def end_pose(tw, word, dur, n):  # pragma: no cover - compiled
    """End pose ``(x, y, θ)`` (θ not wrapped) of the word from the identity."""
    x = 0.0
    y = 0.0
    th = 0.0
    for q in range(n):
        u = word[q]
        x, y, th = _flow(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    return x, y, th


@njit(cache=True)
def continue_word(tw, cb, rot, word, n, dur, mu, gx, gy, gth, maxit, out):  # pragma: no cover
    """Newton on the word's square Lagrange system to the goal, then its maximum condition.

    ``dur[:n]`` and ``mu`` are the starting point and are updated in place. ``out`` (6,)
    receives: the final residual, ``max H_u - 1`` along the path, the largest Lagrange
    residual, the length, the shortest segment and its slot. A word of fewer than three
    segments solves the endpoint only (its multiplier is a family: margin ``inf``).
    """
    r = _polish(tw, word, dur, n, mu, gx, gy, gth, maxit)
    out[RES] = r
    total = 0.0
    shortest = np.inf
    slot = -1
    for q in range(n):
        total += dur[q]
        if dur[q] < shortest:
            shortest = dur[q]
            slot = q
    out[LENGTH] = total
    out[SHORTEST] = shortest
    out[SLOT] = slot
    out[MARGIN] = np.inf
    out[LAG] = np.inf
    if n >= 3 and r < 1e-6:
        a, b = _margin(tw, cb, rot, word, dur, n, mu)
        out[MARGIN] = a
        out[LAG] = b


@njit(cache=True)
def continue_many(tw, cb, rot, words, nseg, dur, mu, gx, gy, gth, maxit, out):  # pragma: no cover
    """:func:`continue_word` for each row ``p`` of ``words (P, K)`` (serial; a few rows)."""
    for p in range(words.shape[0]):
        continue_word(tw, cb, rot, words[p], nseg[p], dur[p], mu[p], gx, gy, gth, maxit, out[p])
