"""The regular family: scan one arc of multipliers, bracket and bisect the residuals' sign
changes, locate structure changes, and seed Newton where bracketing cannot decide
(references §3.4, Algorithm C). Sampling is in :mod:`.visits`, root finding in :mod:`.roots`."""

from __future__ import annotations

import math

import numpy as np

from .common import INF, MAXSEG, internal
from .roots import fold, refine, seed
from .visits import argsort, e_at, sample, settled, whirl_angle


@internal
def scan_arc(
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
        P_nv[s], P_G[s], P_hw[s] = sample(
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
    # and towards the whirl multiplier (k = 0, H = c ω_i > 0): it lies on the arc when both
    # controls turn at one rate, every rotation ties there, and segments vanish and
    # reappear next to it (a root 3e-4 beside such a change was missed between samples)
    nfoc = 2 + nsp
    pw = whirl_angle(basis, tw[i, 2], lo0, hi0)
    if not math.isnan(pw):
        nfoc += 1
    for fq in range(nfoc):
        if fq == 0:
            f0 = lo0
        elif fq == 1:
            f0 = hi0
        elif fq < 2 + nsp:
            f0 = sp[fq - 2]
        else:
            f0 = pw
        for sgn in (-1.0, 1.0):
            if (fq == 0 and sgn < 0.0) or (fq == 1 and sgn > 0.0):
                continue
            dl = 0.5 * dpsi
            taken = 0
            while dl > 2e-15 * (1.0 + abs(f0)) and npool < POOL // 2 + 256:
                if taken >= 4 and settled(P_nv, P_h, P_def, P_e, npool - 3, npool - 2, npool - 1):
                    break
                psi = f0 + sgn * dl
                dl *= 0.3
                if psi <= lo0 or psi >= hi0:
                    continue
                taken += 1
                P_psi[npool] = psi
                P_f[npool] = False
                P_nv[npool], P_G[npool], P_hw[npool] = sample(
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
            ncand, Tub = fold(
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
        _n1, f1, _h1 = sample(
            x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False), np.bool_(True),
            seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
        )  # fmt: skip
        _n2, f2, _h2 = sample(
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
                _n1, f1, _h1 = sample(
                    x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                    np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                    P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
                )  # fmt: skip
            else:
                xa = x1
                x1 = x2
                f1 = f2
                x2 = xa + gr * (xb - xa)
                _n2, f2, _h2 = sample(
                    x2, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                    np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                    P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
                )  # fmt: skip
            counters[7] += 1
        if best_g > 0.0:
            # the island's inside: a sample there shows the extra switch
            P_psi[tmp] = best_x
            P_f[tmp] = False
            P_nv[tmp], P_G[tmp], P_hw[tmp] = sample(
                best_x, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax,
                np.bool_(False), np.bool_(True), seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                P_e[tmp], P_t0[tmp], P_def[tmp], P_h[tmp], P_k[tmp],
            )  # fmt: skip
            npool += 1
            counters[0] += 1
    # stack of intervals (a, b, depth) between consecutive samples in ψ
    order = np.empty(npool, np.int64)
    argsort(P_psi, npool, order)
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
            P_nv[s], P_G[s], P_hw[s] = sample(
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
                ncand, Tub = refine(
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
                        ncand, Tub = seed(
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
                        ncand, Tub = seed(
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
            _ok, _e, hm = e_at(
                pm, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tint, np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
            )  # fmt: skip
            counters[1] += 1
            # the structure only: a translation visit on its mirror branch has no residual
            # (ok False) on either side, and "ok and" made the change unlocatable
            same = hm == hsh
            if same == (ref == a):
                lo_ = pm
            else:
                hi_ = pm
        at_a = lo_ == P_psi[a]
        at_b = hi_ == P_psi[b]
        if at_a and at_b:
            continue  # no change inside (a predicate that disagrees with the samples)
        # the new samples beside the change; a change within the bisection's tolerance of
        # one end (a visit that vanishes for 1e-13 next to a segment of zero length) gets
        # the other side only, kept when it shows the side the predicate saw there:
        # skipping the whole interval lost the bracket beyond the change
        sl = a if at_a else npool
        sr = b if at_b else (npool if at_a else npool + 1)
        for s2 in (sl, sr):
            if s2 == a or s2 == b:
                continue
            npool += 1
            P_psi[s2] = lo_ if s2 == sl else hi_
            P_nv[s2], P_G[s2], P_hw[s2] = sample(
                P_psi[s2], basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tint, nmax, np.bool_(False),
                np.bool_(False),
                seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
                P_e[s2], P_t0[s2], P_def[s2], P_h[s2], P_k[s2],
            )  # fmt: skip
            counters[0] += 1
        if at_a or at_b:
            s2 = sr if at_a else sl
            match = qd < P_nv[s2] and P_h[s2, qd] == hsh
            if match != ((ref == b) if at_a else (ref == a)):
                continue
        if nst + 3 - int(at_a) - int(at_b) <= POOL:
            if not at_b:
                SA[nst] = sr
                SB[nst] = b
                SD[nst] = maxdepth
                nst += 1
            SA[nst] = sl
            SB[nst] = sr
            SD[nst] = maxdepth
            nst += 1
            if not at_a:
                SA[nst] = a
                SB[nst] = sl
                SD[nst] = maxdepth
                nst += 1
    return ncand, Tub
