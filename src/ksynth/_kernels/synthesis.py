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


@njit(cache=True, parallel=True)
def batch_multipliers(start, controls, durations, twists, mu, residual):  # pragma: no cover
    """``A μ = 1`` per path, rows = spatial twists of the active segments (references §2.3).

    Exactly three active rows: Cramer on ``A``. More: normal equations ``AᵀA μ = Aᵀ1``.
    Fewer, or a singular system (relative determinant below 1e-12), or more than
    ``MAX_ROWS`` active segments: NaN. Poses advance by the shared exact flow step
    (:func:`ksynth._kernels.geometry.flow_cs`).
    """
    n, k = controls.shape
    chunks = 64  # buffers are allocated per chunk, not per path
    size = (n + chunks - 1) // chunks
    for ci in prange(chunks):
        rows = np.empty((MAX_ROWS, 3))
        g = np.empty((3, 3))
        hv = np.empty(3)
        for i in range(ci * size, min(n, (ci + 1) * size)):
            _one(i, start, controls, durations, twists, mu, residual, rows, g, hv, k)


@njit(cache=True)
def _one(i, start, controls, durations, twists, mu, residual, rows, g, hv, k):  # pragma: no cover
    """Path ``i`` of :func:`batch_multipliers` with caller-owned buffers."""
    x, y = start[i, 0], start[i, 1]
    ch, sh = math.cos(start[i, 2]), math.sin(start[i, 2])
    m = 0
    for j in range(k):
        c = controls[i, j]
        if c < 0:
            continue
        t = durations[i, j]
        vx, vy, w = twists[c, 0], twists[c, 1], twists[c, 2]
        if t > 0:
            if m < MAX_ROWS:
                rows[m, 0] = ch * vx - sh * vy + w * y
                rows[m, 1] = sh * vx + ch * vy - w * x
                rows[m, 2] = w
            m += 1
        x, y, ch, sh = flow_cs(x, y, ch, sh, vx, vy, w, t)
    mu[i, 0] = mu[i, 1] = mu[i, 2] = np.nan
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
        mu[i, 0] = _det3(1.0, rows[0, 1], rows[0, 2], 1.0, rows[1, 1], rows[1, 2],
                         1.0, rows[2, 1], rows[2, 2]) / d  # fmt: skip
        mu[i, 1] = _det3(rows[0, 0], 1.0, rows[0, 2], rows[1, 0], 1.0, rows[1, 2],
                         rows[2, 0], 1.0, rows[2, 2]) / d  # fmt: skip
        mu[i, 2] = _det3(rows[0, 0], rows[0, 1], 1.0, rows[1, 0], rows[1, 1], 1.0,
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
        mu[i, 0] = (
            _det3(hv[0], g[0, 1], g[0, 2], hv[1], g[1, 1], g[1, 2], hv[2], g[2, 1], g[2, 2]) / d
        )
        mu[i, 1] = (
            _det3(g[0, 0], hv[0], g[0, 2], g[1, 0], hv[1], g[1, 2], g[2, 0], hv[2], g[2, 2]) / d
        )
        mu[i, 2] = (
            _det3(g[0, 0], g[0, 1], hv[0], g[1, 0], g[1, 1], hv[1], g[2, 0], g[2, 1], hv[2]) / d
        )
    res = 0.0
    for r in range(m):
        e = abs(rows[r, 0] * mu[i, 0] + rows[r, 1] * mu[i, 1] + rows[r, 2] * mu[i, 2] - 1.0)
        res = max(res, e)
    residual[i] = res
