"""Compiled kernels of the spatial search (numba), loaded on first use.

Everything here works in the *goal frame* (the goal pose is the identity) with lengths in
units of the system's turning length (the front end scales), so a pose error is the
6-vector ``e = (p_end, log R_end)`` and a multiplier ``μ = (k, J)`` pairs with a spatial
twist ``ξ = (v, ω)`` as ``k·v + J·ω`` (references §6.2). With a free final orientation only
``p_end`` counts and ``J = p_end × k`` (= 0 at the goal: the transversality condition).

Controls are given as arrays: body velocity ``V`` (m, 3), body angular velocity ``W``
(m, 3), rate ``RATE`` (m,) (0 for a translation), unit axis ``AX`` (m, 3) and body centre
``CEN`` (m, 3) of each rotation (references §6.1: ``v = ω × (0 - r)``).

The search (:func:`search`) enumerates words, solves each word's reach equations by
Levenberg–Marquardt, minimises its length on the solution set by Newton on the square
Lagrange system in ``(t, μ)`` (references §3.2; the Jacobian's ``∂ξ_i/∂t_j`` for ``j < i``
is the Lie bracket ``[ξ_j, ξ_i]``), and lengthens a candidate where the maximum condition
fails (a control whose ``H_u`` exceeds ``H = 1`` somewhere is inserted there, which
shortens the path to first order).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._compile_notice import install as _notice

_notice()  # say once on stderr when these kernels compile (first use after install)

#: Longest candidate word (segments), insertions included.
MAXN = 16
#: Candidates kept from the enumeration.
KEEP = 12
#: Reach tolerance on the scaled pose error.
TOL_REACH = 1e-12
#: Lagrange-row tolerance.
TOL_KKT = 1e-10
#: A control whose H exceeds 1 by more than this along a candidate is inserted there.
TOL_INSERT = 1e-7
#: Segments shorter than this (time) are dropped and the word solved again.
SLIVER = 1e-9
#: An insertion is kept only if it shortens the path by more than this (relative): gains at
#: rounding level would only add slivers.
INSERT_GAIN = 1e-10
#: Candidates (the shortest) that the insertion step lengthens.
INSERT_FROM = 4
#: Samples per segment where the maximum condition is checked.
NSAMP = 24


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
def chain(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs):  # pragma: no cover
    """Poses at the segment ends (``Rs``, ``ps``: (n + 1, 3, 3), (n + 1, 3)) and the spatial
    twists ``xs`` (n, 6) of the word's segments (constant along each segment)."""
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    Rs[0] = R0
    ps[0] = p0
    xi = np.empty(6)
    for i in range(n):
        u = word[i]
        _spatial(u, Rs[i], ps[i], V, W, xi)
        xs[i] = xi
        _relative(u, t[i], V, RATE, AX, CEN, Rr, pr)
        _step(Rs[i], ps[i], Rr, pr, Rs[i + 1], ps[i + 1])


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
def _jl_inv(r, M):  # pragma: no cover - compiled
    """Inverse left Jacobian of SO(3) at ``r``: ``d log(R) = M ω`` for ``Ṙ = ω̂ R``."""
    th2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    th = math.sqrt(th2)
    if th < 1e-6:
        b = 1.0 / 12.0 + th2 / 720.0
    else:
        b = (1.0 - 0.5 * th * math.sin(th) / (1.0 - math.cos(th))) / th2
    K = np.zeros((3, 3))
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
def _cross(a, b, out):  # pragma: no cover - compiled
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def residual(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs):  # pragma: no cover
    """Pose error ``e`` (q,) and its Jacobian ``E`` (q, n) in the durations; returns |e|.

    ``q = 6`` (full pose: ``(p_end, log R_end)``) or 3 (``free``: ``p_end``). Column ``j``
    is the velocity of the end point under segment ``j``'s spatial twist and (full pose)
    ``J_l^{-1}(log R_end) ω_j``, exact derivatives of ``e``.
    """
    chain(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs)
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
    r = np.empty(3)
    _log_so3(Rs[n], r)
    M = np.empty((3, 3))
    _jl_inv(r, M)
    for a in range(3):
        e[3 + a] = r[a]
        for j in range(n):
            E[3 + a, j] = M[a, 0] * xs[j, 3] + M[a, 1] * xs[j, 4] + M[a, 2] * xs[j, 5]
    s = 0.0
    for a in range(6):
        s += e[a] * e[a]
    return math.sqrt(s)


@njit(cache=True)
def _chol_solve(A, b, q, x):  # pragma: no cover - compiled
    """Solve the SPD system ``A x = b`` (q × q) by Cholesky; False if not positive."""
    L = np.zeros((q, q))
    for i in range(q):
        for j in range(i + 1):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if s <= 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    y = np.empty(q)
    for i in range(q):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(q - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, q):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return True


@njit(cache=True)
def _wrap_duration(t, rate):  # pragma: no cover - compiled
    """A rotation's duration modulo its period (turning back by ``τ`` ends where turning on
    by ``period - τ`` does), a translation's clamped at 0: the reach problem has no boundary
    in a rotation's duration."""
    if rate == 0.0:
        return max(0.0, t)
    per = 2.0 * math.pi / rate
    if -1e-9 * per < t < 0.0:
        return 0.0  # a sliver that overshot: not a turn the other way round
    if t < 0.0 or t >= per:
        t = t - per * math.floor(t / per)
    return t


@njit(cache=True)
def _wrap_rotation(t, rate):  # pragma: no cover - compiled
    """A rotation's duration less its whole turns; a negative duration is kept (a
    vanishing segment leaves the word: the sign check rejects it, it does not become a
    turn the other way round)."""
    if rate == 0.0 or t < 0.0:
        return t
    per = 2.0 * math.pi / rate
    if t >= per:
        t = t - per * math.floor(t / per)
    return t


@njit(cache=True)
def reach(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, maxit):  # pragma: no cover
    """Levenberg–Marquardt on the reach equations from durations ``t`` (kept >= 0).

    The unknowns have no boundary: a rotation's duration is taken modulo its period, a
    translation's is ``z²``. Minimum-norm steps ``Δz = -Dᵀ (D Dᵀ + λ I)⁻¹ e`` (``D`` the
    Jacobian in ``z``), so words with more segments than equations move along their
    solution set as little as possible. Gives up when the error stops falling. Returns the
    final error; ``t`` holds the durations.
    """
    q = 3 if free else 6
    e = np.empty(q)
    E = np.empty((q, n))
    e2 = np.empty(q)
    E2 = np.empty((q, n))
    Rs = np.empty((n + 1, 3, 3))
    ps = np.empty((n + 1, 3))
    xs = np.empty((n, 6))
    A = np.empty((q, q))
    y = np.empty(q)
    tn = np.empty(n)
    z = np.empty(n)
    zn = np.empty(n)
    d = np.empty(n)
    for j in range(n):
        if RATE[word[j]] == 0.0:
            t[j] = max(t[j], 0.0)
            z[j] = math.sqrt(t[j])
        else:
            z[j] = t[j]
    f = residual(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs)
    lam = 1e-4
    stall = 0
    for _ in range(maxit):
        if f < TOL_REACH:
            return f
        for j in range(n):
            d[j] = 2.0 * z[j] if RATE[word[j]] == 0.0 else 1.0
        for a in range(q):
            for b in range(q):
                s = 0.0
                for j in range(n):
                    s += E[a, j] * E[b, j] * d[j] * d[j]
                A[a, b] = s
            A[a, a] += lam * (1.0 + A[a, a])
        if not _chol_solve(A, -e, q, y):
            lam *= 10.0
            continue
        for j in range(n):
            s = 0.0
            for a in range(q):
                s += E[a, j] * y[a]
            zn[j] = z[j] + s * d[j]
            if RATE[word[j]] == 0.0:
                tn[j] = zn[j] * zn[j]
            else:
                zn[j] = _wrap_duration(zn[j], RATE[word[j]])
                tn[j] = zn[j]
        f2 = residual(word, n, tn, R0, p0, V, W, RATE, AX, CEN, free, e2, E2, Rs, ps, xs)
        if f2 < f:
            stall = stall + 1 if f2 > 0.7 * f else 0
            t[:] = tn
            z[:] = zn
            e[:] = e2
            E[:, :] = E2
            f = f2
            lam = max(lam * 0.2, 1e-12)
            if stall >= 6 and f > 1e-4:
                return f
        else:
            lam *= 8.0
            stall += 1
            if lam > 1e8 or stall >= 12:
                return f
    return f


@njit(cache=True)
def solve_pivoted(A, b, x):  # pragma: no cover - compiled
    """A solution of the square system ``A x = b`` by Gaussian elimination with complete
    pivoting; pivots below ``1e-12`` of the largest end the elimination and the remaining
    unknowns are 0 (a basic solution of a consistent rank-deficient system, as the planar
    embeddings give: their out-of-plane rows and multipliers are identically zero).
    ``A`` and ``b`` are overwritten."""
    nn = A.shape[0]
    col = np.arange(nn)
    big = 0.0
    for i in range(nn):
        for j in range(nn):
            big = max(big, abs(A[i, j]))
    rank = nn
    for k in range(nn):
        pi = k
        pj = k
        pv = 0.0
        for i in range(k, nn):
            for j in range(k, nn):
                if abs(A[i, j]) > pv:
                    pv = abs(A[i, j])
                    pi = i
                    pj = j
        if pv <= 1e-12 * big or pv == 0.0:
            rank = k
            break
        if pi != k:
            for j in range(nn):
                tmp = A[k, j]
                A[k, j] = A[pi, j]
                A[pi, j] = tmp
            tmp = b[k]
            b[k] = b[pi]
            b[pi] = tmp
        if pj != k:
            for i in range(nn):
                tmp = A[i, k]
                A[i, k] = A[i, pj]
                A[i, pj] = tmp
            c_ = col[k]
            col[k] = col[pj]
            col[pj] = c_
        for i in range(k + 1, nn):
            f = A[i, k] / A[k, k]
            if f != 0.0:
                for j in range(k, nn):
                    A[i, j] -= f * A[k, j]
                b[i] -= f * b[k]
    y = np.zeros(nn)
    for k in range(rank - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, rank):
            s -= A[k, j] * y[j]
        y[k] = s / A[k, k]
    for k in range(nn):
        x[col[k]] = y[k]


@njit(cache=True)
def _kkt(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, DG, Rs, ps, xs):  # pragma: no cover
    """The Lagrange system ``G = (e(t), X(t) μ - 1)`` and its Jacobian in ``(t, μ)``;
    returns ``|G|``. Row ``i`` of ``X`` is the spatial twist of segment ``i`` (full pose) or
    the velocity of the end point under it (free orientation, ``μ = k``)."""
    q = 3 if free else 6
    e = np.empty(q)
    E = np.empty((q, n))
    residual(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs)
    DG[:, :] = 0.0
    for a in range(q):
        G[a] = e[a]
        for j in range(n):
            DG[a, j] = E[a, j]
    k = mu[0:3]
    Jm = mu[3:6] if not free else np.zeros(3)
    c1 = np.empty(3)
    c2 = np.empty(3)
    c3 = np.empty(3)
    for i in range(n):
        xi = xs[i]
        vi = xi[0:3]
        wi = xi[3:6]
        if free:
            row = E[0:3, i]
            g = k[0] * row[0] + k[1] * row[1] + k[2] * row[2] - 1.0
            for a in range(3):
                DG[q + i, n + a] = row[a]
        else:
            g = k[0] * vi[0] + k[1] * vi[1] + k[2] * vi[2]
            g += Jm[0] * wi[0] + Jm[1] * wi[1] + Jm[2] * wi[2] - 1.0
            for a in range(3):
                DG[q + i, n + a] = vi[a]
                DG[q + i, n + 3 + a] = wi[a]
        G[q + i] = g
        for j in range(n):
            xj = xs[j]
            vj = xj[0:3]
            wj = xj[3:6]
            d = 0.0
            if j < i:
                # ∂ξ_i/∂t_j = [ξ_j, ξ_i] = (ω_j × v_i - ω_i × v_j, ω_j × ω_i)
                _cross(wj, vi, c1)
                _cross(wi, vj, c2)
                _cross(wj, wi, c3)
                lin0 = c1[0] - c2[0]
                lin1 = c1[1] - c2[1]
                lin2 = c1[2] - c2[2]
                if free:
                    pe = ps[n]
                    # the end-point velocity row: lin + ang × p_end
                    lin0 += c3[1] * pe[2] - c3[2] * pe[1]
                    lin1 += c3[2] * pe[0] - c3[0] * pe[2]
                    lin2 += c3[0] * pe[1] - c3[1] * pe[0]
                else:
                    d += Jm[0] * c3[0] + Jm[1] * c3[1] + Jm[2] * c3[2]
                d += k[0] * lin0 + k[1] * lin1 + k[2] * lin2
            if free:
                # the end point moves with every t_j: ω_i × (∂p_end/∂t_j)
                aj = E[0:3, j]
                _cross(wi, aj, c1)
                d += k[0] * c1[0] + k[1] * c1[1] + k[2] * c1[2]
            DG[q + i, j] = d
    s = 0.0
    for a in range(q + n):
        s += G[a] * G[a]
    return math.sqrt(s)


@njit(cache=True)
def lagrange(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, maxit):  # pragma: no cover
    """Newton on the square Lagrange system from ``(t, μ)`` (least-squares steps, halving).

    Returns ``|G|`` at the end (``t`` and ``mu`` updated); durations must stay >= 0 (a
    negative one means the word's minimum lies on a shorter word: returns inf).
    """
    q = 3 if free else 6
    nz = n + q
    G = np.empty(nz)
    DG = np.empty((nz, nz))
    G2 = np.empty(nz)
    DG2 = np.empty((nz, nz))
    Rs = np.empty((n + 1, 3, 3))
    ps = np.empty((n + 1, 3))
    xs = np.empty((n, 6))
    dz = np.empty(nz)
    t2 = np.empty(n)
    mu2 = np.zeros(6)
    f = _kkt(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, DG, Rs, ps, xs)
    for _ in range(maxit):
        if f < TOL_KKT:
            break
        for a in range(nz):
            G2[a] = -G[a]
        DG2[:, :] = DG
        solve_pivoted(DG2, G2, dz)
        alpha = 1.0
        ok = False
        for _h in range(12):
            for j in range(n):
                t2[j] = _wrap_rotation(t[j] + alpha * dz[j], RATE[word[j]])
            for a in range(q):
                mu2[a] = mu[a] + alpha * dz[n + a]
            f2 = _kkt(word, n, t2, mu2, R0, p0, V, W, RATE, AX, CEN, free, G2, DG2, Rs, ps, xs)
            if f2 < f:
                ok = True
                break
            alpha *= 0.5
        if not ok:
            break
        t[:] = t2
        mu[:] = mu2
        f = f2
        G[:] = G2
        DG[:, :] = DG2
    for j in range(n):
        if t[j] < -1e-12:
            return np.inf
        if t[j] < 0.0:
            t[j] = 0.0
    return f


@njit(cache=True)
def violation(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, out):  # pragma: no cover
    """The largest ``H_u - 1`` along the path over every control ``u`` (sampled, ``NSAMP``
    per segment), with ``out = (segment, time within it, control)``."""
    m = V.shape[0]
    Rs = np.empty((n + 1, 3, 3))
    ps = np.empty((n + 1, 3))
    xs = np.empty((n, 6))
    chain(word, n, t, R0, p0, V, W, RATE, AX, CEN, Rs, ps, xs)
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    Rn = np.empty((3, 3))
    pn = np.empty(3)
    xi = np.empty(6)
    best = -np.inf
    pe = ps[n]
    for i in range(n):
        for s_ in range(NSAMP + 1):
            tau = t[i] * s_ / NSAMP
            _relative(word[i], tau, V, RATE, AX, CEN, Rr, pr)
            _step(Rs[i], ps[i], Rr, pr, Rn, pn)
            for u in range(m):
                h = _hvalue(u, Rn, pn, V, W, mu, free, pe, xi)
                if h - 1.0 > best:
                    best = h - 1.0
                    out[0] = i
                    out[1] = tau
                    out[2] = u
    return best


@njit(cache=True)
def _period_reduce(word, n, t, RATE):  # pragma: no cover - compiled
    """Drop whole turns (they return every body point): shorter, same end."""
    for i in range(n):
        r = RATE[word[i]]
        if r > 0.0:
            per = 2.0 * math.pi / r
            if t[i] >= per:
                t[i] = t[i] - per * math.floor(t[i] / per)


@njit(cache=True)
def _compact(word, n, t, eps):  # pragma: no cover - compiled
    """Remove segments shorter than ``eps`` and merge equal neighbours; returns new n."""
    k = 0
    for i in range(n):
        if t[i] <= eps:
            continue
        if k > 0 and word[k - 1] == word[i]:
            t[k - 1] += t[i]
            continue
        word[k] = word[i]
        t[k] = t[i]
        k += 1
    return k


@njit(cache=True)
def tidy(word, n, t, RATE):  # pragma: no cover - compiled
    """Drop whole turns and slivers and merge equal neighbours until nothing changes (a
    merge can make a whole turn); returns the new segment count. The end pose moves by at
    most the slivers."""
    while True:
        _period_reduce(word, n, t, RATE)
        k = _compact(word, n, t, SLIVER)
        if k == n:
            return k
        n = k


@njit(cache=True)
def solve_word(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free):  # pragma: no cover
    """Reach, then minimise on the word; returns the length (inf if it fails)."""
    f = reach(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, 60)
    if f > 1e-6:
        return np.inf
    for a in range(6):
        mu[a] = 0.0
    g = lagrange(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, 40)
    if not g < 1e-9:
        return np.inf
    s = 0.0
    for j in range(n):
        s += t[j]
    return s


@njit(cache=True)
def _inserted(
    word, n, t, i, tau, u, eps, w2, t2, mu2, R0, p0, V, W, RATE, AX, CEN, free
):  # pragma: no cover
    """The word with control ``u`` inserted for ``eps`` at time ``tau`` of segment ``i``,
    solved (into ``w2``, ``t2``, ``mu2``); returns its segment count and length."""
    k = 0
    for j in range(i):
        w2[k] = word[j]
        t2[k] = t[j]
        k += 1
    w2[k] = word[i]
    t2[k] = tau
    k += 1
    w2[k] = u
    t2[k] = eps
    k += 1
    w2[k] = word[i]
    t2[k] = t[i] - tau
    k += 1
    for j in range(i + 1, n):
        w2[k] = word[j]
        t2[k] = t[j]
        k += 1
    nn = _compact(w2, k, t2, 0.0)
    L2 = solve_word(w2, nn, t2[:nn], mu2, R0, p0, V, W, RATE, AX, CEN, free)
    if L2 < np.inf:
        nn2 = tidy(w2, nn, t2, RATE)
        L3 = solve_word(w2, nn2, t2[:nn2], mu2, R0, p0, V, W, RATE, AX, CEN, free)
        if L3 < np.inf:
            return nn2, L3
    return nn, L2


@njit(cache=True)
def _uniform(state):  # pragma: no cover - compiled
    """A 64-bit LCG (Knuth's MMIX constants) in [0, 1): reproducible seeds."""
    state[0] = (state[0] * 6364136223846793005 + 1442695040888963407) & 0xFFFFFFFFFFFFFFFF
    return ((state[0] >> 11) & 0x1FFFFFFFFFFFFF) / 9007199254740992.0


@njit(cache=True)
def _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L, word, n, t, mu):  # pragma: no cover
    """Insert a candidate into the sorted keep list (duplicates of a word and length
    within 1e-12 are dropped)."""
    K = keep_len.shape[0]
    for c in range(K):
        if keep_n[c] == n and abs(keep_len[c] - L) <= 1e-12 * (1.0 + L):
            same = True
            for j in range(n):
                if keep_w[c, j] != word[j]:
                    same = False
                    break
            if same:
                return
    if L >= keep_len[K - 1]:
        return
    pos = K - 1
    while pos > 0 and keep_len[pos - 1] > L:
        keep_len[pos] = keep_len[pos - 1]
        keep_n[pos] = keep_n[pos - 1]
        keep_w[pos] = keep_w[pos - 1]
        keep_t[pos] = keep_t[pos - 1]
        keep_mu[pos] = keep_mu[pos - 1]
        pos -= 1
    keep_len[pos] = L
    keep_n[pos] = n
    keep_w[pos, :] = -1
    keep_t[pos, :] = 0.0
    for j in range(n):
        keep_w[pos, j] = word[j]
        keep_t[pos, j] = t[j]
    keep_mu[pos] = mu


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
def _first_crossing(c, u, R, p, V, W, RATE, AX, CEN, mu, free, pe, smax):  # pragma: no cover
    """First time ``s`` in ``(0, smax]`` at which ``H_u`` rises through ``H = 1`` while
    control ``c`` runs from ``(R, p)`` (inf if none). Along a rotation of rate ``w``,
    ``H_u(s) = α + β cos ws + γ sin ws`` (the adjoint of a rotation is linear in its
    matrix); along a translation it is affine in ``s``. The coefficients come from three
    (two) exact evaluations."""
    xi = np.empty(6)
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    Rn = np.empty((3, 3))
    pn = np.empty(3)
    h0 = _hvalue(u, R, p, V, W, mu, free, pe, xi)
    w = RATE[c]
    if w == 0.0:
        _relative(c, 1.0, V, RATE, AX, CEN, Rr, pr)
        _step(R, p, Rr, pr, Rn, pn)
        d = _hvalue(u, Rn, pn, V, W, mu, free, pe, xi) - h0
        if d <= 0.0:
            return np.inf
        s = (1.0 - h0) / d
        if s <= 1e-12:
            return np.inf if h0 < 1.0 - 1e-12 else 1e-12
        return s if s <= smax else np.inf
    q = 0.5 * math.pi / w
    _relative(c, q, V, RATE, AX, CEN, Rr, pr)
    _step(R, p, Rr, pr, Rn, pn)
    hq = _hvalue(u, Rn, pn, V, W, mu, free, pe, xi)
    _relative(c, 2.0 * q, V, RATE, AX, CEN, Rr, pr)
    _step(R, p, Rr, pr, Rn, pn)
    hp = _hvalue(u, Rn, pn, V, W, mu, free, pe, xi)
    al = 0.5 * (h0 + hp)
    be = 0.5 * (h0 - hp)
    ga = hq - al
    rho = math.sqrt(be * be + ga * ga)
    if rho <= 1e-14 or al + rho <= 1.0 + 1e-13:
        return np.inf
    phi = math.atan2(ga, be)
    x = (1.0 - al) / rho
    if x <= -1.0:
        return np.inf
    dth = math.acos(min(1.0, x))
    # upward crossings at ws = phi - dth (mod 2π): there h' = -ρ w sin(ws - phi) > 0
    th = phi - dth
    th = th - 2.0 * math.pi * math.floor(th / (2.0 * math.pi))
    if th <= 1e-12:
        th += 2.0 * math.pi
    s = th / w
    return s if s <= smax else np.inf


@njit(cache=True)
def extremal(R0, p0, V, W, RATE, AX, CEN, mu, free, Tmax, ew, et):  # pragma: no cover
    """The normal extremal of multiplier ``mu`` (scaled so that ``H = 1``) from the start,
    integrated exactly up to time ``Tmax``: at each switch the control whose ``H`` rises
    through 1 first takes over. Returns the segment count (``ew``, ``et``: words and
    durations; at most ``MAXN`` segments), 0 if no control has ``H = 1`` at the start."""
    m = V.shape[0]
    xi = np.empty(6)
    pe = np.zeros(3)
    R = R0.copy()
    p = p0.copy()
    c = -1
    best = -np.inf
    for u in range(m):
        h = _hvalue(u, R, p, V, W, mu, free, pe, xi)
        if h > best:
            best = h
            c = u
    if abs(best - 1.0) > 1e-9:
        return 0
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    Rn = np.empty((3, 3))
    pn = np.empty(3)
    n = 0
    T = 0.0
    while n < MAXN and T < Tmax:
        smin = Tmax - T
        nxt = -1
        for u in range(m):
            if u == c:
                continue
            s = _first_crossing(c, u, R, p, V, W, RATE, AX, CEN, mu, free, pe, smin)
            if s < smin:
                smin = s
                nxt = u
        ew[n] = c
        et[n] = smin
        n += 1
        T += smin
        _relative(c, smin, V, RATE, AX, CEN, Rr, pr)
        _step(R, p, Rr, pr, Rn, pn)
        R[:, :] = Rn
        p[:] = pn
        if nxt < 0:
            break
        c = nxt
    return n


@njit(cache=True)
def _pose_error(R, p, free):  # pragma: no cover - compiled
    """Squared distance of a pose from the goal (the identity): ``|p|² + |log R|²``."""
    e = p[0] * p[0] + p[1] * p[1] + p[2] * p[2]
    if free:
        return e
    r = np.empty(3)
    _log_so3(R, r)
    return e + r[0] * r[0] + r[1] * r[1] + r[2] * r[2]


@njit(cache=True)
def sample_stage(R0, p0, V, W, RATE, AX, CEN, free, nsamp, nseeds, Tmax, seed,
                 keep_len, keep_n, keep_w, keep_t, keep_mu, counts):  # pragma: no cover  # fmt: skip
    """Multipliers sampled on the unit sphere of R⁶ (R³ with a free orientation), each
    extremal integrated exactly to ``Tmax`` and its closest approach to the goal recorded
    (24 samples per segment); the ``nseeds`` closest approaches start Newton on their
    word's Lagrange system, from the extremal's own durations and multiplier."""
    q = 3 if free else 6
    m = V.shape[0]
    state = np.array([seed + np.uint64(7)], np.uint64)
    ew = np.zeros(MAXN, np.int64)
    et = np.zeros(MAXN)
    sd_err = np.full(nseeds, np.inf)
    sd_n = np.zeros(nseeds, np.int64)
    sd_w = np.zeros((nseeds, MAXN), np.int64)
    sd_t = np.zeros((nseeds, MAXN))
    sd_mu = np.zeros((nseeds, 6))
    mu = np.zeros(6)
    xi = np.empty(6)
    pe = np.zeros(3)
    Rr = np.empty((3, 3))
    pr = np.empty(3)
    Rn = np.empty((3, 3))
    pn = np.empty(3)
    R = np.empty((3, 3))
    p = np.empty(3)
    for _k in range(nsamp):
        # a Gaussian direction (Box–Muller) is uniform on the sphere
        nrm = 0.0
        for a in range(6):
            mu[a] = 0.0
        for a in range(q):
            u1 = max(_uniform(state), 1e-300)
            u2 = _uniform(state)
            mu[a] = math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)
            nrm += mu[a] * mu[a]
        hmax = -np.inf
        for u in range(m):
            hmax = max(hmax, _hvalue(u, R0, p0, V, W, mu, free, pe, xi))
        if hmax <= 1e-9:
            continue
        for a in range(q):
            mu[a] /= hmax
        n = extremal(R0, p0, V, W, RATE, AX, CEN, mu, free, Tmax, ew, et)
        if n == 0:
            continue
        counts[3] += 1
        R[:, :] = R0
        p[:] = p0
        best = np.inf
        bi = -1
        btau = 0.0
        for i in range(n):
            for s_ in range(1, NSAMP + 1):
                tau = et[i] * s_ / NSAMP
                _relative(ew[i], tau, V, RATE, AX, CEN, Rr, pr)
                _step(R, p, Rr, pr, Rn, pn)
                err = _pose_error(Rn, pn, free)
                if err < best:
                    best = err
                    bi = i
                    btau = tau
            _relative(ew[i], et[i], V, RATE, AX, CEN, Rr, pr)
            _step(R, p, Rr, pr, Rn, pn)
            R[:, :] = Rn
            p[:] = pn
        if bi < 0:
            continue
        et[bi] = btau  # the extremal up to its closest approach
        _push(sd_err, sd_n, sd_w, sd_t, sd_mu, best, ew, bi + 1, et, mu)
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    for k in range(nseeds):
        if sd_err[k] == np.inf:
            break
        n = sd_n[k]
        word[:] = sd_w[k]
        t[:] = sd_t[k]
        mu[:] = sd_mu[k]
        g = lagrange(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free, 40)
        if not g < 1e-9:
            t[:] = sd_t[k]  # Newton wandered off: reach from the extremal's durations
            f = reach(word, n, t[:n], R0, p0, V, W, RATE, AX, CEN, free, 60)
            if f > 1e-6:
                continue
            for a in range(6):
                mu[a] = 0.0
            g = lagrange(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free, 40)
            if not g < 1e-9:
                continue
        counts[1] += 1
        nn = tidy(word, n, t, RATE)
        L = solve_word(word, nn, t[:nn], mu, R0, p0, V, W, RATE, AX, CEN, free)
        if L < np.inf:
            _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L, word, nn, t, mu)


@njit(cache=True)
def insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts):  # pragma: no cover  # fmt: skip
    """Lengthen the ``INSERT_FROM`` shortest candidates where the maximum condition fails:
    the control with the largest ``H_u - 1`` is inserted where it peaks (three trial
    durations) and the longer word solved again, while that shortens the path."""
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    mu = np.zeros(6)
    out = np.zeros(3)
    w2 = np.zeros(MAXN, np.int64)
    t2 = np.zeros(MAXN)
    mu2 = np.zeros(6)
    first_len = keep_len.copy()
    first_n = keep_n.copy()
    first_w = keep_w.copy()
    first_t = keep_t.copy()
    first_mu = keep_mu.copy()
    for c in range(INSERT_FROM):
        if first_len[c] == np.inf:
            break
        n = first_n[c]
        word[:] = first_w[c]
        t[:] = first_t[c]
        mu[:] = first_mu[c]
        L = first_len[c]
        for _rounds in range(12):
            v = violation(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, out)
            if v <= TOL_INSERT or n + 2 > MAXN:
                break
            i = int(out[0])
            tau = out[1]
            u = int(out[2])
            better = False
            nn = 0
            L2 = np.inf
            for eps in (1e-3, 3e-2, 1e-1):
                nn, L2 = _inserted(word, n, t, i, tau, u, eps * (1.0 + L), w2, t2, mu2,
                                   R0, p0, V, W, RATE, AX, CEN, free)  # fmt: skip
                counts[2] += 1
                if L2 < L - INSERT_GAIN * (1.0 + L):
                    better = True
                    break
            if not better:
                # the peak sits on a sliver or a segment the word cannot lengthen: try
                # the violating control in that segment's place
                for j in range(n):
                    w2[j] = word[j]
                    t2[j] = t[j]
                w2[i] = u
                nn = _compact(w2, n, t2, 0.0)
                L2 = solve_word(w2, nn, t2[:nn], mu2, R0, p0, V, W, RATE, AX, CEN, free)
                counts[2] += 1
                better = L2 < L - INSERT_GAIN * (1.0 + L)
            if not better:
                break
            n = nn
            L = L2
            word[:] = w2
            t[:] = t2
            mu[:] = mu2
            _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L, word, n, t, mu)


@njit(cache=True)
def refine(R0, p0, V, W, RATE, AX, CEN, free, seed_n, seed_w, seed_t):  # pragma: no cover
    """Solve the given seed words from their durations, then :func:`insert_stage`; returns
    the keep list as :func:`search` does (with zero counters but the insertions)."""
    keep_len = np.full(KEEP, np.inf)
    keep_n = np.zeros(KEEP, np.int64)
    keep_w = np.full((KEEP, MAXN), -1, np.int64)
    keep_t = np.zeros((KEEP, MAXN))
    keep_mu = np.zeros((KEEP, 6))
    counts = np.zeros(4, np.int64)
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    mu = np.zeros(6)
    for k in range(seed_n.shape[0]):
        n = seed_n[k]
        word[:] = seed_w[k]
        t[:] = seed_t[k]
        L = solve_word(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free)
        if L < np.inf:
            counts[1] += 1
            nn = tidy(word, n, t, RATE)
            L2 = solve_word(word, nn, t[:nn], mu, R0, p0, V, W, RATE, AX, CEN, free)
            if L2 < np.inf:
                _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L2, word, nn, t, mu)
    insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts)  # fmt: skip
    return keep_len, keep_n, keep_w, keep_t, keep_mu, counts


@njit(cache=True)
def search(
    R0, p0, V, W, RATE, AX, CEN, OPP, free, nmax, starts, dof, tscale, seed, nsamp, nseeds
):  # pragma: no cover
    """All words of up to ``nmax`` segments (no control twice in a row, no control next to
    its reverse ``OPP``), ``starts`` seeds each (4 for words longer than ``dof``, the
    dimension of the reachable set: their solutions form families that Levenberg–Marquardt
    lands on from anywhere, and the Lagrange step then slides along them), then insertion
    where the maximum condition fails on the best candidates; with ``nsamp > 0`` the
    extremals of ``nsamp`` sampled multipliers seed the Lagrange system too
    (:func:`sample_stage`, up to the shortest time found so far). Returns the keep list
    ``(len, n, word, t, mu)`` sorted by length and counters ``(words tried, words
    solved, insertions, extremals integrated)``."""
    m = V.shape[0]
    keep_len = np.full(KEEP, np.inf)
    keep_n = np.zeros(KEEP, np.int64)
    keep_w = np.full((KEEP, MAXN), -1, np.int64)
    keep_t = np.zeros((KEEP, MAXN))
    keep_mu = np.zeros((KEEP, 6))
    word = np.zeros(MAXN, np.int64)
    t = np.zeros(MAXN)
    mu = np.zeros(6)
    state = np.array([seed], np.uint64)
    counts = np.zeros(4, np.int64)
    perm = np.zeros((MAXN, max(starts, 1)), np.int64)
    for n in range(1, nmax + 1):
        idx = np.zeros(n, np.int64)
        done = False
        while not done:
            okw = True
            for j in range(1, n):
                if idx[j] == idx[j - 1] or OPP[idx[j]] == idx[j - 1]:
                    okw = False
                    break
            if okw:
                counts[0] += 1
                # a Latin hypercube of seeds: each duration visits every 1/starts band once
                for j in range(n):
                    for s_ in range(starts):
                        perm[j, s_] = s_
                    for s_ in range(starts - 1, 0, -1):
                        r_ = int(_uniform(state) * (s_ + 1))
                        tmp = perm[j, s_]
                        perm[j, s_] = perm[j, r_]
                        perm[j, r_] = tmp
                ns = starts if n <= dof else min(starts, 4)
                for s_ in range(ns):
                    for j in range(n):
                        word[j] = idx[j]
                        r = RATE[idx[j]]
                        hi = tscale if r == 0.0 else min(tscale, 2.0 * math.pi / r)
                        t[j] = hi * (perm[j, s_] + 0.1 + 0.8 * _uniform(state)) / starts
                    L = solve_word(word, n, t[:n], mu, R0, p0, V, W, RATE, AX, CEN, free)
                    if L < np.inf:
                        counts[1] += 1
                        nn = tidy(word, n, t, RATE)
                        L2 = 0.0
                        for j in range(nn):
                            L2 += t[j]
                        if nn != n or abs(L2 - L) > 1e-14:
                            L2 = solve_word(word, nn, t[:nn], mu, R0, p0, V, W, RATE, AX, CEN, free)
                        if L2 < np.inf:
                            _push(keep_len, keep_n, keep_w, keep_t, keep_mu, L2, word, nn, t, mu)
            # next word (odometer)
            j = n - 1
            while j >= 0:
                idx[j] += 1
                if idx[j] < m:
                    break
                idx[j] = 0
                j -= 1
            if j < 0:
                done = True
    if nsamp > 0:
        # the time bound of the extremals: the best time so far, else a multiple of the
        # lower bound max(distance / fastest speed, angle / fastest rate), growing
        vmax = 0.0
        wmax = 0.0
        for u in range(m):
            vmax = max(vmax, math.sqrt(V[u, 0] ** 2 + V[u, 1] ** 2 + V[u, 2] ** 2))
            wmax = max(wmax, RATE[u])
        r = np.empty(3)
        ang = 0.0 if free else _log_so3(R0, r)
        dist = math.sqrt(p0[0] ** 2 + p0[1] ** 2 + p0[2] ** 2)
        lb = max(dist / vmax if vmax > 0 else 0.0, ang / wmax if wmax > 0 else 0.0)
        lb = max(lb, 1e-3 * tscale)
        for rnd in range(3):
            Tmax = keep_len[0] if keep_len[0] < np.inf else (1.3 + rnd) * lb
            sample_stage(R0, p0, V, W, RATE, AX, CEN, free, nsamp // 3, nseeds, Tmax,
                         seed + np.uint64(rnd), keep_len, keep_n, keep_w, keep_t, keep_mu,
                         counts)  # fmt: skip
    insert_stage(R0, p0, V, W, RATE, AX, CEN, free, keep_len, keep_n, keep_w, keep_t, keep_mu,
                 counts)  # fmt: skip
    return keep_len, keep_n, keep_w, keep_t, keep_mu, counts
