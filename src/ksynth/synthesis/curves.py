"""Switching curves of a synthesis slice: located by root finding, typed, traced.

Three kinds of boundary (references §5.1):

``cut``
    Two different optimal paths have equal length; the value is continuous with a kink.
    The tangent is perpendicular to ``k_a - k_b`` because ``∇_p T = -k`` on each side
    (references §2.9). Traced by a predictor along that tangent and a Newton corrector on
    ``L_a - L_b = 0``.
``jump``
    The optimal length is discontinuous: the optimal word on one side stops existing (its
    circles become tangent, a segment reaches a bound). Dubins has these; Reeds–Shepp does
    not.
``degenerate``
    The value is continuous and the optimal paths of both sides converge to the *same*
    path on the curve: a segment shrinks to zero length (for example the Dubins ``S`` ray
    on the negative x axis, where ``RSL`` and ``LSR`` both become ``S``). This widens the
    seed paper's "same word, a segment passes through zero" to the case where the two
    sides' words differ only by the vanishing segment.

Points are located on every grid edge whose end labels differ, by bisection on the sign of
``min_{w∈A} L_w - min_{w∈B} L_w`` (the two sides' word sets ``A`` and ``B``), 52 halvings, so
to about ``1e-15`` of the grid step where that difference crosses zero linearly (cut and
jump curves); lengths are the exact closed forms. On a degenerate curve the difference is
flat (it vanishes to third order or so) and that bisection stops about ``1e-5`` short, so
degenerate points are then located on the vanishing segment's duration, which crosses
zero linearly (:func:`refine_degenerate`): the segment is ``<= 1e-8`` at every point.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ..tolerances import MAP_TIE_TOL

Array = NDArray[np.float64]

__all__ = ["JUMP_RTOL", "SwitchingCurve"]

#: A boundary is a ``jump`` when the optimal length changes by more than
#: ``JUMP_RTOL (1 + T)`` across the located point.
JUMP_RTOL = 1e-7
KINDS = ("cut", "jump", "degenerate")


@dataclass(frozen=True, eq=False)
class SwitchingCurve:
    """A switching curve on a synthesis slice.

    Attributes
    ----------
    kind : {"cut", "jump", "degenerate"}
        See the module docstring.
    sides : tuple of two frozensets of str
        The optimal word, or tie class, on each side.
    points : ndarray, shape (N, 2)
        Points of the curve in order, each located to <= 1e-8 (bisection or Newton on the
        exact lengths; degenerate points by bisection on the vanishing segment, whose
        duration there is <= 1e-8).
    tangents : ndarray, shape (N, 2)
        Unit tangents: perpendicular to ``k_a - k_b`` for a cut curve (by a numerical
        gradient of ``L_a - L_b`` where the multipliers are not unique), finite differences
        of ``points`` otherwise or where that fails. Never NaN: a point without a defined
        tangent (a one-point curve that is not a cut) has ``(0, 0)`` and
        ``tangent_known`` False.
    traced : bool
        True when the points come from predictor–corrector tracing (cut curves), False
        when they are the grid-edge crossings.
    tangent_known : ndarray of bool, shape (N,)
        Which rows of ``tangents`` are defined. Derived from ``tangents`` (finite, nonzero)
        when not given.
    """

    kind: str
    sides: tuple[frozenset[str], frozenset[str]]
    points: Array = field(repr=False)
    tangents: Array = field(repr=False)
    traced: bool = False
    tangent_known: NDArray[np.bool_] = field(
        default_factory=lambda: np.zeros(0, dtype=bool), repr=False
    )

    def __post_init__(self) -> None:
        t = np.asarray(self.tangents, dtype=float).reshape(-1, 2)
        known = np.asarray(self.tangent_known, dtype=bool)
        if known.shape != (len(t),):
            known = np.all(np.isfinite(t), axis=1) & np.any(t != 0, axis=1)
        known = known & np.all(np.isfinite(t), axis=1)
        object.__setattr__(self, "tangents", np.where(known[:, None], t, 0.0))
        object.__setattr__(self, "tangent_known", known)

    def __repr__(self) -> str:
        a, b = ("=".join(sorted(s)) for s in self.sides)
        return f"SwitchingCurve({self.kind!r}, {a} | {b}, {len(self.points)} points)"


# ----------------------------------------------------------------------------------------
# Locating crossings on grid edges


@dataclass
class Crossings:
    """Located crossings of grid edges (internal)."""

    points: Array  # (n, 2)
    kind: NDArray[np.int8]  # index into KINDS, -1 unresolved
    side_a: NDArray[np.uint64]  # word bitmask of the tie class on the first node's side
    side_b: NDArray[np.uint64]
    word_a: NDArray[np.intp]  # best word of each side at the point
    word_b: NDArray[np.intp]
    squares: NDArray[np.intp]  # (n, 2): flat indices of the two grid squares sharing the edge
    a0: Array = field(default_factory=lambda: np.zeros((0, 2)))  # (n, 2): the edge located on
    a1: Array = field(default_factory=lambda: np.zeros((0, 2)))


class LengthsSegments(Protocol):
    """``lengths_segments(starts (n, 3), words (n, W) | None) -> (lengths (n, W), segments
    (n, W, K))``: every word's length and segments at each start. ``words``, if given,
    marks the words a caller needs at each start; an oracle may leave the others ``inf``
    (the continuation oracle then does not polish them) or compute them anyway (the closed
    forms). ``certified (n, W)`` marks words known to exist, certified, on both sides of
    the start: an oracle may then skip their exact certificate."""

    def __call__(
        self,
        starts: Array,
        words: NDArray[np.bool_] | None = None,
        certified: NDArray[np.bool_] | None = None,
    ) -> tuple[Array, Array]: ...


SamePath = Callable[[NDArray[np.intp], Array, NDArray[np.intp], Array], NDArray[np.bool_]]


def _bits(mask: NDArray[np.bool_]) -> NDArray[np.uint64]:
    w = np.arange(mask.shape[-1], dtype=np.uint64)
    return (mask.astype(np.uint64) << w).sum(axis=-1, dtype=np.uint64)


def tied(lens: Array) -> NDArray[np.bool_]:
    """Words within the tie tolerance of the optimum, ``(..., W)``."""
    best = lens.min(axis=-1, keepdims=True)
    return lens <= best + MAP_TIE_TOL * (1.0 + best)


def boundary_labels(tie: NDArray[np.intp], codes: NDArray[np.uint64]) -> NDArray[np.intp]:
    """Node labels for locating boundaries.

    A node whose tie class strictly contains a 4-neighbour's class lies on a measure-zero
    tie set (a curve sampled exactly, such as a grid node on a circle); it takes that
    neighbour's class (left, right, below, above first), so the curve is located between
    the two regions it separates.
    """
    code = codes[tie]
    out = tie.copy()
    done = np.zeros(tie.shape, dtype=bool)
    pad = np.pad(code, 1, constant_values=0)
    padt = np.pad(tie, 1, constant_values=-1)
    ny, nx = tie.shape
    for dj, di in ((0, -1), (0, 1), (-1, 0), (1, 0)):
        nb = pad[1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx]
        nbt = padt[1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx]
        sub = (nbt >= 0) & (nb != code) & ((nb & code) == nb) & ~done
        out[sub] = nbt[sub]
        done |= sub
    return out


def locate(
    lengths_segments: LengthsSegments,
    theta: float,
    x: Array,
    y: Array,
    tie: NDArray[np.intp],
    classes: list[NDArray[np.bool_]],
    same_path: SamePath,
) -> Crossings:
    """Locate and type every boundary crossing of the node grid.

    ``classes[j]`` is the boolean word mask of tie class ``j``; ``tie (ny, nx)`` the class
    of each node. ``same_path(wa, sa, wb, sb)`` says whether word ``wa`` with segments
    ``sa`` and word ``wb`` with ``sb`` are the same path once vanishing segments are
    dropped.
    """
    ny, nx = tie.shape
    masks = np.array(classes)  # (n_classes, W)
    p0, p1, ia, ib, sq = [], [], [], [], []
    jj, ii = np.nonzero(tie[:, :-1] != tie[:, 1:])  # horizontal edges (j, i)-(j, i+1)
    p0.append(np.stack([x[ii], y[jj]], -1))
    p1.append(np.stack([x[ii + 1], y[jj]], -1))
    ia.append(tie[jj, ii])
    ib.append(tie[jj, ii + 1])
    # squares are indexed by their lower-left node (j, i) in a (ny-1, nx-1) array; -1 = none
    below = np.where(jj > 0, (jj - 1) * (nx - 1) + ii, -1)
    above = np.where(jj < ny - 1, jj * (nx - 1) + ii, -1)
    sq.append(np.stack([below, above], -1))
    jj, ii = np.nonzero(tie[:-1, :] != tie[1:, :])  # vertical edges (j, i)-(j+1, i)
    p0.append(np.stack([x[ii], y[jj]], -1))
    p1.append(np.stack([x[ii], y[jj + 1]], -1))
    ia.append(tie[jj, ii])
    ib.append(tie[jj + 1, ii])
    left = np.where(ii > 0, jj * (nx - 1) + ii - 1, -1)
    right = np.where(ii < nx - 1, jj * (nx - 1) + ii, -1)
    sq.append(np.stack([left, right], -1))
    ca, cb = np.concatenate(ia), np.concatenate(ib)
    return locate_edges(
        lengths_segments, theta, np.concatenate(p0), np.concatenate(p1),
        masks[ca], masks[cb], np.concatenate(sq), same_path,
    )  # fmt: skip


def locate_edges(
    lengths_segments: LengthsSegments,
    theta: float,
    a0: Array,
    a1: Array,
    ma: NDArray[np.bool_],
    mb: NDArray[np.bool_],
    squares: NDArray[np.intp],
    same_path: SamePath,
    refine: int = 16,
    depth: int = 2,
) -> Crossings:
    """Locate the change of label along edges ``a0 → a1`` whose end labels are ``ma``, ``mb``.

    Bisection (52 halvings) on the sign of ``min_{A∖B} L - min_{B∖A} L``. A crossing is
    *resolved* when the two side words are optimal on their sides of the point; then it is
    a ``jump`` if the optimal length changes by more than ``JUMP_RTOL (1 + T)`` between
    probes ``1e-10`` of the edge on either side, and by at least half as much as between
    probes ``1e-6`` away (a vanishing segment makes the length vary like a square root,
    steeply but continuously), ``degenerate`` if the two sides' paths are the same path there, and ``cut``
    otherwise. An unresolved edge (two boundaries inside it) is sampled at ``refine + 1``
    points and its sub-edges are located again, ``depth`` levels deep; what is still
    unresolved keeps kind -1.
    """
    n = len(a0)
    if n == 0:
        e = np.zeros(0, dtype=np.intp)
        u = np.zeros(0, dtype=np.uint64)
        return Crossings(
            np.zeros((0, 2)), np.zeros(0, np.int8), u, u, e, e, np.zeros((0, 2), np.intp),
            np.zeros((0, 2)), np.zeros((0, 2)),
        )  # fmt: skip
    only_a, only_b = ma & ~mb, mb & ~ma

    def starts(t: Array) -> Array:
        p = a0 + t[:, None] * (a1 - a0)
        return np.concatenate([p, np.full((n, 1), theta)], axis=1)

    def side_min(lens: Array, m: NDArray[np.bool_]) -> Array:
        return np.where(m, lens, np.inf).min(axis=1)

    # Where one class contains the other, the superset node lies on a measure-zero tie set
    # (e.g. the S ray sampled exactly): the crossing is that node.
    nested = np.asarray(~only_a.any(axis=1) | ~only_b.any(axis=1), dtype=bool)
    # the sign below needs only the words of A∖B and B∖A (none on nested edges, whose
    # bracket is replaced by the node)
    need = (only_a | only_b) & ~nested[:, None]
    # words without a length (not found, not certified) at each end of the bracket; the
    # ends start at the nodes, where nothing was evaluated
    gone_lo = np.zeros(need.shape, dtype=bool)
    gone_hi = np.zeros(need.shape, dtype=bool)
    seen_lo = np.zeros(need.shape, dtype=bool)  # evaluated there
    seen_hi = np.zeros(need.shape, dtype=bool)
    lo, hi = np.zeros(n), np.ones(n)
    for _ in range(52):
        mid = 0.5 * (lo + hi)
        # a word with no length at both ends of the bracket is not evaluated inside it, and
        # one with a length at both ends is taken as certified inside it
        ask = need & ~(gone_lo & gone_hi)
        sure = ask & seen_lo & seen_hi & ~gone_lo & ~gone_hi
        # (an oracle that computes every word anyway, a closed form, is used in full)
        lens, _ = lengths_segments(starts(mid), ask, sure)
        a_side = side_min(lens, only_a) <= side_min(lens, only_b)
        gone = ~np.isfinite(lens)
        lo = np.where(a_side, mid, lo)
        hi = np.where(a_side, hi, mid)
        gone_lo = np.where(a_side[:, None], gone, gone_lo)
        gone_hi = np.where(a_side[:, None], gone_hi, gone)
        seen_lo = np.where(a_side[:, None], ask, seen_lo)
        seen_hi = np.where(a_side[:, None], seen_hi, ask)
    t_star = np.where(nested, np.where(~only_a.any(axis=1), 0.0, 1.0), 0.5 * (lo + hi))
    lo = np.where(nested, t_star, lo)
    hi = np.where(nested, t_star, hi)

    lens_lo, segs_lo = lengths_segments(starts(lo))
    lens_hi, segs_hi = lengths_segments(starts(hi))
    best_lo, best_hi = lens_lo.min(axis=1), lens_hi.min(axis=1)
    # the best word of each side, on its own side of the point
    wa = np.where(ma, lens_lo, np.inf).argmin(axis=1)
    wb = np.where(mb, lens_hi, np.inf).argmin(axis=1)
    rows = np.arange(n)
    ta, tb = lens_lo[rows, wa], lens_hi[rows, wb]
    scale = 1.0 + np.minimum(best_lo, best_hi)
    resolved = (ta <= best_lo + 1e-6 * scale) & (tb <= best_hi + 1e-6 * scale)
    # A jump keeps its size as the probes close in; a square-root singularity (a segment
    # vanishing) shrinks like the square root of their distance.
    near = _probe(lengths_segments, starts, lo, hi, 1e-10)
    far = _probe(lengths_segments, starts, lo, hi, 1e-6)
    jump = (near > JUMP_RTOL * scale) & (near > 0.5 * far)
    same = same_path(wa, segs_lo[rows, wa], wb, segs_hi[rows, wb])
    kind = np.full(n, -1, dtype=np.int8)
    kind[resolved & jump] = 1
    kind[resolved & ~jump & same] = 2
    kind[resolved & ~jump & ~same] = 0
    # Report the end of the bracket where the two sides' lengths agree best: they differ
    # only where a side's word stops existing exactly at the point.
    with np.errstate(invalid="ignore"):  # inf - inf where neither side exists: nan, never chosen
        gap_lo = np.abs(side_min(lens_lo, ma) - side_min(lens_lo, mb))
        gap_hi = np.abs(side_min(lens_hi, ma) - side_min(lens_hi, mb))
    t_rep = np.where(nested, t_star, np.where(gap_lo <= gap_hi, lo, hi))
    pts = a0 + t_rep[:, None] * (a1 - a0)
    out = Crossings(pts, kind, _bits(ma), _bits(mb), wa, wb, squares, a0.copy(), a1.copy())
    bad = np.flatnonzero(~resolved)
    if refine and depth and len(bad):
        out = _merge(out, _refine(lengths_segments, theta, a0[bad], a1[bad], squares[bad],
                                  same_path, refine, depth - 1), keep=resolved)  # fmt: skip
    return out


def _probe(
    lengths_segments: LengthsSegments,
    starts: Callable[[Array], Array],
    lo: Array,
    hi: Array,
    delta: float,
) -> Array:
    """``|T*(lo - δ) - T*(hi + δ)|`` along the edges (``t`` clipped to [0, 1])."""
    a, _ = lengths_segments(starts(np.clip(lo - delta, 0.0, 1.0)))
    b, _ = lengths_segments(starts(np.clip(hi + delta, 0.0, 1.0)))
    return np.abs(a.min(axis=1) - b.min(axis=1))


def _refine(
    lengths_segments: LengthsSegments,
    theta: float,
    a0: Array,
    a1: Array,
    squares: NDArray[np.intp],
    same_path: SamePath,
    m: int,
    depth: int,
) -> Crossings:
    """Split unresolved edges at ``m + 1`` samples and locate the label changes between them."""
    t = np.linspace(0.0, 1.0, m + 1)
    n = len(a0)
    p = a0[:, None, :] + t[None, :, None] * (a1 - a0)[:, None, :]  # (n, m+1, 2)
    st = np.concatenate([p, np.full((n, m + 1, 1), theta)], axis=-1)
    lens, _ = lengths_segments(st.reshape(-1, 3))
    tm = tied(lens).reshape(n, m + 1, -1)
    change = np.any(tm[:, :-1] != tm[:, 1:], axis=-1)  # (n, m)
    e, k = np.nonzero(change)
    return locate_edges(
        lengths_segments, theta, p[e, k], p[e, k + 1], tm[e, k], tm[e, k + 1], squares[e],
        same_path, refine=m, depth=depth,
    )  # fmt: skip


def _merge(a: Crossings, b: Crossings, keep: NDArray[np.bool_]) -> Crossings:
    return Crossings(
        np.concatenate([a.points[keep], b.points]),
        np.concatenate([a.kind[keep], b.kind]),
        np.concatenate([a.side_a[keep], b.side_a]),
        np.concatenate([a.side_b[keep], b.side_b]),
        np.concatenate([a.word_a[keep], b.word_a]),
        np.concatenate([a.word_b[keep], b.word_b]),
        np.concatenate([a.squares[keep], b.squares]),
        np.concatenate([a.a0[keep], b.a0]),
        np.concatenate([a.a1[keep], b.a1]),
    )


# ----------------------------------------------------------------------------------------
# Degenerate points on the vanishing segment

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


# ----------------------------------------------------------------------------------------
# Chaining crossings into curves


def chains(cr: Crossings) -> list[NDArray[np.intp]]:
    """Group crossings of one (kind, sides) into ordered chains through shared grid squares."""
    groups: dict[tuple[int, int, int], list[int]] = {}  # (kind, side bits, side bits)
    for i in range(len(cr.points)):
        if cr.kind[i] < 0:
            continue
        a, b = sorted((int(cr.side_a[i]), int(cr.side_b[i])))
        groups.setdefault((int(cr.kind[i]), a, b), []).append(i)
    out: list[NDArray[np.intp]] = []
    for members in groups.values():
        by_square: dict[int, list[int]] = {}
        for i in members:
            for s in cr.squares[i]:
                if s >= 0:
                    by_square.setdefault(int(s), []).append(i)
        nbr: dict[int, list[int]] = {i: [] for i in members}
        for ids in by_square.values():
            if len(ids) == 2:
                u, v = ids
                nbr[u].append(v)
                nbr[v].append(u)
            elif len(ids) > 2:  # saddle or triple point: link nearest pairs
                pts = cr.points[ids]
                d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
                np.fill_diagonal(d, np.inf)
                used: set[int] = set()
                for flat in np.argsort(d, axis=None):
                    r, c = divmod(int(flat), len(ids))
                    if r in used or c in used or r >= c:
                        continue
                    used |= {r, c}
                    nbr[ids[r]].append(ids[c])
                    nbr[ids[c]].append(ids[r])
        seen: set[int] = set()
        # start chains at ends (degree 1) first, then close loops
        order = sorted(members, key=lambda i: len(nbr[i]))
        for s in order:
            if s in seen:
                continue
            chain = [s]
            seen.add(s)
            cur = s
            while True:
                nxt = [v for v in nbr[cur] if v not in seen]
                if not nxt:
                    break
                cur = nxt[0]
                chain.append(cur)
                seen.add(cur)
            out.append(np.array(chain, dtype=np.intp))
    return out


def curve_tangents(
    kind: str, points: Array, normals: Array | None = None
) -> tuple[Array, NDArray[np.bool_]]:
    """Unit tangents ``(N, 2)`` of a curve's points and which are defined ``(N,)``.

    A cut curve's tangent is perpendicular to its normal ``normals (N, 2)`` (``k_a - k_b``,
    see :func:`robust_cut_normal`), oriented along the polyline; where the normal is NaN,
    and for the other kinds, central differences of the points. Rows defined by neither are
    ``(0, 0)`` with False: never NaN.
    """
    ref = polyline_tangents(points)
    if kind == "cut" and normals is not None:
        tang = unit_perp(normals)
        flip = np.einsum("ij,ij->i", tang, np.nan_to_num(ref)) < 0
        tang[flip] *= -1
        fill = ~np.all(np.isfinite(tang), axis=1)
        tang[fill] = ref[fill]
    else:
        tang = ref
    known = np.all(np.isfinite(tang), axis=1)
    return np.where(known[:, None], tang, 0.0), known


def polyline_tangents(points: Array) -> Array:
    """Unit tangents of a polyline by central differences (one-sided at the ends).

    Repeated points (two crossings located at one node) are skipped: each point's
    difference is taken between its nearest *distinct* neighbours. NaN where the polyline
    has no two distinct points.
    """
    p = np.asarray(points, dtype=float)
    n = len(p)
    out = np.full((n, 2), np.nan)
    if n < 2:
        return out
    step = np.any(p[1:] != p[:-1], axis=1)  # a move between i and i + 1
    # index of the next / previous point different from p[i]
    nxt = np.full(n, -1, dtype=np.intp)
    prv = np.full(n, -1, dtype=np.intp)
    last = -1
    for i in range(n - 2, -1, -1):
        if step[i]:
            last = i + 1
        nxt[i] = last
    last = -1
    for i in range(1, n):
        if step[i - 1]:
            last = i - 1
        prv[i] = last
    hi = np.where(nxt >= 0, nxt, np.arange(n))
    lo = np.where(prv >= 0, prv, np.arange(n))
    d = p[hi] - p[lo]
    nrm = np.linalg.norm(d, axis=1)
    ok = nrm > 0
    out[ok] = d[ok] / nrm[ok, None]
    return out


# ----------------------------------------------------------------------------------------
# Tracing cut curves

WordK = Callable[[Array, NDArray[np.intp]], Array]
Lengths = Callable[[Array], Array]


def cut_normal(word_k: WordK, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]) -> Array:
    """``k_a - k_b`` at start positions ``p (n, 2)``: the normal of a cut curve.

    ``∇_p L_w = -k_w`` for each word (references §2.9), so on ``L_a = L_b`` the normal is
    along ``k_a - k_b`` and the tangent perpendicular to it. NaN where a multiplier is not
    unique; see :func:`robust_cut_normal` for the normal with a fallback.
    """
    return word_k(p, wa) - word_k(p, wb)


#: A normal ``k_a - k_b`` shorter than this (1/length units) does not define a direction.
MIN_NORMAL = 1e-9


def fd_cut_normal(lengths: Lengths, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]) -> Array:
    """``-∇_p (L_a - L_b)`` by central differences at ``p (n, 2)``: ``k_a - k_b`` where it exists.

    The fallback of :func:`robust_cut_normal` where the multipliers are not unique (a
    path with fewer than three segments, or both words' ``k`` vanishing, as on the
    Reeds–Shepp slice θ = π where a whole family of turning paths ties). Step
    ``1e-6 (1 + |p|)``; NaN where a word does not exist next to the point.
    """
    n = len(p)
    h = 1e-6 * (1.0 + np.linalg.norm(p, axis=1))
    rows = np.arange(n)
    g = np.empty((n, 2))
    with np.errstate(invalid="ignore"):  # inf - inf where a word does not exist
        for d in range(2):
            e = np.zeros((n, 2))
            e[:, d] = h
            lp, lm = lengths(p + e), lengths(p - e)
            fp = lp[rows, wa] - lp[rows, wb]
            fm = lm[rows, wa] - lm[rows, wb]
            g[:, d] = -(fp - fm) / (2 * h)
    return g


def robust_cut_normal(
    lengths: Lengths, word_k: WordK, p: Array, wa: NDArray[np.intp], wb: NDArray[np.intp]
) -> Array:
    """:func:`cut_normal`, by :func:`fd_cut_normal` where it is NaN or shorter than
    :data:`MIN_NORMAL`. Rows that have no normal either way are NaN (callers test them)."""
    g = cut_normal(word_k, p, wa, wb)
    bad = ~(np.linalg.norm(g, axis=1) >= MIN_NORMAL)  # NaN compares False
    if bad.any():
        g = g.copy()
        g[bad] = fd_cut_normal(lengths, p[bad], wa[bad], wb[bad])
    bad = ~(np.linalg.norm(g, axis=1) >= MIN_NORMAL)
    g[bad] = np.nan
    return g


def unit_perp(nrm: Array) -> Array:
    """Unit vectors perpendicular to ``nrm (n, 2)`` (rotated +90°); NaN where ``nrm`` is
    NaN or zero."""
    t = np.stack([-nrm[:, 1], nrm[:, 0]], -1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return t / np.linalg.norm(t, axis=1, keepdims=True)


def newton_cut(
    lengths: Lengths,
    word_k: WordK,
    q: Array,
    wa: NDArray[np.intp],
    wb: NDArray[np.intp],
    iterations: int = 8,
) -> tuple[Array, NDArray[np.bool_]]:
    """Newton on ``f = L_a - L_b`` along the normal ``k_a - k_b`` (vectorized over points).

    ``∇f = -(k_a - k_b)``, so the step is ``q ← q + f (k_a - k_b)/|k_a - k_b|²``; where the
    multipliers do not give a normal, :func:`robust_cut_normal` differentiates ``f``
    numerically. Points that are not finite, or have no normal either way, do not move.
    Returns the corrected points and which converged to ``|f| <= 1e-12 (1 + L_a)``.
    """
    q = np.asarray(q, dtype=float)
    rows = np.arange(len(q))
    ok = np.zeros(len(q), dtype=bool)
    live = np.all(np.isfinite(q), axis=1)
    if not live.all():  # never evaluate lengths at a non-finite start
        q = np.where(live[:, None], q, 0.0)
    for _ in range(iterations):
        lens = lengths(q)
        la, lb = lens[rows, wa], lens[rows, wb]
        with np.errstate(invalid="ignore"):  # inf - inf: a word not found there
            f = la - lb
        ok = live & np.isfinite(f) & (np.abs(f) <= 1e-12 * (1 + np.abs(la)))
        if (ok | ~live).all():
            break
        move = live & ~ok & np.isfinite(f)
        g = np.full((len(q), 2), np.nan)
        if move.any():
            g[move] = robust_cut_normal(lengths, word_k, q[move], wa[move], wb[move])
        gg = np.einsum("ij,ij->i", g, g)
        usable = move & np.isfinite(gg) & (gg > 1e-18)
        step = np.where(usable, f / np.where(usable, gg, 1.0), 0.0)
        q = q + step[:, None] * np.where(usable[:, None], g, 0.0)
    q = np.where(live[:, None], q, np.nan)
    return q, ok & live


def densify_cut(
    lengths: Lengths, word_k: WordK, points: Array, wa: int, wb: int
) -> tuple[Array, NDArray[np.bool_]]:
    """Insert a traced point between consecutive points of a cut curve.

    From each point a predictor step of half the gap along the tangent ``⊥ (k_a - k_b)``,
    oriented toward the next point, then :func:`newton_cut`. Points that do not converge,
    or land where a third word is strictly shorter, are left out.

    Returns the interleaved points and a mask of which are traced (True) or grid-located.
    """
    n = len(points)
    if n < 2:
        return points, np.zeros(n, dtype=bool)
    p = points[:-1]
    gap = points[1:] - p
    ia = np.full(n - 1, wa, dtype=np.intp)
    ib = np.full(n - 1, wb, dtype=np.intp)
    t = unit_perp(robust_cut_normal(lengths, word_k, p, ia, ib))
    glen = np.linalg.norm(gap, axis=1)
    # no tangent there (multipliers not unique, no numerical gradient): predict along the chord
    chord = gap / np.where(glen > 0, glen, 1.0)[:, None]
    t = np.where(np.all(np.isfinite(t), axis=1)[:, None], t, chord)
    t *= np.where(np.einsum("ij,ij->i", t, gap) < 0, -1.0, 1.0)[:, None]
    q = p + 0.5 * glen[:, None] * t
    q, ok = newton_cut(lengths, word_k, q, ia, ib)
    q = np.where(ok[:, None], q, p)  # failed points are dropped; keep them finite
    lens = lengths(q)
    rows = np.arange(n - 1)
    pair = np.minimum(lens[rows, wa], lens[rows, wb])
    with np.errstate(invalid="ignore"):
        ok &= np.isfinite(pair) & (lens.min(axis=1) >= pair - 10 * MAP_TIE_TOL * (1 + pair))
    # keep a traced point only if it lies between its neighbours
    ok &= np.linalg.norm(q - p, axis=1) < np.linalg.norm(gap, axis=1)
    out = [points[:1]]
    traced = [np.zeros(1, dtype=bool)]
    for i in range(n - 1):
        if ok[i]:
            out.append(q[i : i + 1])
            traced.append(np.ones(1, dtype=bool))
        out.append(points[i + 1 : i + 2])
        traced.append(np.zeros(1, dtype=bool))
    return np.concatenate(out), np.concatenate(traced)


def trace_cut(
    lengths: Lengths,
    word_k: WordK,
    wa: int,
    wb: int,
    seed: Array,
    direction: Array,
    step: float,
    extent: tuple[float, float, float, float],
    max_points: int = 100_000,
) -> Array:
    """Follow the cut curve ``L_a = L_b`` from ``seed`` (on it) by predictor–corrector.

    Predictor: a step of ``step`` along the tangent ``⊥ (k_a - k_b)``, oriented like
    ``direction`` and then like the last step. Corrector: :func:`newton_cut`. Stops when
    the trace leaves ``extent``, when another word becomes strictly shorter than ``a`` and
    ``b`` (a triple point), or when Newton fails.

    Parameters
    ----------
    lengths : callable
        ``lengths(p (n, 2)) -> (n, W)``: word lengths at start positions ``p``.
    word_k : callable
        ``word_k(p (n, 2), w (n,)) -> k (n, 2)``: the multiplier ``k`` of word ``w``'s path.

    Returns
    -------
    ndarray, shape (N, 2)
        The traced points, ``seed`` first.
    """
    xmin, xmax, ymin, ymax = extent
    ia, ib = np.array([wa], dtype=np.intp), np.array([wb], dtype=np.intp)
    p = np.asarray(seed, dtype=float).reshape(1, 2)
    pts = [p[0]]
    d_prev = np.asarray(direction, dtype=float)
    for _ in range(max_points):
        t = unit_perp(robust_cut_normal(lengths, word_k, p, ia, ib))[0]
        if not np.all(np.isfinite(t)):  # no tangent here either way: stop at this point
            break
        if t @ d_prev < 0:
            t = -t
        q, ok = newton_cut(lengths, word_k, p + step * t, ia, ib)
        if not ok[0] or not (xmin <= q[0, 0] <= xmax and ymin <= q[0, 1] <= ymax):
            break
        lens = lengths(q)[0]
        if lens.min() < min(lens[wa], lens[wb]) - 10 * MAP_TIE_TOL * (1 + lens[wa]):
            break
        d_prev = q[0] - p[0]
        p = q
        pts.append(q[0])
    return np.array(pts)
