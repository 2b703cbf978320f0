"""The walk of boundary_along on Dubins and Reeds–Shepp cars: exact word lengths along the ray.

Every word's closed-form length is known along ``start + s · direction`` (in the goal
frame), so a change of the optimal word is a competitor catching up or the word ceasing
to exist. Steps are bounded by the smallest gap to a competitor; a change is located by
bisection accelerated by secant estimates on the gap (cut and jump curves) or on the
vanishing segment's duration (degenerate curves), and the curve's tangent comes from the
multipliers, the vanishing segment's gradient, or the curve's crossings of two nearby
lines. The walk on other systems is :mod:`ksynth.synthesis.walk`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import DomainError
from ..tolerances import MAP_TIE_TOL
from .boundary import Boundary
from .newton import Array, _goal_frame_mu, _same, _Sys, _Word
from .poses import _from_goal_frame_vec

# -- closed forms ------------------------------------------------------------------------
#: Points per batch of the closed-form walk, and per round of its bisection (6 bits a round).
_BATCH = 16
#: Points per batch of the closed-form walk while its steps are bounded by a gap.
_LONG_BATCH = 64
_ROUND = 32


class _CFRay:
    """Word lengths of a closed form along a ray in the goal frame (internal)."""

    def __init__(self, s: _Sys, p0: Array, d0: Array):
        from .oracle import ClosedForm

        self.oracle = ClosedForm.for_system(s.system)
        self.p0, self.d0 = p0, d0
        self.evaluations = 0

    def at(self, ss: Array) -> tuple[Array, Array]:
        """Lengths ``(n, W)`` and signed segments ``(n, W, K)`` at parameters ``ss (n,)``."""
        pts = self.p0[None, :] + np.asarray(ss, dtype=float)[:, None] * self.d0[None, :]
        self.evaluations += len(pts)
        return self.oracle.lengths_segments(pts)


def _good(lens: Array, inside: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """Whether the tie class ``inside`` (W,) is still optimal and still tied, per row."""
    a = np.where(inside, lens, np.inf)
    b = np.where(inside, np.inf, lens)
    amin, amax = a.min(axis=1), np.where(inside, lens, -np.inf).max(axis=1)
    fin = np.isfinite(amin)
    with np.errstate(invalid="ignore"):
        tie = amax - amin <= MAP_TIE_TOL * (1.0 + amin)
    return fin & (b.min(axis=1) > amin) & tie


def _gap(lens: Array, inside: NDArray[np.bool_]) -> Array:
    """The shortest competitor's length minus the tie class's shortest, per row (NaN where
    either is missing): positive while the class is optimal, crossing zero on a cut."""
    a = np.where(inside, lens, np.inf).min(axis=1)
    b = np.where(inside, np.inf, lens).min(axis=1)
    with np.errstate(invalid="ignore"):
        g = b - a
    return np.where(np.isfinite(g), g, np.nan)


def _bisect(pred: Any, lo: float, hi: float, tol: float) -> tuple[float, float, int]:
    """Shrink ``[lo, hi]`` (``pred(lo)`` True, ``pred(hi)`` False) to width ``tol``.

    ``pred`` maps an array of parameters to booleans; each round evaluates
    ``_ROUND - 1`` interior points (so 5 bits per round: the cost of a round is mostly
    the call). Returns the bracket and the number of points evaluated.
    """
    used = 0
    frac = np.linspace(0.0, 1.0, _ROUND + 1)[1:-1]
    for _ in range(40):
        if hi - lo <= tol:
            break
        ss = lo + (hi - lo) * frac
        ok = np.asarray(pred(ss), dtype=bool)
        used += len(ss)
        bad = np.flatnonzero(~ok)
        if len(bad):
            j = int(bad[0])
            hi = float(ss[j])
            if j > 0:
                lo = float(ss[j - 1])
        else:
            lo = float(ss[-1])
    return lo, hi, used


def _bisect_secant(
    evalf: Any, pred: Any, lo: float, hi: float, tol: float, f_lo: float, f_hi: float
) -> tuple[float, float, int, bool]:
    """:func:`_bisect`, first narrowed by secant estimates of a function crossing zero.

    ``evalf`` maps parameters ``(n,)`` to ``(ok, f)``: the predicate (True on ``lo``'s
    side) and a value that is positive there and negative beyond, linear near the change
    (NaN where unknown); ``f_lo``, ``f_hi`` are its values at the ends. Each round tests
    two points at ``±δ`` about the secant estimate, ``δ`` shrinking quadratically while
    the estimates are confirmed (the bracket halves at least); otherwise, or where ``f`` is
    not a clean sign change, :func:`_bisect` finishes. Returns the bracket, the number
    of points evaluated and whether the secant rounds alone reached ``tol`` with ``f``
    nonzero at both ends.
    """
    used = 0
    frac = 1e-3
    for _ in range(8):
        if hi - lo <= tol or not (f_lo > 0.0 > f_hi):  # (False for NaN)
            break
        width = hi - lo
        x = lo + width * f_lo / (f_lo - f_hi)
        dx = max(0.25 * tol, frac * width)
        pts = np.array([x - dx, x + dx])
        pts = pts[(pts > lo) & (pts < hi)]
        if not len(pts):
            break
        ok, f = evalf(pts)
        used += len(pts)
        oks, fs = np.asarray(ok).tolist(), np.asarray(f).tolist()
        for q, good, v in zip(pts.tolist(), oks, fs, strict=True):
            if good:
                lo, f_lo = q, v
            else:
                hi, f_hi = q, v
                break
        if hi - lo > 0.5 * width:
            break
        frac = max(frac * frac, 1e-12)
    clean = hi - lo <= tol and f_lo > 0.0 > f_hi
    lo, hi, more = _bisect(pred, lo, hi, tol)
    return lo, hi, used + more, clean


def _tie_class(lens_row: Array) -> NDArray[np.bool_]:
    from .curves import tied

    return np.asarray(tied(lens_row[None])[0], dtype=bool)


def _along_closed_form(
    s: _Sys, st: Array, d: Array, gl: Array, p0: Array, d0: Array, md: float
) -> Boundary:
    from .curves import JUMP_RTOL, MIN_NORMAL

    ray = _CFRay(s, p0, d0)
    orc = ray.oracle
    words = np.array(orc.words)
    lens0, _ = ray.at(np.array([0.0]))
    inside = _tie_class(lens0[0])
    if not np.isfinite(lens0[0]).any():  # pragma: no cover - every closed form has a word
        raise DomainError("no word of the closed form reaches the goal")

    def pred(ss: Array) -> NDArray[np.bool_]:
        return _good(ray.at(ss)[0], inside)

    size = 1.0 + float(np.linalg.norm(p0[:2])) + s.scale
    dn = float(np.linalg.norm(d0[:2]) + abs(d0[2]) * s.scale)
    h_max = md / 64.0
    h_min = md / 4096.0
    h = h_max
    lo = 0.0
    hi = math.nan
    prev_gap: float | None = None
    f_lo = f_hi = math.nan
    while lo < md:
        # steps bounded by a gap: longer batches (the cost of a call is mostly its own)
        nb = _BATCH if h >= h_max else _LONG_BATCH
        ss = np.minimum(lo + h * np.arange(1, nb + 1), md)
        lens, _ = ray.at(ss)
        ok = _good(lens, inside)
        bad = np.flatnonzero(~ok)
        if len(bad):
            j = int(bad[0])
            hi = float(ss[j])
            gaps = _gap(lens, inside)
            f_hi = float(gaps[j])
            if j > 0:
                lo = float(ss[j - 1])
                f_lo = float(gaps[j - 1])
            else:
                f_lo = math.nan if prev_gap is None else prev_gap
            break
        # the next step: half the smallest gap to a competitor over its observed slope
        a = np.where(inside, lens, np.inf).min(axis=1)
        b = np.where(inside, np.inf, lens).min(axis=1)
        gap = b - a
        fin = np.isfinite(gap)
        last = len(ss) - 1
        if fin.any():
            g = gap[fin]
            slope = float(np.abs(np.diff(g)).max() / h) if len(g) > 1 else 0.0
            if prev_gap is not None and math.isfinite(prev_gap):
                slope = max(slope, abs(prev_gap - float(g[0])) / h)
            slope = max(slope, 2.0 * dn)
            if nb > _BATCH:
                # a long batch keeps its points only while each one's gap is wider than
                # the slope lets a step close (the step from it cannot cross)
                with np.errstate(invalid="ignore"):
                    short = np.flatnonzero(fin & (gap / slope < h) & (h > h_min))
                if len(short):
                    last = int(short[0])
            gl_ = float(gap[last]) if fin[last] else float(g[-1])
            h = min(h_max, max(h_min, 0.5 * gl_ / slope))
            prev_gap = gl_
        else:
            h = h_max
        lo = float(ss[last])
    if not math.isfinite(hi):
        return Boundary(False, math.nan, None, None, None, None, None, None, None, md,
                        ray.evaluations, 0)  # fmt: skip
    tol = 1e-12 * size / max(dn, 1e-300)

    def gap_at(ss: Array) -> tuple[NDArray[np.bool_], Array]:
        lz = ray.at(ss)[0]
        return _good(lz, inside), _gap(lz, inside)

    # located first to 1e-9, where the kind is already decided (a cut's lengths differ by
    # far less than JUMP_RTOL there, a vanishing segment is far below SAME_PATH_TOL); a
    # degenerate point is then relocated on its vanishing segment, the others bisected on
    lo, hi, *_ = _bisect_secant(gap_at, pred, lo, hi, max(tol, 1e-9 * size / dn), f_lo, f_hi)
    for final in (False, True):
        # the two sides at the point
        lab, sab = ray.at(np.array([lo, hi]))
        la, sa, lb, sb = lab[:1], sab[:1], lab[1:], sab[1:]
        wa = int(np.argmin(np.where(inside, la[0], np.inf)))
        wb = int(np.argmin(np.where(inside, np.inf, lb[0])))
        if not (lb[0, wb] <= lb[0].min() + MAP_TIE_TOL * (1.0 + lb[0].min())):  # pragma: no cover
            wb = int(np.argmin(lb[0]))  # a word of the class left the tie: the class itself
        Ta, Tb = float(la[0, wa]), float(lb[0].min())
        if abs(Ta - Tb) > JUMP_RTOL * (1.0 + min(Ta, Tb)):
            kind = "jump"
        else:
            same = _same(_cf_word(s, orc, wa, sa[0, wa]), _cf_word(s, orc, wb, sb[0, wb]))
            kind = "degenerate" if same else "cut"
        if final or kind == "degenerate" or hi - lo <= tol:
            break
        if kind == "jump":  # the gap is discontinuous: no secant
            lo, hi, _ = _bisect(pred, lo, hi, tol)
        else:
            g = _gap(lab, inside)
            lo, hi, *_ = _bisect_secant(gap_at, pred, lo, hi, tol, float(g[0]), float(g[1]))
    s_star = 0.5 * (lo + hi)
    if kind == "degenerate":
        r_star, r_lo, r_hi = _refine_vanishing(ray, s_star, wa, wb, sa, sb, dn, s.scale, size)
        if r_lo == r_hi:  # no bracket on the segment: the gap's, located to the end
            g = _gap(np.concatenate([la, lb]), inside)
            lo, hi, *_ = _bisect_secant(gap_at, pred, lo, hi, tol, float(g[0]), float(g[1]))
            r_star = r_lo = r_hi = 0.5 * (lo + hi)
        s_star, lo, hi = r_star, r_lo, r_hi
        lab, sab = ray.at(np.array([lo, hi]))
        la, sa, lb, sb = lab[:1], sab[:1], lab[1:], sab[1:]
        Ta, Tb = float(la[0, wa]), float(lb[0, wb])
    # side labels: the tie class beyond the point, far enough out that the tie tolerance
    # resolves it (on a degenerate curve the two sides' lengths agree to high order)
    eps = np.array([1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]) * s.scale / dn
    from .curves import tied

    labs = np.asarray(tied(ray.at(hi + eps)[0]), dtype=bool)
    side_b = labs[-1]
    for lab in labs:
        if not np.any(lab & inside):
            side_b = lab
            break
    sides = (frozenset(words[inside].tolist()), frozenset(words[side_b].tolist()))
    # multipliers of both sides (goal frame) and the tangent
    pa = p0 + lo * d0
    pb = p0 + hi * d0
    ca, cb = _cf_word(s, orc, wa, sa[0, wa]), _cf_word(s, orc, wb, sb[0, wb])
    mua = _goal_frame_mu(s, pa, ca.word, ca.dur)
    mub = _goal_frame_mu(s, pb, cb.word, cb.dur)
    p_star = p0 + s_star * d0
    tangent = None
    dk = mua[:2] - mub[:2]
    if kind == "cut" and np.all(np.isfinite(dk)) and np.linalg.norm(dk) >= MIN_NORMAL:
        tangent = np.array([-dk[1], dk[0]]) / np.linalg.norm(dk)
    else:
        if kind == "degenerate":
            tangent = _vanishing_tangent(ray, orc, p_star, wa, sa[0, wa], s.scale)
            if tangent is None:
                tangent = _sided_vanishing_tangent(ray, orc, p_star, d0 / dn, wa, wb, s.scale)
        if tangent is None:
            tangent = _tangent_by_lines(ray, orc, p_star, d0, inside, kind, wa, wb, s.scale, size)
    if tangent is not None:
        tangent = _from_goal_frame_vec(tangent, gl)
    return Boundary(
        True, float(s_star), st + s_star * d, kind, sides,
        (str(words[wa]), str(words[wb])), tangent, (Ta, Tb), (mua, mub), md,
        ray.evaluations, 0,
    )  # fmt: skip


def _cf_word(s: _Sys, orc: Any, w: int, segments: Array) -> _Word:
    """Word ``w`` of the closed form with signed ``segments (K,)`` as control indices and
    durations of the user's system (zero segments dropped; no multiplier)."""
    names = orc.controls(w, segments)
    idx = np.array([s.system.index(n) for n, _ in names], dtype=np.int64)
    dur = np.array([t for _, t in names], dtype=np.float64)
    return _Word(idx, dur, np.full(3, np.nan))


def _signed_segment(orc: Any, lens: Array, segs: Array, w: int, k: int) -> Array:
    """Slot ``k`` of word ``w`` as a function that crosses zero where it vanishes: the
    signed duration (Reeds–Shepp), a turn past half a revolution counted negative
    (Dubins); NaN where the word does not exist."""
    v = segs[:, w, k].copy()
    if not orc.gear and orc.letters[w][k] != "S":
        full = 2.0 * np.pi * orc.radius / orc.speed
        v = np.where(v > 0.5 * full, v - full, v)
    return np.where(np.isfinite(lens[:, w]), v, np.nan)


def _vanishing_tangent(
    ray: _CFRay, orc: Any, p: Array, w: int, seg: Array, scale: float
) -> Array | None:
    """Tangent of a degenerate curve: perpendicular to the gradient (in the slice) of the
    vanishing segment's duration, by central differences at the point."""
    n = int(orc.slot_count(np.array([w]))[0])
    k = int(np.argmin(np.abs(seg[:n])))
    h = 1e-6 * scale
    steps = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], float)
    pts = p[None, :] + h * steps
    ray.evaluations += len(pts)
    lens, segs = orc.lengths_segments(pts)
    v = _signed_segment(orc, lens, segs, w, k)
    g = np.full(2, np.nan)
    for axis in range(2):
        a, b = v[1 + 2 * axis], v[2 + 2 * axis]
        if np.isfinite(a) and np.isfinite(b):  # central where the word exists on both sides
            g[axis] = (a - b) / 2.0
        elif np.isfinite(v[0]):  # one-sided from the point
            g[axis] = a - v[0] if np.isfinite(a) else v[0] - b
    if not np.all(np.isfinite(g)) or not np.any(g):
        return None
    return np.array([-g[1], g[0]]) / np.linalg.norm(g)


def _sided_vanishing_tangent(
    ray: _CFRay, orc: Any, p: Array, u: Array, wa: int, wb: int, scale: float
) -> Array | None:
    """Tangent of a degenerate curve where :func:`_vanishing_tangent` has no stencil (the
    start's word does not exist at the point, or the segment is born on the far side).

    Central differences of the shortest segment of each side's word on a stencil of
    radius ``h = 1e-6 ℓ`` centred ``3h`` into that side along the ray (``u``, the ray's
    direction per unit length); the side whose segment is the shorter there (the one that
    vanishes or is born at the curve) gives the gradient. None where neither side's word
    exists on its whole stencil.
    """
    h = 1e-6 * scale
    steps = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], float)
    pts = np.concatenate([p + side * 3.0 * h * u + h * steps for side in (-1.0, 1.0)])
    ray.evaluations += len(pts)
    lens, segs = orc.lengths_segments(pts)
    cnt = orc.slot_count(np.array([wa, wb]))
    best: tuple[float, Array] | None = None
    for i, w in enumerate((wa, wb)):
        rows = slice(5 * i, 5 * i + 5)
        if not np.isfinite(lens[5 * i, w]):
            continue
        seg0 = np.abs(segs[5 * i, w, : cnt[i]])
        k = int(np.argmin(seg0))
        v = _signed_segment(orc, lens[rows], segs[rows], w, k)
        if not np.all(np.isfinite(v)):
            continue
        g = np.array([v[1] - v[2], v[3] - v[4]])
        if np.any(g) and (best is None or seg0[k] < best[0]):
            best = (float(seg0[k]), g)
    if best is None:
        return None
    g = best[1]
    return np.array([-g[1], g[0]]) / float(np.linalg.norm(g))


def _seg_sign(orc: Any, w: int, slot: int, lens: Array, segs: Array, ref: float) -> Array:
    """Whether slot ``slot`` of word ``w`` exists on the side of ``ref`` (its sign there)."""
    if orc.gear:  # Reeds–Shepp: signed segments cross zero
        v = segs[:, w, slot]
        return np.isfinite(lens[:, w]) & (np.sign(v) == np.sign(ref)) & (v != 0)
    r = orc.segment_root(np.full(len(lens), w), segs[:, w], lens[:, w], np.full(len(lens), slot))
    return r > 0


def _line(x: Array, y: Array) -> tuple[float, float]:
    """Least-squares line ``y ≈ slope x + intercept`` through a few points (no SVD)."""
    xm, ym = float(x.mean()), float(y.mean())
    dx = x - xm
    sxx = float(dx @ dx)
    slope = float(dx @ (y - ym)) / sxx if sxx > 0 else 0.0
    return slope, ym - slope * xm


def _refine_vanishing(
    ray: _CFRay, s0: float, wa: int, wb: int, sa: Array, sb: Array, dn: float, scale: float,
    size: float,
) -> tuple[float, float, float]:  # fmt: skip
    """Relocate a degenerate point on the vanishing segment's duration (crosses zero linearly).

    The segment shortest at the point (of either side's word) is followed: bracketed on
    ``[s0 - δ, s0 + δ]`` and bisected; the point moves to where it vanishes. Returns
    ``(s, lo, hi)``; the input point where no bracket is found.
    """
    orc = ray.oracle
    cnt = orc.slot_count(np.array([wa, wb]))
    best = (np.inf, wa, 0, 0.0)
    for w, seg, n in ((wa, sa, cnt[0]), (wb, sb, cnt[1])):
        v = np.abs(seg[0, w, :n])
        k = int(np.argmin(v))
        if v[k] < best[0]:
            best = (float(v[k]), w, k, float(seg[0, w, k]))
    _, w, k, ref = best
    if ref == 0.0:
        return s0, s0, s0
    # near a transversal crossing the segment's signed duration is a line: its zero from
    # three points 1e-8, 2e-8, 3e-8 each side of s0 (a side counts where its second
    # difference is below 1 % of its rise: not a square-root end), confirmed by the
    # segment existing on one side of it and not the other 3e-10 away (the tables round
    # segments of ~1e-12 to zero, a plateau ~1e-10 wide)
    h = 1e-8 * scale / dn
    xs = s0 + h * np.array([-3.0, -2.0, -1.0, 1.0, 2.0, 3.0])
    lz, sz = ray.at(xs)
    f = _signed_segment(orc, lz, sz, w, k)
    fit: list[int] = []
    for a, b, c in ((2, 1, 0), (3, 4, 5)):
        trio = f[[a, b, c]]
        if np.all(np.isfinite(trio)) and np.all(trio != 0):
            rise = abs(trio[2] - trio[0])
            if rise > 0 and abs(trio[0] - 2 * trio[1] + trio[2]) <= 0.01 * rise:
                fit += [a, b, c]
    if fit:
        slope, icpt = _line(xs[fit] - s0, f[fit])
        z = s0 - icpt / slope if slope != 0 else math.nan
        if abs(z - s0) <= 4.0 * h:
            eps = 3e-10 * size / dn
            pz = np.array([z - eps, z + eps])
            lp, sp = ray.at(pz)
            has = _seg_sign(orc, w, k, lp, sp, ref)
            if has[0] != has[1]:
                return float(z), float(pz[0]), float(pz[1])
    delta = 1e-4 * scale / dn
    ss = s0 + delta * np.linspace(-1.0, 1.0, 33)
    lens, segs = ray.at(ss)
    has = _seg_sign(orc, w, k, lens, segs, ref)
    change = np.flatnonzero(has[:-1] != has[1:])
    if not len(change):
        return s0, s0, s0
    j = int(change[np.argmin(np.abs(ss[change] - s0))])
    first = bool(has[j])  # whether the segment exists below the sign change

    def pred(x: Array) -> NDArray[np.bool_]:
        lz, sz = ray.at(x)
        return _seg_sign(orc, w, k, lz, sz, ref) == first

    # the segment's signed duration, positive on the bracket's low side
    sgn = math.copysign(1.0, ref) * (1.0 if first else -1.0)

    def seg_at(x: Array) -> tuple[NDArray[np.bool_], Array]:
        lz, sz = ray.at(x)
        return _seg_sign(orc, w, k, lz, sz, ref) == first, sgn * _signed_segment(orc, lz, sz, w, k)

    v = sgn * _signed_segment(orc, lens, segs, w, k)
    lo, hi, _, clean = _bisect_secant(
        seg_at, pred, float(ss[j]), float(ss[j + 1]), 1e-13 * size / dn, float(v[j]),
        float(v[j + 1]),
    )  # fmt: skip
    s = lo if first else hi
    if clean:
        return s, lo, hi
    # the tables round segments of ~1e-12 to zero, so the predicate can change at the edge
    # of a plateau ~1e-10 wide: where the segment crosses zero linearly (its values at
    # 1e-8 and 2e-8 beyond the plateau double), the point is that line's zero
    h = 1e-8 * scale / dn
    xs = s + h * np.array([-2.0, -1.0, 1.0, 2.0])
    lz, sz = ray.at(xs)
    f = _signed_segment(orc, lz, sz, w, k)
    fit = []
    for a, b in ((1, 0), (2, 3)):  # (nearer, farther) on each side
        if np.isfinite(f[a]) and np.isfinite(f[b]) and f[a] != 0 and 1.9 < f[b] / f[a] < 2.1:
            fit += [a, b]
    if fit:
        slope, icpt = _line(xs[fit] - s, f[fit])
        z = s - icpt / slope if slope != 0 else math.nan
        if abs(z - s) <= h:
            s = float(z)
    return s, lo, hi


def _tangent_by_lines(
    ray: _CFRay, orc: Any, p: Array, d0: Array, inside: NDArray[np.bool_], kind: str, wa: int,
    wb: int, scale: float, size: float,
) -> Array | None:  # fmt: skip
    """The curve's tangent from its crossings of two lines parallel to the ray (θ fixed);
    where the ray runs nearly along the curve, of two lines across it."""
    u = d0[:2].copy()
    if np.linalg.norm(u) == 0:
        u = np.array([1.0, 0.0])
    u = u / np.linalg.norm(u)
    for axis in (u, np.array([-u[1], u[0]])):
        t = _crossings_tangent(ray, orc, p, axis, inside, kind, wa, wb, scale, size)
        if t is not None:
            return t
    return None


def _crossings_tangent(
    ray: _CFRay, orc: Any, p: Array, u: Array, inside: NDArray[np.bool_], kind: str, wa: int,
    wb: int, scale: float, size: float,
) -> Array | None:  # fmt: skip
    """The line through the curve's crossings of two lines along ``u`` offset from ``p``."""
    nrm = np.array([-u[1], u[0]])
    eta = 1e-4 * scale
    pts = []
    for sgn in (-1.0, 1.0):
        q0 = np.array([p[0] + sgn * eta * nrm[0], p[1] + sgn * eta * nrm[1], p[2]])
        line = _CFRay.__new__(_CFRay)
        line.oracle, line.p0, line.d0, line.evaluations = orc, q0, np.array([u[0], u[1], 0.0]), 0
        ts = 20 * eta * np.linspace(-1.0, 1.0, 41)
        good = _good(line.at(ts)[0], inside)
        ray.evaluations += len(ts)
        change = np.flatnonzero(good[:-1] != good[1:])
        if not len(change):
            return None
        j = int(change[np.argmin(np.abs(ts[change]))])
        first = bool(good[j])

        def pred(x: Array, line: _CFRay = line, first: bool = first) -> NDArray[np.bool_]:
            return _good(line.at(x)[0], inside) == first

        lo, hi, used = _bisect(pred, float(ts[j]), float(ts[j + 1]), 1e-13 * size)
        t_c = 0.5 * (lo + hi)
        if kind == "degenerate":  # on the vanishing segment (the gap is flat there)
            _, sa = line.at(np.array([lo]))
            _, sb = line.at(np.array([hi]))
            t_c, _, _ = _refine_vanishing(line, t_c, wa, wb, sa, sb, 1.0, scale, size)
        ray.evaluations += used + line.evaluations
        pts.append(q0[:2] + t_c * u)
    t = pts[1] - pts[0]
    nt = float(np.linalg.norm(t))
    return t / nt if nt > 0 else None
