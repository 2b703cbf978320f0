"""Compiled kernels of the synthesis maps (numba, loaded on first use)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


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
    Fewer, or a singular system (relative determinant below 1e-12): NaN.
    """
    n, k = controls.shape
    for i in prange(n):
        x, y, th = start[i, 0], start[i, 1], start[i, 2]
        rows = np.zeros((k, 3))
        m = 0
        for j in range(k):
            c = controls[i, j]
            if c < 0:
                continue
            t = durations[i, j]
            vx, vy, w = twists[c, 0], twists[c, 1], twists[c, 2]
            c0, s0 = math.cos(th), math.sin(th)
            if t > 0:
                wx = c0 * vx - s0 * vy
                wy = s0 * vx + c0 * vy
                rows[m, 0] = wx + w * y
                rows[m, 1] = wy - w * x
                rows[m, 2] = w
                m += 1
            phi = w * t
            if phi == 0.0:
                s1, s2 = 1.0, 0.0
            elif abs(phi) < 1e-4:
                p2 = phi * phi
                s1 = 1.0 - p2 / 6.0 + p2 * p2 / 120.0
                s2 = phi * (0.5 - p2 / 24.0 + p2 * p2 / 720.0)
            else:
                s1 = math.sin(phi) / phi
                h = 0.5 * phi
                s2 = math.sin(h) * (math.sin(h) / h)
            bx = t * (vx * s1 - vy * s2)
            by = t * (vx * s2 + vy * s1)
            x += c0 * bx - s0 * by
            y += s0 * bx + c0 * by
            th += phi
        mu[i, 0] = mu[i, 1] = mu[i, 2] = np.nan
        residual[i] = np.nan
        if m < 3:
            continue
        if m == 3:
            a = rows
            d = _det3(
                a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0], a[2, 1], a[2, 2]
            )
            scale = 1.0
            for r in range(3):
                scale *= math.sqrt(a[r, 0] ** 2 + a[r, 1] ** 2 + a[r, 2] ** 2)
            if not abs(d) > 1e-12 * scale:
                continue
            b0 = b1 = b2 = 1.0
            mu[i, 0] = _det3(b0, a[0, 1], a[0, 2], b1, a[1, 1], a[1, 2], b2, a[2, 1], a[2, 2]) / d
            mu[i, 1] = _det3(a[0, 0], b0, a[0, 2], a[1, 0], b1, a[1, 2], a[2, 0], b2, a[2, 2]) / d
            mu[i, 2] = _det3(a[0, 0], a[0, 1], b0, a[1, 0], a[1, 1], b1, a[2, 0], a[2, 1], b2) / d
        else:
            g = np.zeros((3, 3))
            h = np.zeros(3)
            for r in range(m):
                for p in range(3):
                    h[p] += rows[r, p]
                    for q in range(3):
                        g[p, q] += rows[r, p] * rows[r, q]
            d = _det3(
                g[0, 0], g[0, 1], g[0, 2], g[1, 0], g[1, 1], g[1, 2], g[2, 0], g[2, 1], g[2, 2]
            )
            if not abs(d) > 1e-12 * g[0, 0] * g[1, 1] * g[2, 2]:
                continue
            mu[i, 0] = (
                _det3(h[0], g[0, 1], g[0, 2], h[1], g[1, 1], g[1, 2], h[2], g[2, 1], g[2, 2]) / d
            )
            mu[i, 1] = (
                _det3(g[0, 0], h[0], g[0, 2], g[1, 0], h[1], g[1, 2], g[2, 0], h[2], g[2, 2]) / d
            )
            mu[i, 2] = (
                _det3(g[0, 0], g[0, 1], h[0], g[1, 0], g[1, 1], h[1], g[2, 0], g[2, 1], h[2]) / d
            )
        res = 0.0
        for r in range(m):
            e = abs(rows[r, 0] * mu[i, 0] + rows[r, 1] * mu[i, 1] + rows[r, 2] * mu[i, 2] - 1.0)
            res = max(res, e)
        residual[i] = res
