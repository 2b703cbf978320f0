"""Compiled SE(2) kernels (numba), loaded on first use so ``import ksynth`` stays light.

The scalar flow helpers here are the one compiled copy of :func:`ksynth.se2.flow`
(references §1.2); every kernel that walks a planar path calls them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .._compile_notice import install as _notice

_notice()  # say once on stderr when these kernels compile (first use after install)


@njit(cache=True, inline="always")
def body_step(vx, vy, w, t):  # pragma: no cover - compiled
    """Body-frame displacement and rotation of ``exp(t (vx, vy, w))``: ``(bx, by, cos φ, sin φ)``.

    ``φ = w t``; ``sin φ`` and ``1 - cos φ`` come from the half angle (no cancellation), and
    ``sin φ / φ``, ``(1 - cos φ)/φ`` from their Taylor series below ``|φ| = 1e-4``.
    """
    phi = w * t
    if phi == 0.0:
        return t * vx, t * vy, 1.0, 0.0
    h = 0.5 * phi
    sn, cs = math.sin(h), math.cos(h)
    sp = 2.0 * sn * cs
    om = 2.0 * sn * sn
    if abs(phi) < 1e-4:
        p2 = phi * phi
        s1 = 1.0 - p2 / 6.0 + p2 * p2 / 120.0
        s2 = phi * (0.5 - p2 / 24.0 + p2 * p2 / 720.0)
    else:
        s1 = sp / phi
        s2 = om / phi
    return t * (vx * s1 - vy * s2), t * (vx * s2 + vy * s1), 1.0 - om, sp


@njit(cache=True, inline="always")
def flow_cs(x, y, ch, sh, vx, vy, w, t):  # pragma: no cover - compiled
    """One exact flow step with the heading carried as ``(cos θ, sin θ)``."""
    bx, by, cp, sp = body_step(vx, vy, w, t)
    return x + ch * bx - sh * by, y + sh * bx + ch * by, ch * cp - sh * sp, sh * cp + ch * sp


@njit(cache=True, inline="always")
def flow_step(x, y, th, vx, vy, w, t):  # pragma: no cover - compiled
    """One exact flow step of the pose ``(x, y, θ)`` (θ not wrapped)."""
    bx, by, _, _ = body_step(vx, vy, w, t)
    c, s = math.cos(th), math.sin(th)
    return x + c * bx - s * by, y + s * bx + c * by, th + w * t


@njit(cache=True, inline="always")
def wrap(th):  # pragma: no cover - compiled
    """θ wrapped to (-π, π], as :func:`ksynth.se2.wrap`."""
    if -math.pi < th <= math.pi:
        return th
    th = math.pi - ((math.pi - th) % (2.0 * math.pi))
    return th + 2.0 * math.pi if th <= -math.pi else th


@njit(cache=True, parallel=True)
def batch_end_se2(start, controls, durations, twists, out):  # pragma: no cover - compiled
    """End poses of many planar paths: ``out[i] = start[i] · Π_j exp(d[i, j] twists[c[i, j]])``.

    ``controls[i, j] < 0`` marks an unused slot.
    """
    n, k = controls.shape
    for i in prange(n):
        x, y, th = start[i, 0], start[i, 1], start[i, 2]
        ch, sh = math.cos(th), math.sin(th)
        for j in range(k):
            c = controls[i, j]
            if c < 0:
                continue
            t = durations[i, j]
            x, y, ch, sh = flow_cs(x, y, ch, sh, twists[c, 0], twists[c, 1], twists[c, 2], t)
            th += twists[c, 2] * t
        out[i, 0], out[i, 1], out[i, 2] = x, y, wrap(th)


def warm() -> None:
    """Compile (or load from cache) the kernels."""
    out = np.empty((1, 3))
    batch_end_se2(
        np.zeros((1, 3)), np.zeros((1, 1), np.intp), np.zeros((1, 1)), np.ones((1, 3)), out
    )
