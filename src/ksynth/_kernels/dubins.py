"""Numba kernels of :mod:`ksynth.dubins` (internal).

This module imports numba, so :mod:`ksynth.dubins` imports it only on the first call that
needs a kernel; ``import ksynth`` stays fast. Every kernel is ``@njit(cache=True)``.

Geometry (the tangent-circle construction behind the closed forms of Shkel & Lumelsky
2001 and LaValle 2006 §15.3.1; references §4.1). A query is first expressed in the start
frame with unit radius: start ``(0, 0, 0)``, goal ``(x, y, θ)``. The start's turning
circles have centres ``(0, ±1)``; the goal's have centres ``(x ∓ sin θ, y ± cos θ)``
(upper sign: L). For a straight segment of heading ψ leaving circle ``c1`` for circle
``c2``, with ``w = c2 - c1``:

* outer tangents (LSL, RSR): ``w = p (cos ψ, sin ψ)``;
* inner tangents: LSR ``w = R(ψ) (p, -2)``, RSL ``w = R(ψ) (p, 2)``, so
  ``p = sqrt(|w|² - 4)`` and ``ψ = arg(w · (p ± 2i))``;
* CCC (RLR, LRL): the middle circle touches both, ``|w| <= 4``; with
  ``A = acos(|w|/4)`` and ``γ = arg w`` the middle arc is ``π + 2A`` (the root longer
  than π, the only one that can be optimal); RLR ``t = π/2 + A - γ``,
  ``q = γ + A + π/2 - θ``; LRL ``t = γ + A + π/2``, ``q = θ - γ + A + π/2``.

Arc lengths are heading differences reduced to ``[0, 2π)``; a reduced angle close to 0
or 2π is snapped to 0, and a straight segment between two circles that coincide to
their rounding error (``1e-15`` of the query's size and coordinates, at least
``LEN_ATOL``) is treated as absent. These two rules make the degenerate queries exact
(start = goal, goal on a turning circle, goal straight ahead). "Close" is relative to
the query: an arc is snapped by at most ``ANG_TOL``, and only by as much as moves the end
point by ``END_RTOL · scale + END_ATOL`` (half of it for each of the two arcs; a change
δ of the first arc rotates the end about the start's circle centre, by at most
``δ (1 + |goal|)``, of the last about the goal's, by ``δ``), ``scale = max(|Δp|, |Δθ|)``
(radii) being a lower bound on every path's length. So a query smaller than the
tolerances is not answered by a path that misses it. The goal heading is kept in
``[-π, π)`` and ``1 - cos θ`` is computed as ``sin²θ / (1 + cos θ)`` where ``cos θ > 0``,
and ``|w|² - 4`` of the inner-tangent vectors ``w`` from the same-side vectors, so a
small query keeps its relative precision.

Speed. The per-query code is branch-free (selects only) and calls no libm function: sine,
cosine and arctangent are the polynomials below, accurate to 1–2 ulp, so LLVM
vectorizes the batch loops (AVX2/AVX-512 where the CPU has them). This is about 4× faster
than the same kernel calling libm ``sin``/``cos``/``atan2``/``hypot`` on the 2-core
development machine (see ``benchmarks/bench_dubins.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._compile_notice import install as _notice
from ..tolerances import WORD_TIE_RTOL

_notice()  # say once on stderr when these kernels compile (first use after install)

TWO_PI = 2.0 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
HALF_PI = 0.5 * math.pi
QUARTER_PI = 0.25 * math.pi
PI = math.pi
INF = math.inf
#: Largest angle (radians) from 0 or 2π that an arc is snapped to 0 by; smaller where
#: the snap would move the end point by more than ``END_RTOL * scale + END_ATOL``.
ANG_TOL = 1e-12
#: A snapped path ends within ``END_RTOL * scale + END_ATOL`` (radii and radians, plus
#: the rounding of the input) of the goal, ``scale = max(|Δp|/ρ, |Δθ|)``.
END_RTOL = 1e-12
END_ATOL = 8e-16
#: Absolute floor (radii) of the rounding error of the circle-centre vectors: circles
#: closer than their rounding error coincide.
LEN_ATOL = 5e-16
#: Relative tie tolerance on lengths: ``L_w <= L* (1 + TIE_RTOL)``.
TIE_RTOL = WORD_TIE_RTOL
#: The representative word is the first one within ``REP_RTOL`` (relative) of the
#: shortest: a word tied only to the tie tolerance is not returned as the path.
REP_RTOL = 1e-13
#: The absolute floors ``LEN_ATOL`` and ``END_ATOL`` are at most ``FLOOR_RTOL * scale``
#: and the rounding of the input coordinates counts for at most ``EPS_RTOL * scale``, so
#: no tolerance lets a path miss a small query, or one far from the origin, by more than
#: about ``1e-9`` of its size.
FLOOR_RTOL = 1e-10
EPS_RTOL = 1e-9
#: Representable range (see :mod:`ksynth._closed_form`): ``|Δp|/ρ <= MAX_RATIO`` (the
#: kernels square it) and a non-zero ``scale >= MIN_SCALE`` (radii; below, squares
#: underflow). Out of range, every output of the query is NaN.
MAX_RATIO = 1e150
MIN_SCALE = 1e-150
#: a query other than the identity at least this size in length units (smaller ones have
#: subnormal lengths, without relative precision)
MIN_SIZE = 1e-290
NAN = math.nan
#: Headings beyond this (rad) are reduced with the exact ``fmod`` first (the value of
#: ``ksynth._closed_form._MAX_ANGLE``, which the batch path applies).
MAX_ANGLE = 1e6

# sin/cos: Cody–Waite reduction by π/2 (π/2 split into two 30-bit parts and a remainder,
# from its decimal expansion 1.57079632679489661923132169163975144209858469968755...),
# then the Taylor series on [-π/4, π/4] (sin to r^15, cos to r^16; truncation < 5e-17).
_PIO2_1 = 1.570796325802803  # first 30 bits of π/2
_PIO2_2 = 9.920935791635221e-10  # next 30 bits
_PIO2_3 = 5.170182981794105e-19  # the rest
_TWO_OVER_PI = 2.0 / math.pi
_S3, _S5, _S7, _S9, _S11, _S13, _S15 = (
    (-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 8)
)
_C4, _C6, _C8, _C10, _C12, _C14, _C16 = ((-1.0) ** k / math.factorial(2 * k) for k in range(2, 9))

# atan on |u| <= tan(π/8): atan(u) = u + u³ Q(u²), Q the degree-10 Chebyshev interpolant
# (400 nodes on [0, tan²(π/8)]) of (atan(√t)/√t - 1)/t = Σ_{k>=1} (-1)^k t^(k-1)/(2k+1),
# converted to monomials; max error 1 ulp against numpy.arctan. Larger |u| use
# atan(z) = π/4 + atan((z - 1)/(z + 1)) and atan(1/z) = π/2 - atan(z).
_TAN_PI_8 = math.tan(math.pi / 8)
_A0, _A1, _A2, _A3, _A4, _A5, _A6, _A7, _A8, _A9, _A10 = (
    -0.3333333333333335,
    0.1999999999999655,
    -0.1428571428491054,
    0.11111111036688395,
    -0.09090905499469297,
    0.07692205322903164,
    -0.06664828935105085,
    0.05860930558351267,
    -0.05100042289500811,
    0.03965272704332466,
    -0.019690822004180538,
)

# Every function: cached, numpy error model (no Python-style checks such as division by
# zero, which would block vectorization). Helpers are inlined into the kernels at the
# numba IR level (inline="always"): LLVM vectorizes only a loop with no calls in it.


@njit(cache=True, error_model="numpy", inline="always")
def _sincos(x):  # pragma: no cover - compiled
    """``(sin x, cos x)``, 1–2 ulp, branch-free, for ``|x| <= 1e6`` (``k π/2`` exact for
    ``k < 2^23``); :mod:`ksynth.dubins` reduces larger headings with ``fmod`` first."""
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    r2 = r * r
    s = r + r * r2 * (
        _S3 + r2 * (_S5 + r2 * (_S7 + r2 * (_S9 + r2 * (_S11 + r2 * (_S13 + r2 * _S15)))))
    )
    c = (
        1.0
        - 0.5 * r2
        + r2
        * r2
        * (_C4 + r2 * (_C6 + r2 * (_C8 + r2 * (_C10 + r2 * (_C12 + r2 * (_C14 + r2 * _C16))))))
    )
    q = np.int64(k) & 3
    swap = (q & 1) == 1
    sin_sign = 1.0 - 2.0 * ((q >> 1) & 1)
    cos_sign = 1.0 - 2.0 * (((q + 1) >> 1) & 1)
    so = c if swap else s
    co = s if swap else c
    return sin_sign * so, cos_sign * co


@njit(cache=True, error_model="numpy", inline="always")
def _atan2(y, x):  # pragma: no cover - compiled
    """``atan2(y, x)`` in [-π, π], 1–2 ulp, branch-free; ``_atan2(0, 0) = 0``."""
    ax = abs(x)
    ay = abs(y)
    mx = max(ax, ay)
    mn = min(ax, ay)
    z = mn / (mx if mx > 0.0 else 1.0)
    big = z > _TAN_PI_8
    w = (z - 1.0) / (z + 1.0)
    u = w if big else z
    u2 = u * u
    poly = _A0 + u2 * (
        _A1
        + u2
        * (
            _A2
            + u2
            * (
                _A3
                + u2
                * (_A4 + u2 * (_A5 + u2 * (_A6 + u2 * (_A7 + u2 * (_A8 + u2 * (_A9 + u2 * _A10))))))
            )
        )
    )
    a = u + u * u2 * poly
    a = a + (QUARTER_PI if big else 0.0)
    a = (HALF_PI - a) if ay > ax else a
    a = (PI - a) if x < 0.0 else a
    return -a if y < 0.0 else a


@njit(cache=True, error_model="numpy", inline="always")
def _acos01(c):  # pragma: no cover - compiled
    """``acos(c)`` for ``c`` in [0, 1]."""
    return _atan2(math.sqrt((1.0 - c) * (1.0 + c)), c)


@njit(cache=True, error_model="numpy", inline="always")
def _snap(a, thr):  # pragma: no cover - compiled
    """``a`` reduced to ``[0, 2π)``, taken as 0 within ``thr`` of 0 or 2π (a small
    negative ``a`` is tested before the reduction, which would round it to 2π)."""
    r = a - TWO_PI * np.floor(a * INV_TWO_PI)
    return 0.0 if (r < thr) | (r > TWO_PI - thr) | (abs(a) < thr) else r


@njit(cache=True, error_model="numpy", inline="always")
def _local(x0, y0, t0, x1, y1, t1, rho):  # pragma: no cover - compiled
    """Goal in the start frame, unit radius: ``(x, y, θ, eps)``, θ in [-π, π) (not
    reduced to [0, 2π), so that a small negative heading keeps its relative precision),
    ``eps`` the absolute rounding error of the three (from the size of the coordinates,
    and of the heading difference where it must be reduced), ``ax = max(|Δx|, |Δy|)/ρ``
    (without the squares that may underflow) and whether the query is not the identity."""
    s, c = _sincos(t0)
    dx = x1 - x0
    dy = y1 - y0
    x = (c * dx + s * dy) / rho
    y = (c * dy - s * dx) / rho
    d = t1 - t0
    th = d - TWO_PI * np.floor((d + PI) * INV_TWO_PI)
    eps = 1e-15 * (abs(x0) + abs(y0) + abs(x1) + abs(y1)) / rho
    eps += 1e-15 * abs(d) if abs(d) > PI else 0.0
    ax = max(abs(dx), abs(dy)) / rho
    nz = (dx != 0.0) | (dy != 0.0) | (th != 0.0)
    return x, y, th, eps, ax, nz


@njit(cache=True, error_model="numpy", inline="always")
def _words(x, y, th, eps, ax):  # pragma: no cover - compiled
    """All six words at unit radius: 18 segment lengths ``(t, p, q)`` in WORDS order, 6
    lengths (inf for an infeasible word) and the scale of the query. ``eps`` is the
    rounding error of the input and ``ax`` the larger coordinate offset (see
    :func:`_local`)."""
    st, ct = _sincos(th)
    # 1 - cos θ without cancellation (sin²θ / (1 + cos θ) where cos θ > 0)
    vers = (st * st / (1.0 + ct)) if ct > 0.0 else (1.0 - ct)
    g = math.sqrt(x * x + y * y)
    # the size of the query (a lower bound on every path's length) and how close to the
    # goal a path must end
    scale = max(max(g, ax), abs(th))
    # tolerances relative to the query: the floors and the rounding of the coordinates
    # count only up to a small fraction of its size
    eps = min(eps, EPS_RTOL * scale)
    floor = FLOOR_RTOL * scale
    tol_end = END_RTOL * scale + min(END_ATOL, floor) + eps
    # snapping the first arc by δ moves the end by at most δ (1 + |g|) (a rotation about
    # the start's circle centre), snapping the last arc by at most δ (about the goal's)
    thr_t = min(ANG_TOL, tol_end / (2.0 * (1.0 + g)))
    thr_q = min(ANG_TOL, 0.5 * tol_end)
    # rounding error of the circle-centre vectors, and the margin of the tests on them
    erel = eps + 1e-15 * (abs(x) + abs(y) + abs(st) + vers)
    tol = erel + min(LEN_ATOL, floor)
    vlx = x - st  # goal L centre - start L centre (0, 1)
    vly = y - vers
    vrx = x + st  # goal R centre - start R centre (0, -1)
    vry = y + vers
    wlry = vry - 2.0  # (vrx, wlry): goal R centre - start L centre
    wrly = vly + 2.0  # (vlx, wrly): goal L centre - start R centre
    dl = math.sqrt(vlx * vlx + vly * vly)
    dr = math.sqrt(vrx * vrx + vry * vry)
    # |w|^2 - 4 of the inner-tangent vectors without cancellation, and its rounding error
    # (from the components, not the rounded norms: exact where they are, as on a grid)
    dlr2 = vrx * vrx + vry * (vry - 4.0)
    elr = (2.0 * dr + 4.0) * erel + 1e-15 * (dr * dr + 4.0 * abs(vry))
    drl2 = vlx * vlx + vly * (vly + 4.0)
    erl = (2.0 * dl + 4.0) * erel + 1e-15 * (dl * dl + 4.0 * abs(vly))
    gl = _atan2(vly, vlx)
    gr = _atan2(vry, vrx)
    # LSL: when the L circles coincide the path is one arc of θ
    deg = dl <= tol
    t0 = _snap(th, thr_t) if deg else _snap(gl, thr_t)
    p0 = 0.0 if deg else dl
    q0 = 0.0 if deg else _snap(th - gl, thr_q)
    # RSR
    deg = dr <= tol
    t1 = _snap(-th, thr_t) if deg else _snap(-gr, thr_t)
    p1 = 0.0 if deg else dr
    q1 = 0.0 if deg else _snap(gr - th, thr_q)
    # LSR (circles tangent to within the rounding of |w|² - 4: no straight segment)
    p2 = math.sqrt(dlr2) if dlr2 > elr else 0.0
    psi = _atan2(wlry * p2 + 2.0 * vrx, vrx * p2 - 2.0 * wlry)
    t2 = _snap(psi, thr_t)
    q2 = _snap(psi - th, thr_q)
    # RSL
    p3 = math.sqrt(drl2) if drl2 > erl else 0.0
    psi = _atan2(wrly * p3 - 2.0 * vlx, vlx * p3 + 2.0 * wrly)
    t3 = _snap(-psi, thr_t)
    q3 = _snap(th - psi, thr_q)
    # RLR
    a = _acos01(min(dr * 0.25, 1.0))
    t4 = _snap(HALF_PI + a - gr, thr_t)
    p4 = PI + 2.0 * a
    q4 = _snap(gr + a + HALF_PI - th, thr_q)
    # LRL
    a = _acos01(min(dl * 0.25, 1.0))
    t5 = _snap(gl + a + HALF_PI, thr_t)
    p5 = PI + 2.0 * a
    q5 = _snap(th - gl + a + HALF_PI, thr_q)
    len0 = t0 + p0 + q0
    len1 = t1 + p1 + q1
    len2 = (t2 + p2 + q2) if dlr2 >= -elr else INF
    len3 = (t3 + p3 + q3) if drl2 >= -erl else INF
    len4 = (t4 + p4 + q4) if dr <= 4.0 + tol else INF
    len5 = (t5 + p5 + q5) if dl <= 4.0 + tol else INF
    return (
        (t0, p0, q0, t1, p1, q1, t2, p2, q2, t3, p3, q3, t4, p4, q4, t5, p5, q5),
        (len0, len1, len2, len3, len4, len5),
        scale,
    )


@njit(cache=True, error_model="numpy", inline="always")
def _in_range(ax, nz, scale, r):  # pragma: no cover - compiled
    """Whether the query lies in the representable range (constants ``MAX_RATIO`` ...);
    False for NaN."""
    small = nz & ((scale < MIN_SCALE) | (scale * r < MIN_SIZE))
    return (ax <= MAX_RATIO) & (not small)


@njit(cache=True, error_model="numpy", inline="always")
def _min6(lens):  # pragma: no cover - compiled
    a, b, c, d, e, f = lens
    return min(min(min(a, b), min(c, d)), min(e, f))


@njit(cache=True, error_model="numpy", inline="always")
def _pick(lens):  # pragma: no cover - compiled
    """Best normalised length, tie bits (bit w: word w tied), representative (the first
    word within ``REP_RTOL`` of the best: the shortest, up to rounding)."""
    best = _min6(lens)
    lim = best + TIE_RTOL * best
    lim_rep = best + REP_RTOL * best
    bits = 0
    rep = 5
    for w in range(5, -1, -1):
        tied = lens[w] <= lim
        bits |= np.int64(tied) << w
        rep = w if lens[w] <= lim_rep else rep
    return best, bits, rep


@njit(cache=True, error_model="numpy", inline="always")
def _select(rep, a0, a1, a2, a3, a4, a5):  # pragma: no cover - compiled
    """``(a0, ..., a5)[rep]`` as a chain of selects (vectorizes; a tuple index does not)."""
    r = a5
    r = a4 if rep == 4 else r
    r = a3 if rep == 3 else r
    r = a2 if rep == 2 else r
    r = a1 if rep == 1 else r
    return a0 if rep == 0 else r


# Batch kernels work in blocks of _BLOCK queries: a scalar loop copies the block's inputs
# from the (n, 3) arrays into contiguous rows of a small buffer, then a branch-free loop
# over the rows does the work. LLVM vectorizes the second loop (it does not vectorize one
# that reads the interleaved (n, 3) layout), about 4x faster overall.
_BLOCK = 256


@njit(cache=True, error_model="numpy", inline="always")
def _load(start, goal, rho, b0, m, buf):  # pragma: no cover - compiled
    for j in range(m):
        i = b0 + j
        buf[0, j] = start[i, 0]
        buf[1, j] = start[i, 1]
        buf[2, j] = start[i, 2]
        buf[3, j] = goal[i, 0]
        buf[4, j] = goal[i, 1]
        buf[5, j] = goal[i, 2]
        buf[6, j] = rho[i]


#: Modes of :func:`batch_kernel`.
DISTANCE, ALL_WORDS, SHORTEST = 0, 1, 2


@njit(cache=True, error_model="numpy", nogil=True)
def batch_kernel(
    mode, start, goal, rho, length, lens, segs6, word, segs, ties
):  # pragma: no cover - compiled
    """Every batch query type in one compiled function (one compilation, ~7 s cold).

    ``start, goal`` are ``(n, 3)``, ``rho`` is ``(n,)``, all C-contiguous float64.

    * ``DISTANCE``: ``length[n]`` = optimal lengths.
    * ``ALL_WORDS``: ``lens[n, 6]`` and ``segs6[n, 6, 3]``, every word (inf and zero
      segments where infeasible).
    * ``SHORTEST``: ``length[n]``, ``segs[n, 3]`` of the representative ``word[n]`` (int8,
      the first tied word in WORDS order) and ``ties[n, 6]``.

    Returns the number of queries out of the representable range (see ``_in_range``),
    whose outputs are NaN (word 0, no ties). Unused outputs may be size-0 arrays. The mode test is loop-invariant, so LLVM unswitches
    it and vectorizes each version of the inner loop. The GIL is released, so threads can
    split a batch. (A ``prange`` version over blocks hits a numba parfors assertion with
    the inlined helpers; on the shared 2-core machine it would gain at most ~1.45x.)
    """
    n = rho.shape[0]
    buf = np.empty((7, _BLOCK))
    res = np.empty((24, _BLOCK))
    code = np.empty((2, _BLOCK), dtype=np.int64)
    nbad = 0
    for b0 in range(0, n, _BLOCK):
        m = min(_BLOCK, n - b0)
        _load(start, goal, rho, b0, m, buf)
        x0, y0, t0, x1, y1, t1, rr = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6]
        for j in range(m):
            r = rr[j]
            x, y, th, e, ax, nz = _local(x0[j], y0[j], t0[j], x1[j], y1[j], t1[j], r)
            sg, ln, scale = _words(x, y, th, e, ax)
            if mode == DISTANCE:
                best = _min6(ln)
                ok = _in_range(ax, nz, scale, r)
                nbad += np.int64(not ok)
                length[b0 + j] = best * r if ok else NAN
            elif mode == ALL_WORDS:
                ok = _in_range(ax, nz, scale, r)
                nbad += np.int64(not ok)
                for w in range(6):
                    fin = ln[w] < INF
                    res[w, j] = ln[w] * r if ok else NAN
                    for k in range(3):
                        res[6 + 3 * w + k, j] = (sg[3 * w + k] * r if fin else 0.0) if ok else NAN
            else:
                best, bits, rep = _pick(ln)
                ok = _in_range(ax, nz, scale, r)
                nbad += np.int64(not ok)
                res[0, j] = best * r if ok else NAN
                a = _select(rep, sg[0], sg[3], sg[6], sg[9], sg[12], sg[15]) * r
                b = _select(rep, sg[1], sg[4], sg[7], sg[10], sg[13], sg[16]) * r
                c = _select(rep, sg[2], sg[5], sg[8], sg[11], sg[14], sg[17]) * r
                res[1, j] = a if ok else NAN
                res[2, j] = b if ok else NAN
                res[3, j] = c if ok else NAN
                code[0, j] = rep
                code[1, j] = bits if ok else 0
        if mode == ALL_WORDS:
            for j in range(m):
                i = b0 + j
                for w in range(6):
                    lens[i, w] = res[w, j]
                    for k in range(3):
                        segs6[i, w, k] = res[6 + 3 * w + k, j]
        elif mode == SHORTEST:
            for j in range(m):
                i = b0 + j
                length[i] = res[0, j]
                segs[i, 0] = res[1, j]
                segs[i, 1] = res[2, j]
                segs[i, 2] = res[3, j]
                word[i] = code[0, j]
                bits = code[1, j]
                for w in range(6):
                    ties[i, w] = (bits >> w) & 1
    return nbad


@njit(cache=True, error_model="numpy")
def distance_scalar(x0, y0, t0, x1, y1, t1, r):  # pragma: no cover - compiled
    """One query's length (NaN out of the representable range): the ``length`` of
    :func:`shortest_scalar`, without the tuple (the scalar ``distance`` is latency-bound)."""
    x, y, th, e, ax, nz = _local(x0, y0, t0, x1, y1, t1, r)
    _, ln, scale = _words(x, y, th, e, ax)
    best = _min6(ln)
    return best * r if _in_range(ax, nz, scale, r) else NAN


@njit(cache=True, error_model="numpy")
def distance_query(x0, y0, t0, x1, y1, t1, r):  # pragma: no cover - compiled
    """The scalar ``distance`` with its checks compiled in (latency-bound: the caller's only
    test is ``d >= 0``): NaN when an input is not finite, ``r`` is not > 0 or the query is
    out of the representable range (the caller's batch path then raises the error that
    names it), else :func:`distance_scalar` of the query, headings beyond ``MAX_ANGLE``
    first reduced with the exact ``fmod`` as the batch path reduces them (the same bits)."""
    ok = (
        math.isfinite(x0)
        and math.isfinite(y0)
        and math.isfinite(t0)
        and math.isfinite(x1)
        and math.isfinite(y1)
        and math.isfinite(t1)
        and math.isfinite(r)
    )
    if not (ok and r > 0.0):
        return NAN
    if abs(t0) > MAX_ANGLE:
        t0 = np.fmod(t0, TWO_PI)
    if abs(t1) > MAX_ANGLE:
        t1 = np.fmod(t1, TWO_PI)
    return distance_scalar(x0, y0, t0, x1, y1, t1, r)


@njit(cache=True, error_model="numpy")
def shortest_scalar(x0, y0, t0, x1, y1, t1, r):  # pragma: no cover - compiled
    """One query: ``(word, t, p, q, length, tie_bits)``, lengths in length units (NaN
    out of the representable range).

    The same operations as :func:`batch_kernel`, so the same numbers to the last bit.
    """
    x, y, th, e, ax, nz = _local(x0, y0, t0, x1, y1, t1, r)
    sg, ln, scale = _words(x, y, th, e, ax)
    best, bits, rep = _pick(ln)
    if not _in_range(ax, nz, scale, r):
        return rep, NAN, NAN, NAN, NAN, bits
    return (
        rep,
        _select(rep, sg[0], sg[3], sg[6], sg[9], sg[12], sg[15]) * r,
        _select(rep, sg[1], sg[4], sg[7], sg[10], sg[13], sg[16]) * r,
        _select(rep, sg[2], sg[5], sg[8], sg[11], sg[14], sg[17]) * r,
        best * r,
        bits,
    )
