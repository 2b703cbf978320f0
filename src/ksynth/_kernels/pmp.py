"""Compiled kernels of :mod:`ksynth.pmp` (numba), loaded on first use.

Called through :mod:`ksynth.pmp.model`. Same formulas as the numpy reference in
``tests/oracles/pmp_model.py`` (references §2.2, §2.5), which the tests check them against;
they exist only to cut the per-path latency of :func:`ksynth.pmp.certify`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._compile_notice import install as _notice

_notice()  # say once on stderr when these kernels compile (first use after install)

_TWO_PI = 2.0 * math.pi


@njit(cache=True, fastmath=False)
def model2d(
    start, tw, dur, utw, min_dur, rows, a, b, e, rot, span, rate, t0, seg, own, goal
):  # pragma: no cover - compiled
    """Segment-start poses (frame translated to the start) and the coefficients of the
    spatial twist of every control along every active segment; returns the count.

    Rotation segment (world centre r, rate ω, σ = sign ω), control j with rate ω' and
    spatial twist ξ0 at the segment start: ``ξ(s) = a + b cos s + e sin s`` with
    ``a = (ω' J(r), ω')``, ``w = ξ0_lin - ω' J(r)``, ``b = (w, 0)``, ``e = σ (ẑ × w, 0)``;
    translation segment (world velocity V): ``ξ(τ) = ξ0 + τ (ω' J(V), 0)``, with
    ``J(p) = (p_y, -p_x)``.
    """
    x = 0.0
    y = 0.0
    th = start[2]
    t_now = 0.0
    n = 0
    m = utw.shape[0]
    for i in range(tw.shape[0]):
        vx, vy, w = tw[i, 0], tw[i, 1], tw[i, 2]
        t = dur[i]
        c, s = math.cos(th), math.sin(th)
        vwx = c * vx - s * vy
        vwy = s * vx + c * vy
        if w != 0.0:
            rx = x + c * (-vy / w) - s * (vx / w)
            ry = y + s * (-vy / w) + c * (vx / w)
        else:
            rx = 0.0
            ry = 0.0
        if t > min_dur:
            rows[n, 0] = vwx + w * y
            rows[n, 1] = vwy - w * x
            rows[n, 2] = w
            rot[n] = w != 0.0
            span[n] = abs(w) * t if w != 0.0 else t
            rate[n] = abs(w) if w != 0.0 else 1.0
            t0[n] = t_now
            seg[n] = i
            own[n] = -1
            for j in range(m):
                ux, uy, uw = utw[j, 0], utw[j, 1], utw[j, 2]
                if ux == vx and uy == vy and uw == w and own[n] < 0:
                    own[n] = j
                lx = c * ux - s * uy + uw * y
                ly = s * ux + c * uy - uw * x
                if w != 0.0:
                    arx = uw * ry
                    ary = -uw * rx
                    wx = lx - arx
                    wy = ly - ary
                    sg = 1.0 if w > 0 else -1.0
                    a[n, j, 0] = arx
                    a[n, j, 1] = ary
                    b[n, j, 0] = wx
                    b[n, j, 1] = wy
                    e[n, j, 0] = -sg * wy
                    e[n, j, 1] = sg * wx
                else:
                    a[n, j, 0] = lx
                    a[n, j, 1] = ly
                    b[n, j, 0] = 0.0
                    b[n, j, 1] = 0.0
                    e[n, j, 0] = uw * vwy
                    e[n, j, 1] = -uw * vwx
                a[n, j, 2] = uw
                b[n, j, 2] = 0.0
                e[n, j, 2] = 0.0
            n += 1
        if w != 0.0:
            phi = w * t
            cp, sp = math.cos(phi), math.sin(phi)
            dx, dy = x - rx, y - ry
            x = rx + cp * dx - sp * dy
            y = ry + sp * dx + cp * dy
            th += phi
        else:
            x += t * vwx
            y += t * vwy
        t_now += t
    goal[0] = x + start[0]
    goal[1] = y + start[1]
    thw = th - _TWO_PI * round(th / _TWO_PI)
    goal[2] = thw + _TWO_PI if thw <= -math.pi else thw
    return n


@njit(cache=True, fastmath=False, inline="always")
def _cross(a, b, out):  # pragma: no cover - compiled
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, fastmath=False)
def model3d(  # pragma: no cover - compiled
    start_r, tw, dur, utw, min_dur, rows, a, b, e, rot, span, rate, t0, seg, own, goal
):
    """Spatial analogue of :func:`model2d` (positions relative to the start).

    Rotation segment (world axis ``n`` through ``r``, rate ``ρ``): the spatial twist of a
    control is transported by the adjoint of ``Rot(n, s)`` about that axis, so with
    ``x1 = lin - r × ang``, ``x2 = ang`` and ``Rot = P + cos s Q + sin s N``:
    ``a = (P x1 + r × P x2, P x2)``, ``b = (Q x1 + r × Q x2, Q x2)``,
    ``e = (N x1 + r × N x2, N x2)``. Translation (world velocity V):
    ``ξ(τ) = (lin + τ V × ang, ang)``.
    """
    R = start_r.copy()
    p = np.zeros(3)
    t_now = 0.0
    n = 0
    m = utw.shape[0]
    vw = np.empty(3)
    ww = np.empty(3)
    rb = np.empty(3)
    r = np.zeros(3)
    nh = np.zeros(3)
    tmp = np.empty(3)
    lin = np.empty(3)
    ang = np.empty(3)
    x1 = np.empty(3)
    x2 = np.empty(3)
    c1 = np.empty(3)
    c2 = np.empty(3)
    for i in range(tw.shape[0]):
        t = dur[i]
        for k in range(3):
            vw[k] = R[k, 0] * tw[i, 0] + R[k, 1] * tw[i, 1] + R[k, 2] * tw[i, 2]
            ww[k] = R[k, 0] * tw[i, 3] + R[k, 1] * tw[i, 4] + R[k, 2] * tw[i, 5]
        rt = math.sqrt(ww[0] ** 2 + ww[1] ** 2 + ww[2] ** 2)
        isrot = rt > 0.0
        if isrot:
            wb2 = tw[i, 3] ** 2 + tw[i, 4] ** 2 + tw[i, 5] ** 2
            _cross(tw[i, 3:], tw[i, :3], rb)
            for k in range(3):
                rb[k] /= wb2
            for k in range(3):
                r[k] = p[k] + R[k, 0] * rb[0] + R[k, 1] * rb[1] + R[k, 2] * rb[2]
                nh[k] = ww[k] / rt
        if t > min_dur:
            _cross(p, ww, tmp)
            for k in range(3):
                rows[n, k] = vw[k] + tmp[k]
                rows[n, 3 + k] = ww[k]
            rot[n] = isrot
            span[n] = rt * t if isrot else t
            rate[n] = rt if isrot else 1.0
            t0[n] = t_now
            seg[n] = i
            own[n] = -1
            for j in range(m):
                same = True
                for k in range(6):
                    if utw[j, k] != tw[i, k]:
                        same = False
                if same and own[n] < 0:
                    own[n] = j
                for k in range(3):
                    lin[k] = R[k, 0] * utw[j, 0] + R[k, 1] * utw[j, 1] + R[k, 2] * utw[j, 2]
                    ang[k] = R[k, 0] * utw[j, 3] + R[k, 1] * utw[j, 4] + R[k, 2] * utw[j, 5]
                _cross(p, ang, tmp)
                for k in range(3):
                    lin[k] += tmp[k]
                if isrot:
                    _cross(r, ang, tmp)
                    for k in range(3):
                        x1[k] = lin[k] - tmp[k]
                        x2[k] = ang[k]
                    d1 = nh[0] * x1[0] + nh[1] * x1[1] + nh[2] * x1[2]
                    d2 = nh[0] * x2[0] + nh[1] * x2[1] + nh[2] * x2[2]
                    # P part
                    for k in range(3):
                        c2[k] = nh[k] * d2
                    _cross(r, c2, tmp)
                    for k in range(3):
                        a[n, j, k] = nh[k] * d1 + tmp[k]
                        a[n, j, 3 + k] = c2[k]
                    # Q part
                    for k in range(3):
                        c2[k] = x2[k] - nh[k] * d2
                    _cross(r, c2, tmp)
                    for k in range(3):
                        b[n, j, k] = x1[k] - nh[k] * d1 + tmp[k]
                        b[n, j, 3 + k] = c2[k]
                    # N part
                    _cross(nh, x1, c1)
                    _cross(nh, x2, c2)
                    _cross(r, c2, tmp)
                    for k in range(3):
                        e[n, j, k] = c1[k] + tmp[k]
                        e[n, j, 3 + k] = c2[k]
                else:
                    _cross(vw, ang, tmp)
                    for k in range(3):
                        a[n, j, k] = lin[k]
                        a[n, j, 3 + k] = ang[k]
                        b[n, j, k] = 0.0
                        b[n, j, 3 + k] = 0.0
                        e[n, j, k] = tmp[k]
                        e[n, j, 3 + k] = 0.0
            n += 1
        if isrot:
            th = rt * t
            sn, cs = math.sin(th), 1.0 - math.cos(th)
            K = np.array([[0.0, -nh[2], nh[1]], [nh[2], 0.0, -nh[0]], [-nh[1], nh[0], 0.0]])
            Rot = np.eye(3) + sn * K + cs * (K @ K)
            R = Rot @ R
            for k in range(3):
                tmp[k] = p[k] - r[k]
            for k in range(3):
                p[k] = r[k] + Rot[k, 0] * tmp[0] + Rot[k, 1] * tmp[1] + Rot[k, 2] * tmp[2]
        else:
            for k in range(3):
                p[k] += t * vw[k]
        t_now += t
    for k in range(3):
        for q in range(3):
            goal[k, q] = R[k, q]
        goal[k, 3] = p[k]
    return n


@njit(cache=True, fastmath=False)
def extreme(a, b, e, rot, span, mu, vmax, amax, vmin):  # pragma: no cover - compiled
    """Closed-form max (with its argument) and min of ``μ·ξ`` over each segment, for every
    control: ``C + A cos s + B sin s`` on ``[0, S]`` (rotations) or ``C + B τ`` (translations)."""
    n, m, d = a.shape
    for i in range(n):
        S = span[i]
        cS, sS = math.cos(S), math.sin(S)
        for j in range(m):
            C = 0.0
            A = 0.0
            B = 0.0
            for k in range(d):
                C += a[i, j, k] * mu[k]
                A += b[i, j, k] * mu[k]
                B += e[i, j, k] * mu[k]
            if rot[i]:
                v0 = C + A
                v1 = C + A * cS + B * sS
                hi, lo = (v1, v0) if v1 > v0 else (v0, v1)
                arg = S if v1 > v0 else 0.0
                amp = math.hypot(A, B)
                s_hi = math.atan2(B, A) % _TWO_PI
                if (s_hi <= S or S >= _TWO_PI) and C + amp > hi:
                    hi = C + amp
                    arg = s_hi
                s_lo = math.atan2(-B, -A) % _TWO_PI
                if (s_lo <= S or S >= _TWO_PI) and C - amp < lo:
                    lo = C - amp
            else:
                v0 = C
                v1 = C + B * S
                hi, lo = (v1, v0) if v1 > v0 else (v0, v1)
                arg = S if v1 > v0 else 0.0
            vmax[i, j] = hi
            amax[i, j] = arg
            vmin[i, j] = lo


def warm() -> None:
    """Compile (or load from the cache) the kernels."""
    k = 1
    rows = np.zeros((k, 3))
    a = np.zeros((k, 1, 3))
    model2d(
        np.zeros(3), np.ones((k, 3)), np.ones(k), np.ones((1, 3)), 0.0, rows, a, a.copy(),
        a.copy(), np.zeros(k, np.bool_), np.zeros(k), np.zeros(k), np.zeros(k),
        np.zeros(k, np.intp), np.zeros(k, np.intp), np.zeros(3),
    )  # fmt: skip
    out = np.zeros((k, 1))
    extreme(a, a, a, np.zeros(k, np.bool_), np.zeros(k), np.zeros(3), out, out.copy(), out.copy())
