"""Serial chains: the pose after each segment of a word (goal frame), the pose error and its
Jacobian, a control's Hamiltonian value. Imports nothing else of the spatial kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _relative(u, t, V, RATE, AX, CEN, Rr, pr):  # pragma: no cover - compiled
    """Body-frame displacement ``(Rr, pr)`` of control ``u`` for duration ``t``."""
    if RATE[u] == 0.0:
        for a in range(3):
            for b in range(3):
                Rr[a, b] = 1.0 if a == b else 0.0
            pr[a] = t * V[u, a]
        return
    ang = RATE[u] * t
    c = math.cos(ang)
    s = math.sin(ang)
    x = AX[u, 0]
    y = AX[u, 1]
    z = AX[u, 2]
    C = 1.0 - c
    Rr[0, 0] = c + x * x * C
    Rr[0, 1] = x * y * C - z * s
    Rr[0, 2] = x * z * C + y * s
    Rr[1, 0] = y * x * C + z * s
    Rr[1, 1] = c + y * y * C
    Rr[1, 2] = y * z * C - x * s
    Rr[2, 0] = z * x * C - y * s
    Rr[2, 1] = z * y * C + x * s
    Rr[2, 2] = c + z * z * C
    for a in range(3):
        pr[a] = CEN[u, a] - (Rr[a, 0] * CEN[u, 0] + Rr[a, 1] * CEN[u, 1] + Rr[a, 2] * CEN[u, 2])


@njit(cache=True)
def _step(R, p, Rr, pr, Rn, pn):  # pragma: no cover - compiled
    """``(Rn, pn) = (R, p) · (Rr, pr)``."""
    for a in range(3):
        pn[a] = p[a] + R[a, 0] * pr[0] + R[a, 1] * pr[1] + R[a, 2] * pr[2]
        for b in range(3):
            Rn[a, b] = R[a, 0] * Rr[0, b] + R[a, 1] * Rr[1, b] + R[a, 2] * Rr[2, b]


@njit(cache=True)
def _spatial(u, R, p, V, W, xi):  # pragma: no cover - compiled
    """Spatial twist ``(R v + p × R ω, R ω)`` of control ``u`` at pose ``(R, p)``."""
    for a in range(3):
        xi[3 + a] = R[a, 0] * W[u, 0] + R[a, 1] * W[u, 1] + R[a, 2] * W[u, 2]
        xi[a] = R[a, 0] * V[u, 0] + R[a, 1] * V[u, 1] + R[a, 2] * V[u, 2]
    xi[0] += p[1] * xi[5] - p[2] * xi[4]
    xi[1] += p[2] * xi[3] - p[0] * xi[5]
    xi[2] += p[0] * xi[4] - p[1] * xi[3]


@njit(cache=True)
def _chain_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs, Rr, pr):  # pragma: no cover
    """:func:`chain` with its scratch ``Rr`` (3, 3) and ``pr`` (3,) given (no allocation in
    the Levenberg–Marquardt loop); the same arithmetic, so the same numbers."""
    Rs[0] = R0
    ps[0] = p0
    for i in range(n):
        u = word[i]
        _spatial(u, Rs[i], ps[i], V, W, xs[i])
        _relative(u, t[i], V, RATE, AX, CEN, Rr, pr)
        _step(Rs[i], ps[i], Rr, pr, Rs[i + 1], ps[i + 1])


@njit(cache=True)
def chain(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs):  # pragma: no cover
    """Poses at the segment ends (``Rs``, ``ps``: (n + 1, 3, 3), (n + 1, 3)) and the spatial
    twists ``xs`` (n, 6) of the word's segments (constant along each segment)."""
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    _chain_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs, Rr, pr)


@njit(cache=True)
def _log_so3(R, r):  # pragma: no cover - compiled
    """Rotation vector of ``R`` (axis × angle, angle in [0, π])."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    c = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    wx = 0.5 * (R[2, 1] - R[1, 2])
    wy = 0.5 * (R[0, 2] - R[2, 0])
    wz = 0.5 * (R[1, 0] - R[0, 1])
    s = math.sqrt(wx * wx + wy * wy + wz * wz)
    th = math.atan2(s, c)
    if c > -0.99:
        f = 1.0 + th * th / 6.0 if s < 1e-8 else th / s
        r[0] = f * wx
        r[1] = f * wy
        r[2] = f * wz
        return th
    # near π: the axis from the symmetric part, its sign from the skew part
    k = 0
    if R[1, 1] > R[k, k]:
        k = 1
    if R[2, 2] > R[k, k]:
        k = 2
    ax = np.empty(3)
    d = math.sqrt(max(0.0, (R[k, k] - c) / (1.0 - c)))
    ax[k] = d
    for j in range(3):
        if j != k:
            ax[j] = (R[j, k] + R[k, j]) / (2.0 * (1.0 - c) * d)
    nn = math.sqrt(ax[0] ** 2 + ax[1] ** 2 + ax[2] ** 2)
    sg = 1.0 if ax[0] * wx + ax[1] * wy + ax[2] * wz >= 0.0 else -1.0
    for j in range(3):
        r[j] = sg * th * ax[j] / nn
    return th


@njit(cache=True)
def _jl_inv_ws(r, M, K):  # pragma: no cover - compiled
    """:func:`_jl_inv` with its scratch ``K`` (3, 3) given."""
    th2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    th = math.sqrt(th2)
    if th < 1e-6:
        b = 1.0 / 12.0 + th2 / 720.0
    else:
        b = (1.0 - 0.5 * th * math.sin(th) / (1.0 - math.cos(th))) / th2
    K[0, 0] = 0.0
    K[1, 1] = 0.0
    K[2, 2] = 0.0
    K[0, 1] = -r[2]
    K[0, 2] = r[1]
    K[1, 0] = r[2]
    K[1, 2] = -r[0]
    K[2, 0] = -r[1]
    K[2, 1] = r[0]
    for a in range(3):
        for c in range(3):
            kk = K[a, 0] * K[0, c] + K[a, 1] * K[1, c] + K[a, 2] * K[2, c]
            M[a, c] = (1.0 if a == c else 0.0) - 0.5 * K[a, c] + b * kk


@njit(cache=True)
def _jl_inv(r, M):  # pragma: no cover - compiled
    """Inverse left Jacobian of SO(3) at ``r``: ``d log(R) = M ω`` for ``Ṙ = ω̂ R``."""
    _jl_inv_ws(r, M, np.zeros((3, 3)))


@njit(cache=True)
def _cross(a, b, out):  # pragma: no cover - compiled
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def residual_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs, ws3,
                ws33):  # pragma: no cover  # fmt: skip
    """:func:`residual` with its scratch given: ``ws3`` (4, 3), ``ws33`` (3, 3, 3); the same
    arithmetic, no allocation."""
    _chain_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs, ws33[0], ws3[0])
    pe = ps[n]
    for a in range(3):
        e[a] = pe[a]
    for j in range(n):
        x = xs[j]
        E[0, j] = x[0] + x[4] * pe[2] - x[5] * pe[1]
        E[1, j] = x[1] + x[5] * pe[0] - x[3] * pe[2]
        E[2, j] = x[2] + x[3] * pe[1] - x[4] * pe[0]
    if free:
        return math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
    r = ws3[1]
    _log_so3(Rs[n], r)
    M = ws33[1]
    _jl_inv_ws(r, M, ws33[2])
    for a in range(3):
        e[3 + a] = r[a]
        for j in range(n):
            E[3 + a, j] = M[a, 0] * xs[j, 3] + M[a, 1] * xs[j, 4] + M[a, 2] * xs[j, 5]
    s = 0.0
    for a in range(6):
        s += e[a] * e[a]
    return math.sqrt(s)


@njit(cache=True)
def residual(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs):  # pragma: no cover
    """Pose error ``e`` (q,) and its Jacobian ``E`` (q, n) in the durations; returns |e|.

    ``q = 6`` (full pose: ``(p_end, log R_end)``) or 3 (``free``: ``p_end``). Column ``j``
    is the velocity of the end point under segment ``j``'s spatial twist and (full pose)
    ``J_l^{-1}(log R_end) ω_j``, exact derivatives of ``e``.
    """
    return residual_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs,
                       np.empty((4, 3)), np.empty((3, 3, 3)))  # fmt: skip


@njit(cache=True)
def _hvalue(u, R, p, V, W, mu, free, pe, xi):  # pragma: no cover - compiled
    """``H_u = ⟨μ, ξ_u⟩`` at pose ``(R, p)`` (free orientation: ``k·`` the velocity of the
    goal point ``pe``)."""
    _spatial(u, R, p, V, W, xi)
    if free:
        return (
            mu[0] * (xi[0] + xi[4] * pe[2] - xi[5] * pe[1])
            + mu[1] * (xi[1] + xi[5] * pe[0] - xi[3] * pe[2])
            + mu[2] * (xi[2] + xi[3] * pe[1] - xi[4] * pe[0])
        )
    h = 0.0
    for a in range(6):
        h += mu[a] * xi[a]
    return h


@njit(cache=True)
def _pose_error(R, p, free):  # pragma: no cover - compiled
    """Squared distance of a pose from the goal (the identity): ``|p|² + |log R|²``."""
    e = p[0] * p[0] + p[1] * p[1] + p[2] * p[2]
    if free:
        return e
    r = np.empty(3)
    _log_so3(R, r)
    return e + r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
