"""Integration of a normal extremal: the maximum condition, the next switch in closed form,
ties broken by derivatives, the residual of a visit of the goal's control (references §2.4, §2.5), and the flow of a
fixed word with its endpoint test."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import flow_step, wrap
from .common import EPS_D, INF, TIE_H, TWO_PI, internal, mod2pi


@internal
def hval(k1, k2, c, tw, j, x, y, cth, sth):  # pragma: no cover - compiled
    """``H_j`` at pose ``(x, y, θ)`` (``cth, sth = cos θ, sin θ``)."""
    vx = cth * tw[j, 0] - sth * tw[j, 1]
    vy = sth * tw[j, 0] + cth * tw[j, 1]
    return k1 * vx + k2 * vy + tw[j, 2] * (k1 * y - k2 * x + c)


@internal
def coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth):  # pragma: no cover - compiled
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


@internal
def rises(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth):  # pragma: no cover - compiled
    """First and second derivatives at τ = 0 of ``H_b`` along control ``a``."""
    A, B, _C = coef(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth)
    if rot[a]:
        w = tw[a, 2]
        return w * B, -w * w * A
    return B, 0.0


@internal
def valid_among(k1, k2, c, tw, cb, rot, a, cand, nc, x, y, cth, sth):  # pragma: no cover
    """Whether following ``a`` keeps every tied control ``cand[:nc]`` from rising, and the
    largest first derivative among them (a score: lower is safer)."""
    ok = True
    worst = -INF
    for q in range(nc):
        b = cand[q]
        if b == a:
            continue
        d1, d2 = rises(k1, k2, c, tw, cb, rot, a, b, x, y, cth, sth)
        if d1 > worst:
            worst = d1
        if d1 > EPS_D:
            ok = False
        elif d1 > -EPS_D and d2 > EPS_D:
            ok = False
    return ok, worst


@internal
def select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, pref, cand):  # pragma: no cover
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
        h = hval(k1, k2, c, tw, j, x, y, cth, sth)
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
        ok, worst = valid_among(k1, k2, c, tw, cb, rot, a, cand, nc, x, y, cth, sth)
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


@internal
def next_switch(k1, k2, c, H, tw, cb, rot, skip, x, y, th, u, ztol):  # pragma: no cover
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
            A, B, C = coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
            R = math.hypot(A, B)
            if R <= 1e-15:
                continue
            z = (H - C) / R
            if z >= 1.0 - ztol or z <= -1.0:
                continue
            alpha = math.acos(z)
            phi0 = math.atan2(s * B, A)
            ang = mod2pi(phi0 - alpha)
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
            A, B, C = coef(k1, k2, c, tw, cb, rot, u, j, x, y, cth, sth)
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


@internal
def integrate(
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
        u = select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, np.int64(-1), cand)
    n = n0
    while n < nmax and t < Tmax:
        tau, jev = next_switch(
            k1, k2, c, H, tw, cb, rot, skip, x, y, th, u, 1e-10 if nsing > 0 else 0.0
        )
        status = np.int64(0)
        if nsing > 0 and rot[u]:
            w = tw[u, 2]
            a = abs(w)
            s = 1.0 if w > 0 else -1.0
            for q in range(nsing):
                ang = mod2pi(s * (sing_th[q] - th))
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
        x, y, th = flow_step(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur)
        t += dur
        if cut:
            if jev < 0 and status == 0:
                return n, 2, x, y, th, t, u
            return n, 0, x, y, th, t, u
        if status == 1:
            return n, 1, x, y, th, t, u
        u = select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, jev, cand)
    return n, 0, x, y, th, t, u


@internal
def visit(k1, k2, tw, cb, rot, j, sx, sy, sth, sdur, gx, gy, gth, rgx, rgy):  # pragma: no cover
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
        ang = mod2pi(s * (gth - sth))
        if ang > TWO_PI - 1e-11:
            ang = 0.0
        return True, e, ang / abs(w)
    if abs(wrap(sth - gth)) > 1e-7:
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


@internal
def forward(tw, word, dur, n, X, Y, TH):  # pragma: no cover - compiled
    x = 0.0
    y = 0.0
    th = 0.0
    for q in range(n):
        X[q] = x
        Y[q] = y
        TH[q] = th
        u = word[q]
        x, y, th = flow_step(x, y, th, tw[u, 0], tw[u, 1], tw[u, 2], dur[q])
    X[n] = x
    Y[n] = y
    TH[n] = th


@internal
def endpoint_error(tw, word, dur, n, gx, gy, gth):  # pragma: no cover - compiled
    """``(position error, heading error, size)`` of a word with durations against the goal;
    the size of the query is the goal distance plus the path length."""
    X = np.empty(n + 1)
    Y = np.empty(n + 1)
    TH = np.empty(n + 1)
    forward(tw, word, dur, n, X, Y, TH)
    T = 0.0
    for q in range(n):
        T += dur[q]
    size = math.hypot(gx, gy) + T
    return max(abs(X[n] - gx), abs(Y[n] - gy)), abs(wrap(TH[n] - gth)), size


@internal
def endpoint_ok(tw, word, dur, n, gx, gy, gth):  # pragma: no cover - compiled
    """Whether a word with durations reaches the goal: position to ``1e-11`` of the size of
    the query (so tiny queries are judged relatively) and heading to ``1e-11`` rad."""
    pe, he, size = endpoint_error(tw, word, dur, n, gx, gy, gth)
    return pe <= 1e-11 * size + 1e-300 and he <= 1e-11
