"""The singular family (references §2.6): multipliers with ``|k| σ = H`` where a translation
of speed ``σ`` runs along the control line; branching at singular encounters, the free
duration solved exactly."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import wrap
from .common import TIE_SING, TWO_PI, internal
from .integrate import hval, integrate, select, valid_among, visit
from .store import add_candidate


@internal
def push_angle(psi, lo, hi, h1, h2, out, n):  # pragma: no cover - compiled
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


@internal
def parallel_points(basis, lo, hi, vx, vy, h1, h2, out, n):  # pragma: no cover - compiled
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
            n = push_angle(p, lo, hi, h1, h2, out, n)
    return n


@internal
def singular_points(basis, lo, hi, i, j, tw, xg, gth, sigma, out):  # pragma: no cover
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
        n = parallel_points(basis, lo, hi, tw[i, 0], tw[i, 1], h1, h2, out, n)
    sp_j = math.hypot(tw[j, 0], tw[j, 1])
    if tw[j, 2] == 0.0 and abs(sp_j - sigma) <= 1e-12 * (1.0 + sigma):
        n = parallel_points(basis, lo, hi, xg[j, 0], xg[j, 1], h1, h2, out, n)
    if R < 1e-14:
        return n
    z = -0.5 * (a + cc) / R
    # |z| = 1 is a double root (the two singular multipliers of a near-straight far goal
    # merge: their separation in ψ is about the tiny turn, far below the rounding of z);
    # rounding can push |z| just past 1, which would drop both: clamp, and let Newton on
    # the word's Lagrange system (store.add_candidate) refine the merged root
    if z > 1.0 + 1e-12 or z < -1.0 - 1e-12:
        return n
    z = min(1.0, max(-1.0, z))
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


@internal
def free_visits(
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
        ok, e0, tg = visit(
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
        ncand, T2 = add_candidate(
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


@internal
def singular_family(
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
    solved exactly (:func:`free_visits`). Depth first over the encounters, up to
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
        u = select(k1, k2, c, H, tw, cb, rot, skip, x, y, th, i, cand)
        Tint = Tub * (1.0 + 1e-6) + 1e-9
        n, status, x, y, th, t, u = integrate(
            k1, k2, c, H, tw, cb, rot, skip, x, y, th, t, u, Tint, nmax,
            nsing, sing_th, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, np.int64(0), cand,
        )  # fmt: skip
        counters[3] += 1
        if status != 1 or t > Tub:
            return ncand, Tub
        ev_t = sing_idx[0]
        for q in range(nsing):
            if abs(wrap(sing_th[q] - th)) < 1e-8:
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
            if rot[r] and abs(hval(k1, k2, c, tw, r, x, y, cth, sth) - H) <= TIE_SING:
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
                abs(wrap(th - gth)) < 1e-9
                and abs(off) <= 1e-10 * (math.hypot(dx, dy) + t)
                and along >= -1e-12
                and t + along <= Tub * (1.0 + 1e-9) + 1e-12
            ):
                for r2 in range(n):
                    word[r2] = seg_u[r2]
                    durs[r2] = seg_d[r2]
                word[n] = ev_t
                durs[n] = max(along, 0.0)
                ncand, T2 = add_candidate(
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
                ok, _w = valid_among(k1, k2, c, tw, cb, rot, r, tied, nt, x, y, cth, sth)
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
            n2, status, x2, y2, th2, t2, u2 = integrate(
                k1, k2, c, H, tw, cb, rot, skip, x, y, th, t, r, Tint, nmax,
                nsing, sing_th, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, n1, cand,
            )  # fmt: skip
            counters[3] += 1
            if free1 >= 0:
                ncand, Tub = free_visits(
                    k1, k2, kx, ky, tw, cb, rot, j, gx, gy, gth, rgx, rgy, Tub, free1, fvx1,
                    fvy1, n1, n2, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, word, durs, c, H,
                    cw, cd, cn, cmu, cT, cfam, ncand, counters,
                )  # fmt: skip
            if status != 1 or ev + 1 >= maxev or t2 > Tub or n2 >= nmax or nst >= SMAX:
                continue
            ev_t2 = sing_idx[0]
            for q in range(nsing):
                if abs(wrap(sing_th[q] - th2)) < 1e-8:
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
