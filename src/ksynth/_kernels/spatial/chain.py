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
    """:func:`chain` written out with scalars and explicit indices (``Rr``, ``pr`` unused):
    the arithmetic of :func:`_spatial`, :func:`_relative` and :func:`_step` operation for
    operation, so the same numbers, without the views and calls whose reference counting
    dominated the Levenberg–Marquardt loop."""
    for a in range(3):
        ps[0, a] = p0[a]
        for b in range(3):
            Rs[0, a, b] = R0[a, b]
    for i in range(n):
        u = word[i]
        # spatial twist
        for a in range(3):
            xs[i, 3 + a] = Rs[i, a, 0] * W[u, 0] + Rs[i, a, 1] * W[u, 1] + Rs[i, a, 2] * W[u, 2]
            xs[i, a] = Rs[i, a, 0] * V[u, 0] + Rs[i, a, 1] * V[u, 1] + Rs[i, a, 2] * V[u, 2]
        xs[i, 0] += ps[i, 1] * xs[i, 5] - ps[i, 2] * xs[i, 4]
        xs[i, 1] += ps[i, 2] * xs[i, 3] - ps[i, 0] * xs[i, 5]
        xs[i, 2] += ps[i, 0] * xs[i, 4] - ps[i, 1] * xs[i, 3]
        ti = t[i]
        if RATE[u] == 0.0:
            pr0 = ti * V[u, 0]
            pr1 = ti * V[u, 1]
            pr2 = ti * V[u, 2]
            for a in range(3):
                ps[i + 1, a] = ps[i, a] + Rs[i, a, 0] * pr0 + Rs[i, a, 1] * pr1 + Rs[i, a, 2] * pr2
                for b in range(3):
                    # R · I, term by term as the matrix product does it
                    Rs[i + 1, a, b] = (Rs[i, a, 0] * (1.0 if b == 0 else 0.0)
                                       + Rs[i, a, 1] * (1.0 if b == 1 else 0.0)
                                       + Rs[i, a, 2] * (1.0 if b == 2 else 0.0))  # fmt: skip
            continue
        ang = RATE[u] * ti
        c = math.cos(ang)
        s = math.sin(ang)
        x = AX[u, 0]
        y = AX[u, 1]
        z = AX[u, 2]
        C = 1.0 - c
        r00 = c + x * x * C
        r01 = x * y * C - z * s
        r02 = x * z * C + y * s
        r10 = y * x * C + z * s
        r11 = c + y * y * C
        r12 = y * z * C - x * s
        r20 = z * x * C - y * s
        r21 = z * y * C + x * s
        r22 = c + z * z * C
        c0 = CEN[u, 0]
        c1 = CEN[u, 1]
        c2 = CEN[u, 2]
        pr0 = c0 - (r00 * c0 + r01 * c1 + r02 * c2)
        pr1 = c1 - (r10 * c0 + r11 * c1 + r12 * c2)
        pr2 = c2 - (r20 * c0 + r21 * c1 + r22 * c2)
        for a in range(3):
            q0 = Rs[i, a, 0]
            q1 = Rs[i, a, 1]
            q2 = Rs[i, a, 2]
            ps[i + 1, a] = ps[i, a] + q0 * pr0 + q1 * pr1 + q2 * pr2
            Rs[i + 1, a, 0] = q0 * r00 + q1 * r10 + q2 * r20
            Rs[i + 1, a, 1] = q0 * r01 + q1 * r11 + q2 * r21
            Rs[i + 1, a, 2] = q0 * r02 + q1 * r12 + q2 * r22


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
    pe0 = ps[n, 0]
    pe1 = ps[n, 1]
    pe2 = ps[n, 2]
    e[0] = pe0
    e[1] = pe1
    e[2] = pe2
    for j in range(n):
        E[0, j] = xs[j, 0] + xs[j, 4] * pe2 - xs[j, 5] * pe1
        E[1, j] = xs[j, 1] + xs[j, 5] * pe0 - xs[j, 3] * pe2
        E[2, j] = xs[j, 2] + xs[j, 3] * pe1 - xs[j, 4] * pe0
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
