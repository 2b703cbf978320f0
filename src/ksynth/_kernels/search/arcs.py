"""The curve of consistent multipliers: arcs of great circles on the unit sphere of
``μ = (k1, k2, c)``, one per pair (control at the start, control at the goal)."""

from __future__ import annotations

import math

from .common import TWO_PI, internal


@internal
def goal_twists(tw, gx, gy, gth, out):  # pragma: no cover - compiled
    """Spatial twists of every control at the goal pose, ``(m, 3)`` (references §2.2)."""
    c = math.cos(gth)
    s = math.sin(gth)
    for j in range(tw.shape[0]):
        w = tw[j, 2]
        out[j, 0] = c * tw[j, 0] - s * tw[j, 1] + w * gy
        out[j, 1] = s * tw[j, 0] + c * tw[j, 1] - w * gx
        out[j, 2] = w


@internal
def arc(tw, xg, i, j, basis):  # pragma: no cover - compiled
    """The arc of unit multipliers with ``i`` maximal at the start, ``j`` maximal at the
    goal, both with the same ``H >= 0``.

    The set is the great circle ``μ · (ξ_j(g) - ξ_i(0)) = 0`` cut by the half-spaces of
    the maximum conditions at both ends and ``H >= 0``; each cuts a closed half circle, so
    the set is one arc ``[lo, hi]`` of the angle ψ in ``μ = cos ψ e1 + sin ψ e2``.
    Returns ``(nonempty, lo, hi)``; ``basis`` receives ``e1, e2`` (rows).
    """
    m = tw.shape[0]
    nx = xg[j, 0] - tw[i, 0]
    ny = xg[j, 1] - tw[i, 1]
    nz = xg[j, 2] - tw[i, 2]
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn < 1e-12:
        return False, 0.0, 0.0
    nx /= nn
    ny /= nn
    nz /= nn
    # e1: unit vector orthogonal to n
    if abs(nx) <= abs(ny) and abs(nx) <= abs(nz):
        ax, ay, az = 1.0, 0.0, 0.0
    elif abs(ny) <= abs(nz):
        ax, ay, az = 0.0, 1.0, 0.0
    else:
        ax, ay, az = 0.0, 0.0, 1.0
    d = ax * nx + ay * ny + az * nz
    e1x = ax - d * nx
    e1y = ay - d * ny
    e1z = az - d * nz
    e1n = math.sqrt(e1x * e1x + e1y * e1y + e1z * e1z)
    e1x /= e1n
    e1y /= e1n
    e1z /= e1n
    e2x = ny * e1z - nz * e1y
    e2y = nz * e1x - nx * e1z
    e2z = nx * e1y - ny * e1x
    basis[0, 0] = e1x
    basis[0, 1] = e1y
    basis[0, 2] = e1z
    basis[1, 0] = e2x
    basis[1, 1] = e2y
    basis[1, 2] = e2z
    have = False
    lo = 0.0
    hi = 0.0
    for q in range(2 * m + 1):
        if q < m:
            if q == i:
                continue
            wx = tw[i, 0] - tw[q, 0]
            wy = tw[i, 1] - tw[q, 1]
            wz = tw[i, 2] - tw[q, 2]
        elif q < 2 * m:
            r = q - m
            if r == j:
                continue
            wx = xg[j, 0] - xg[r, 0]
            wy = xg[j, 1] - xg[r, 1]
            wz = xg[j, 2] - xg[r, 2]
        else:
            wx = tw[i, 0]
            wy = tw[i, 1]
            wz = tw[i, 2]
        a = wx * e1x + wy * e1y + wz * e1z
        b = wx * e2x + wy * e2y + wz * e2z
        if math.hypot(a, b) < 1e-14:
            continue
        beta = math.atan2(b, a)
        if not have:
            lo = beta - 0.5 * math.pi
            hi = beta + 0.5 * math.pi
            have = True
            continue
        mid = 0.5 * (lo + hi)
        beta = beta + TWO_PI * math.floor((mid - beta + math.pi) / TWO_PI)
        l2 = beta - 0.5 * math.pi
        h2 = beta + 0.5 * math.pi
        if l2 > lo:
            lo = l2
        if h2 < hi:
            hi = h2
        if lo > hi:
            return False, 0.0, 0.0
    if not have:
        lo = -math.pi
        hi = math.pi
    return True, lo, hi
