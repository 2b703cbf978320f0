"""Where the optimal word changes on the edges of a grid: located by bisection on the gap.

Points are located on every grid edge whose end labels differ, by bisection on the sign
of ``min_{w∈A} L_w - min_{w∈B} L_w`` (the two sides' word sets ``A`` and ``B``), and
typed (:data:`ksynth.synthesis.switching_curve.KINDS`); see :mod:`ksynth.synthesis.curves`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ..tolerances import MAP_TIE_TOL
from .switching_curve import JUMP_RTOL

Array = NDArray[np.float64]

__all__ = ["Crossings", "LengthsSegments", "boundary_labels", "locate", "locate_edges", "tied"]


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
