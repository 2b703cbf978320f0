"""Compiled SE(2) kernels (numba), loaded on first use so ``import ksynth`` stays light."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, fastmath=False, parallel=True)
def batch_end_se2(start, controls, durations, twists, out):  # pragma: no cover - compiled
    """End poses of many planar paths: ``out[i] = start[i] · Π_j exp(d[i, j] twists[c[i, j]])``.

    ``controls[i, j] < 0`` marks an unused slot. Same formulas as :func:`ksynth.se2.flow`.
    """
    n, k = controls.shape
    for i in prange(n):
        x, y, th = start[i, 0], start[i, 1], start[i, 2]
        for j in range(k):
            c = controls[i, j]
            if c < 0:
                continue
            t = durations[i, j]
            vx, vy, w = twists[c, 0], twists[c, 1], twists[c, 2]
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
            c0, s0 = math.cos(th), math.sin(th)
            x += c0 * bx - s0 * by
            y += s0 * bx + c0 * by
            th += phi
        th = math.pi - ((math.pi - th) % (2.0 * math.pi))
        if th <= -math.pi:
            th += 2.0 * math.pi
        out[i, 0], out[i, 1], out[i, 2] = x, y, th


def warm() -> None:
    """Compile (or load from cache) the kernels."""
    out = np.empty((1, 3))
    batch_end_se2(
        np.zeros((1, 3)), np.zeros((1, 1), np.intp), np.zeros((1, 1)), np.ones((1, 3)), out
    )
