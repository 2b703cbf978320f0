"""Solving one word: Levenberg–Marquardt on the reach equations, Newton on the square Lagrange
system in (t, μ) (complete-pivot elimination), and the maximum-condition violation along a
path. Imports ``chain`` and ``common``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .chain import _hvalue, _relative, _step, chain, residual_ws
from .common import NSAMP, TOL_KKT, TOL_REACH


@njit(cache=True)
def _chol_solve(A, b, q, x):  # pragma: no cover - compiled
    """Solve the SPD system ``A x = b`` (q × q) by Cholesky; False if not positive."""
    return _chol_solve_ws(A, b, q, x, np.zeros((q, q)), np.empty(q))


@njit(cache=True)
def _chol_solve_ws(A, b, q, x, L, y):  # pragma: no cover - compiled
    """:func:`_chol_solve` with its scratch ``L`` (q, q) and ``y`` (q,) given (the entries of
    ``L`` it reads are the ones it writes first)."""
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
    me = np.empty(q)
    cL = np.zeros((q, q))
    cy = np.empty(q)
    ws3 = np.empty((4, 3))
    ws33 = np.empty((3, 3, 3))
    for j in range(n):
        if RATE[word[j]] == 0.0:
            t[j] = max(t[j], 0.0)
            z[j] = math.sqrt(t[j])
        else:
            z[j] = t[j]
    f = residual_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs, ws3, ws33)
    lam = 1e-4
    stall = 0
    for _ in range(maxit):
        if f < TOL_REACH:
            return f
        for j in range(n):
            d[j] = 2.0 * z[j] if RATE[word[j]] == 0.0 else 1.0
        # the lower triangle only: the Cholesky factorisation reads no other entry (and
        # the products are the same either way round)
        for a in range(q):
            for b in range(a + 1):
                s = 0.0
                for j in range(n):
                    s += E[a, j] * E[b, j] * d[j] * d[j]
                A[a, b] = s
            A[a, a] += lam * (1.0 + A[a, a])
        for a in range(q):
            me[a] = -e[a]
        if not _chol_solve_ws(A, me, q, y, cL, cy):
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
        f2 = residual_ws(word, n, tn, R0, p0, V, W, RATE, AX, CEN, free, e2, E2, Rs, ps, xs,
                         ws3, ws33)  # fmt: skip
        if f2 < f:
            stall = stall + 1 if f2 > 0.7 * f else 0
            for j in range(n):
                t[j] = tn[j]
                z[j] = zn[j]
            for a in range(q):
                e[a] = e2[a]
                for j in range(n):
                    E[a, j] = E2[a, j]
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
    _solve_pivoted_ws(A, b, x, np.empty(nn, np.int64), np.empty(nn))


@njit(cache=True)
def _solve_pivoted_ws(A, b, x, col, y):  # pragma: no cover - compiled
    """:func:`solve_pivoted` with its scratch ``col`` (int, n) and ``y`` (n) given."""
    nn = A.shape[0]
    for k in range(nn):
        col[k] = k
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
    for k in range(nn):
        y[k] = 0.0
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
    return _kkt_ws(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, DG, Rs, ps, xs,
                   np.empty(q), np.empty((q, n)), np.empty((4, 3)), np.empty((3, 3, 3)),
                   np.empty((4, 3)))  # fmt: skip


@njit(cache=True)
def _kkt_ws(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, DG, Rs, ps, xs, e, E, ws3,
            ws33, cc):  # pragma: no cover  # fmt: skip
    """:func:`_kkt` with its scratch given: ``e`` (q,), ``E`` (q, n), ``ws3`` (4, 3),
    ``ws33`` (3, 3, 3), ``cc`` (4, 3, unused); the same arithmetic, no allocation."""
    f = _kkt_value(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, Rs, ps, xs, e, E, ws3,
                   ws33)  # fmt: skip
    _kkt_jacobian(n, mu, free, DG, ps, xs, E)
    return f


@njit(cache=True)
def _kkt_value(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, Rs, ps, xs, e, E, ws3,
               ws33):  # pragma: no cover  # fmt: skip
    """``G`` of :func:`_kkt` and ``|G|``, leaving the chain (``Rs``, ``ps``, ``xs``) and the
    pose-error Jacobian ``E`` of ``t`` in the scratch for :func:`_kkt_jacobian`."""
    q = 3 if free else 6
    residual_ws(word, n, t, R0, p0, V, W, RATE, AX, CEN, free, e, E, Rs, ps, xs, ws3, ws33)
    for a in range(q):
        G[a] = e[a]
    k0 = mu[0]
    k1 = mu[1]
    k2 = mu[2]
    J0 = 0.0 if free else mu[3]
    J1 = 0.0 if free else mu[4]
    J2 = 0.0 if free else mu[5]
    for i in range(n):
        if free:
            g = k0 * E[0, i] + k1 * E[1, i] + k2 * E[2, i] - 1.0
        else:
            g = k0 * xs[i, 0] + k1 * xs[i, 1] + k2 * xs[i, 2]
            g += J0 * xs[i, 3] + J1 * xs[i, 4] + J2 * xs[i, 5] - 1.0
        G[q + i] = g
    s = 0.0
    for a in range(q + n):
        s += G[a] * G[a]
    return math.sqrt(s)


@njit(cache=True)
def _kkt_jacobian(n, mu, free, DG, ps, xs, E):  # pragma: no cover - compiled
    """The Jacobian ``DG`` of :func:`_kkt` at the point :func:`_kkt_value` last evaluated
    (its ``ps``, ``xs``, ``E``), scalars and explicit indices rather than views."""
    q = 3 if free else 6
    DG[:, :] = 0.0
    for a in range(q):
        for j in range(n):
            DG[a, j] = E[a, j]
    k0 = mu[0]
    k1 = mu[1]
    k2 = mu[2]
    J0 = 0.0 if free else mu[3]
    J1 = 0.0 if free else mu[4]
    J2 = 0.0 if free else mu[5]
    pe0 = ps[n, 0]
    pe1 = ps[n, 1]
    pe2 = ps[n, 2]
    for i in range(n):
        vi0 = xs[i, 0]
        vi1 = xs[i, 1]
        vi2 = xs[i, 2]
        wi0 = xs[i, 3]
        wi1 = xs[i, 4]
        wi2 = xs[i, 5]
        if free:
            for a in range(3):
                DG[q + i, n + a] = E[a, i]
        else:
            DG[q + i, n] = vi0
            DG[q + i, n + 1] = vi1
            DG[q + i, n + 2] = vi2
            DG[q + i, n + 3] = wi0
            DG[q + i, n + 4] = wi1
            DG[q + i, n + 5] = wi2
        for j in range(n):
            vj0 = xs[j, 0]
            vj1 = xs[j, 1]
            vj2 = xs[j, 2]
            wj0 = xs[j, 3]
            wj1 = xs[j, 4]
            wj2 = xs[j, 5]
            d = 0.0
            if j < i:
                # ∂ξ_i/∂t_j = [ξ_j, ξ_i] = (ω_j × v_i - ω_i × v_j, ω_j × ω_i)
                c10 = wj1 * vi2 - wj2 * vi1
                c11 = wj2 * vi0 - wj0 * vi2
                c12 = wj0 * vi1 - wj1 * vi0
                c20 = wi1 * vj2 - wi2 * vj1
                c21 = wi2 * vj0 - wi0 * vj2
                c22 = wi0 * vj1 - wi1 * vj0
                c30 = wj1 * wi2 - wj2 * wi1
                c31 = wj2 * wi0 - wj0 * wi2
                c32 = wj0 * wi1 - wj1 * wi0
                lin0 = c10 - c20
                lin1 = c11 - c21
                lin2 = c12 - c22
                if free:
                    # the end-point velocity row: lin + ang × p_end
                    lin0 += c31 * pe2 - c32 * pe1
                    lin1 += c32 * pe0 - c30 * pe2
                    lin2 += c30 * pe1 - c31 * pe0
                else:
                    d += J0 * c30 + J1 * c31 + J2 * c32
                d += k0 * lin0 + k1 * lin1 + k2 * lin2
            if free:
                # the end point moves with every t_j: ω_i × (∂p_end/∂t_j)
                a0 = E[0, j]
                a1 = E[1, j]
                a2 = E[2, j]
                c10 = wi1 * a2 - wi2 * a1
                c11 = wi2 * a0 - wi0 * a2
                c12 = wi0 * a1 - wi1 * a0
                d += k0 * c10 + k1 * c11 + k2 * c12
            DG[q + i, j] = d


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
    ke = np.empty(q)
    kE = np.empty((q, n))
    ws3 = np.empty((4, 3))
    ws33 = np.empty((3, 3, 3))
    pcol = np.empty(nz, np.int64)
    py = np.empty(nz)
    # the Jacobian only where a step starts (not at trial points the line search rejects):
    # the scratch holds the chain of the last point evaluated, which is the current one
    f = _kkt_value(word, n, t, mu, R0, p0, V, W, RATE, AX, CEN, free, G, Rs, ps, xs, ke, kE,
                   ws3, ws33)  # fmt: skip
    for _ in range(maxit):
        if f < TOL_KKT:
            break
        _kkt_jacobian(n, mu, free, DG, ps, xs, kE)
        for a in range(nz):
            G2[a] = -G[a]
        DG2[:, :] = DG
        _solve_pivoted_ws(DG2, G2, dz, pcol, py)
        alpha = 1.0
        ok = False
        for _h in range(12):
            for j in range(n):
                t2[j] = _wrap_rotation(t[j] + alpha * dz[j], RATE[word[j]])
            for a in range(q):
                mu2[a] = mu[a] + alpha * dz[n + a]
            f2 = _kkt_value(word, n, t2, mu2, R0, p0, V, W, RATE, AX, CEN, free, G2, Rs, ps,
                            xs, ke, kE, ws3, ws33)  # fmt: skip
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
