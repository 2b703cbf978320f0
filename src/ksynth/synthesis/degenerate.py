"""Degenerate points relocated on the vanishing segment's duration, which crosses zero linearly.

On a degenerate curve the length gap is flat, so its bisection stops about ``1e-5``
short; :func:`refine_degenerate` moves each such point to where the vanishing segment's
duration crosses zero (see :mod:`ksynth.synthesis.curves`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .crossings import Crossings, LengthsSegments

Array = NDArray[np.float64]

__all__ = ["refine_degenerate"]


#: Starts evaluated at once by :func:`refine_degenerate` (bounds its temporaries).
EVAL_BLOCK = 4096

#: ``root(word (n,), segments (n, K), length (n,), slot (n,)) -> h (n,)``: the vanishing
#: segment's root function (its duration where the word exists and the segment has not
#: wrapped past half a turn, else -1).
SegmentRoot = Callable[[NDArray[np.intp], Array, Array, NDArray[np.intp]], Array]
#: ``slot_count(word (n,)) -> (n,)``: how many segment slots each word uses.
SlotCount = Callable[[NDArray[np.intp]], NDArray[np.intp]]


def refine_degenerate(
    cr: Crossings,
    lengths_segments: LengthsSegments,
    theta: float,
    root: SegmentRoot,
    slot_count: SlotCount,
    samples: int = 16,
) -> Crossings:
    """Relocate degenerate crossings on the vanishing segment itself.

    On a degenerate curve the two sides' lengths agree to third order or so, so the
    bisection of :func:`locate_edges` on their difference stops where the difference drowns
    in rounding: about ``1e-5`` from the curve. The vanishing segment's duration crosses
    zero linearly there. For each degenerate crossing the segment (of either side's word)
    shortest at the located point is followed along its grid edge: ``samples + 1`` points
    and the located one bracket its root (the word existing with the segment ``>= 0`` on
    one side, not on the other), 60 halvings locate it, and the point is moved to the end
    of the bracket where the segment exists. The move is kept only if it makes the
    segment shorter and the two sides still have equal lengths (``1e-9 (1 + T)``).
    """
    idx = np.flatnonzero(cr.kind == 2)
    if not len(idx):
        return cr
    n = len(idx)
    a0, a1 = cr.a0[idx], cr.a1[idx]
    d = a1 - a0
    dd = np.einsum("ij,ij->i", d, d)
    t0 = np.einsum("ij,ij->i", cr.points[idx] - a0, d) / np.where(dd > 0, dd, 1.0)
    rows = np.arange(n)

    width = [0]  # the number of words, known from the first evaluation

    def evaluate(t: Array, r: NDArray[np.intp], *need: NDArray[np.intp]) -> tuple[Array, Array]:
        """Lengths and segments at ``t`` along edges ``r``: all words, or, once their number
        is known, the words ``need`` at least (one array of word indices per word wanted
        at each point)."""
        p = a0[r] + t[:, None] * d[r]
        st = np.concatenate([p, np.full((len(r), 1), theta)], axis=1)
        if not width[0]:
            out = lengths_segments(st)
            width[0] = out[0].shape[-1]
            return out
        mask = np.zeros((len(st), width[0]), dtype=bool)
        for w in need:
            mask[np.arange(len(st)), w] = True
        if len(st) <= EVAL_BLOCK:
            return lengths_segments(st, mask)
        parts = [
            lengths_segments(st[i : i + EVAL_BLOCK], mask[i : i + EVAL_BLOCK])
            for i in range(0, len(st), EVAL_BLOCK)
        ]
        return np.concatenate([q[0] for q in parts]), np.concatenate([q[1] for q in parts])

    _, segs = evaluate(t0, rows, cr.word_a[idx], cr.word_b[idx])
    # the vanishing segment: the shortest used slot of the two side words at the point
    words = np.stack([cr.word_a[idx], cr.word_b[idx]], axis=1)  # (n, 2)
    best_v = np.full(n, np.inf)
    w_star = words[:, 0].copy()
    k_star = np.zeros(n, dtype=np.intp)
    for side in range(2):
        w = words[:, side]
        used = np.arange(segs.shape[-1])[None, :] < slot_count(w)[:, None]
        v = np.where(used, np.abs(segs[rows, w]), np.inf)
        k = np.argmin(v, axis=1)
        better = v[rows, k] < best_v
        best_v = np.where(better, v[rows, k], best_v)
        w_star = np.where(better, w, w_star)
        k_star = np.where(better, k, k_star)
    # sample the root function along each edge and take the sign change nearest t0
    # (in blocks: only the chosen word's length and segments are kept)
    ts = np.sort(
        np.concatenate([np.tile(np.linspace(0, 1, samples + 1), (n, 1)), t0[:, None]], 1), 1
    )
    m = ts.shape[1]
    rr = np.repeat(rows, m)
    tf = ts.reshape(-1)
    wz, kz = np.repeat(w_star, m), np.repeat(k_star, m)
    hf = np.empty(len(rr))
    for i in range(0, len(rr), EVAL_BLOCK):
        b = slice(i, i + EVAL_BLOCK)
        lz, sz = evaluate(tf[b], rr[b], wz[b])
        q = np.arange(len(lz))
        hf[b] = root(wz[b], sz[q, wz[b]], lz[q, wz[b]], kz[b])
    h = hf.reshape(n, m)
    change = (h[:, :-1] >= 0) != (h[:, 1:] >= 0)
    mid = 0.5 * (ts[:, :-1] + ts[:, 1:])
    dist = np.where(change, np.abs(mid - t0[:, None]), np.inf)
    pick = np.argmin(dist, axis=1)
    has = np.isfinite(dist[rows, pick])
    lo, hi = ts[rows, pick], ts[rows, pick + 1]
    pos_lo = h[rows, pick] >= 0  # which end has the segment
    sel = np.flatnonzero(has)
    if not len(sel):
        return cr
    lo, hi, pos_lo = lo[sel], hi[sel], pos_lo[sel]
    for _ in range(60):
        mid1 = 0.5 * (lo + hi)
        ws, ks = w_star[sel], k_star[sel]
        lm, sm = evaluate(mid1, sel, ws)
        r = np.arange(len(sel))
        pos = root(ws, sm[r, ws], lm[r, ws], ks) >= 0
        go_lo = pos == pos_lo  # mid is on lo's side
        lo = np.where(go_lo, mid1, lo)
        hi = np.where(go_lo, hi, mid1)
    t_new = np.where(pos_lo, lo, hi)
    ws, ks = w_star[sel], k_star[sel]
    ln, sn = evaluate(t_new, sel, ws, cr.word_a[idx[sel]], cr.word_b[idx[sel]])
    r = np.arange(len(sel))
    v_new = np.abs(sn[r, ws, ks])
    exists = np.isfinite(ln[r, ws])
    side_a = ln[r, cr.word_a[idx[sel]]]
    side_b = ln[r, cr.word_b[idx[sel]]]
    with np.errstate(invalid="ignore"):
        equal = np.abs(side_a - side_b) <= 1e-9 * (1.0 + np.minimum(side_a, side_b))
    keep = exists & equal & (v_new < best_v[sel])
    pts = cr.points.copy()
    target = idx[sel][keep]
    pts[target] = a0[sel][keep] + t_new[keep, None] * d[sel][keep]
    return Crossings(pts, cr.kind, cr.side_a, cr.side_b, cr.word_a, cr.word_b, cr.squares,
                     cr.a0, cr.a1)  # fmt: skip
