"""Newton on a word's square Lagrange system (references §3.2, Algorithm A), its small
least-squares solver, and the exact maximum condition along a path (references §2.3, §2.5)."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import flow_step, wrap
from .common import INF, TWO_PI, internal, mod2pi
from .integrate import coef, forward, hval


@internal
def lstsq(A, b, x):  # pragma: no cover - compiled
    """Minimum-norm least-squares solution of ``A x = b`` (``A`` of shape (m, n), m >= n).

    One-sided Jacobi SVD (Hestenes; Demmel & Veselić, SIAM J. Matrix Anal. Appl. 13, 1992):
    rotate pairs of columns of ``A`` until they are orthogonal, accumulating ``V``; the
    column norms are the singular values. Singular values below ``eps · s_max`` count as
    zero, as LAPACK's ``gelsd`` with ``rcond = -1`` (``np.linalg.lstsq``) treats them. A
    hand-written solver compiles in a fraction of the time of ``np.linalg.lstsq`` (whose
    LAPACK glue is most of the search's first-call compile) and is as accurate for the
    small Jacobians of :func:`polish`. ``A`` is overwritten; the solution goes to ``x``.
    """
    m, n = A.shape
    V = np.zeros((n, n))
    for q in range(n):
        V[q, q] = 1.0
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for r in range(m):
                    alpha += A[r, p] * A[r, p]
                    beta += A[r, q] * A[r, q]
                    gamma += A[r, p] * A[r, q]
                if gamma == 0.0 or abs(gamma) <= 1e-16 * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for r in range(m):
                    ap = A[r, p]
                    aq = A[r, q]
                    A[r, p] = cs * ap - sn * aq
                    A[r, q] = sn * ap + cs * aq
                for r in range(n):
                    vp = V[r, p]
                    vq = V[r, q]
                    V[r, p] = cs * vp - sn * vq
                    V[r, q] = sn * vp + cs * vq
        if not rotated:
            break
    smax = 0.0
    for q in range(n):
        s = 0.0
        for r in range(m):
            s += A[r, q] * A[r, q]
        if s > smax:
            smax = s
    smax = math.sqrt(smax)
    for q in range(n):
        x[q] = 0.0
    for q in range(n):
        s2 = 0.0
        ub = 0.0
        for r in range(m):
            s2 += A[r, q] * A[r, q]
            ub += A[r, q] * b[r]
        s = math.sqrt(s2)
        if s <= 2.220446049250313e-16 * smax or s == 0.0:
            continue
        cf = ub / s2  # (u_q · b) / s_q with u_q = A[:, q] / s_q
        for r in range(n):
            x[r] += cf * V[r, q]


@internal
def polish(tw, word, dur, n, mu, gx, gy, gth, maxit):  # pragma: no cover - compiled
    """Newton on the square system ``end(t) = g`` (3) and ``A(t) μ = 1`` (n) in ``(t, μ)``.

    References §3.2 (Algorithm A) and §2.3: row ``i`` of ``A`` is the spatial twist of
    segment ``i`` at its start pose. Jacobian: ``∂p_end/∂t_l = ξ_l + ω_l ẑ × p_end``,
    ``∂θ_end/∂t_l = ω_l``, ``∂(ξ_i·μ)/∂t_l = -k × (ω_l ξ_i - ω_i ξ_l)`` for ``l < i``.
    Solved by least squares (so rank-deficient words still move), with step halving.
    With fewer than three segments only the endpoint equations are solved.
    Returns the final residual norm (inf on failure); ``dur`` and ``mu`` are updated.
    """
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    TH = np.empty(n + 1)
    if n == 0:
        return max(abs(gx), abs(gy), abs(wrap(gth)))
    full = n >= 3
    neq = 3 + (n if full else 0)
    nun = n + (3 if full else 0)
    F = np.empty(neq)
    J = np.zeros((neq, nun))
    xi = np.empty((n, 3))
    best = INF
    t_try = np.empty(n)
    mu_try = np.empty(3)
    negF = np.empty(neq)
    step = np.empty(nun)
    for _it in range(maxit):
        forward(tw, word, dur, n, X, Y, TH)
        for q in range(n):
            u = word[q]
            c = math.cos(TH[q])
            s = math.sin(TH[q])
            w = tw[u, 2]
            xi[q, 0] = c * tw[u, 0] - s * tw[u, 1] + w * Y[q]
            xi[q, 1] = s * tw[u, 0] + c * tw[u, 1] - w * X[q]
            xi[q, 2] = w
        px = X[n]
        py = Y[n]
        F[0] = px - gx
        F[1] = py - gy
        F[2] = wrap(TH[n] - gth)
        k1 = mu[0]
        k2 = mu[1]
        if full:
            for q in range(n):
                F[3 + q] = xi[q, 0] * mu[0] + xi[q, 1] * mu[1] + xi[q, 2] * mu[2] - 1.0
        nrm = 0.0
        for q in range(neq):
            if abs(F[q]) > nrm:
                nrm = abs(F[q])
        if nrm < best:
            best = nrm
        # relative to the query's size, so tiny queries converge too (then stagnation,
        # the line search's failure to improve, ends the loop)
        if nrm <= 1e-16 * (abs(gx) + abs(gy)) or nrm == 0.0:
            return nrm
        for r in range(neq):
            for q in range(nun):
                J[r, q] = 0.0
        for ll in range(n):
            w = xi[ll, 2]
            J[0, ll] = xi[ll, 0] - w * py
            J[1, ll] = xi[ll, 1] + w * px
            J[2, ll] = w
            if full:
                for q in range(ll + 1, n):
                    wq = xi[q, 2]
                    dx = w * xi[q, 0] - wq * xi[ll, 0]
                    dy = w * xi[q, 1] - wq * xi[ll, 1]
                    J[3 + q, ll] = -(k1 * dy - k2 * dx)
        if full:
            for q in range(n):
                J[3 + q, n] = xi[q, 0]
                J[3 + q, n + 1] = xi[q, 1]
                J[3 + q, n + 2] = xi[q, 2]
        for q in range(neq):
            negF[q] = -F[q]
        lstsq(J, negF, step)
        lam = 1.0
        improved = False
        for _ls in range(12):
            for q in range(n):
                t_try[q] = dur[q] + lam * step[q]
                if t_try[q] < 0.0:
                    t_try[q] = 0.0
            if full:
                for q in range(3):
                    mu_try[q] = mu[q] + lam * step[n + q]
            else:
                for q in range(3):
                    mu_try[q] = mu[q]
            forward(tw, word, t_try, n, X, Y, TH)
            nr = max(abs(X[n] - gx), abs(Y[n] - gy), abs(wrap(TH[n] - gth)))
            if full:
                for q in range(n):
                    u = word[q]
                    c = math.cos(TH[q])
                    s = math.sin(TH[q])
                    w = tw[u, 2]
                    a0 = c * tw[u, 0] - s * tw[u, 1] + w * Y[q]
                    a1 = s * tw[u, 0] + c * tw[u, 1] - w * X[q]
                    v = abs(a0 * mu_try[0] + a1 * mu_try[1] + w * mu_try[2] - 1.0)
                    if v > nr:
                        nr = v
            if nr < nrm or nr <= 1e-15:
                improved = True
                break
            lam *= 0.5
        if not improved:
            return best
        for q in range(n):
            dur[q] = t_try[q]
        for q in range(3):
            mu[q] = mu_try[q]
    forward(tw, word, dur, n, X, Y, TH)
    nrm = max(abs(X[n] - gx), abs(Y[n] - gy), abs(wrap(TH[n] - gth)))
    return nrm


@internal
def margin(tw, cb, rot, word, dur, n, mu):  # pragma: no cover - compiled
    """``max over controls and instants of H_u - 1`` along a path and the largest Lagrange
    residual ``|H_{u_i} - 1|`` (references §2.3, closed form of §2.5)."""
    m = tw.shape[0]
    k1 = mu[0]
    k2 = mu[1]
    c = mu[2]
    x = 0.0
    y = 0.0
    th = 0.0
    worst = -INF
    lag = 0.0
    for q in range(n):
        u = word[q]
        cth = math.cos(th)
        sth = math.sin(th)
        hu = hval(k1, k2, c, tw, u, x, y, cth, sth)
        if dur[q] > 0.0 and abs(hu - 1.0) > lag:
            lag = abs(hu - 1.0)
        for j in range(m):
            A, B, C = coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
            if rot[u]:
                span = abs(tw[u, 2]) * dur[q]
                s = 1.0 if tw[u, 2] > 0 else -1.0
                # C + A cos φ + sB sin φ over φ in [0, span]
                v0 = C + A
                v1 = C + A * math.cos(span) + s * B * math.sin(span)
                v = v0 if v0 > v1 else v1
                sstar = mod2pi(math.atan2(s * B, A))
                if sstar <= span or span >= TWO_PI:
                    vin = C + math.hypot(A, B)
                    if vin > v:
                        v = vin
            else:
                v0 = C
                v1 = C + B * dur[q]
                v = v0 if v0 > v1 else v1
            if v - 1.0 > worst:
                worst = v - 1.0
        x, y, th = flow_step(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    return worst, lag
