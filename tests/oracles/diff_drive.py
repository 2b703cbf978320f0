"""Balkcom–Mason (2002) closed form for the differential drive, as a test oracle.

Restated from references §4.3 (the structure of ``yuhanlyu/RigidBody`` ``DiffDrive.cpp``,
re-derived, not copied). Model: forward speed ``<= 1``, spin rate ``<= W`` with
``|v| + |ω|/W <= 1``; time-optimal paths use ``F``, ``B`` and the two spins.

The formula is written for ``W = 2`` with the *start* ``(x, y, φ)`` in the goal frame and
the goal at the origin; other ``W`` follow from ``T_W(x, y, θ) = (2/W) T_2(W x/2, W y/2, θ)``.
The system is reversible (``U = -U``), so ``T(a → b) = T(b → a)``.
"""

from __future__ import annotations

import math

import numpy as np


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def time_w2(x: float, y: float, phi: float) -> float:
    """Optimal time from start ``(x, y, φ)`` to the origin, spin rate ``W = 2``."""
    phi = _wrap(phi)
    if phi < 0:
        phi, y = -phi, -y
    c, s = math.cos(phi / 2), math.sin(phi / 2)
    xp, yp = c * x + s * y, -s * x + c * y  # R(-φ/2)(x, y)
    ax, ay = abs(xp), abs(yp)
    x, y = c * ax - s * ay, s * ax + c * ay  # R(φ/2)(|x'|, |y'|)
    d = math.hypot(x, y)
    th = math.atan2(y, x)
    if th <= phi:
        return d + 0.5 * (abs(th - phi) + abs(th))
    if y <= 1.0 - math.cos(phi):
        if abs(math.sin(phi)) < 1e-300:
            return abs(x)
        return abs(y / math.sin(phi)) + phi / 2 + abs(y / math.tan(phi) - x)
    if d >= math.tan(th / 2):
        return d + 0.5 * (abs(th - phi) + abs(th))
    ts = math.acos(1.0 - y)
    return 0.5 * (abs(ts - phi) + ts) + y / math.sin(ts) + abs(y / math.tan(ts) - x)


def time(start: np.ndarray, goal: np.ndarray, spin_rate: float = 1.0) -> float:
    """Optimal time of the differential drive with spin rate ``W`` from start to goal."""
    sx, sy, st = (float(v) for v in start)
    gx, gy, gt = (float(v) for v in goal)
    # start expressed in the goal frame (goal at the origin)
    c, s = math.cos(gt), math.sin(gt)
    dx, dy = sx - gx, sy - gy
    x, y = c * dx + s * dy, -s * dx + c * dy
    phi = st - gt
    w = float(spin_rate)
    return (2.0 / w) * time_w2(w * x / 2.0, w * y / 2.0, phi)
