"""Numpy reference of the certificate's per-path model and its closed-form extremes.

The compiled kernels of :mod:`ksynth._kernels.pmp` (through :mod:`ksynth.pmp.model`)
compute, for a path and a control set ``U``, the Lagrange rows of the path's active
segments and, for every control of ``U``, the coefficients of its spatial twist along each
segment (``a + b cos s + e sin s`` along a rotation, ``a + e τ`` along a translation),
then the largest and smallest Hamiltonian over each segment (references §2.2, §2.5,
§6.2). This module writes the same formulas in plain numpy, vectorised over segments
and controls, from the path's controls and durations alone: ``tests/test_pmp.py``
checks the kernels against it. Not part of the library; it imports nothing of ksynth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass
class Model:
    """The fields of :class:`ksynth.pmp.model.PathModel`, computed here."""

    dim: int
    rows: np.ndarray  # (n, D)
    a: np.ndarray  # (n, m, D)
    b: np.ndarray
    e: np.ndarray
    rot: np.ndarray  # (n,) bool
    span: np.ndarray
    rate: np.ndarray
    t0: np.ndarray
    seg: tuple[int, ...]
    own: np.ndarray
    shift: np.ndarray
    U: Any
    path: Any
    goal: np.ndarray


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` over the last axis (length 3), broadcasting."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack(
        np.broadcast_arrays(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1
    )


def _index_in(U: Any, c: Any) -> int:
    """Index of control ``c`` in ``U``: its twist exactly, else to 1e-12 of the largest."""
    for j, u in enumerate(U.controls):
        if u.twist == c.twist:
            return j
    tw = U.twists
    d = np.abs(tw - np.asarray(c.twist)).max(axis=1)
    j = int(np.argmin(d))
    return j if d[j] <= 1e-12 * max(1.0, float(np.abs(tw).max())) else -1


def _rodrigues(n: np.ndarray, ang: float) -> np.ndarray:
    k = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + math.sin(ang) * k + (1.0 - math.cos(ang)) * (k @ k)


def planar_model(path: Any, U: Any, min_dur: float) -> Model:
    """Reference of :func:`ksynth.pmp.model.planar_model` (the same formulas)."""
    st = path.start
    sx, sy = float(st[0]), float(st[1])
    x, y, th = 0.0, 0.0, float(st[2])
    t_now = 0.0
    P: list[tuple[float, float, float]] = []
    TW: list[tuple[float, ...]] = []
    T: list[float] = []
    T0: list[float] = []
    seg: list[int] = []
    own: list[int] = []
    for i, (ctrl, t) in enumerate(zip(path.controls, path.durations.tolist(), strict=True)):
        vx, vy, w = ctrl.twist
        if t > min_dur:
            P.append((x, y, th))
            TW.append(ctrl.twist)
            T.append(t)
            T0.append(t_now)
            seg.append(i)
            own.append(_index_in(U, ctrl))
        c, s = math.cos(th), math.sin(th)
        if w != 0.0:
            rx = x + c * (-vy / w) - s * (vx / w)
            ry = y + s * (-vy / w) + c * (vx / w)
            phi = w * t
            cp, sp = math.cos(phi), math.sin(phi)
            dx, dy = x - rx, y - ry
            x, y = rx + cp * dx - sp * dy, ry + sp * dx + cp * dy
            th += phi
        else:
            x += t * (c * vx - s * vy)
            y += t * (s * vx + c * vy)
        t_now += t
    thw = th - TWO_PI * round(th / TWO_PI)
    goal = np.array([x + sx, y + sy, thw + TWO_PI if thw <= -math.pi else thw])
    n, m = len(P), len(U)
    Uw = U.twists
    if n == 0:
        z = np.zeros((0, m, 3))
        return Model(
            2, np.zeros((0, 3)), z, z, z, np.zeros(0, bool), np.zeros(0), np.zeros(0),
            np.zeros(0), (), np.zeros(0, np.intp), np.array([sx, sy]), U, path, goal,
        )  # fmt: skip
    q = np.array(P)
    tw = np.array(TW)
    dur = np.array(T)
    cth, sth = np.cos(q[:, 2]), np.sin(q[:, 2])
    px, py = q[:, 0], q[:, 1]
    om = tw[:, 2]
    isrot = om != 0.0
    wsafe = np.where(isrot, om, 1.0)
    # own rows
    vwx = cth * tw[:, 0] - sth * tw[:, 1]
    vwy = sth * tw[:, 0] + cth * tw[:, 1]
    rows = np.stack([vwx + om * py, vwy - om * px, om], axis=-1)
    # world rotation centres of rotation segments
    rbx, rby = -tw[:, 1] / wsafe, tw[:, 0] / wsafe
    crx = np.where(isrot, px + cth * rbx - sth * rby, 0.0)
    cry = np.where(isrot, py + sth * rbx + cth * rby, 0.0)
    # spatial twists of all controls of U at each segment start, (n, m)
    c_, s_ = cth[:, None], sth[:, None]
    wU = Uw[:, 2][None, :]
    lx = c_ * Uw[:, 0] - s_ * Uw[:, 1] + wU * py[:, None]
    ly = s_ * Uw[:, 0] + c_ * Uw[:, 1] - wU * px[:, None]
    ang = np.broadcast_to(wU, lx.shape)
    sig = np.sign(om)[:, None]
    # rotation segment: a = (ω' J(r), ω'), w = lin - ω' J(r), b = (w, 0), e = σ (ẑ × w, 0)
    ar_x, ar_y = wU * cry[:, None], -wU * crx[:, None]
    wvx, wvy = lx - ar_x, ly - ar_y
    # translation segment (world velocity V): a = ξ0, e = (ω' J(V), 0)
    Vx, Vy = vwx[:, None], vwy[:, None]
    R = isrot[:, None]
    zero = np.zeros_like(lx)
    a = np.stack([np.where(R, ar_x, lx), np.where(R, ar_y, ly), ang], axis=-1)
    b = np.stack([np.where(R, wvx, 0.0), np.where(R, wvy, 0.0), zero], axis=-1)
    e = np.stack(
        [np.where(R, -sig * wvy, wU * Vy), np.where(R, sig * wvx, -wU * Vx), zero], axis=-1
    )
    span = np.where(isrot, np.abs(om) * dur, dur)
    rate = np.where(isrot, np.abs(om), 1.0)
    return Model(
        2, rows, a, b, e, isrot, span, rate, np.array(T0), tuple(seg),
        np.array(own, dtype=np.intp), np.array([sx, sy]), U, path, goal,
    )  # fmt: skip


def spatial_model(path: Any, U: Any, min_dur: float) -> Model:
    """Reference of :func:`ksynth.pmp.model.spatial_model` (the same formulas)."""
    st = path.start
    shift = st[:3, 3].copy()
    R = st[:3, :3].copy()
    p = np.zeros(3)
    t_now = 0.0
    Rs: list[np.ndarray] = []
    Ps: list[np.ndarray] = []
    TW: list[tuple[float, ...]] = []
    T: list[float] = []
    T0: list[float] = []
    seg: list[int] = []
    own: list[int] = []
    for i, (ctrl, t) in enumerate(zip(path.controls, path.durations.tolist(), strict=True)):
        vb, wb = np.array(ctrl.twist[:3]), np.array(ctrl.twist[3:])
        if t > min_dur:
            Rs.append(R)
            Ps.append(p)
            TW.append(ctrl.twist)
            T.append(t)
            T0.append(t_now)
            seg.append(i)
            own.append(_index_in(U, ctrl))
        ww = R @ wb
        rate = float(np.linalg.norm(ww))
        if rate > 0:
            r = p + R @ (_cross(wb, vb) / float(wb @ wb))
            rot = _rodrigues(ww / rate, rate * t)
            R = rot @ R
            p = r + rot @ (p - r)
        else:
            p = p + t * (R @ vb)
        t_now += t
    goal = np.eye(4)
    goal[:3, :3] = R
    goal[:3, 3] = p + shift
    n, m = len(Rs), len(U)
    if n == 0:
        z = np.zeros((0, m, 6))
        return Model(
            3, np.zeros((0, 6)), z, z, z, np.zeros(0, bool), np.zeros(0), np.zeros(0),
            np.zeros(0), (), np.zeros(0, np.intp), shift, U, path, goal,
        )  # fmt: skip
    Rm = np.array(Rs)  # (n, 3, 3)
    pm = np.array(Ps)  # (n, 3)
    tw = np.array(TW)
    dur = np.array(T)
    Uw = U.twists
    vw = np.einsum("nij,nj->ni", Rm, tw[:, :3])
    ww = np.einsum("nij,nj->ni", Rm, tw[:, 3:])
    rows = np.concatenate([vw + _cross(pm, ww), ww], axis=-1)
    rate = np.linalg.norm(ww, axis=-1)
    rot = rate > 0
    rsafe = np.where(rot, rate, 1.0)
    nhat = ww / rsafe[:, None]
    wb = tw[:, 3:]
    wb2 = np.where(rot, np.einsum("ni,ni->n", wb, wb), 1.0)
    rb = _cross(wb, tw[:, :3]) / wb2[:, None]
    r = np.where(rot[:, None], pm + np.einsum("nij,nj->ni", Rm, rb), 0.0)
    # spatial twists of U at each segment start, (n, m, 3) each
    lin = np.einsum("nij,mj->nmi", Rm, Uw[:, :3])
    angv = np.einsum("nij,mj->nmi", Rm, Uw[:, 3:])
    lin = lin + _cross(pm[:, None, :], angv)
    # rotation segments: ξ(s) = (Rot x1 + r × Rot x2, Rot x2), x1 = lin - r × ang, x2 = ang,
    # Rot = P + cos s Q + sin s N (P = n nᵀ, Q = I - n nᵀ, N = n×).
    rr = r[:, None, :]
    nn = nhat[:, None, :]
    x1 = lin - _cross(rr, angv)
    x2 = angv

    def split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        nb = np.broadcast_to(nn, x.shape)
        px_ = nb * np.einsum("nmi,nmi->nm", nb, x)[..., None]
        return px_, x - px_, _cross(nn, x)

    p1, q1, n1 = split(x1)
    p2, q2, n2 = split(x2)
    ar = np.concatenate([p1 + _cross(rr, p2), p2], axis=-1)
    br = np.concatenate([q1 + _cross(rr, q2), q2], axis=-1)
    er = np.concatenate([n1 + _cross(rr, n2), n2], axis=-1)
    # translation segments: ξ(τ) = (lin + τ V × ang, ang)
    V = vw[:, None, :]
    at = np.concatenate([lin, angv], axis=-1)
    et = np.concatenate(
        [_cross(np.broadcast_to(V, angv.shape), angv), np.zeros_like(angv)], axis=-1
    )
    Rk = rot[:, None, None]
    a = np.where(Rk, ar, at)
    b = np.where(Rk, br, 0.0)
    e = np.where(Rk, er, et)
    span = np.where(rot, rate * dur, dur)
    return Model(
        3, rows, a, b, e, rot, span, np.where(rot, rate, 1.0), np.array(T0), tuple(seg),
        np.array(own, dtype=np.intp), shift, U, path, goal,
    )  # fmt: skip


def _extreme(
    C: np.ndarray, A: np.ndarray, B: np.ndarray, rot: np.ndarray, span: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form max of ``C + A cos s + B sin s`` over ``[0, S]`` (rotation rows) or of
    ``C + B τ`` over ``[0, T]`` (translation rows); returns the values and the arguments.

    References §2.5: the interior maximum of ``A cos s + B sin s`` is ``hypot(A, B)`` at
    ``s* = atan2(B, A)``; it counts when ``s*`` lies in the interval. Along a translation
    ``A = 0`` and the function is linear, so an end point is the maximum.
    """
    S = span[:, None]
    R = rot[:, None]
    v_end = np.where(R, C + A * np.cos(S) + B * np.sin(S), C + B * S)
    v_beg = C + A
    ss = np.mod(np.arctan2(B, A), TWO_PI)
    v_in = np.where(R & ((ss <= S) | (S >= TWO_PI)), C + np.hypot(A, B), -np.inf)
    end_better = v_end > v_beg
    val = np.where(end_better, v_end, v_beg)
    arg = np.where(end_better, S, 0.0)
    in_better = v_in > val
    return np.where(in_better, v_in, val), np.where(in_better, ss, arg)


def extremes(model: Model, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference of :func:`ksynth.pmp.model.extremes`: max, its argument, and min."""
    C, A, B = model.a @ mu, model.b @ mu, model.e @ mu
    vmax, amax = _extreme(C, A, B, model.rot, model.span)
    vmin, _ = _extreme(-C, -A, -B, model.rot, model.span)
    return vmax, amax, -vmin
