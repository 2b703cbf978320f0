"""Compiled kernel of synthesis by continuation (numba, loaded on first use)."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .search.polish import margin as _margin  # the kernel has an argument named margin
from .search.polish import polish as _polish


@njit(cache=True, parallel=True)
def polish_batch(
    tw, cb, rot, words, nseg, dur, mu, goals, maxit, res, margin, lag
):  # pragma: no cover
    """Newton on the square Lagrange system of each word, then its exact maximum condition.

    Row ``p``: word ``words[p, :nseg[p]]`` from the identity to ``goals[p]``, starting from
    ``dur[p]`` and ``mu[p]`` (updated in place). ``res`` is the final residual; ``margin``
    and ``lag`` the largest ``H_u - 1`` along the path and the largest Lagrange residual
    (references §2.3, §2.5), through :mod:`ksynth._kernels.search.polish`.
    """
    for p in prange(words.shape[0]):
        n = nseg[p]
        if n == 0:  # the empty path: only the identity goal
            res[p] = max(abs(goals[p, 0]), abs(goals[p, 1]), abs(goals[p, 2]))
            margin[p] = -1.0
            lag[p] = 0.0
            continue
        r = _polish(tw, words[p], dur[p], n, mu[p], goals[p, 0], goals[p, 1], goals[p, 2], maxit)
        res[p] = r
        margin[p] = np.inf
        lag[p] = np.inf
        if r < 1e-6:
            a, b = _margin(tw, cb, rot, words[p], dur[p], n, mu[p])
            margin[p] = a
            lag[p] = b
