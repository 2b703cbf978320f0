"""Numba kernels of the generic PMP search (:mod:`ksynth.solve`), internal.

Everything here works in a *normalised* frame: the start is the identity pose, the goal is
``g = start⁻¹ ∘ goal`` (left-invariance, references §1.1), and the twists are scaled so
that the fastest rotation has rate 1 and the fastest body point speed is 1 (see
:func:`ksynth.solve._normalise`). A system is passed as three arrays:

``tw`` (m, 3)
    body twists ``(vx, vy, ω)``;
``cb`` (m, 2)
    body rotation centres ``(-vy/ω, vx/ω)`` (zero for translations);
``rot`` (m,)
    True for rotations.

The multiplier is ``μ = (k1, k2, c)`` with the PMP ``c`` (references §2.1); since the start
is the identity, the spatial twist of control ``u`` at the start is its body twist, so
``H_u(start) = μ · tw[u]``.

The pieces (references §2.4–2.8, §3.2–3.4):

* :func:`_integrate` follows a normal extremal: the active control is the maximiser of
  ``H``; the next switch is the first upward crossing of another control's switching
  function, in closed form (references §2.5); ties at a switch are broken by the first
  and second derivatives (references §2.4).
* :func:`_scan_arc` scans one arc of the curve of multipliers that are consistent with
  ``H`` at *both* ends (see :mod:`ksynth.solve`), records a scalar residual per visit of
  the goal's active control, and brackets and bisects its sign changes.
* :func:`_singular_family` follows the isolated multipliers with ``|k| |v| = H`` (a
  translation of speed ``|v|`` can run along the control line: a singular arc, references
  §2.6) and branches at each singular encounter; the free duration of the singular arc
  enters the residual linearly, so it is solved exactly.
* :func:`_whirls` solves the ``k = 0`` family (all rotations of the extreme rate tie;
  references §2.2, §2.7) in closed form for up to three segments.
* :func:`_polish` is Newton's method on the square Lagrange system of a fixed word
  (references §3.2: endpoint = goal and ``A(t) μ = 1``), :func:`_margin` the exact maximum
  condition (references §2.3, §2.5).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry._kernels import flow_step as _flow

TWO_PI = 2.0 * math.pi
INF = math.inf

#: Hamiltonian values within this of ``H`` count as tied at a switch (μ is a unit vector;
#: switch times are exact to rounding, and a looser tolerance mistakes a control that only
#: touches ``H`` later for one that is tied now).
TIE_H = 1e-14
#: Tie tolerance among the rotations at a singular encounter (a structural tie).
TIE_SING = 1e-9
#: First/second derivative thresholds of the tie-break rule.
EPS_D = 1e-10
#: Largest number of segments of one integrated extremal.
MAXSEG = 64
#: Largest number of visits of the goal's control recorded per extremal.
NJ = 24
#: Candidate slots.
MAXC = 512
#: Largest number of segments of a candidate path.
MAXN = MAXSEG + 2


# ---------------------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _mod2pi(a):  # pragma: no cover - compiled
    r = a - TWO_PI * math.floor(a / TWO_PI)
    if r >= TWO_PI:
        r -= TWO_PI
    if r < 0.0:
        r = 0.0
    return r


@njit(cache=True)
def _wrap(a):  # pragma: no cover - compiled
    r = a - TWO_PI * math.floor((a + math.pi) / TWO_PI)
    if r <= -math.pi:
        r += TWO_PI
    if r > math.pi:
        r -= TWO_PI
    return r


@njit(cache=True)
def _hval(k1, k2, c, tw, j, x, y, cth, sth):  # pragma: no cover - compiled
    """``H_j`` at pose ``(x, y, θ)`` (``cth, sth = cos θ, sin θ``)."""
    vx = cth * tw[j, 0] - sth * tw[j, 1]
    vy = sth * tw[j, 0] + cth * tw[j, 1]
    return k1 * vx + k2 * vy + tw[j, 2] * (k1 * y - k2 * x + c)


@njit(cache=True)
def _coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth):  # pragma: no cover - compiled
    """Switching-function coefficients of ``H_j`` along control ``u`` from a pose.

    Rotation ``u`` (rate ω): ``H_j(τ) = C + A cos ωτ + B sin ωτ``. Translation ``u``:
    ``H_j(τ) = C + B τ`` (``A = 0``). References §2.5.
    """
    if rot[u]:
        rux = x + cth * cb[u, 0] - sth * cb[u, 1]
        ruy = y + sth * cb[u, 0] + cth * cb[u, 1]
        if rot[j]:
            wj = tw[j, 2]
            dbx = cb[j, 0] - cb[u, 0]
            dby = cb[j, 1] - cb[u, 1]
            dx = cth * dbx - sth * dby
            dy = sth * dbx + cth * dby
            C = wj * (k1 * ruy - k2 * rux + c)
            A = wj * (k1 * dy - k2 * dx)
            B = wj * (k1 * dx + k2 * dy)
            return A, B, C
        vx = cth * tw[j, 0] - sth * tw[j, 1]
        vy = sth * tw[j, 0] + cth * tw[j, 1]
        return k1 * vx + k2 * vy, -(k1 * vy - k2 * vx), 0.0
    Vx = cth * tw[u, 0] - sth * tw[u, 1]
    Vy = sth * tw[u, 0] + cth * tw[u, 1]
    if rot[j]:
        wj = tw[j, 2]
        rjx = x + cth * cb[j, 0] - sth * cb[j, 1]
        rjy = y + sth * cb[j, 0] + cth * cb[j, 1]
        C = wj * (k1 * rjy - k2 * rjx + c)
        B = wj * (k1 * Vy - k2 * Vx)
        return 0.0, B, C
    vx = cth * tw[j, 0] - sth * tw[j, 1]
    vy = sth * tw[j, 0] + cth * tw[j, 1]
    return 0.0, 0.0, k1 * vx + k2 * vy


@njit(cache=True)
def _rises(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth):  # pragma: no cover - compiled
    """First and second derivatives at τ = 0 of ``H_b`` along control ``a``."""
    A, B, _C = _coef(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth)
    if rot[a]:
        w = tw[a, 2]
        return w * B, -w * w * A
    return B, 0.0


@njit(cache=True)
def _valid_among(k1, k2, c, tw, cb, rot, a, cand, nc, x, y, cth, sth):  # pragma: no cover
    """Whether following ``a`` keeps every tied control ``cand[:nc]`` from rising, and the
    largest first derivative among them (a score: lower is safer)."""
    ok = True
    worst = -INF
    for q in range(nc):
        b = cand[q]
        if b == a:
            continue
        d1, d2 = _rises(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth)
        if d1 > worst:
            worst = d1
        if d1 > EPS_D:
            ok = False
        elif d1 > -EPS_D and d2 > EPS_D:
            ok = False
    return ok, worst


@njit(cache=True)
def _select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, pref, cand):  # pragma: no cover
    """The control to follow from a pose where several controls may tie (references §2.4).

    Candidates are the controls with ``H_j >= H - TIE_H (1 + |x| + |y|)``. A candidate is valid when no
    other candidate rises along it (first derivative, then second). The preferred control
    ``pref`` wins when valid; otherwise the valid candidate with the most negative largest
    first derivative; with no valid candidate, the least bad one.
    """
    m = tw.shape[0]
    cth = math.cos(th)
    sth = math.sin(th)
    nc = np.int64(0)
    best_h = -INF
    best_j = -1
    # H_j carries the rounding of k × p: relative to the distance from the start
    tie = TIE_H * (1.0 + abs(x) + abs(y))
    for j in range(m):
        if skip[j]:
            continue
        h = _hval(k1, k2, c, tw, j, x, y, cth, sth)
        if h > best_h:
            best_h = h
            best_j = j
        if h >= H - tie:
            cand[nc] = j
            nc += 1
    if nc == 0:
        return best_j
    if nc == 1:
        return cand[0]
    pick = -1
    pick_score = INF
    bad = -1
    bad_score = INF
    for q in range(nc):
        a = cand[q]
        ok, worst = _valid_among(k1, k2, c, tw, cb, rot, a, cand, nc, x, y, cth, sth)
        if ok:
            if a == pref:
                return a
            if worst < pick_score:
                pick_score = worst
                pick = a
        elif worst < bad_score:
            bad_score = worst
            bad = a
    if pick >= 0:
        return pick
    return bad


@njit(cache=True)
def _next_switch(k1, k2, c, H, tw, cb, rot, skip, x, y, th, u, ztol):  # pragma: no cover
    """Time to the next upward crossing of ``H`` by another control along ``u``, and
    which control crosses (references §2.5). ``(inf, -1)`` when none ever does.

    A crossing with ``(H - C)/R > 1 - ztol`` is a tangency and is ignored (used at singular
    multipliers, where controls touch ``H`` exactly at the encounter)."""
    m = tw.shape[0]
    cth = math.cos(th)
    sth = math.sin(th)
    best = INF
    jev = -1
    tie = TIE_H * (1.0 + abs(x) + abs(y))
    if rot[u]:
        w = tw[u, 2]
        a = abs(w)
        s = 1.0 if w > 0 else -1.0
        for j in range(m):
            if j == u or skip[j]:
                continue
            A, B, C = _coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
            R = math.hypot(A, B)
            if R <= 1e-15:
                continue
            z = (H - C) / R
            if z >= 1.0 - ztol or z <= -1.0:
                continue
            alpha = math.acos(z)
            phi0 = math.atan2(s * B, A)
            ang = _mod2pi(phi0 - alpha)
            g0 = H - (C + A)
            if ang < 1e-3 and g0 > 0.0 and s * B > 0.0:
                # near a tangency phi0 - alpha cancels (acos is sqrt(eps)-accurate near
                # 1): the smaller root of B' sin φ - A (1 - cos φ) = g0 in tan(φ/2)
                bp = s * B
                disc = bp * bp - g0 * (2.0 * A + g0)
                if disc >= 0.0:
                    ang = 2.0 * math.atan(g0 / (bp + math.sqrt(disc)))
            # a crossing at (nearly) zero angle is the one just made (j tied now) unless
            # j is still strictly below H: then it is a real, tiny first segment
            if ang < 1e-12 and H - (C + A) <= tie:
                # tied now: rising along u (a forced start at an arc's end) it takes over
                # at once; otherwise it is the control just left, next crossing a turn on
                if w * B > EPS_D:
                    ang = 0.0
                else:
                    ang += TWO_PI
            tau = ang / a
            if tau < best:
                best = tau
                jev = j
    else:
        for j in range(m):
            if j == u or skip[j] or not rot[j]:
                continue
            A, B, C = _coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
            if B <= 1e-15:
                continue
            gap = H - C
            if gap <= 1e-13 * (1.0 + abs(x) + abs(y)):
                continue
            tau = gap / B
            if tau < best:
                best = tau
                jev = j
    return best, jev


@njit(cache=True)
def _integrate(
    k1, k2, c, H, tw, cb, rot, skip, x, y, th, t, u, Tmax, nmax,
    nsing, sing_th, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, n0, cand,
):  # pragma: no cover - compiled  # fmt: skip
    """Follow the normal extremal of ``μ`` (with ``max H = H``) from a pose.

    Segments are appended to the ``seg_*`` arrays from index ``n0``. ``u < 0`` selects the
    first control by the maximum condition. With ``nsing > 0`` the headings ``sing_th``
    at which a singular translation aligns with ``k`` are *events*: integration stops there.

    Returns
    -------
    n : int
        Index after the last segment written.
    status : int
        0 reached ``Tmax`` or ``nmax``; 1 stopped at a singular event (the pose after the
        last segment is the event pose); 2 no switch ever (the last segment is infinite and
        was cut at ``Tmax``).
    x, y, th, t, u
        State after the last segment.
    """
    if u < 0:
        u = _select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, np.int64(-1), cand)
    n = n0
    while n < nmax and t < Tmax:
        tau, jev = _next_switch(
            k1, k2, c, H, tw, cb, rot, skip, x, y, th, u, 1e-10 if nsing > 0 else 0.0
        )
        status = np.int64(0)
        if nsing > 0 and rot[u]:
            w = tw[u, 2]
            a = abs(w)
            s = 1.0 if w > 0 else -1.0
            for q in range(nsing):
                ang = _mod2pi(s * (sing_th[q] - th))
                if ang < 1e-12:
                    ang += TWO_PI
                te = ang / a
                # an encounter wins a near-simultaneous regular switch: at the tangency
                # the rotations tie with the translation (the switch is an exit option)
                if te <= tau * (1.0 + 1e-9) + 1e-12:
                    tau = te
                    status = 1
        dur = tau
        cut = False
        if t + dur > Tmax:
            dur = Tmax - t
            cut = True
        seg_u[n] = u
        seg_x[n] = x
        seg_y[n] = y
        seg_th[n] = th
        seg_t0[n] = t
        seg_d[n] = dur
        n += 1
        x, y, th = _flow(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur)
        t += dur
        if cut:
            if jev < 0 and status == 0:
                return n, 2, x, y, th, t, u
            return n, 0, x, y, th, t, u
        if status == 1:
            return n, 1, x, y, th, t, u
        u = _select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, jev, cand)
    return n, 0, x, y, th, t, u


# ---------------------------------------------------------------------------------------
# residual of a visit of the goal's control
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _visit(k1, k2, tw, cb, rot, j, sx, sy, sth, sdur, gx, gy, gth, rgx, rgy):  # pragma: no cover
    """Residual of a segment of the goal's control ``j`` (references §2.2 control line).

    Rotation ``j``: both the segment's world centre and the goal's centre of ``j`` lie at
    the same signed distance from the control line, so they differ along ``k``: the
    residual is ``k̂ · (r_seg - r_goal)``. Translation ``j``: the segment's heading is the
    goal heading or its mirror about ``k``; on the right branch the residual is the
    perpendicular offset of the goal from the segment's line.

    Returns ``(defined, e, tau_goal)``: ``tau_goal`` is the time into the segment at which
    the goal heading (rotation) or the goal's foot point (translation) is reached.
    """
    kn = math.hypot(k1, k2)
    if kn < 1e-13:
        return False, 0.0, 0.0
    cth = math.cos(sth)
    snt = math.sin(sth)
    if rot[j]:
        rx = sx + cth * cb[j, 0] - snt * cb[j, 1]
        ry = sy + snt * cb[j, 0] + cth * cb[j, 1]
        e = (k1 * (rx - rgx) + k2 * (ry - rgy)) / kn
        w = tw[j, 2]
        s = 1.0 if w > 0 else -1.0
        ang = _mod2pi(s * (gth - sth))
        if ang > TWO_PI - 1e-11:
            ang = 0.0
        return True, e, ang / abs(w)
    if abs(_wrap(sth - gth)) > 1e-7:
        return False, 0.0, 0.0
    vx = cth * tw[j, 0] - snt * tw[j, 1]
    vy = snt * tw[j, 0] + cth * tw[j, 1]
    sp = math.hypot(vx, vy)
    ux = vx / sp
    uy = vy / sp
    dx = gx - sx
    dy = gy - sy
    e = dx * uy - dy * ux
    along = dx * ux + dy * uy
    return True, e, along / sp


# ---------------------------------------------------------------------------------------
# candidate store
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _add_candidate(
    tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, dur, n, k1, k2, c, H, fam,
):  # pragma: no cover - compiled  # fmt: skip
    """Store a candidate (merging equal neighbours and dropping zero segments).

    Every candidate lowers the time bound of the rest of the search, so it is stored only
    when it reaches the goal as :func:`_endpoint_ok` judges the final answer (position
    within ``1e-11`` of the query's size, goal distance plus path length; heading within
    ``1e-11`` rad): a looser test lets a near miss (a straight run 1e-8 beside the goal)
    lower the bound below the true optimum. A near miss within ``1e-3`` is first polished
    by Newton on its word's Lagrange system (:func:`_polish`). Returns ``(ncand, T)``,
    ``T = inf`` for a rejected one.
    """
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    TH = np.empty(n + 1)
    _forward(tw, word, dur, n, X, Y, TH)
    Tsum = 0.0
    for q in range(n):
        Tsum += dur[q]
    size = math.hypot(gx, gy) + Tsum
    perr = max(abs(X[n] - gx), abs(Y[n] - gy))
    herr = abs(_wrap(TH[n] - gth))
    if perr > 1e-11 * size + 1e-300 or herr > 1e-11:
        # a near miss: the multiplier of a root is known only to rounding of the scan (a
        # double root of the singular quadratic, a far goal that amplifies it); Newton on
        # the word's Lagrange system decides whether a path of this word reaches the goal
        if perr > 1e-3 * size or herr > 1e-3 or H <= 0.0:
            return ncand, INF
        word = word[:n].copy()
        dur = dur[:n].copy()
        mu = np.empty(3)
        mu[0] = k1 / H
        mu[1] = k2 / H
        mu[2] = c / H
        _polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        if not _endpoint_ok(tw, word, dur, n, gx, gy, gth):
            return ncand, INF
        k1 = mu[0]
        k2 = mu[1]
        c = mu[2]
        H = 1.0
    if ncand >= cw.shape[0]:
        # replace the worst candidate when full
        worst = np.int64(0)
        for q in range(ncand):
            if cT[q] > cT[worst]:
                worst = q
        slot = worst
    else:
        slot = ncand
        ncand += 1
    m = np.int64(0)
    T = 0.0
    for q in range(n):
        d = dur[q]
        if d <= 1e-14:
            continue
        if m > 0 and cw[slot, m - 1] == word[q]:
            cd[slot, m - 1] += d
        else:
            if m >= cw.shape[1]:
                break
            cw[slot, m] = word[q]
            cd[slot, m] = d
            m += 1
        T += d
    cn[slot] = m
    cmu[slot, 0] = k1 / H
    cmu[slot, 1] = k2 / H
    cmu[slot, 2] = c / H
    cT[slot] = T
    cfam[slot] = fam
    return ncand, T


# ---------------------------------------------------------------------------------------
# the curve of consistent multipliers: arcs of great circles
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _goal_twists(tw, gx, gy, gth, out):  # pragma: no cover - compiled
    """Spatial twists of every control at the goal pose, ``(m, 3)`` (references §2.2)."""
    c = math.cos(gth)
    s = math.sin(gth)
    for j in range(tw.shape[0]):
        w = tw[j, 2]
        out[j, 0] = c * tw[j, 0] - s * tw[j, 1] + w * gy
        out[j, 1] = s * tw[j, 0] + c * tw[j, 1] - w * gx
        out[j, 2] = w


@njit(cache=True)
def _arc(tw, xg, i, j, basis):  # pragma: no cover - compiled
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


# ---------------------------------------------------------------------------------------
# regular family: scan an arc
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _near_miss(k1, k2, c, H, tw, cb, rot, u, x, y, th, dur, nxt):  # pragma: no cover
    """How close another control comes to overtaking inside a rotation segment.

    The largest ``peak - H`` over the controls ``j != u, nxt`` whose switching function
    ``C + R cos(...)`` peaks strictly inside the segment (a negative number: they do not
    switch). Where it rises to 0 between two samples, a window of multipliers (an *island*)
    has an extra switch there that the samples on both sides do not show.
    """
    if not rot[u]:
        return -INF
    m = tw.shape[0]
    cth = math.cos(th)
    sth = math.sin(th)
    w = tw[u, 2]
    a = abs(w)
    s = 1.0 if w > 0 else -1.0
    g = -INF
    for j in range(m):
        if j == u or j == nxt:
            continue
        A, B, C = _coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
        R = math.hypot(A, B)
        gap = C + R - H
        if gap <= g or gap > 0.0:
            continue
        tp = _mod2pi(math.atan2(s * B, A)) / a
        if tp > 1e-9 and tp < dur - 1e-9:
            g = gap
    return g


@njit(cache=True)
def _sample(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tmax, nmax, force, near,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, out_e, out_t0, out_def, out_h, out_k,
):  # pragma: no cover - compiled  # fmt: skip
    """Integrate the extremal of ``μ(ψ)`` and record the visits of ``j``.

    Returns ``(nv, G, hash)``: the number of visits, the closest near miss
    (:func:`_near_miss`, when ``near``) and the hash of the whole word; ``out_*[q]`` hold
    the residual, the start time of the visit, whether the residual is defined, the hash of
    the word up to the visit and the number of segments up to and including it.
    """
    cp = math.cos(psi)
    sp = math.sin(psi)
    k1 = cp * basis[0, 0] + sp * basis[1, 0]
    k2 = cp * basis[0, 1] + sp * basis[1, 1]
    c = cp * basis[0, 2] + sp * basis[1, 2]
    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
    h = np.uint64(1469598103934665603)
    if H <= 1e-12 or math.hypot(k1, k2) < 1e-12:
        return 0, -INF, h
    dummy = np.zeros(1)
    u0 = i if force else _select(k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, i, cand)
    n, _st, _x, _y, _th, _t, _u = _integrate(
        k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, 0.0, u0, Tmax, nmax,
        np.int64(0), dummy, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
    )  # fmt: skip
    nv = np.int64(0)
    G = -INF
    for q in range(n):
        h = (h ^ np.uint64(seg_u[q] + 1)) * np.uint64(1099511628211)
        if near:
            nxt = seg_u[q + 1] if q + 1 < n else -1
            g = _near_miss(
                k1, k2, c, H, tw, cb, rot, seg_u[q], seg_x[q], seg_y[q], seg_th[q], seg_d[q], nxt
            )
            if g > G:
                G = g
        if seg_u[q] != j:
            continue
        if nv >= out_e.shape[0]:
            break
        ok, e, _tg = _visit(
            k1, k2, tw, cb, rot, j, seg_x[q], seg_y[q], seg_th[q], seg_d[q], gx, gy, gth, rgx, rgy
        )
        out_e[nv] = e
        out_t0[nv] = seg_t0[q]
        out_def[nv] = ok
        out_h[nv] = h
        out_k[nv] = q + 1
        nv += 1
    return nv, G, h


@njit(cache=True)
def _visit_at(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
):  # pragma: no cover - compiled  # fmt: skip
    """Residual of the visit that ends the first ``nseg`` segments at ``μ(ψ)``.

    Returns ``(ok, e, tau_goal, hash, k1, k2, c, H)``; ``ok`` is False when the extremal
    does not have ``nseg`` segments ending in ``j``.
    """
    cp = math.cos(psi)
    sp = math.sin(psi)
    k1 = cp * basis[0, 0] + sp * basis[1, 0]
    k2 = cp * basis[0, 1] + sp * basis[1, 1]
    c = cp * basis[0, 2] + sp * basis[1, 2]
    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
    h = np.uint64(1469598103934665603)
    if H <= 1e-12 or math.hypot(k1, k2) < 1e-12:
        return False, 0.0, 0.0, h, k1, k2, c, H
    dummy = np.zeros(1)
    u0 = i if force else _select(k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, i, cand)
    n, _st, _x, _y, _th, _t, _u = _integrate(
        k1, k2, c, H, tw, cb, rot, skip0, 0.0, 0.0, 0.0, 0.0, u0, Tbig, nseg,
        np.int64(0), dummy, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
    )  # fmt: skip
    if n < nseg or seg_u[nseg - 1] != j:
        return False, 0.0, 0.0, h, k1, k2, c, H
    for q in range(n):
        h = (h ^ np.uint64(seg_u[q] + 1)) * np.uint64(1099511628211)
    q = nseg - 1
    ok, e, tg = _visit(
        k1, k2, tw, cb, rot, j, seg_x[q], seg_y[q], seg_th[q], seg_d[q], gx, gy, gth, rgx, rgy
    )
    return ok, e, tg, h, k1, k2, c, H


@njit(cache=True)
def _seed(
    psi, nseg, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam,
    ncand, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """Newton from the extremal of ``μ(ψ)`` cut at its visit ``nseg`` (Algorithm A seeded by
    the scan, references §3.4): used where the scan cannot bracket a root (the visit ends
    at a structure boundary, or a fold). Stores the polished path when it reaches the goal
    and passes the maximum condition."""
    ok, _e, tg, _h, k1, k2, c, H = _visit_at(
        psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, 4.0 * Tub + 100.0, force,
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    counters[5] += 1
    if not ok or H <= 0.0:
        return ncand, Tub
    q = nseg - 1
    for r in range(nseg):
        word[r] = seg_u[r]
        durs[r] = seg_d[r]
    durs[q] = tg
    w = word[:nseg].copy()
    d = durs[:nseg].copy()
    mu = np.empty(3)
    mu[0] = k1 / H
    mu[1] = k2 / H
    mu[2] = c / H
    _polish(tw, w, d, nseg, mu, gx, gy, gth, np.int64(30))
    if not _endpoint_ok(tw, w, d, nseg, gx, gy, gth):
        return ncand, Tub
    marg, lag = _margin(tw, cb, rot, w, d, nseg, mu)
    if marg > 1e-7 or lag > 1e-7:
        return ncand, Tub
    T = 0.0
    for r in range(nseg):
        T += d[r]
    if T > Tub * (1.0 + 1e-9) + 1e-12:
        return ncand, Tub
    ncand, T2 = _add_candidate(
        tw,
        gx,
        gy,
        gth,
        cw,
        cd,
        cn,
        cmu,
        cT,
        cfam,
        ncand,
        w,
        d,
        nseg,
        mu[0],
        mu[1],
        mu[2],
        1.0,
        np.int64(0),
    )
    counters[2] += 1
    if T2 < Tub:
        Tub = T2 * (1.0 + 1e-9) + 1e-12
    return ncand, Tub


@njit(cache=True)
def _e_at(
    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
):  # pragma: no cover - compiled  # fmt: skip
    """``(ok, e, hash)`` of :func:`_visit_at`."""
    ok, e, _tg, h, _k1, _k2, _c, _H = _visit_at(
        psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, force,
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    return ok, e, h


@njit(cache=True)
def _fold(
    pl, pm, pr, em, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam,
    ncand, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """A local minimum of ``|e|`` between samples: golden-section search of ``sign·e`` on
    ``[pl, pr]``; a minimum across zero gives two brackets, one touching zero a seed."""
    sg = 1.0 if em > 0 else -1.0
    gr = 0.6180339887498949
    a = pl
    b = pr
    x1 = b - gr * (b - a)
    x2 = a + gr * (b - a)
    Tbig = 4.0 * Tub + 100.0
    ok1, e1, h1 = _e_at(
        x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    ok2, e2, h2 = _e_at(
        x2, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    if not (ok1 and ok2) or h1 != hsh or h2 != hsh:
        return ncand, Tub
    f1 = sg * e1
    f2 = sg * e2
    for _ in range(40):
        counters[1] += 1
        if f1 <= 0.0 or f2 <= 0.0:
            break
        if f1 < f2:
            b = x2
            x2 = x1
            f2 = f1
            x1 = b - gr * (b - a)
            okn, en, hn = _e_at(
                x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            )  # fmt: skip
            if not okn or hn != hsh:
                return ncand, Tub
            f1 = sg * en
        else:
            a = x1
            x1 = x2
            f1 = f2
            x2 = a + gr * (b - a)
            okn, en, hn = _e_at(
                x2, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            )  # fmt: skip
            if not okn or hn != hsh:
                return ncand, Tub
            f2 = sg * en
        if b - a < 1e-13:
            break
    if f1 <= 0.0 or f2 <= 0.0:
        xm = x1 if f1 <= f2 else x2
        fm = f1 if f1 <= f2 else f2
        ncand, Tub = _refine(
            pl, xm, em, sg * fm, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx,
            rgy, Tub, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn,
            cmu, cT, cfam, ncand, counters,
        )  # fmt: skip
        ncand, Tub = _refine(
            xm, pr, sg * fm, em, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx,
            rgy, Tub, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn,
            cmu, cT, cfam, ncand, counters,
        )  # fmt: skip
        return ncand, Tub
    fm = min(f1, f2)
    if fm < 1e-6 * (1.0 + abs(gx) + abs(gy)):
        xm = x1 if f1 <= f2 else x2
        ncand, Tub = _seed(
            xm, nseg, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, np.bool_(False), seg_u, seg_x,
            seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam, ncand,
            counters,
        )  # fmt: skip
    return ncand, Tub


@njit(cache=True)
def _scan_arc(
    basis, lo, hi, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, dpsi, maxdepth, nmax,
    cw, cd, cn, cmu, cT, cfam, ncand, counters, P_psi, P_nv, P_e, P_t0, P_def, P_h, P_k,
    SA, SB, SD, sp, nsp,
):  # pragma: no cover - compiled  # fmt: skip
    """Scan one arc: sample ψ, bracket sign changes of each visit's residual between
    neighbours with the same word prefix, subdivide where the prefixes differ, bisect the
    brackets, and store the roots that reach the goal as candidates.

    Returns ``(ncand, Tub)`` with ``Tub`` lowered to the best candidate found.
    """
    POOL = P_psi.shape[0]
    seg_u = np.empty(MAXSEG + 2, np.int64)
    seg_x = np.empty(MAXSEG + 2)
    seg_y = np.empty(MAXSEG + 2)
    seg_th = np.empty(MAXSEG + 2)
    seg_t0 = np.empty(MAXSEG + 2)
    seg_d = np.empty(MAXSEG + 2)
    cand = np.empty(tw.shape[0], np.int64)
    word = np.empty(MAXSEG + 2, np.int64)
    durs = np.empty(MAXSEG + 2)
    span = hi - lo
    ns = int(math.ceil(span / dpsi)) + 1  # noqa: RUF046 (numba)
    if ns < 3:
        ns = 3
    if ns > POOL // 2:
        ns = POOL // 2
    Tint = 1.5 * Tub + 1e-9
    # the ends of an arc are ties of the start (or goal) control with a neighbour: their
    # extremals belong to the neighbouring arc, so sample just inside
    # extremals belong to the neighbouring arc, so sample just inside; the ends themselves
    # are sampled with the start control forced to ``i``, to catch a root that sits there
    P_f = np.zeros(POOL, np.bool_)
    P_G = np.empty(POOL)
    P_hw = np.empty(POOL, np.uint64)
    eps = 1e-9 * (1.0 + abs(lo) + abs(hi))
    ends = span > 4.0 * eps
    lo0 = lo
    hi0 = hi
    if ends:
        lo = lo + eps
        span = span - 2.0 * eps
    first = 1 if ends else 0
    total = ns + 2 * first
    for s in range(total):
        if ends and s == 0:
            psi = lo0
        elif ends and s == total - 1:
            psi = hi0
        else:
            psi = lo + span * (s - first) / (ns - 1)
        force_s = ends and (s == 0 or s == total - 1)
        P_psi[s] = psi
        P_f[s] = force_s
        P_nv[s], P_G[s], P_hw[s] = _sample(
            psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, force_s, np.bool_(True),
            seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            P_e[s], P_t0[s], P_def[s], P_h[s], P_k[s],
        )  # fmt: skip
        counters[0] += 1
    npool = total
    # geometric samples towards the arc's ends and its singular multipliers: far goals
    # (long straight runs) and near-degenerate ones (tiny first or last segments) put
    # their roots within 1e-8 or less of these points, where the uniform step cannot
    # resolve them; decades of distance bracket the root between two samples
    nfoc = 2 + nsp
    for fq in range(nfoc):
        if fq == 0:
            f0 = lo0
        elif fq == 1:
            f0 = hi0
        else:
            f0 = sp[fq - 2]
        for sgn in (-1.0, 1.0):
            if (fq == 0 and sgn < 0.0) or (fq == 1 and sgn > 0.0):
                continue
            dl = 0.5 * dpsi
            while dl > 2e-15 * (1.0 + abs(f0)) and npool < POOL // 2 + 256:
                psi = f0 + sgn * dl
                dl *= 0.3
                if psi <= lo0 or psi >= hi0:
                    continue
                P_psi[npool] = psi
                P_f[npool] = False
                P_nv[npool], P_G[npool], P_hw[npool] = _sample(
                    psi, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                    np.bool_(False), np.bool_(False), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                    P_e[npool], P_t0[npool], P_def[npool], P_h[npool], P_k[npool],
                )  # fmt: skip
                counters[0] += 1
                npool += 1
    scale = 1.0 + abs(gx) + abs(gy)
    # folds: a local minimum of |e| among three samples with one word prefix, where the
    # parabola through them comes near zero, may hide two close roots
    for s in range(first + 1, first + ns - 1):
        nv3 = min(P_nv[s - 1], P_nv[s], P_nv[s + 1])
        for q in range(nv3):
            if P_h[s - 1, q] != P_h[s, q] or P_h[s + 1, q] != P_h[s, q]:
                break
            if not (P_def[s - 1, q] and P_def[s, q] and P_def[s + 1, q]):
                continue
            if P_t0[s, q] > Tub:
                continue
            e0 = P_e[s - 1, q]
            e1 = P_e[s, q]
            e2 = P_e[s + 1, q]
            if e1 == 0.0 or (e0 < 0.0) != (e1 < 0.0) or (e2 < 0.0) != (e1 < 0.0):
                continue
            if not (abs(e1) < abs(e0) and abs(e1) < abs(e2)):
                continue
            # vertex of the parabola through the three (equally spaced) samples
            curv = e0 - 2.0 * e1 + e2
            lin = 0.5 * (e2 - e0)
            vert = e1 - lin * lin / (2.0 * curv) if curv != 0.0 else e1
            if (vert < 0.0) == (e1 < 0.0) and abs(vert) > 0.25 * abs(e1):
                continue
            ncand, Tub = _fold(
                P_psi[s - 1], P_psi[s], P_psi[s + 1], e1, P_k[s, q], P_h[s, q], basis, i, j,
                tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, seg_u, seg_x, seg_y, seg_th,
                seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam, ncand, counters,
            )  # fmt: skip
    # islands: between samples with one whole word, a window of multipliers where some
    # control's switching function peaks above H adds a switch that neither sample shows;
    # a local maximum of the closest near miss that comes near 0 is searched (golden
    # section) and, where it crosses 0, sampled
    for s in range(first + 1, first + ns - 1):
        if npool >= POOL - 8:
            break
        if P_hw[s - 1] != P_hw[s] or P_hw[s + 1] != P_hw[s]:
            continue
        g0 = P_G[s - 1]
        g1 = P_G[s]
        g2 = P_G[s + 1]
        if not (g1 > g0 and g1 >= g2) or g1 == -INF or g0 == -INF or g2 == -INF:
            continue
        curv = g0 - 2.0 * g1 + g2
        lin = 0.5 * (g2 - g0)
        vert = g1 - lin * lin / (2.0 * curv) if curv < 0.0 else g1
        if vert < -2e-2 and g1 < -2e-2:
            continue
        gr = 0.6180339887498949
        xa = P_psi[s - 1]
        xb = P_psi[s + 1]
        tmp = npool
        best_x = P_psi[s]
        best_g = g1
        x1 = xb - gr * (xb - xa)
        x2 = xa + gr * (xb - xa)
        _n1, f1, _h1 = _sample(
            x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False), np.bool_(True),
            seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
        )  # fmt: skip
        _n2, f2, _h2 = _sample(
            x2, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False), np.bool_(True),
            seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
        )  # fmt: skip
        counters[7] += 2
        for _ in range(24):
            if f1 > best_g:
                best_g = f1
                best_x = x1
            if f2 > best_g:
                best_g = f2
                best_x = x2
            if best_g > 0.0 or xb - xa < 1e-12:
                break
            if f1 >= f2:
                xb = x2
                x2 = x1
                f2 = f1
                x1 = xb - gr * (xb - xa)
                _n1, f1, _h1 = _sample(
                    x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                    np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                    P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
                )  # fmt: skip
            else:
                xa = x1
                x1 = x2
                f1 = f2
                x2 = xa + gr * (xb - xa)
                _n2, f2, _h2 = _sample(
                    x2, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                    np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                    P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
                )  # fmt: skip
            counters[7] += 1
        if best_g > 0.0:
            # the island's inside: a sample there shows the extra switch
            P_psi[tmp] = best_x
            P_f[tmp] = False
            P_nv[tmp], P_G[tmp], P_hw[tmp] = _sample(
                best_x, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
            )  # fmt: skip
            npool += 1
            counters[0] += 1
    # stack of intervals (a, b, depth) between consecutive samples in ψ
    order = np.empty(npool, np.int64)
    _argsort(P_psi, npool, order)
    nst = np.int64(0)
    for r in range(npool - 2, -1, -1):
        s = order[r]
        s2 = order[r + 1]
        SA[nst] = s
        SB[nst] = s2
        SD[nst] = -1 if (P_f[s] or P_f[s2]) else 0
        nst += 1
    nloc = np.int64(0)
    while nst > 0:
        nst -= 1
        a = SA[nst]
        b = SB[nst]
        dep = SD[nst]
        na = P_nv[a]
        nb = P_nv[b]
        nmin = na if na < nb else nb
        # first visit (starting before the bound) whose word prefix differs
        qd = -1
        for q in range(nmin):
            if P_h[a, q] != P_h[b, q]:
                if min(P_t0[a, q], P_t0[b, q]) <= Tub:
                    qd = q
                break
        if qd < 0 and na != nb:
            q = nmin
            if q == 0 or P_h[a, q - 1] == P_h[b, q - 1]:
                if (P_t0[a, q] if na > nb else P_t0[b, q]) <= Tub:
                    qd = q
        width = P_psi[b] - P_psi[a]
        if (
            (qd >= 0 or P_hw[a] != P_hw[b])
            and 0 <= dep < maxdepth
            and npool < POOL - 3
            and width > 1e-11
        ):
            # coarse subdivision (separates neighbouring structure changes); a change of
            # the whole word, even with the same visits at both ends, may hide visits
            # in between
            mid = 0.5 * (P_psi[a] + P_psi[b])
            s = npool
            npool += 1
            P_psi[s] = mid
            P_nv[s], P_G[s], P_hw[s] = _sample(
                mid, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False), np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                P_e[s], P_t0[s], P_def[s], P_h[s], P_k[s],
            )  # fmt: skip
            counters[0] += 1
            if nst + 2 <= POOL:
                SA[nst] = s
                SB[nst] = b
                SD[nst] = dep + 1
                nst += 1
                SA[nst] = a
                SB[nst] = s
                SD[nst] = dep + 1
                nst += 1
            continue
        # brackets on the common, equal-prefix visits
        lim = qd if qd >= 0 else nmin
        for q in range(lim):
            if P_h[a, q] != P_h[b, q]:
                break
            if not (P_def[a, q] and P_def[b, q]):
                continue
            if min(P_t0[a, q], P_t0[b, q]) > Tub:
                continue
            ea = P_e[a, q]
            eb = P_e[b, q]
            if abs(ea) <= 1e-13 * scale or abs(eb) <= 1e-13 * scale or (ea < 0.0) != (eb < 0.0):
                ncand, Tub = _refine(
                    P_psi[a], P_psi[b], ea, eb, P_k[a, q], P_h[a, q], basis, i, j, tw, cb, rot,
                    skip0, gx, gy, gth, rgx, rgy, Tub, seg_u, seg_x, seg_y, seg_th, seg_t0,
                    seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam, ncand, counters,
                )  # fmt: skip
        if qd < 0 and dep < 0:
            # an interval at a forced arc end with one structure: a root may sit on the end
            for side in range(2):
                sd = a if side == 0 else b
                if not P_f[sd]:
                    continue
                for q in range(P_nv[sd]):
                    if P_t0[sd, q] > Tub:
                        break
                    if P_def[sd, q] and abs(P_e[sd, q]) <= 1e-9 * scale:
                        ncand, Tub = _seed(
                            P_psi[sd], P_k[sd, q], basis, i, j, tw, cb, rot, skip0, gx, gy,
                            gth, rgx, rgy, Tub, np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0,
                            seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam, ncand, counters,
                        )  # fmt: skip
            continue
        if qd < 0:
            continue
        if dep < 0 or width <= 1e-12 * (1.0 + abs(P_psi[a])) or nloc >= 4 * ns or npool >= POOL - 3:
            # a located boundary (or the budget is spent): a root may sit on it (a segment
            # of zero length) or the residual may change sign across it; seed Newton
            lim2 = max(na, nb)
            for q in range(qd, lim2):
                for side in range(2):
                    sd = a if side == 0 else b
                    ot = b if side == 0 else a
                    if q >= P_nv[sd] or not P_def[sd, q] or P_t0[sd, q] > Tub:
                        continue
                    e = P_e[sd, q]
                    cross = False
                    if q < P_nv[ot] and P_def[ot, q]:
                        if abs(P_t0[ot, q] - P_t0[sd, q]) <= 1e-6 * (1.0 + P_t0[sd, q]):
                            cross = (P_e[ot, q] < 0.0) != (e < 0.0)
                    small = abs(e) <= (1e-6 if (width <= 1e-9 or dep < 0) else 1e-2) * scale
                    if cross or small:
                        ncand, Tub = _seed(
                            P_psi[sd], P_k[sd, q], basis, i, j, tw, cb, rot, skip0, gx, gy,
                            gth, rgx, rgy, Tub, P_f[sd], seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                            word, durs, cw, cd, cn, cmu, cT, cfam, ncand, counters,
                        )  # fmt: skip
            continue
        # locate the structure change of visit qd: bisect on "same word prefix as the
        # side that has it", with integrations cut at that visit
        nloc += 1
        counters[6] += 1
        if qd < na:
            ref = a
        else:
            ref = b
        nseg = P_k[ref, qd]
        hsh = P_h[ref, qd]
        lo_ = P_psi[a]
        hi_ = P_psi[b]
        for _ in range(64):
            if hi_ - lo_ <= 1e-13 * (1.0 + abs(lo_)):
                break
            pm = 0.5 * (lo_ + hi_)
            # the samples' horizon: a visit that starts past it is missing there too
            ok, _e, hm = _e_at(
                pm, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tint, np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            )  # fmt: skip
            counters[1] += 1
            same = ok and hm == hsh
            if same == (ref == a):
                lo_ = pm
            else:
                hi_ = pm
        if lo_ == P_psi[a] or hi_ == P_psi[b]:
            continue  # no change inside (a predicate that disagrees with the samples)
        sl = npool
        sr = npool + 1
        npool += 2
        P_psi[sl] = lo_
        P_psi[sr] = hi_
        for s2 in (sl, sr):
            P_nv[s2], P_G[s2], P_hw[s2] = _sample(
                P_psi[s2], basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False),
                np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                P_e[s2], P_t0[s2], P_def[s2], P_h[s2], P_k[s2],
            )  # fmt: skip
            counters[0] += 1
        if nst + 3 <= POOL:
            SA[nst] = sr
            SB[nst] = b
            SD[nst] = maxdepth
            nst += 1
            SA[nst] = sl
            SB[nst] = sr
            SD[nst] = maxdepth
            nst += 1
            SA[nst] = a
            SB[nst] = sl
            SD[nst] = maxdepth
            nst += 1
    return ncand, Tub


@njit(cache=True)
def _refine(
    pa, pb, ea, eb, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam,
    ncand, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """Bisect a sign change of one visit's residual and store the root as a candidate."""
    Tbig = 4.0 * Tub + 100.0
    for _ in range(80):
        if pb - pa <= 2e-16 * (1.0 + abs(pa)):
            break
        pm = 0.5 * (pa + pb)
        ok, e, tg, h, k1, k2, c, H = _visit_at(
            pm, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
            seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
        )  # fmt: skip
        counters[1] += 1
        if not ok or h != hsh:
            return ncand, Tub
        if e == 0.0:
            pa = pm
            pb = pm
            ea = 0.0
            break
        if (e < 0.0) == (ea < 0.0):
            pa = pm
            ea = e
        else:
            pb = pm
            eb = e
    p = pa if abs(ea) <= abs(eb) else pb
    ok, e, tg, h, k1, k2, c, H = _visit_at(
        p, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    if not ok or h != hsh:
        return ncand, Tub
    scale = 1.0 + abs(gx) + abs(gy)
    if abs(e) > 1e-3 * scale:
        return ncand, Tub  # a jump of the residual, not a root
    q = nseg - 1
    if tg > seg_d[q] + 1e-9 * (1.0 + seg_d[q]):
        return ncand, Tub  # the goal heading is not reached on this visit
    if tg > seg_d[q]:
        tg = seg_d[q]
    T = seg_t0[q] + tg
    # the root's multiplier is exact only to rounding; far goals amplify it into an
    # endpoint error of about |e| (polished away in _add_candidate): compare with slack
    if T > Tub * (1.0 + 1e-9) + 1e-12 + 4.0 * abs(e):
        return ncand, Tub
    for r in range(nseg):
        word[r] = seg_u[r]
        durs[r] = seg_d[r]
    durs[q] = tg
    ncand, T2 = _add_candidate(
        tw,
        gx,
        gy,
        gth,
        cw,
        cd,
        cn,
        cmu,
        cT,
        cfam,
        ncand,
        word,
        durs,
        nseg,
        k1,
        k2,
        c,
        H,
        np.int64(0),
    )
    counters[2] += 1
    if T2 < Tub:
        Tub = T2 * (1.0 + 1e-9) + 1e-12
    return ncand, Tub


# ---------------------------------------------------------------------------------------
# singular family
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _push_angle(psi, lo, hi, h1, h2, out, n):  # pragma: no cover - compiled
    """Append ``psi`` (any branch) to ``out`` if it lies in ``[lo, hi]`` with ``H > 0``."""
    for kk in range(-3, 4):
        p = psi + TWO_PI * kk
        if p < lo - 1e-12 or p > hi + 1e-12:
            continue
        if math.cos(p) * h1 + math.sin(p) * h2 <= 1e-12:
            continue
        for q in range(n):
            if abs(out[q] - p) < 1e-13:
                return n
        if n < out.shape[0]:
            out[n] = p
            n += 1
    return n


@njit(cache=True)
def _parallel_points(basis, lo, hi, vx, vy, h1, h2, out, n):  # pragma: no cover - compiled
    """Angles where ``k(ψ)`` points along the world velocity ``(vx, vy)``."""
    nx = -vy
    ny = vx
    a = basis[0, 0] * nx + basis[0, 1] * ny
    b = basis[1, 0] * nx + basis[1, 1] * ny
    if math.hypot(a, b) < 1e-15:
        return n
    base = math.atan2(-a, b)  # a cos ψ + b sin ψ = 0
    for add in (0.0, math.pi):
        p = base + add
        kx = math.cos(p) * basis[0, 0] + math.sin(p) * basis[1, 0]
        ky = math.cos(p) * basis[0, 1] + math.sin(p) * basis[1, 1]
        if kx * vx + ky * vy > 0.0:
            n = _push_angle(p, lo, hi, h1, h2, out, n)
    return n


@njit(cache=True)
def _singular_points(basis, lo, hi, i, j, tw, xg, gth, sigma, out):  # pragma: no cover
    """Angles ψ in ``[lo, hi]`` with ``σ |k(ψ)| = H(ψ) > 0`` (a singular translation of
    speed σ along the control line, references §2.6). Returns their number.

    When the start control ``i`` (or the goal control ``j``) is itself a translation of
    speed σ, ``σ |k| >= H`` on the whole arc (Cauchy–Schwarz) and the roots are double:
    they are the angles where ``k`` is parallel to that translation, solved directly.
    """
    k1x = basis[0, 0]
    k1y = basis[0, 1]
    k2x = basis[1, 0]
    k2y = basis[1, 1]
    h1 = basis[0, 0] * tw[i, 0] + basis[0, 1] * tw[i, 1] + basis[0, 2] * tw[i, 2]
    h2 = basis[1, 0] * tw[i, 0] + basis[1, 1] * tw[i, 1] + basis[1, 2] * tw[i, 2]
    s2 = sigma * sigma
    a = s2 * (k1x * k1x + k1y * k1y) - h1 * h1
    b = s2 * (k1x * k2x + k1y * k2y) - h1 * h2
    cc = s2 * (k2x * k2x + k2y * k2y) - h2 * h2
    p = 0.5 * (a - cc)
    R = math.hypot(p, b)
    n = np.int64(0)
    sp_i = math.hypot(tw[i, 0], tw[i, 1])
    if tw[i, 2] == 0.0 and abs(sp_i - sigma) <= 1e-12 * (1.0 + sigma):
        n = _parallel_points(basis, lo, hi, tw[i, 0], tw[i, 1], h1, h2, out, n)
    sp_j = math.hypot(tw[j, 0], tw[j, 1])
    if tw[j, 2] == 0.0 and abs(sp_j - sigma) <= 1e-12 * (1.0 + sigma):
        n = _parallel_points(basis, lo, hi, xg[j, 0], xg[j, 1], h1, h2, out, n)
    if R < 1e-14:
        return n
    z = -0.5 * (a + cc) / R
    if z > 1.0 or z < -1.0:
        return n
    base = math.atan2(b, p)
    al = math.acos(z)
    for sgn in (-1.0, 1.0):
        two = base + sgn * al
        for kk in range(-3, 4):
            psi = 0.5 * two + math.pi * kk
            if psi < lo - 1e-12 or psi > hi + 1e-12:
                continue
            H = math.cos(psi) * h1 + math.sin(psi) * h2
            if H <= 1e-12:
                continue
            dup = False
            for q in range(n):
                # 1e-6: a double root found above is only ~sqrt(eps) accurate here
                if abs(out[q] - psi) < 1e-6:
                    dup = True
            if dup or n >= out.shape[0]:
                continue
            out[n] = psi
            n += 1
    return n


@njit(cache=True)
def _free_visits(
    k1, k2, kx, ky, tw, cb, rot, j, gx, gy, gth, rgx, rgy, Tub, free, fvx, fvy, q0, n,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, word, durs, c, H,
    cw, cd, cn, cmu, cT, cfam, ncand, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """Candidates from the visits ``q0..n-1`` of ``j`` after a free singular arc.

    After the free arc of duration τ the extremal is the τ = 0 one translated by ``τ v``
    (``v = (fvx, fvy)``, parallel to ``k``), so each visit's residual is affine in τ.
    """
    for q in range(q0, n):
        if seg_u[q] != j:
            continue
        if seg_t0[q] > Tub:
            break
        ok, e0, tg = _visit(
            k1, k2, tw, cb, rot, j, seg_x[q], seg_y[q], seg_th[q], seg_d[q], gx, gy, gth, rgx, rgy
        )
        if not ok:
            continue
        if rot[j]:
            slope = kx * fvx + ky * fvy
            tau = -e0 / slope
            tg2 = tg
        else:
            cj = math.cos(seg_th[q])
            sj = math.sin(seg_th[q])
            vx = cj * tw[j, 0] - sj * tw[j, 1]
            vy = sj * tw[j, 0] + cj * tw[j, 1]
            spj = math.hypot(vx, vy)
            ux = vx / spj
            uy = vy / spj
            cr = fvx * uy - fvy * ux
            if abs(cr) < 1e-12:
                continue
            tau = e0 / cr
            # the foot point moves along the visit by -τ (v · u)
            tg2 = tg - tau * (fvx * ux + fvy * uy) / spj
        if tau < -1e-11 * (1.0 + Tub):
            continue
        if tau < 0.0:
            tau = 0.0
        if tg2 < -1e-9 or tg2 > seg_d[q] + 1e-9 * (1.0 + seg_d[q]):
            continue
        tg2 = min(max(tg2, 0.0), seg_d[q])
        T = seg_t0[q] + tau + tg2
        if T > Tub * (1.0 + 1e-6) + 1e-12:
            continue
        for r2 in range(q + 1):
            word[r2] = seg_u[r2]
            durs[r2] = seg_d[r2]
        durs[free] = tau
        durs[q] = tg2
        ncand, T2 = _add_candidate(
            tw,
            gx,
            gy,
            gth,
            cw,
            cd,
            cn,
            cmu,
            cT,
            cfam,
            ncand,
            word,
            durs,
            q + 1,
            k1,
            k2,
            c,
            H,
            np.int64(1),
        )
        counters[2] += 1
        if T2 < Tub:
            Tub = T2 * (1.0 + 1e-9) + 1e-12
    return ncand, Tub


@njit(cache=True)
def _singular_family(
    k1, k2, c, H, i, j, sigma, tw, cb, rot, speed, gx, gy, gth, rgx, rgy, Tub, maxev, nseg_max,
    cw, cd, cn, cmu, cT, cfam, ncand, counters, S_f, S_i, S_su, S_sf,
):  # pragma: no cover - compiled  # fmt: skip
    """Extremals of a singular multiplier (``|k| σ = H``), branching at singular encounters.

    At each encounter (the heading at which a translation of speed σ aligns with ``k``; the
    robot is then on the singular line and the rotations there tie) the extremal may pass
    through, leave at once into another tied rotation, or run the translation for a free
    time ``τ`` and then leave into a tied rotation. At most one free arc per extremal:
    further free arcs give a continuum of equal-time paths whose ends (one arc of length
    0) are already enumerated. After the free arc the residuals are affine in ``τ`` and
    solved exactly (:func:`_free_visits`). Depth first over the encounters, up to
    ``maxev`` of them; each pending encounter is kept with its prefix (``S_*`` arrays) so
    every branch is integrated once, and a branch stops when its time passes ``Tub``.
    """
    m = tw.shape[0]
    kn = math.hypot(k1, k2)
    kx = k1 / kn
    ky = k2 / kn
    sing_idx = np.empty(m, np.int64)
    sing_th = np.empty(m)
    nsing = np.int64(0)
    skip = np.zeros(m, np.bool_)
    for t in range(m):
        if not rot[t] and abs(kn * speed[t] - H) <= 1e-9 * (1.0 + H):
            sing_idx[nsing] = t
            sing_th[nsing] = math.atan2(ky, kx) - math.atan2(tw[t, 1], tw[t, 0])
            nsing += 1
            skip[t] = True
    if nsing == 0:
        return ncand, Tub
    SMAX = S_f.shape[0]
    NS = S_su.shape[1]
    seg_u = np.empty(NS, np.int64)
    seg_x = np.empty(NS)
    seg_y = np.empty(NS)
    seg_th = np.empty(NS)
    seg_t0 = np.empty(NS)
    seg_d = np.empty(NS)
    cand = np.empty(m, np.int64)
    tied = np.empty(m, np.int64)
    word = np.empty(NS, np.int64)
    durs = np.empty(NS)
    nmax = NS - 2
    if nseg_max < nmax:
        nmax = nseg_max
    # ---- root: from the start to the first encounter
    n = np.int64(0)
    x = 0.0
    y = 0.0
    th = 0.0
    t = 0.0
    # a singular translation tied at the start (aligned with k, on its line) makes the
    # start an encounter: always when it is the arc's start control, and at arc ends
    # where a rotation ties with it
    ev0 = -1
    if skip[i]:
        ev0 = i
    else:
        for q in range(nsing):
            tq = sing_idx[q]
            if abs(k1 * tw[tq, 0] + k2 * tw[tq, 1] - H) <= TIE_SING:
                ev0 = tq
    if ev0 >= 0:
        u = i if rot[i] else -1
        ev_t = ev0
    else:
        u = _select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, i, cand)
        Tint = Tub * (1.0 + 1e-6) + 1e-9
        n, status, x, y, th, t, u = _integrate(
            k1, k2, c, H, tw, cb, rot, skip, x, y, th, t, u, Tint, nmax,
            nsing, sing_th, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
        )  # fmt: skip
        counters[3] += 1
        if status != 1 or t > Tub:
            return ncand, Tub
        ev_t = sing_idx[0]
        for q in range(nsing):
            if abs(_wrap(sing_th[q] - th)) < 1e-8:
                ev_t = sing_idx[q]
    nst = np.int64(0)
    # state: floats x, y, th, t, fvx, fvy; ints u, n, free, ev, ev_t
    S_f[0, 0] = x
    S_f[0, 1] = y
    S_f[0, 2] = th
    S_f[0, 3] = t
    S_f[0, 4] = 0.0
    S_f[0, 5] = 0.0
    S_i[0, 0] = u
    S_i[0, 1] = n
    S_i[0, 2] = -1
    S_i[0, 3] = 0
    S_i[0, 4] = ev_t
    for q in range(n):
        S_su[0, q] = seg_u[q]
        S_sf[0, q, 0] = seg_x[q]
        S_sf[0, q, 1] = seg_y[q]
        S_sf[0, q, 2] = seg_th[q]
        S_sf[0, q, 3] = seg_t0[q]
        S_sf[0, q, 4] = seg_d[q]
    nst = 1
    while nst > 0:
        nst -= 1
        x = S_f[nst, 0]
        y = S_f[nst, 1]
        th = S_f[nst, 2]
        t = S_f[nst, 3]
        fvx = S_f[nst, 4]
        fvy = S_f[nst, 5]
        u = S_i[nst, 0]
        n = S_i[nst, 1]
        free = S_i[nst, 2]
        ev = S_i[nst, 3]
        ev_t = S_i[nst, 4]
        for q in range(n):
            seg_u[q] = S_su[nst, q]
            seg_x[q] = S_sf[nst, q, 0]
            seg_y[q] = S_sf[nst, q, 1]
            seg_th[q] = S_sf[nst, q, 2]
            seg_t0[q] = S_sf[nst, q, 3]
            seg_d[q] = S_sf[nst, q, 4]
        if t > Tub or n >= nmax:
            continue
        cth = math.cos(th)
        sth = math.sin(th)
        nt = np.int64(0)
        for r in range(m):
            if rot[r] and abs(_hval(k1, k2, c, tw, r, x, y, cth, sth) - H) <= TIE_SING:
                tied[nt] = r
                nt += 1
        # the goal on this singular line: the path ends on the free arc
        if free < 0 and j == ev_t:
            vx = cth * tw[ev_t, 0] - sth * tw[ev_t, 1]
            vy = sth * tw[ev_t, 0] + cth * tw[ev_t, 1]
            sp = math.hypot(vx, vy)
            dx = gx - x
            dy = gy - y
            off = (dx * vy - dy * vx) / sp
            along = (dx * vx + dy * vy) / (sp * sp)
            if (
                abs(_wrap(th - gth)) < 1e-9
                and abs(off) <= 1e-10 * (math.hypot(dx, dy) + t)
                and along >= -1e-12
                and t + along <= Tub * (1.0 + 1e-9) + 1e-12
            ):
                for r2 in range(n):
                    word[r2] = seg_u[r2]
                    durs[r2] = seg_d[r2]
                word[n] = ev_t
                durs[n] = max(along, 0.0)
                ncand, T2 = _add_candidate(
                    tw,
                    gx,
                    gy,
                    gth,
                    cw,
                    cd,
                    cn,
                    cmu,
                    cT,
                    cfam,
                    ncand,
                    word,
                    durs,
                    n + 1,
                    k1,
                    k2,
                    c,
                    H,
                    np.int64(1),
                )
                if T2 < Tub:
                    Tub = T2 * (1.0 + 1e-9) + 1e-12
        # options: 0 pass, 1 leave now into r, 2 free arc then leave into r
        for opt in range(2 * nt + 1):
            if opt == 0:
                if u < 0 or not rot[u]:
                    continue
                kind = np.int64(0)
                r = u
            else:
                r = tied[(opt - 1) // 2]
                kind = 1 if (opt - 1) % 2 == 0 else 2
                if kind == 1 and r == u:
                    continue
                if kind == 2 and free >= 0:
                    continue
                ok, _w = _valid_among(k1, k2, c, tw, cb, rot, r, tied, nt, x, y, cth, sth)
                if not ok:
                    continue
            n1 = n
            free1 = free
            fvx1 = fvx
            fvy1 = fvy
            if kind == 2:
                free1 = n
                fvx1 = cth * tw[ev_t, 0] - sth * tw[ev_t, 1]
                fvy1 = sth * tw[ev_t, 0] + cth * tw[ev_t, 1]
                seg_u[n] = ev_t
                seg_x[n] = x
                seg_y[n] = y
                seg_th[n] = th
                seg_t0[n] = t
                seg_d[n] = 0.0
                n1 = n + 1
            Tint = Tub * (1.0 + 1e-6) + 1e-9
            n2, status, x2, y2, th2, t2, u2 = _integrate(
                k1, k2, c, H, tw, cb, rot, skip, x, y, th, t, r, Tint, nmax,
                nsing, sing_th, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, n1, cand,
            )  # fmt: skip
            counters[3] += 1
            if free1 >= 0:
                ncand, Tub = _free_visits(
                    k1, k2, kx, ky, tw, cb, rot, j, gx, gy, gth, rgx, rgy, Tub, free1, fvx1,
                    fvy1, n1, n2, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, word, durs, c, H,
                    cw, cd, cn, cmu, cT, cfam, ncand, counters,
                )  # fmt: skip
            if status != 1 or ev + 1 >= maxev or t2 > Tub or n2 >= nmax or nst >= SMAX:
                continue
            ev_t2 = sing_idx[0]
            for q in range(nsing):
                if abs(_wrap(sing_th[q] - th2)) < 1e-8:
                    ev_t2 = sing_idx[q]
            S_f[nst, 0] = x2
            S_f[nst, 1] = y2
            S_f[nst, 2] = th2
            S_f[nst, 3] = t2
            S_f[nst, 4] = fvx1
            S_f[nst, 5] = fvy1
            S_i[nst, 0] = u2
            S_i[nst, 1] = n2
            S_i[nst, 2] = free1
            S_i[nst, 3] = ev + 1
            S_i[nst, 4] = ev_t2
            for q in range(n2):
                S_su[nst, q] = seg_u[q]
                S_sf[nst, q, 0] = seg_x[q]
                S_sf[nst, q, 1] = seg_y[q]
                S_sf[nst, q, 2] = seg_th[q]
                S_sf[nst, q, 3] = seg_t0[q]
                S_sf[nst, q, 4] = seg_d[q]
            nst += 1
    return ncand, Tub


# ---------------------------------------------------------------------------------------
# whirls (k = 0)
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _whirls(
    tw, cb, rot, gx, gy, gth, Tub, maxrev, cw, cd, cn, cmu, cT, cfam, ncand
):  # pragma: no cover
    """Paths of the ``k = 0`` multiplier: only the rotations of the extreme rate (all tied,
    ``H_u = ω_u c``), any sequence of them; the total time is fixed by the total angle.

    Closed forms for one, two and three segments (the middle centre lies on two circles).
    Tries ``n = 0, 1, ..., maxrev`` extra revolutions and stops at the first that works.
    """
    m = tw.shape[0]
    word = np.empty(4, np.int64)
    durs = np.empty(4)
    cg = math.cos(gth)
    sg = math.sin(gth)
    for sgn in (1.0, -1.0):
        wext = 0.0
        for u in range(m):
            if rot[u] and sgn * tw[u, 2] > wext:
                wext = sgn * tw[u, 2]
        if wext <= 0.0:
            continue
        W = np.empty(m, np.int64)
        nw = np.int64(0)
        for u in range(m):
            if rot[u] and abs(sgn * tw[u, 2] - wext) <= 1e-12 * wext:
                W[nw] = u
                nw += 1
        base = _mod2pi(sgn * gth)
        if base > TWO_PI - 1e-13:
            base = 0.0
        found = False
        for nrev in range(maxrev + 1):
            Phi = base + TWO_PI * nrev
            T = Phi / wext
            if T > Tub * (1.0 + 1e-9) + 1e-12:
                break
            for qa in range(nw):
                a = W[qa]
                # goal centres
                agx = gx + cg * cb[a, 0] - sg * cb[a, 1]
                agy = gy + sg * cb[a, 0] + cg * cb[a, 1]
                # one segment
                if math.hypot(agx - cb[a, 0], agy - cb[a, 1]) <= 1e-10 * (1.0 + abs(gx) + abs(gy)):
                    if T > 0.0:
                        word[0] = a
                        durs[0] = T
                        ncand, _T2 = _add_candidate(
            tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, durs, np.int64(1), 0.0, 0.0,
                            sgn * 1.0, wext, np.int64(2),
                        )  # fmt: skip
                        found = True
                for qb in range(nw):
                    b = W[qb]
                    if b == a:
                        continue
                    dbx = cb[b, 0] - cb[a, 0]
                    dby = cb[b, 1] - cb[a, 1]
                    D = math.hypot(dbx, dby)
                    bgx = gx + cg * cb[b, 0] - sg * cb[b, 1]
                    bgy = gy + sg * cb[b, 0] + cg * cb[b, 1]
                    # two segments a, b: b's centre after phi1 about a's start centre = goal's b centre
                    ex = bgx - cb[a, 0]
                    ey = bgy - cb[a, 1]
                    if abs(math.hypot(ex, ey) - D) <= 1e-10 * (1.0 + D):
                        ph1 = _mod2pi(sgn * (math.atan2(ey, ex) - math.atan2(dby, dbx)))
                        ph2 = Phi - ph1
                        if ph2 >= -1e-12:
                            word[0] = a
                            word[1] = b
                            durs[0] = ph1 / wext
                            durs[1] = max(ph2, 0.0) / wext
                            ncand, _T2 = _add_candidate(
            tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, durs, np.int64(2), 0.0, 0.0,
                                sgn * 1.0, wext, np.int64(2),
                            )  # fmt: skip
                            found = True
                    # three segments a, b, cc
                    for qc in range(nw):
                        cc = W[qc]
                        if cc == b:
                            continue
                        E = math.hypot(cb[cc, 0] - cb[b, 0], cb[cc, 1] - cb[b, 1])
                        cgx = gx + cg * cb[cc, 0] - sg * cb[cc, 1]
                        cgy = gy + sg * cb[cc, 0] + cg * cb[cc, 1]
                        # circles (cb[a], D) and (cg, E)
                        ox = cgx - cb[a, 0]
                        oy = cgy - cb[a, 1]
                        dd = math.hypot(ox, oy)
                        if dd < 1e-14 or dd > D + E or dd < abs(D - E):
                            continue
                        el = (D * D - E * E + dd * dd) / (2.0 * dd)
                        h2 = D * D - el * el
                        hh = math.sqrt(h2) if h2 > 0.0 else 0.0
                        for sside in (-1.0, 1.0):
                            px = cb[a, 0] + (el * ox - sside * hh * oy) / dd
                            py = cb[a, 1] + (el * oy + sside * hh * ox) / dd
                            ph1 = _mod2pi(
                                sgn
                                * (math.atan2(py - cb[a, 1], px - cb[a, 0]) - math.atan2(dby, dbx))
                            )
                            # c's centre after phi1 about a's centre
                            c1 = math.cos(sgn * ph1)
                            s1 = math.sin(sgn * ph1)
                            rx0 = cb[cc, 0] - cb[a, 0]
                            ry0 = cb[cc, 1] - cb[a, 1]
                            rcx = cb[a, 0] + c1 * rx0 - s1 * ry0
                            rcy = cb[a, 1] + s1 * rx0 + c1 * ry0
                            ph2 = _mod2pi(
                                sgn
                                * (math.atan2(cgy - py, cgx - px) - math.atan2(rcy - py, rcx - px))
                            )
                            ph3 = Phi - ph1 - ph2
                            if ph3 < -1e-12:
                                continue
                            word[0] = a
                            word[1] = b
                            word[2] = cc
                            durs[0] = ph1 / wext
                            durs[1] = ph2 / wext
                            durs[2] = max(ph3, 0.0) / wext
                            ncand, _T2 = _add_candidate(
            tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, durs, np.int64(3), 0.0, 0.0,
                                sgn * 1.0, wext, np.int64(2),
                            )  # fmt: skip
                            found = True
            if found:
                if T < Tub:
                    Tub = T * (1.0 + 1e-9) + 1e-12
                break
    return ncand, Tub


# ---------------------------------------------------------------------------------------
# Newton polish on the Lagrange system of a word, and the exact maximum condition
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def _forward(tw, word, dur, n, X, Y, TH):  # pragma: no cover - compiled
    x = 0.0
    y = 0.0
    th = 0.0
    for q in range(n):
        X[q] = x
        Y[q] = y
        TH[q] = th
        u = word[q]
        x, y, th = _flow(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    X[n] = x
    Y[n] = y
    TH[n] = th


@njit(cache=True)
def _endpoint_ok(tw, word, dur, n, gx, gy, gth):  # pragma: no cover - compiled
    """Whether a word with durations reaches the goal: position to ``1e-11`` of the size of
    the query (goal distance plus path length, so tiny queries are judged relatively) and
    heading to ``1e-11`` rad."""
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    TH = np.empty(n + 1)
    _forward(tw, word, dur, n, X, Y, TH)
    T = 0.0
    for q in range(n):
        T += dur[q]
    size = math.hypot(gx, gy) + T
    pe = max(abs(X[n] - gx), abs(Y[n] - gy))
    return pe <= 1e-11 * size + 1e-300 and abs(_wrap(TH[n] - gth)) <= 1e-11


@njit(cache=True)
def _lstsq(A, b, x):  # pragma: no cover - compiled
    """Minimum-norm least-squares solution of ``A x = b`` (``A`` of shape (m, n), m >= n).

    One-sided Jacobi SVD (Hestenes; Demmel & Veselić, SIAM J. Matrix Anal. Appl. 13, 1992):
    rotate pairs of columns of ``A`` until they are orthogonal, accumulating ``V``; the
    column norms are the singular values. Singular values below ``eps · s_max`` count as
    zero, as LAPACK's ``gelsd`` with ``rcond = -1`` (``np.linalg.lstsq``) treats them. A
    hand-written solver compiles in a fraction of the time of ``np.linalg.lstsq`` (whose
    LAPACK glue is most of the search's first-call compile) and is as accurate for the
    small Jacobians of :func:`_polish`. ``A`` is overwritten; the solution goes to ``x``.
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
        coef = ub / s2  # (u_q · b) / s_q with u_q = A[:, q] / s_q
        for r in range(n):
            x[r] += coef * V[r, q]


@njit(cache=True)
def _argsort(a, n, out):  # pragma: no cover - compiled
    """Indices sorting ``a[:n]`` ascending into ``out[:n]`` (Shell's sort with Ciura's gaps;
    a few lines that compile in milliseconds, where ``np.argsort`` costs seconds)."""
    for q in range(n):
        out[q] = q
    for gap in (701, 301, 132, 57, 23, 10, 4, 1):
        for q in range(gap, n):
            v = out[q]
            r = q
            while r >= gap and a[out[r - gap]] > a[v]:
                out[r] = out[r - gap]
                r -= gap
            out[r] = v


@njit(cache=True)
def _polish(tw, word, dur, n, mu, gx, gy, gth, maxit):  # pragma: no cover - compiled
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
        return max(abs(gx), abs(gy), abs(_wrap(gth)))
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
        _forward(tw, word, dur, n, X, Y, TH)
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
        F[2] = _wrap(TH[n] - gth)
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
        _lstsq(J, negF, step)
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
            _forward(tw, word, t_try, n, X, Y, TH)
            nr = max(abs(X[n] - gx), abs(Y[n] - gy), abs(_wrap(TH[n] - gth)))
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
    _forward(tw, word, dur, n, X, Y, TH)
    nrm = max(abs(X[n] - gx), abs(Y[n] - gy), abs(_wrap(TH[n] - gth)))
    return nrm


@njit(cache=True)
def _margin(tw, cb, rot, word, dur, n, mu):  # pragma: no cover - compiled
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
        hu = _hval(k1, k2, c, tw, u, x, y, cth, sth)
        if dur[q] > 0.0 and abs(hu - 1.0) > lag:
            lag = abs(hu - 1.0)
        for j in range(m):
            A, B, C = _coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
            if rot[u]:
                span = abs(tw[u, 2]) * dur[q]
                s = 1.0 if tw[u, 2] > 0 else -1.0
                # C + A cos φ + sB sin φ over φ in [0, span]
                v0 = C + A
                v1 = C + A * math.cos(span) + s * B * math.sin(span)
                v = v0 if v0 > v1 else v1
                sstar = _mod2pi(math.atan2(s * B, A))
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
        x, y, th = _flow(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    return worst, lag


# ---------------------------------------------------------------------------------------
# the whole search for one query
# ---------------------------------------------------------------------------------------
@njit(cache=True)
def search(
    tw, cb, rot, speed, classes, gx, gy, gth, Tub, dpsi, maxdepth, maxev, maxrev, do_regular,
    nseg_max, cw, cd, cn, cmu, cT, cfam, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """All candidate extremals from the identity to ``g = (gx, gy, gth)`` up to time ``Tub``.

    Order: whirls (closed form), singular multipliers on every arc (exact), then the
    regular scan of every arc with the bound lowered to the best candidate so far.

    Parameters
    ----------
    classes : ndarray, shape (nc,)
        Distinct speeds of the translations (the critical ``H/|k|``).
    counters : ndarray of int64, shape (8,)
        Receives: extremals sampled, bisection steps, candidates, singular runs, arcs.

    Returns
    -------
    (ncand, Tub)
    """
    m = tw.shape[0]
    xg = np.empty((m, 3))
    _goal_twists(tw, gx, gy, gth, xg)
    cgt = math.cos(gth)
    sgt = math.sin(gth)
    rg = np.zeros((m, 2))
    for j in range(m):
        rg[j, 0] = gx + cgt * cb[j, 0] - sgt * cb[j, 1]
        rg[j, 1] = gy + sgt * cb[j, 0] + cgt * cb[j, 1]
    skip0 = np.zeros(m, np.bool_)
    ncand = np.int64(0)
    ncand, Tub = _whirls(tw, cb, rot, gx, gy, gth, Tub, maxrev, cw, cd, cn, cmu, cT, cfam, ncand)
    basis = np.empty((2, 3))
    arcs_b = np.empty((m * m, 2, 3))
    arcs_lo = np.empty(m * m)
    arcs_hi = np.empty(m * m)
    arcs_i = np.empty(m * m, np.int64)
    arcs_j = np.empty(m * m, np.int64)
    na = np.int64(0)
    for i in range(m):
        for j in range(m):
            ok, lo, hi = _arc(tw, xg, i, j, basis)
            if not ok:
                continue
            for r in range(2):  # element-wise: an array store compiles shape-error code
                for cc in range(3):
                    arcs_b[na, r, cc] = basis[r, cc]
            arcs_lo[na] = lo
            arcs_hi[na] = hi
            arcs_i[na] = i
            arcs_j[na] = j
            na += 1
    counters[4] = na
    arcs_sp = np.empty((na, 16))
    arcs_nsp = np.zeros(na, np.int64)
    # singular multipliers: a first pass with the free arc at the first encounter only
    # (cheap; usually finds the optimum and lowers the bound), then the full depth
    pts = np.empty(16)
    SMAX = 512
    S_f = np.empty((SMAX, 6))
    S_i = np.empty((SMAX, 5), np.int64)
    S_su = np.empty((SMAX, MAXSEG + 4), np.int64)
    S_sf = np.empty((SMAX, MAXSEG + 4, 5))
    for depth in (1, maxev):
        if depth <= 1 and maxev <= 1 and depth != maxev:
            continue
        for q in range(na):
            i = arcs_i[q]
            j = arcs_j[q]
            for cl in range(classes.shape[0]):
                sigma = classes[cl]
                npt = _singular_points(
                    arcs_b[q], arcs_lo[q], arcs_hi[q], i, j, tw, xg, gth, sigma, pts
                )
                if depth == maxev:
                    for r in range(npt):
                        if arcs_nsp[q] < arcs_sp.shape[1]:
                            arcs_sp[q, arcs_nsp[q]] = pts[r]
                            arcs_nsp[q] += 1
                for r in range(npt):
                    psi = pts[r]
                    cp = math.cos(psi)
                    sp = math.sin(psi)
                    k1 = cp * arcs_b[q, 0, 0] + sp * arcs_b[q, 1, 0]
                    k2 = cp * arcs_b[q, 0, 1] + sp * arcs_b[q, 1, 1]
                    c = cp * arcs_b[q, 0, 2] + sp * arcs_b[q, 1, 2]
                    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
                    ncand, Tub = _singular_family(
                        k1, k2, c, H, i, j, sigma, tw, cb, rot, speed, gx, gy, gth,
                        rg[j, 0], rg[j, 1], Tub, depth, nseg_max, cw, cd, cn, cmu, cT, cfam,
                        ncand, counters, S_f, S_i, S_su, S_sf,
                    )  # fmt: skip
        if maxev <= 1:
            break
    if do_regular:
        POOL = 2048
        P_psi = np.empty(POOL)
        P_nv = np.zeros(POOL, np.int64)
        P_e = np.empty((POOL, NJ))
        P_t0 = np.empty((POOL, NJ))
        P_def = np.empty((POOL, NJ), np.bool_)
        P_h = np.empty((POOL, NJ), np.uint64)
        P_k = np.empty((POOL, NJ), np.int64)
        SA = np.empty(POOL, np.int64)
        SB = np.empty(POOL, np.int64)
        SD = np.empty(POOL, np.int64)
        for q in range(na):
            i = arcs_i[q]
            j = arcs_j[q]
            ncand, Tub = _scan_arc(
                arcs_b[q], arcs_lo[q], arcs_hi[q], i, j, tw, cb, rot, skip0, gx, gy, gth,
                rg[j, 0], rg[j, 1], Tub, dpsi, maxdepth, min(nseg_max, MAXSEG), cw, cd, cn,
                cmu, cT, cfam, ncand,
                counters, P_psi, P_nv, P_e, P_t0, P_def, P_h, P_k, SA, SB, SD,
                arcs_sp[q], arcs_nsp[q],
            )  # fmt: skip
    return ncand, Tub


@njit(cache=True)
def finish(
    tw, cb, rot, gx, gy, gth, cw, cd, cn, cmu, cT, ncand, rel, out_ok, out_res, out_marg
):  # pragma: no cover
    """Polish (Newton) and check (maximum condition) every candidate within ``rel`` of the
    best length; results in place, lengths updated in ``cT``."""
    Tmin = INF
    for q in range(ncand):
        if cT[q] < Tmin:
            Tmin = cT[q]
    for q in range(ncand):
        out_ok[q] = False
        if cT[q] > Tmin * (1.0 + rel) + rel:
            continue
        n = cn[q]
        word = cw[q, :n].copy()
        dur = cd[q, :n].copy()
        mu = cmu[q].copy()
        res = _polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        # drop segments that Newton drove to zero and polish again
        m2 = np.int64(0)
        for r in range(n):
            if dur[r] > 1e-13:
                if m2 > 0 and word[m2 - 1] == word[r]:
                    dur[m2 - 1] += dur[r]
                else:
                    word[m2] = word[r]
                    dur[m2] = dur[r]
                    m2 += 1
        if m2 != n:
            n = m2
            res = _polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        marg, lag = _margin(tw, cb, rot, word, dur, n, mu)
        T = 0.0
        for r in range(n):
            T += dur[r]
            cw[q, r] = word[r]
            cd[q, r] = dur[r]
        cn[q] = n
        for r in range(3):
            cmu[q, r] = mu[r]
        cT[q] = T
        out_res[q] = res
        out_marg[q] = max(marg, lag)
        out_ok[q] = _endpoint_ok(tw, word, dur, n, gx, gy, gth)
