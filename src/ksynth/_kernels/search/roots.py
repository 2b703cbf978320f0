"""From a bracket, a fold or a located structure change to a stored candidate: bisection,
golden-section search of a fold, and Newton on the word's Lagrange system (Algorithm A)."""

from __future__ import annotations

import numpy as np

from .common import internal
from .integrate import endpoint_ok
from .polish import margin, polish
from .store import add_candidate
from .visits import e_at, visit_at


@internal
def seed(
    psi, nseg, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, force,
    seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam,
    ncand, counters,
):  # pragma: no cover - compiled  # fmt: skip
    """Newton from the extremal of ``μ(ψ)`` cut at its visit ``nseg`` (Algorithm A seeded by
    the scan, references §3.4): used where the scan cannot bracket a root (the visit ends
    at a structure boundary, or a fold). Stores the polished path when it reaches the goal
    and passes the maximum condition."""
    ok, _e, tg, _h, k1, k2, c, H = visit_at(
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
    polish(tw, w, d, nseg, mu, gx, gy, gth, np.int64(30))
    if not endpoint_ok(tw, w, d, nseg, gx, gy, gth):
        return ncand, Tub
    marg, lag = margin(tw, cb, rot, w, d, nseg, mu)
    if marg > 1e-7 or lag > 1e-7:
        return ncand, Tub
    T = 0.0
    for r in range(nseg):
        T += d[r]
    if T > Tub * (1.0 + 1e-9) + 1e-12:
        return ncand, Tub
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


@internal
def fold(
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
    ok1, e1, h1 = e_at(
        x1, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, nseg, Tbig, np.bool_(False),
        seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand,
    )  # fmt: skip
    ok2, e2, h2 = e_at(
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
            okn, en, hn = e_at(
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
            okn, en, hn = e_at(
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
        ncand, Tub = refine(
            pl, xm, em, sg * fm, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx,
            rgy, Tub, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn,
            cmu, cT, cfam, ncand, counters,
        )  # fmt: skip
        ncand, Tub = refine(
            xm, pr, sg * fm, em, nseg, hsh, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx,
            rgy, Tub, seg_u, seg_x, seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn,
            cmu, cT, cfam, ncand, counters,
        )  # fmt: skip
        return ncand, Tub
    fm = min(f1, f2)
    if fm < 1e-6 * (1.0 + abs(gx) + abs(gy)):
        xm = x1 if f1 <= f2 else x2
        ncand, Tub = seed(
            xm, nseg, basis, i, j, tw, cb, rot, skip0, gx, gy, gth, rgx, rgy, Tub, np.bool_(False), seg_u, seg_x,
            seg_y, seg_th, seg_t0, seg_d, cand, word, durs, cw, cd, cn, cmu, cT, cfam, ncand,
            counters,
        )  # fmt: skip
    return ncand, Tub


@internal
def refine(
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
        ok, e, tg, h, k1, k2, c, H = visit_at(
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
    ok, e, tg, h, k1, k2, c, H = visit_at(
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
    # endpoint error of about |e| (polished away in add_candidate): compare with slack
    if T > Tub * (1.0 + 1e-9) + 1e-12 + 4.0 * abs(e):
        return ncand, Tub
    for r in range(nseg):
        word[r] = seg_u[r]
        durs[r] = seg_d[r]
    durs[q] = tg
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
