"""Compiled kernels of the synthesis maps (numba, loaded on first use)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .geometry import flow_cs

MAX_ROWS = 8  # segments per path handled by batch_multipliers


@njit(cache=True, inline="always")
def _det3(a00, a01, a02, a10, a11, a12, a20, a21, a22):  # pragma: no cover - compiled
    return (
        a00 * (a11 * a22 - a12 * a21)
        - a01 * (a10 * a22 - a12 * a20)
        + a02 * (a10 * a21 - a11 * a20)
    )


@njit(cache=True, parallel=True, nogil=True)
def batch_multipliers(start, controls, durations, twists, mu, residual):  # pragma: no cover
    """``A μ = 1`` per path, rows = spatial twists of the active segments (references §2.3).

    Exactly three active rows: Cramer on ``A``. More: normal equations ``AᵀA μ = Aᵀ1``.
    Fewer, or a singular system (relative determinant below 1e-12), or more than
    ``MAX_ROWS`` active segments: NaN. Poses advance by the shared exact flow step
    (:func:`ksynth._kernels.geometry.flow_cs`).
    """
    n = controls.shape[0]
    chunks = 64  # buffers are allocated per chunk, not per path
    size = (n + chunks - 1) // chunks
    for ci in prange(chunks):
        rows = np.empty((MAX_ROWS, 3))
        g = np.empty((3, 3))
        hv = np.empty(3)
        for i in range(ci * size, min(n, (ci + 1) * size)):
            _one(start[i], controls[i], durations[i], twists, mu[i], residual, i, rows, g, hv)


@njit(cache=True, parallel=True, nogil=True)
def closed_form_cells(
    starts, lens, segs, table, twists, tie_tol, word, best, rep, tied, mu
):  # pragma: no cover - compiled
    """Representative word, length, segments, tie mask and multipliers of grid cells.

    The reductions of a closed-form slice in one pass per cell (no ``(n, W, K)``
    temporaries): ``best = min_w lens``; word ``w`` is tied when
    ``lens[w] <= best + tie_tol (1 + best)`` (the map tie rule); the representative is
    the first tied word; its signed segments ``segs[w]`` map to control indices through
    ``table[w, slot, segment > 0]`` (zero segments unused) and give the multipliers by
    :func:`batch_multipliers`' ``A μ = 1`` from the world start ``starts[i]``.

    ``starts (n, 3)``, ``lens (n, W)``, ``segs (n, W, K)`` (times, signed), ``table
    (W, K, 2)`` int; outputs ``word (n,)`` int16, ``best (n,)``, ``rep (n, K)``, ``tied
    (n, W)`` bool, ``mu (n, 3)``.
    """
    n, nw = lens.shape
    k = segs.shape[2]
    chunks = 64
    size = (n + chunks - 1) // chunks
    for ci in prange(chunks):
        rows = np.empty((MAX_ROWS, 3))
        g = np.empty((3, 3))
        hv = np.empty(3)
        ctrl = np.empty(k, dtype=np.intp)
        dur = np.empty(k)
        res = np.empty(1)
        for i in range(ci * size, min(n, (ci + 1) * size)):
            b = lens[i, 0]
            for w in range(1, nw):
                if lens[i, w] < b:
                    b = lens[i, w]
            best[i] = b
            lim = b + tie_tol * (1.0 + b)
            r = -1
            for w in range(nw):
                t = lens[i, w] <= lim
                tied[i, w] = t
                if t and r < 0:
                    r = w
            word[i] = r
            for j in range(k):
                s = segs[i, r, j] if r >= 0 else 0.0
                rep[i, j] = s
                if s == 0.0:
                    ctrl[j] = -1
                    dur[j] = 0.0
                else:
                    ctrl[j] = table[r, j, 1 if s > 0.0 else 0]
                    dur[j] = abs(s)
            _one(starts[i], ctrl, dur, twists, mu[i], res, 0, rows, g, hv)


@njit(cache=True)
def _one(start, controls, durations, twists, mu, residual, i, rows, g, hv):  # pragma: no cover
    """One path of :func:`batch_multipliers`: ``start (3,)``, ``controls (K,)``,
    ``durations (K,)``; writes ``mu (3,)`` and ``residual[i]``; caller-owned buffers."""
    k = controls.shape[0]
    x, y = start[0], start[1]
    ch, sh = math.cos(start[2]), math.sin(start[2])
    m = 0
    for j in range(k):
        c = controls[j]
        if c < 0:
            continue
        t = durations[j]
        vx, vy, w = twists[c, 0], twists[c, 1], twists[c, 2]
        if t > 0:
            if m < MAX_ROWS:
                rows[m, 0] = ch * vx - sh * vy + w * y
                rows[m, 1] = sh * vx + ch * vy - w * x
                rows[m, 2] = w
            m += 1
        x, y, ch, sh = flow_cs(x, y, ch, sh, vx, vy, w, t)
    mu[0] = mu[1] = mu[2] = np.nan
    residual[i] = np.nan
    if m < 3 or m > MAX_ROWS:
        return
    if m == 3:
        d = _det3(rows[0, 0], rows[0, 1], rows[0, 2], rows[1, 0], rows[1, 1], rows[1, 2],
                  rows[2, 0], rows[2, 1], rows[2, 2])  # fmt: skip
        scale = 1.0
        for r in range(3):
            scale *= math.sqrt(rows[r, 0] ** 2 + rows[r, 1] ** 2 + rows[r, 2] ** 2)
        if not abs(d) > 1e-12 * scale:
            return
        mu[0] = _det3(1.0, rows[0, 1], rows[0, 2], 1.0, rows[1, 1], rows[1, 2],
                         1.0, rows[2, 1], rows[2, 2]) / d  # fmt: skip
        mu[1] = _det3(rows[0, 0], 1.0, rows[0, 2], rows[1, 0], 1.0, rows[1, 2],
                         rows[2, 0], 1.0, rows[2, 2]) / d  # fmt: skip
        mu[2] = _det3(rows[0, 0], rows[0, 1], 1.0, rows[1, 0], rows[1, 1], 1.0,
                         rows[2, 0], rows[2, 1], 1.0) / d  # fmt: skip
    else:
        g[:] = 0.0
        hv[:] = 0.0
        for r in range(m):
            for p in range(3):
                hv[p] += rows[r, p]
                for q in range(3):
                    g[p, q] += rows[r, p] * rows[r, q]
        d = _det3(g[0, 0], g[0, 1], g[0, 2], g[1, 0], g[1, 1], g[1, 2], g[2, 0], g[2, 1], g[2, 2])
        if not abs(d) > 1e-12 * g[0, 0] * g[1, 1] * g[2, 2]:
            return
        mu[0] = _det3(hv[0], g[0, 1], g[0, 2], hv[1], g[1, 1], g[1, 2], hv[2], g[2, 1], g[2, 2]) / d
        mu[1] = _det3(g[0, 0], hv[0], g[0, 2], g[1, 0], hv[1], g[1, 2], g[2, 0], hv[2], g[2, 2]) / d
        mu[2] = _det3(g[0, 0], g[0, 1], hv[0], g[1, 0], g[1, 1], hv[1], g[2, 0], g[2, 1], hv[2]) / d
    res = 0.0
    for r in range(m):
        e = abs(rows[r, 0] * mu[0] + rows[r, 1] * mu[1] + rows[r, 2] * mu[2] - 1.0)
        res = max(res, e)
    residual[i] = res
