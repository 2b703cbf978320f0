"""The search for one query in stages (whirls, singular multipliers, the regular scan) and the
final polish of the candidates.

Each stage is a separately compiled kernel called from :func:`search` (Python): no kernel
holds the whole search, so the first use compiles smaller modules, and on a cold cache
(:func:`is_cold`) ``ksynth.solve`` compiles the regular stage in a second process while
this one compiles the rest.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit

from .arcs import arc, goal_twists
from .common import INF, MAXC, MAXN, MAXSEG, NJ, Arcs, Body, Store, internal
from .integrate import endpoint_ok
from .polish import margin, polish
from .regular import scan_arc
from .singular import singular_family, singular_points
from .whirls import whirls

__all__ = [
    "MAXC",
    "MAXN",
    "MAXSEG",
    "Body",
    "Store",
    "finish",
    "is_cold",
    "new_store",
    "search",
]


def new_store() -> Store:
    """Empty candidate slots (``MAXC`` paths of up to ``MAXN`` segments) and counters."""
    return Store(
        cw=np.zeros((MAXC, MAXN), np.int64),
        cd=np.zeros((MAXC, MAXN)),
        cn=np.zeros(MAXC, np.int64),
        cmu=np.zeros((MAXC, 3)),
        cT=np.zeros(MAXC),
        cfam=np.zeros(MAXC, np.int64),
        counters=np.zeros(8, np.int64),
    )


def search(
    body: Body, gx: float, gy: float, gth: float, Tub: float, dpsi: float, maxdepth: int,
    maxev: int, maxrev: int, nseg_max: int, store: Store,
    before_regular: Callable[[], object] | None = None,
) -> tuple[int, float]:  # fmt: skip
    """All candidate extremals from the identity to ``g = (gx, gy, gth)`` up to time ``Tub``.

    Order: whirls (closed form), singular multipliers on every arc (exact), then the
    regular scan of every arc with the bound lowered to the best candidate so far. The
    candidates go to ``store`` (counters: extremals sampled, bisection steps, candidates,
    singular runs, arcs). ``before_regular`` runs before the regular stage (the wait for a
    parallel compile of it). Returns ``(ncand, Tub)``.
    """
    gx, gy, gth, Tub = float(gx), float(gy), float(gth), float(Tub)
    ncand, Tub, arcs = exact_stage(
        body, gx, gy, gth, Tub, int(maxrev), int(maxev), int(nseg_max), store
    )
    if before_regular is not None:
        before_regular()
    ncand, Tub = regular_stage(
        body, arcs, gx, gy, gth, Tub, float(dpsi), int(maxdepth), int(nseg_max), store, ncand
    )
    return int(ncand), float(Tub)


def is_cold(dispatcher: object) -> bool:
    """Whether numba's on-disk cache holds no compiled version of ``dispatcher``."""
    try:
        return not dispatcher._cache._cache_file._load_index()  # type: ignore[attr-defined]
    except Exception:  # an unexpected numba layout: assume warm, compile as usual
        return False


@njit(cache=True)
def exact_stage(body, gx, gy, gth, Tub, maxrev, maxev, nseg_max, store):  # pragma: no cover
    """The families solved exactly: whirls (:func:`.whirls.whirls`), then the singular
    multipliers on every arc. One kernel, so their shared callees (the candidate store,
    Newton) are compiled and optimised once. Returns ``(ncand, Tub, arcs)``."""
    ncand, Tub = whirls(
        body.tw, body.cb, body.rot, gx, gy, gth, Tub, maxrev, store.cw, store.cd, store.cn,
        store.cmu, store.cT, store.cfam, np.int64(0),
    )  # fmt: skip
    arcs = arcs_of(body, gx, gy, gth)
    store.counters[4] = arcs.i.shape[0]
    ncand, Tub = singular_stage(body, arcs, gx, gy, gth, Tub, maxev, nseg_max, store, ncand)
    return ncand, Tub, arcs


@njit(cache=True)
def arcs_of(body, gx, gy, gth):  # pragma: no cover - compiled
    """The arcs of consistent multipliers, one per (start control, goal control) pair."""
    tw = body.tw
    cb = body.cb
    m = tw.shape[0]
    xg = np.empty((m, 3))
    goal_twists(tw, gx, gy, gth, xg)
    cgt = math.cos(gth)
    sgt = math.sin(gth)
    rg = np.zeros((m, 2))
    for j in range(m):
        rg[j, 0] = gx + cgt * cb[j, 0] - sgt * cb[j, 1]
        rg[j, 1] = gy + sgt * cb[j, 0] + cgt * cb[j, 1]
    basis = np.empty((2, 3))
    b = np.empty((m * m, 2, 3))
    lo = np.empty(m * m)
    hi = np.empty(m * m)
    ii = np.empty(m * m, np.int64)
    jj = np.empty(m * m, np.int64)
    na = 0
    for i in range(m):
        for j in range(m):
            ok, a0, a1 = arc(tw, xg, i, j, basis)
            if not ok:
                continue
            for r in range(2):  # element-wise: an array store compiles shape-error code
                for cc in range(3):
                    b[na, r, cc] = basis[r, cc]
            lo[na] = a0
            hi[na] = a1
            ii[na] = i
            jj[na] = j
            na += 1
    return Arcs(
        basis=b[:na], lo=lo[:na], hi=hi[:na], i=ii[:na], j=jj[:na],
        sp=np.empty((na, 16)), nsp=np.zeros(na, np.int64), rg=rg, xg=xg,
    )  # fmt: skip


@internal
def singular_stage(body, arcs, gx, gy, gth, Tub, maxev, nseg_max, store, ncand):  # pragma: no cover
    """Singular multipliers on every arc: a first pass with the free arc at the first
    encounter only (cheap; usually finds the optimum and lowers the bound), then the full
    depth. Records each arc's singular multipliers in ``arcs.sp`` for the regular scan."""
    tw = body.tw
    classes = body.classes
    pts = np.empty(16)
    SMAX = 512
    S_f = np.empty((SMAX, 6))
    S_i = np.empty((SMAX, 5), np.int64)
    S_su = np.empty((SMAX, MAXSEG + 4), np.int64)
    S_sf = np.empty((SMAX, MAXSEG + 4, 5))
    na = arcs.i.shape[0]
    for depth in (1, maxev):
        if depth <= 1 and maxev <= 1 and depth != maxev:
            continue
        for q in range(na):
            i = arcs.i[q]
            j = arcs.j[q]
            for cl in range(classes.shape[0]):
                sigma = classes[cl]
                npt = singular_points(
                    arcs.basis[q], arcs.lo[q], arcs.hi[q], i, j, tw, arcs.xg, gth, sigma, pts
                )
                if depth == maxev:
                    for r in range(npt):
                        if arcs.nsp[q] < arcs.sp.shape[1]:
                            arcs.sp[q, arcs.nsp[q]] = pts[r]
                            arcs.nsp[q] += 1
                for r in range(npt):
                    psi = pts[r]
                    cp = math.cos(psi)
                    sp = math.sin(psi)
                    k1 = cp * arcs.basis[q, 0, 0] + sp * arcs.basis[q, 1, 0]
                    k2 = cp * arcs.basis[q, 0, 1] + sp * arcs.basis[q, 1, 1]
                    c = cp * arcs.basis[q, 0, 2] + sp * arcs.basis[q, 1, 2]
                    H = k1 * tw[i, 0] + k2 * tw[i, 1] + c * tw[i, 2]
                    ncand, Tub = singular_family(
                        k1, k2, c, H, i, j, sigma, tw, body.cb, body.rot, body.speed, gx, gy,
                        gth, arcs.rg[j, 0], arcs.rg[j, 1], Tub, depth, nseg_max, store.cw,
                        store.cd, store.cn, store.cmu, store.cT, store.cfam, ncand,
                        store.counters, S_f, S_i, S_su, S_sf,
                    )  # fmt: skip
        if maxev <= 1:
            break
    return ncand, Tub


@njit(cache=True)
def regular_stage(
    body, arcs, gx, gy, gth, Tub, dpsi, maxdepth, nseg_max, store, ncand
):  # pragma: no cover - compiled
    """The regular scan of every arc (:func:`.regular.scan_arc`); returns ``(ncand, Tub)``."""
    m = body.tw.shape[0]
    skip0 = np.zeros(m, np.bool_)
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
    for q in range(arcs.i.shape[0]):
        j = arcs.j[q]
        ncand, Tub = scan_arc(
            arcs.basis[q], arcs.lo[q], arcs.hi[q], arcs.i[q], j, body.tw, body.cb, body.rot,
            skip0, gx, gy, gth, arcs.rg[j, 0], arcs.rg[j, 1], Tub, dpsi, maxdepth,
            min(nseg_max, MAXSEG), store.cw, store.cd, store.cn, store.cmu, store.cT,
            store.cfam, ncand, store.counters, P_psi, P_nv, P_e, P_t0, P_def, P_h, P_k, SA, SB,
            SD, arcs.sp[q], arcs.nsp[q],
        )  # fmt: skip
    return ncand, Tub


@njit(cache=True)
def finish(body, gx, gy, gth, store, ncand, rel, out_ok, out_res, out_marg):  # pragma: no cover
    """Polish (Newton) and check (maximum condition) every candidate within ``rel`` of the
    best length; results in place, lengths updated in ``store.cT``."""
    tw = body.tw
    cb = body.cb
    rot = body.rot
    cw = store.cw
    cd = store.cd
    cn = store.cn
    cmu = store.cmu
    cT = store.cT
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
        res = polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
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
            res = polish(tw, word, dur, n, mu, gx, gy, gth, np.int64(30))
        marg, lag = margin(tw, cb, rot, word, dur, n, mu)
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
        out_ok[q] = endpoint_ok(tw, word, dur, n, gx, gy, gth)
