"""Extremals integrated exactly from sampled multipliers (each switching function is a sinusoid
along a rotation, affine along a translation) and the optional sampling stage that seeds the
Lagrange Newton from them. Imports ``chain``, ``newton``, ``words``, ``common``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .chain import _hvalue, _pose_error, _relative, _step
from .common import MAXN, NSAMP
from .newton import lagrange, reach
from .words import _push, _uniform, solve_word, tidy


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
