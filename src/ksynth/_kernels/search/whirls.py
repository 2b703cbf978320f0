"""Whirls (``k = 0``, references §2.2, §2.7): the rotations of the extreme rate tie; paths of
up to three segments in closed form."""

from __future__ import annotations

import math

import numpy as np

from .common import TWO_PI, internal, mod2pi
from .store import add_candidate


@internal
def whirls(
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
        base = mod2pi(sgn * gth)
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
                        ncand, _T2 = add_candidate(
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
                        ph1 = mod2pi(sgn * (math.atan2(ey, ex) - math.atan2(dby, dbx)))
                        ph2 = Phi - ph1
                        if ph2 >= -1e-12:
                            word[0] = a
                            word[1] = b
                            durs[0] = ph1 / wext
                            durs[1] = max(ph2, 0.0) / wext
                            ncand, _T2 = add_candidate(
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
                            ph1 = mod2pi(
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
                            ph2 = mod2pi(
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
                            ncand, _T2 = add_candidate(
            tw, gx, gy, gth, cw, cd, cn, cmu, cT, cfam, ncand, word, durs, np.int64(3), 0.0, 0.0,
                                sgn * 1.0, wext, np.int64(2),
                            )  # fmt: skip
                            found = True
            if found:
                if T < Tub:
                    Tub = T * (1.0 + 1e-9) + 1e-12
                break
    return ncand, Tub
