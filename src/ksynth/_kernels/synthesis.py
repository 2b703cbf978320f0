"""Compiled kernels of the synthesis maps (numba, loaded on first use)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import dubins as _dk
from . import reeds_shepp as _rk
from .geometry import flow_cs

MAX_ROWS = 8  # segments per path handled by batch_multipliers
NAN = math.nan
INF = math.inf


@njit(cache=True, inline="always")
def _det3(a00, a01, a02, a10, a11, a12, a20, a21, a22):  # pragma: no cover - compiled
    return (
        a00 * (a11 * a22 - a12 * a21)
        - a01 * (a10 * a22 - a12 * a20)
        + a02 * (a10 * a21 - a11 * a20)
    )


@njit(cache=True, parallel=True, nogil=True)
def batch_multipliers(start, controls, durations, twists, mu, residual):  # pragma: no cover
    """``A μ = 1`` per path, rows = spatial twists of the active segments (references §2.3).

    Exactly three active rows: Cramer on ``A``. More: normal equations ``AᵀA μ = Aᵀ1``.
    Fewer, or a singular system (relative determinant below 1e-12), or more than
    ``MAX_ROWS`` active segments: NaN. Poses advance by the shared exact flow step
    (:func:`ksynth._kernels.geometry.flow_cs`).
    """
    n = controls.shape[0]
    chunks = 64  # buffers are allocated per chunk, not per path
    size = (n + chunks - 1) // chunks
    for ci in prange(chunks):
        rows = np.empty((MAX_ROWS, 3))
        g = np.empty((3, 3))
        hv = np.empty(3)
        for i in range(ci * size, min(n, (ci + 1) * size)):
            _one(start[i], controls[i], durations[i], twists, mu[i], residual, i, rows, g, hv)


@njit(cache=True, parallel=True, nogil=True)
def closed_form_cells(
    starts, lens, segs, table, twists, tie_tol, word, best, rep, tied, mu
):  # pragma: no cover - compiled
    """Representative word, length, segments, tie mask and multipliers of grid cells.

    The reductions of a closed-form slice in one pass per cell (no ``(n, W, K)``
    temporaries): ``best = min_w lens``; word ``w`` is tied when
    ``lens[w] <= best + tie_tol (1 + best)`` (the map tie rule); the representative is
    the first tied word; its signed segments ``segs[w]`` map to control indices through
    ``table[w, slot, segment > 0]`` (zero segments unused) and give the multipliers by
    :func:`batch_multipliers`' ``A μ = 1`` from the world start ``starts[i]``.

    ``starts (n, 3)``, ``lens (n, W)``, ``segs (n, W, K)`` (times, signed), ``table
    (W, K, 2)`` int; outputs ``word (n,)`` int16, ``best (n,)``, ``rep (n, K)``, ``tied
    (n, W)`` bool, ``mu (n, 3)``.
    """
    n, nw = lens.shape
    k = segs.shape[2]
    chunks = 64
    size = (n + chunks - 1) // chunks
    for ci in prange(chunks):
        rows = np.empty((MAX_ROWS, 3))
        g = np.empty((3, 3))
        hv = np.empty(3)
        ctrl = np.empty(k, dtype=np.intp)
        dur = np.empty(k)
        res = np.empty(1)
        for i in range(ci * size, min(n, (ci + 1) * size)):
            b = lens[i, 0]
            for w in range(1, nw):
                if lens[i, w] < b:
                    b = lens[i, w]
            best[i] = b
            lim = b + tie_tol * (1.0 + b)
            r = -1
            for w in range(nw):
                t = lens[i, w] <= lim
                tied[i, w] = t
                if t and r < 0:
                    r = w
            word[i] = r
            for j in range(k):
                s = segs[i, r, j] if r >= 0 else 0.0
                rep[i, j] = s
                if s == 0.0:
                    ctrl[j] = -1
                    dur[j] = 0.0
                else:
                    ctrl[j] = table[r, j, 1 if s > 0.0 else 0]
                    dur[j] = abs(s)
            _one(starts[i], ctrl, dur, twists, mu[i], res, 0, rows, g, hv)


@njit(cache=True)
def _one(start, controls, durations, twists, mu, residual, i, rows, g, hv):  # pragma: no cover
    """One path of :func:`batch_multipliers`: ``start (3,)``, ``controls (K,)``,
    ``durations (K,)``; writes ``mu (3,)`` and ``residual[i]``; caller-owned buffers."""
    m = _one_at(start[0], start[1], math.cos(start[2]), math.sin(start[2]), controls,
                durations, twists, hv, mu, rows, g)  # fmt: skip
    residual[i] = np.nan
    if m < 0:
        return
    res = 0.0
    for r in range(m):
        e = abs(rows[r, 0] * mu[0] + rows[r, 1] * mu[1] + rows[r, 2] * mu[2] - 1.0)
        res = max(res, e)
    residual[i] = res


# Fused closed-form cells: every word's length and segments computed cell by cell and
# reduced at once (no (n, W) / (n, W, K) arrays). The arithmetic is that of the batch
# kernels (``_kernels.dubins.batch_kernel`` in ALL_WORDS mode, ``_kernels.reeds_shepp``
# ``_all_rows``), the division by the speed of ``ClosedForm.lengths_segments`` and the
# reduction and multipliers of :func:`closed_form_cells`, operation for operation, so the
# results are the same bits.


@njit(cache=True, inline="always")
def _mu3(x, y, ch, sh, ctrl, dur, twists):  # pragma: no cover - compiled
    """:func:`_one` for a path of three slots, rows in registers: ``(μ1, μ2, μ3)``."""
    m = 0
    r00 = r01 = r02 = r10 = r11 = r12 = r20 = r21 = r22 = 0.0
    for j in range(3):
        c = ctrl[j]
        if c < 0:
            continue
        t = dur[j]
        vx, vy, w = twists[c, 0], twists[c, 1], twists[c, 2]
        if t > 0:
            a = ch * vx - sh * vy + w * y
            b = sh * vx + ch * vy - w * x
            if m == 0:
                r00, r01, r02 = a, b, w
            elif m == 1:
                r10, r11, r12 = a, b, w
            else:
                r20, r21, r22 = a, b, w
            m += 1
        x, y, ch, sh = flow_cs(x, y, ch, sh, vx, vy, w, t)
    if m < 3:
        return NAN, NAN, NAN
    d = _det3(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    scale = 1.0
    scale *= math.sqrt(r00**2 + r01**2 + r02**2)
    scale *= math.sqrt(r10**2 + r11**2 + r12**2)
    scale *= math.sqrt(r20**2 + r21**2 + r22**2)
    if not abs(d) > 1e-12 * scale:
        return NAN, NAN, NAN
    return (
        _det3(1.0, r01, r02, 1.0, r11, r12, 1.0, r21, r22) / d,
        _det3(r00, 1.0, r02, r10, 1.0, r12, r20, 1.0, r22) / d,
        _det3(r00, r01, 1.0, r10, r11, 1.0, r20, r21, 1.0) / d,
    )


@njit(cache=True, inline="always")
def _cell(
    i, cl, cs, table, twists, tie_tol, x, y, ch, sh, word, best, rep, tied, k1, k2, c,
    ctrl, dur, rows, g, hv, res,
):  # fmt: skip  # pragma: no cover - compiled
    """The reduction of :func:`closed_form_cells` for cell ``i`` from its word lengths
    ``cl (W,)`` and segments ``cs (W, K)``; world start ``(x, y)``, heading ``(ch, sh)``."""
    nw = cl.shape[0]
    k = cs.shape[1]
    b = cl[0]
    for w in range(1, nw):
        if cl[w] < b:
            b = cl[w]
    best[i] = b
    lim = b + tie_tol * (1.0 + b)
    r = -1
    for w in range(nw):
        t = cl[w] <= lim
        tied[i, w] = t
        if t and r < 0:
            r = w
    word[i] = r
    for j in range(k):
        s = cs[r, j] if r >= 0 else 0.0
        rep[i, j] = s
        if s == 0.0:
            ctrl[j] = -1
            dur[j] = 0.0
        else:
            ctrl[j] = table[r, j, 1 if s > 0.0 else 0]
            dur[j] = abs(s)
    if k == 3:
        m0, m1, m2 = _mu3(x, y, ch, sh, ctrl, dur, twists)
        k1[i], k2[i], c[i] = m0, m1, m2
    else:
        _one_at(x, y, ch, sh, ctrl, dur, twists, hv, res, rows, g)
        k1[i], k2[i], c[i] = res[0], res[1], res[2]


@njit(cache=True, inline="always")
def _one_at(x, y, ch, sh, controls, durations, twists, out, res, rows, g):  # pragma: no cover
    """``A μ = 1`` of one path from a start given as ``(x, y)`` and ``(cos θ, sin θ)``:
    ``res[:3]`` gets ``μ`` (NaN where it is not determined; ``out (3,)`` is scratch) and
    ``rows[:m]`` the active rows; returns ``m``, or -1 where ``μ`` is NaN."""
    k = controls.shape[0]
    m = 0
    for j in range(k):
        cj = controls[j]
        if cj < 0:
            continue
        t = durations[j]
        vx, vy, w = twists[cj, 0], twists[cj, 1], twists[cj, 2]
        if t > 0:
            if m < MAX_ROWS:
                rows[m, 0] = ch * vx - sh * vy + w * y
                rows[m, 1] = sh * vx + ch * vy - w * x
                rows[m, 2] = w
            m += 1
        x, y, ch, sh = flow_cs(x, y, ch, sh, vx, vy, w, t)
    res[0] = res[1] = res[2] = NAN
    if m < 3 or m > MAX_ROWS:
        return -1
    if m == 3:
        d = _det3(rows[0, 0], rows[0, 1], rows[0, 2], rows[1, 0], rows[1, 1], rows[1, 2],
                  rows[2, 0], rows[2, 1], rows[2, 2])  # fmt: skip
        scale = 1.0
        for r in range(3):
            scale *= math.sqrt(rows[r, 0] ** 2 + rows[r, 1] ** 2 + rows[r, 2] ** 2)
        if not abs(d) > 1e-12 * scale:
            return -1
        res[0] = _det3(1.0, rows[0, 1], rows[0, 2], 1.0, rows[1, 1], rows[1, 2],
                          1.0, rows[2, 1], rows[2, 2]) / d  # fmt: skip
        res[1] = _det3(rows[0, 0], 1.0, rows[0, 2], rows[1, 0], 1.0, rows[1, 2],
                          rows[2, 0], 1.0, rows[2, 2]) / d  # fmt: skip
        res[2] = _det3(rows[0, 0], rows[0, 1], 1.0, rows[1, 0], rows[1, 1], 1.0,
                          rows[2, 0], rows[2, 1], 1.0) / d  # fmt: skip
        return m
    g[:] = 0.0
    out[:] = 0.0
    for r in range(m):
        for p in range(3):
            out[p] += rows[r, p]
            for q in range(3):
                g[p, q] += rows[r, p] * rows[r, q]
    hv = out
    d = _det3(g[0, 0], g[0, 1], g[0, 2], g[1, 0], g[1, 1], g[1, 2], g[2, 0], g[2, 1], g[2, 2])
    if not abs(d) > 1e-12 * g[0, 0] * g[1, 1] * g[2, 2]:
        return -1
    res[0] = _det3(hv[0], g[0, 1], g[0, 2], hv[1], g[1, 1], g[1, 2], hv[2], g[2, 1], g[2, 2]) / d
    res[1] = _det3(g[0, 0], hv[0], g[0, 2], g[1, 0], hv[1], g[1, 2], g[2, 0], hv[2], g[2, 2]) / d
    res[2] = _det3(g[0, 0], g[0, 1], hv[0], g[1, 0], g[1, 1], hv[1], g[2, 0], g[2, 1], hv[2]) / d
    return m


@njit(cache=True, error_model="numpy", nogil=True)
def dubins_cells(
    ref, world, radius, speed, table, twists, tie_tol, word, best, rep, tied, k1, k2, c
):  # pragma: no cover - compiled
    """:func:`closed_form_cells` of a Dubins slice with the word lengths computed inside.

    ``ref (n, 3)``: the starts seen by the reference point (headings reduced, goal the
    origin), turning radius ``radius``; lengths and segments are divided by ``speed``
    (skipped at 1, as ``ClosedForm.lengths_segments``). ``world (n, 3)``: the user's starts
    for the multipliers. Outputs as :func:`closed_form_cells`, the multipliers as ``k1,
    k2, c (n,)``. Returns the number of queries out of the representable range (their
    outputs are not defined; the caller raises).
    """
    n = ref.shape[0]
    nb = _dk._BLOCK
    buf = np.empty((3, nb))
    res = np.empty((24, nb))
    cl = np.empty(6)
    cs = np.empty((6, 3))
    ctrl = np.empty(3, dtype=np.intp)
    dur = np.empty(3)
    rows = np.empty((MAX_ROWS, 3))
    g = np.empty((3, 3))
    hv = np.empty(3)
    mres = np.empty(3)
    div = speed != 1.0
    r = radius
    nbad = 0
    th_last = NAN
    ch = sh = 0.0
    for b0 in range(0, n, nb):
        m = min(nb, n - b0)
        for j in range(m):
            buf[0, j] = ref[b0 + j, 0]
            buf[1, j] = ref[b0 + j, 1]
            buf[2, j] = ref[b0 + j, 2]
        x0, y0, t0 = buf[0], buf[1], buf[2]
        for j in range(m):
            x, y, th, e, ax, nz = _dk._local(x0[j], y0[j], t0[j], 0.0, 0.0, 0.0, r)
            sg, ln, scale = _dk._words(x, y, th, e, ax)
            ok = _dk._in_range(ax, nz, scale, r)
            nbad += np.int64(not ok)
            for w in range(6):
                fin = ln[w] < INF
                res[w, j] = ln[w] * r if ok else NAN
                for q in range(3):
                    res[6 + 3 * w + q, j] = (sg[3 * w + q] * r if fin else 0.0) if ok else NAN
        for j in range(m):
            i = b0 + j
            for w in range(6):
                cl[w] = res[w, j] / speed if div else res[w, j]
                for q in range(3):
                    v = res[6 + 3 * w + q, j]
                    cs[w, q] = v / speed if div else v
            th = world[i, 2]
            if th != th_last:
                ch, sh = math.cos(th), math.sin(th)
                th_last = th
            _cell(i, cl, cs, table, twists, tie_tol, world[i, 0], world[i, 1], ch, sh,
                  word, best, rep, tied, k1, k2, c, ctrl, dur, rows, g, hv, mres)  # fmt: skip
    return nbad


@njit(cache=True, nogil=True)
def reeds_shepp_cells(
    ref, world, radius, speed, table, twists, tie_tol, word, best, rep, tied, k1, k2, c
):  # pragma: no cover - compiled
    """:func:`dubins_cells` for a Reeds–Shepp slice (48 words, 5 slots). Returns the
    number of cells whose first word's length is NaN (the batch route's error count)."""
    n = ref.shape[0]
    nw, ns = _rk.NWORDS, _rk.NSEG
    lens = np.empty(nw)
    segs = np.zeros((nw, ns))
    cl = np.empty(nw)
    cs = np.empty((nw, ns))
    ctrl = np.empty(ns, dtype=np.intp)
    dur = np.empty(ns)
    rows = np.empty((MAX_ROWS, 3))
    g = np.empty((3, 3))
    hv = np.empty(3)
    mres = np.empty(3)
    div = speed != 1.0
    r = radius
    nbad = 0
    th_last = NAN
    ch = sh = 0.0
    for i in range(n):
        x, y, p, e, ax, nz = _rk._normalise(ref[i, 0], ref[i, 1], ref[i, 2], 0.0, 0.0, 0.0, r)
        segs[:, :] = 0.0
        _rk._solve(x, y, p, e, ax, lens, segs, False)
        f = r if _rk._in_range(x, y, p, ax, nz, r) else NAN
        for w in range(nw):
            v = f * lens[w]
            cl[w] = v / speed if div else v
            for q in range(ns):
                v = f * segs[w, q]
                cs[w, q] = v / speed if div else v
        nbad += np.int64(np.isnan(f * lens[0]))
        th = world[i, 2]
        if th != th_last:
            ch, sh = math.cos(th), math.sin(th)
            th_last = th
        _cell(i, cl, cs, table, twists, tie_tol, world[i, 0], world[i, 1], ch, sh,
              word, best, rep, tied, k1, k2, c, ctrl, dur, rows, g, hv, mres)  # fmt: skip
    return nbad
