"""Numba kernels of :mod:`ksynth.reeds_shepp` (internal; imported on first use).

Everything here works in *normalised* units: the goal is expressed in the start frame and
divided by the turning radius, so the car turns on unit circles. The base formulas are
Reeds & Shepp (1990) §8, equations 8.1–8.11, as restated in references §4.2; the other 36
words come from the timeflip, reflect and backwards symmetries. The slot order of the 48
words is the table :data:`ksynth.reeds_shepp.WORDS`; it is fixed by the constants ``_LSL``
... ``_CCSCC`` below, and the tests check every slot's signs and letters against that
table.

Accuracy at every scale. The circle-centre vectors are computed with ``1 - cos φ`` as
``sin²φ / (1 + cos φ)`` (where ``cos φ > 0``), and the quantity ``|w|² - 4`` of the
vectors ``w`` between a left and a right circle (``|w|`` near 2 for a small query) as
``|w'|² ± 4 w'_y`` from the corresponding same-side vector ``w'``, so both carry a
rounding error proportional to the size of the query, not to the radius. A small first
arc is the argument of a product of vectors, not a sum of angles near π (see the base
formulas below).

Snapping and verification. Feasibility tests of the formulas (``t >= 0``, ``u <= 0``, ...)
accept ``ANG_TOL`` for angles and the rounding error ``eps`` of the circle-centre vectors
for distances, and clamp, so exactly degenerate goals (a straight line, a single arc, the
start itself) are not lost to rounding. The CSC word ``L+S+L+`` treats the direction of
its straight segment as uncertain by ``eps/u`` when the segment is short: turning that
direction by ``δ`` moves the end point by only ``u δ``; a segment below ``eps`` is
dropped, so a goal on a turning circle gives exactly one arc; circles tangent to within
the rounding error of ``D = |w|² - 4`` are tangent (no straight segment, or ``u = 0``
in the CCCC words). These margins are absolute,
so on a query smaller than them a clamped candidate need not reach the goal: every
candidate whose formula clamped something is therefore simulated (:func:`_misses`) and
kept only if it ends within ``END_RTOL · scale + END_ATOL`` of the goal (plus the
rounding of the input), ``scale = max(|Δp|/ρ, |Δθ|)`` being a lower bound on every
path's length. A candidate that clamped nothing is exact up to rounding and is not
simulated, so random queries pay nothing for the check.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .._compile_notice import install as _notice
from ..tolerances import WORD_TIE_RTOL

_notice()  # say once on stderr when these kernels compile (first use after install)

PI = math.pi
HALF_PI = 0.5 * math.pi
TWO_PI = 2.0 * math.pi
INF = math.inf

#: Angular margin of the feasibility tests (radians; lengths in units of the radius).
ANG_TOL = 1e-12
#: Absolute floor of the rounding error of the circle-centre vectors (radii): the
#: rounding of a coordinate of order ρ, so that a goal given on a turning circle to that
#: accuracy is still reached by one arc.
LEN_ATOL = 5e-16
#: A clamped candidate is kept only if it ends within ``END_RTOL * scale + END_ATOL``
#: (radii and radians) of the goal, plus the rounding of the input.
END_RTOL = 1e-12
END_ATOL = 8e-16
#: A first arc computed from the shared angles of the centre vectors (one atan2 each per
#: query, sums of angles near π: an absolute rounding error of ~1e-15) is recomputed as
#: the argument of a product of vectors (accurate relative to a small arc) below this.
SMALL_ARC = 0.05
#: Two words tie when their lengths differ by at most ``TIE_RTOL * L*``.
TIE_RTOL = WORD_TIE_RTOL
#: The representative is the first word within ``REP_RTOL * L*`` of the shortest (the
#: shortest up to a few ulps): a word tied only to ``TIE_RTOL`` is not the returned path
#: (far sideways goals tie non-extremal words to 1e-13).
REP_RTOL = 1e-15
#: The floors ``LEN_ATOL``, ``END_ATOL`` count for at most ``FLOOR_RTOL * scale`` and
#: the rounding of the input coordinates for at most ``EPS_RTOL * scale``, so that no
#: margin lets a candidate miss a small (or far) query by more than ~1e-9 of its size.
FLOOR_RTOL = 1e-10
EPS_RTOL = 1e-9
#: Representable range, as in :mod:`ksynth._closed_form`; out of it the length is NaN.
MAX_RATIO = 1e150
MIN_SCALE = 1e-150
MIN_SIZE = 1e-290
NAN = math.nan
#: Headings beyond this (rad) are reduced with the exact ``fmod`` first (the value of
#: ``ksynth._closed_form._MAX_ANGLE``, which the batch path applies).
MAX_ANGLE = 1e6
#: A lower bound prunes a word only when it exceeds the best length by
#: ``PRUNE_RTOL * (1 + best)`` (units of ρ; at least the tie tolerance).
PRUNE_RTOL = 1e-8

NWORDS = 48
NSEG = 5

# First slot of each family; the variant k = 0..3 (identity, timeflip, reflect, both) adds k.
_LSL = 0  # 8.1   L+ S+ L+
_LSR = 4  # 8.2   L+ S+ R+
_CCC = 8  # 8.3   L+ R- L+      (C|C|C, forward and backwards formula)
_CCCM = 12  # 8.4 L+ R- L-      (C|CC)
_CCCB = 16  # 8.4 backwards: L- R- L+ (CC|C)
_CCCCA = 20  # 8.7  L+ R+ L- R-  (CC_u|C_uC)
_CCCCB = 24  # 8.8  L+ R- L- R+  (C|C_uC_u|C)
_CCSCA = 28  # 8.9  L+ R- S- L-  (C|C_{π/2}SC)
_CCSCB = 32  # 8.10 L+ R- S- R-
_CCSCC_ = 36  # 8.9 backwards:  L- S- R- L+  (CSC_{π/2}|C)
_CCSCD = 40  # 8.10 backwards: R- S- R- L+
_CCSCC = 44  # 8.11 L+ R- S- L- R+ (C|C_{π/2}SC_{π/2}|C)

# Letters of each block of four slots in execution order (variants 2 and 3 swap L and R);
# KAPPA[k, i] is the curvature (+1 L, 0 S, -1 R) of segment i of slot k.
_BLOCK_LETTERS = (
    "LSL", "LSR", "LRL", "LRL", "LRL", "LRLR", "LRLR", "LRSL", "LRSR", "LSRL", "RSRL", "LRSLR",
)  # fmt: skip


def _kappa_table() -> np.ndarray:
    table = np.zeros((NWORDS, NSEG))
    for b, letters in enumerate(_BLOCK_LETTERS):
        for k in range(4):
            for i, ch in enumerate(letters):
                kap = {"L": 1.0, "S": 0.0, "R": -1.0}[ch]
                table[4 * b + k, i] = -kap if k >= 2 else kap
    return table


KAPPA = _kappa_table()


@njit(cache=True, inline="always")
def _wrap(a: float) -> float:
    """Angle in (-π, π] for ``-3π < a <= 3π`` (the sums of a few angles met here); values
    already in (-π, π] are returned unchanged. Branch-free (two selects)."""
    return a - (TWO_PI if a > PI else 0.0) + (TWO_PI if a <= -PI else 0.0)


@njit(cache=True, inline="always")
def _wrap_any(a: float) -> float:
    """Angle in (-π, π] for any finite ``a`` (input headings)."""
    r = a - TWO_PI * math.floor((a + PI) * (1.0 / TWO_PI))
    return PI if r <= -PI else r


@njit(cache=True, inline="always")
def _mod2pi(a: float) -> float:
    """Angle in [0, 2π)."""
    r = _wrap(a)
    if r < 0.0:
        r += TWO_PI
    return r


# --- base formulas ----------------------------------------------------------------------
# Start at the origin, goal (X, Y, P) (one of the symmetric variants of the query). The
# circle-centre vector of the formula, ``w = (X - sin P, Y - 1 + cos P)`` (the start's
# left circle to the goal's left circle) or ``w = (X + sin P, Y - 1 - cos P)`` (left to
# right), is given by its components ``(wx, wy)`` and norm ``n``; a left-to-right vector
# also comes with ``D = n² - 4`` and its rounding error ``eD`` (accurate where ``n`` is
# near 2). Each formula's first arc is ``t = arg w + α(u)``; it is computed as the
# argument of the product ``w z`` with ``z`` an (unnormalised) complex number of
# argument ``α``, so that a small ``t`` is accurate relative to the query and not only
# to the rounding of an angle near π (see :func:`_arg`). Where α is a cheap function of
# ``u`` (8.1, 8.3, 8.10) the sum ``th + α`` of the shared angle ``th = arg w`` is used
# instead unless it is below ``SMALL_ARC``. Each formula returns
# ``(ok, snapped, t, u, v)``: ``snapped`` says a value was clamped to a bound, so the
# candidate must be simulated before it is kept. ``cut`` is the length above which the
# word is not wanted (inf: compute everything); a pruned word returns ok = False.


@njit(cache=True, inline="always")
def _arg(im, re):
    """``atan2(im, re)`` in (-π, π], with signed zeros made +0: the zero vector has
    argument 0, as ``atan2(0, 0)`` in the reference formulas."""
    return math.atan2(im + 0.0, re + 0.0)


@njit(cache=True, inline="always")
def _lsl(wx, wy, th, n, P, eps, cut):
    """8.1 L+ S+ L+ (t, u, v): t, v >= 0, so t + v = mod2π(P) and the length is u + mod2π(P)."""
    u = n
    m = _mod2pi(P)
    if u + m > cut:
        return False, False, 0.0, 0.0, 0.0
    if abs(th) < SMALL_ARC:
        th = _arg(wy, wx)
    # feasible first arcs: t in [lo, hi] (t and v = m - t both in [0, π])
    lo = max(0.0, m - PI)
    hi = min(PI, m)
    if th < lo:
        d = lo - th
        t = lo
        if th < 0.0:
            d2 = th + TWO_PI - hi
            if d2 < d:
                d = d2
                t = hi
    elif th > hi:
        d = th - hi
        t = hi
        d2 = lo - th + TWO_PI
        if d2 < d:
            d = d2
            t = lo
    else:
        d = 0.0
        t = th
    if u <= eps:
        # a straight segment below the rounding error of the centres is no segment, and
        # the two arcs are one (the first is 0 unless the turn exceeds π)
        return True, True, lo, 0.0, m - lo
    if d > 0.0:
        # the direction of a straight segment of length u is only known to about eps / u,
        # and turning it by d moves the end point by u d
        if d > ANG_TOL + eps / u:
            return False, False, 0.0, 0.0, 0.0
        return True, True, t, u, m - t
    return True, False, t, u, m - t


@njit(cache=True, inline="always")
def _lsr(wx, wy, D, eD, P, cut):
    """8.2 L+ S+ R+ (t, u, v): t, v >= 0; ``u = sqrt(n² - 4)``, ``t = arg w + atan2(2, u)``."""
    if D < -eD:
        return False, False, 0.0, 0.0, 0.0
    snap = D <= eD  # tangent circles, to rounding: no straight segment
    u = math.sqrt(D) if not snap else 0.0
    if u + abs(_wrap(P)) > cut:  # t - v = M(P)
        return False, False, 0.0, 0.0, 0.0
    t = _arg(wy * u + 2.0 * wx, wx * u - 2.0 * wy)  # arg(w (u + 2i))
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = snap or t < 0.0 or v < 0.0
    return True, snap, max(t, 0.0), u, max(v, 0.0)


@njit(cache=True, inline="always")
def _lrl(wx, wy, th, n, P, eps, cut):
    """8.3/8.4 L+ R- L± (t, u, v): t >= 0, u <= 0, v of either sign; ``u = -2 asin(n/4)``,
    ``t = arg w + u/2 + π``."""
    if n > 4.0 + 2.0 * eps or 0.5 * n > cut:  # |u| = 2 asin(n/4) >= n/2
        return False, False, 0.0, 0.0, 0.0
    q = min(0.25 * n, 1.0)
    u = -2.0 * math.asin(q)
    if -u + abs(_wrap(P + u)) > cut:  # t - u + v = P, so |t| + |v| >= |M(P + u)|
        return False, False, 0.0, 0.0, 0.0
    t = _wrap(th + 0.5 * u + PI)
    if abs(t) < SMALL_ARC:
        cq = math.sqrt((1.0 - q) * (1.0 + q))  # e^{iu/2} = cq - i q
        t = _arg(wx * q - wy * cq, -(wx * cq + wy * q))  # arg(-w e^{iu/2})
    if t < -ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = n > 4.0 or t < 0.0
    t = max(t, 0.0)
    v = _wrap(P - t + u)
    return True, snap, t, u, v


@njit(cache=True, inline="always")
def _lrlr_a(wx, wy, n, D, eD, P, cut):
    """8.7 L+ R+ L- R- (t, u, -u, v): t >= 0, 0 <= u <= π/3, v <= 0."""
    # cos u = (2 + n)/4, so 1 - cos u = (2 - n)/4 = -D / (4 (2 + n))
    if D > eD:
        return False, False, 0.0, 0.0, 0.0
    snap = D >= -eD  # D within its rounding error of 0: u = 0
    w = -D / (4.0 * (2.0 + n)) if not snap else 0.0
    u = 2.0 * math.asin(math.sqrt(0.5 * w))  # acos(1 - w), accurate for small w
    if 2.0 * u + abs(_wrap(P + 2.0 * u)) > cut:  # t - 2u - v = P
        return False, False, 0.0, 0.0, 0.0
    cu = 1.0 - w
    su = math.sqrt(w * (2.0 - w))
    # τω(u, -u) with δ = 2u: A = sin u - sin 2u, B = cos u - cos 2u - 1, and
    # atan2(ηA - ξB, ξA + ηB) = arg w + atan2(-B, A) = arg w + π/2 + u (cos u > 1/2 here),
    # the argument of w i e^{iu}; its t2 = (2 cos u - 1)^2 is never negative, so τ = M(t1)
    t = _arg(wx * cu - wy * su, -(wx * su + wy * cu))
    v = _wrap(t - 2.0 * u - P)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = snap or t < 0.0 or v > 0.0
    return True, snap, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrlr_b(wx, wy, D, eD, P, cut):
    """8.8 L+ R- L- R+ (t, u, u, v): t, v >= 0, -π/2 <= u <= 0."""
    # cos u = (20 - n²)/16, so 1 - cos u = D / 16
    if D < -eD or D > 16.0 + eD:
        return False, False, 0.0, 0.0, 0.0
    snap = D <= eD or D > 16.0  # D within its rounding error of 0: u = 0
    w = min(D / 16.0, 1.0) if D > eD else 0.0
    u = -2.0 * math.asin(math.sqrt(0.5 * w))  # -acos(1 - w)
    if -2.0 * u + abs(_wrap(P)) > cut:  # t - v = P
        return False, False, 0.0, 0.0, 0.0
    a = 1.0 + w  # 2 - cos u
    su = -math.sqrt(w * (2.0 - w))
    # τω(u, u) with δ = 0: A = sin u, B = cos u - 2; t2 = 5 - 4 cos u > 0, so τ = M(t1),
    # t1 = arg w + atan2(2 - cos u, sin u) = arg(w (sin u + i (2 - cos u)))
    t = _arg(wx * a + wy * su, wx * su - wy * a)
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = snap or t < 0.0 or v < 0.0
    return True, snap, max(t, 0.0), u, max(v, 0.0)


@njit(cache=True, inline="always")
def _lrsl(wx, wy, n, P, eps, cut):
    """8.9 L+ R- S- L- (t, -π/2, u, v): t >= 0, u <= 0, v <= 0."""
    rsq = n * n
    if rsq < 8.0 - 8.0 * eps:  # u = 2 - sqrt(n^2 - 4) <= 0
        return False, False, 0.0, 0.0, 0.0
    r = math.sqrt(rsq - 4.0)
    u = min(2.0 - r, 0.0)
    if HALF_PI - u + abs(_wrap(P - HALF_PI)) > cut:  # t + π/2 + v = P
        return False, False, 0.0, 0.0, 0.0
    t = _arg(wx * r - 2.0 * wy, -2.0 * wx - wy * r)  # arg w + atan2(r, -2) = arg(w (-2 + ir))
    v = _wrap(P - HALF_PI - t)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = r < 2.0 or t < 0.0 or v > 0.0
    return True, snap, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrsr(wx, wy, th, n, D, eD, P, cut):
    """8.10 L+ R- S- R- (t, -π/2, u, v): t >= 0, u <= 0, v <= 0; ``u = 2 - n``."""
    if D < -eD:
        return False, False, 0.0, 0.0, 0.0
    snap = D <= eD  # tangent circles, to rounding: no straight segment
    u = -D / (2.0 + n) if not snap else 0.0
    if HALF_PI - u + abs(_wrap(P - HALF_PI)) > cut:  # t + π/2 - v = P
        return False, False, 0.0, 0.0, 0.0
    t = _wrap(th + HALF_PI)
    if abs(t) < SMALL_ARC:
        t = _arg(wx, -wy)  # arg w + π/2: the angle of (-η, ξ)
    v = _wrap(t + HALF_PI - P)
    if t < -ANG_TOL or v > ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = snap or t < 0.0 or v > 0.0
    return True, snap, max(t, 0.0), u, min(v, 0.0)


@njit(cache=True, inline="always")
def _lrslr(wx, wy, D, eD, P, cut):
    """8.11 L+ R- S- L- R+ (t, -π/2, u, -π/2, v): t, v >= 0, u <= 0."""
    if D < 16.0 - eD:  # u = 4 - sqrt(n^2 - 4) <= 0
        return False, False, 0.0, 0.0, 0.0
    a = math.sqrt(max(D, 16.0))  # 4 - u
    u = 4.0 - a
    if PI - u + abs(_wrap(P)) > cut:  # t - v = P
        return False, False, 0.0, 0.0, 0.0
    # atan2((4-u)ξ - 2η, -2ξ + (u-4)η) = arg(w (-2 + i (4 - u)))
    t = _arg(wx * a - 2.0 * wy, -2.0 * wx - wy * a)
    v = _wrap(t - P)
    if t < -ANG_TOL or v < -ANG_TOL:
        return False, False, 0.0, 0.0, 0.0
    snap = D < 16.0 or t < 0.0 or v < 0.0
    return True, snap, max(t, 0.0), u, max(v, 0.0)


# --- storing a candidate ---------------------------------------------------------------


@njit(cache=True)
def _misses(k, s0, s1, s2, s3, s4, x, y, phi, tol):
    """Whether slot ``k`` with signed segments ``s0..s4`` (execution order, unit radius)
    ends farther than ``tol`` from ``(x, y, phi)`` in a coordinate or the heading.

    Arcs are integrated through their chords ``2 sin(s/2)``, accurate for short arcs.
    """
    th = 0.0
    px = 0.0
    py = 0.0
    segs = (s0, s1, s2, s3, s4)
    for i in range(NSEG):
        s = segs[i]
        if s == 0.0:
            continue
        kap = KAPPA[k, i]
        if kap == 0.0:
            px += s * math.cos(th)
            py += s * math.sin(th)
        else:
            chord = 2.0 * math.sin(0.5 * s)
            mid = th + 0.5 * kap * s
            px += chord * math.cos(mid)
            py += chord * math.sin(mid)
            th += kap * s
    return abs(px - x) > tol or abs(py - y) > tol or abs(_wrap_any(th - phi)) > tol


@njit(cache=True, inline="always")
def _put(lens, segs, k, sg, rev, n, a, b, c, d, e, snap, x, y, phi, tol):
    """Store candidate ``sg * (a, b, c, d, e)[:n]`` (reversed if ``rev``) in slot ``k``.

    Keeps the shorter candidate when the slot already holds one (C|C|C comes from the
    forward and the backwards formula). A ``snap``-ped candidate is first simulated and
    dropped if it misses the goal ``(x, y, phi)`` by more than ``tol`` plus the rounding of
    its own length. Returns the slot's length.
    """
    length = abs(a) + abs(b) + abs(c)
    if n >= 4:
        length += abs(d)
    if n >= 5:
        length += abs(e)
    if length >= lens[k]:
        return lens[k]
    if n == 3:
        d = 0.0
        e = 0.0
        if rev:
            a, c = c, a
    elif n == 4:
        e = 0.0
        if rev:
            a, b, c, d = d, c, b, a
    elif rev:
        a, b, d, e = e, d, b, a
    a *= sg
    b *= sg
    c *= sg
    d *= sg
    e *= sg
    if snap and _misses(k, a, b, c, d, e, x, y, phi, tol + 4e-16 * length):
        return lens[k]
    lens[k] = length
    row = segs[k]
    row[0] = a
    row[1] = b
    row[2] = c
    row[3] = d
    row[4] = e
    return length


@njit(cache=True)
def _solve(x, y, phi, eps, ax, lens, segs, prune):
    """Fill ``lens[48]`` and ``segs[48, 5]`` for the normalised goal ``(x, y, phi)``.

    ``eps`` is the absolute rounding error of the goal's normalised coordinates and
    heading, ``ax`` its larger normalised coordinate offset (see :func:`_normalise`).

    With ``prune`` a word whose cheap lower bound exceeds the best length found so far by
    more than ``PRUNE_RTOL`` is skipped (its length stays inf); every word within the tie
    tolerance of the optimum is still computed. Returns the shortest length.

    Variant k of a base formula is evaluated at (timeflip ``(-x, y, -φ)``, reflect
    ``(x, -y, -φ)``): k = 0 identity, 1 timeflip, 2 reflect, 3 both. Its circle-centre
    vectors are those of the query, mirrored: with LL = (x - s, y - 1 + c) (start's left
    centre to the goal's left centre), RR = (x + s, y + 1 - c), LR = (x + s, y - 1 - c),
    RL = (x - s, y + 1 + c), the "left-left" vector of variant k is LL, (-LLx, LLy),
    (RRx, -RRy), -RR and the "left-right" one LR, (-LRx, LRy), (RLx, -RLy), -RL. The
    backwards goal ``(x c + y s, x s - y c, φ)`` has the same vectors conjugated and
    rotated by φ (``w_b = e^{iφ} conj(w)``): LL_b from LL, RR_b from RR, LR_b from RL and
    RL_b from LR. With ``1 - c = s² / (1 + c)`` (where c > 0) the same-side vectors LL and RR are accurate
    relative to the size of the query, and ``|LR|² - 4 = |RR|² - 4 RRy``,
    ``|RL|² - 4 = |LL|² + 4 LLy`` inherit that accuracy. Mirroring flips signs, exactly.
    """
    for k in range(NWORDS):
        lens[k] = INF
    s = math.sin(phi)
    c = math.cos(phi)
    vers = s * s / (1.0 + c) if c > 0.0 else 1.0 - c  # 1 - cos(phi), without cancellation
    # scale of the query: a lower bound on the length of every path to it
    scale = max(max(math.sqrt(x * x + y * y), ax), abs(phi))
    # the floors and the rounding of the coordinates count only up to a small fraction of
    # the query's size; a clamped candidate must end this close to the goal
    eps = min(eps, EPS_RTOL * scale)
    floor = FLOOR_RTOL * scale
    tol = END_RTOL * scale + min(END_ATOL, floor) + eps
    # absolute rounding error of the same-side circle-centre vectors, and the margin of
    # the tests on them (at least LEN_ATOL, for goals given on a circle or a line)
    erel = eps + 1e-15 * (abs(x) + abs(y) + abs(s) + vers)
    eps = erel + min(LEN_ATOL, floor)
    llx = x - s
    lly = y - vers
    rrx = x + s
    rry = y + vers
    lrx = rrx  # LR = (RRx, RRy - 2)
    lry = rry - 2.0
    rlx = llx  # RL = (LLx, LLy + 2)
    rly = lly + 2.0
    n_ll = math.sqrt(llx * llx + lly * lly)
    n_rr = math.sqrt(rrx * rrx + rry * rry)
    n_lr = math.sqrt(lrx * lrx + lry * lry)
    n_rl = math.sqrt(rlx * rlx + rly * rly)
    # D = |w|^2 - 4 of the left-right vectors, and its rounding error
    # (from the components, not the rounded norms: exact where they are, as on a grid)
    d_lr = rrx * rrx + rry * (rry - 4.0)
    e_lr = (2.0 * n_rr + 4.0) * erel + 1e-15 * (n_rr * n_rr + 4.0 * abs(rry))
    d_rl = llx * llx + lly * (lly + 4.0)
    e_rl = (2.0 * n_ll + 4.0) * erel + 1e-15 * (n_ll * n_ll + 4.0 * abs(lly))
    # their angles, shared by the formulas that only add a function of u to them
    th_ll = math.atan2(lly, llx)
    th_rr = math.atan2(rry, rrx)
    th_lr = math.atan2(lry, lrx)
    th_rl = math.atan2(rly, rlx)
    # the backwards goal's vectors, e^{iφ} conj(w)
    llbx = c * llx + s * lly
    llby = s * llx - c * lly
    rrbx = c * rrx + s * rry
    rrby = s * rrx - c * rry
    lrbx = c * rlx + s * rly  # LR_b from RL
    lrby = s * rlx - c * rly
    rlbx = c * lrx + s * lry  # RL_b from LR
    rlby = s * lrx - c * lry
    best = INF
    cut = INF
    for k in range(4):
        fx = 1.0 if (k & 1) == 0 else -1.0  # timeflip: x -> -x, negate lengths
        fy = 1.0 if k < 2 else -1.0  # reflect: y -> -y
        P = phi if (k == 0 or k == 3) else -phi
        if k < 2:
            ax, ay, na, ta = llx, lly, n_ll, th_ll
            bx, by, db, eb = lrx, lry, d_lr, e_lr
        else:
            ax, ay, na, ta = rrx, rry, n_rr, th_rr
            bx, by, db, eb = rlx, rly, d_rl, e_rl
        ax *= fx
        ay *= fy
        bx *= fx
        by *= fy
        ta = _variant_angle(ta, k)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, sn, t, u, v = _lsl(ax, ay, ta, na, P, eps, cut)
        if ok:
            L = _put(lens, segs, _LSL + k, fx, False, 3, t, u, v, 0.0, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
            if prune:
                cut = best + PRUNE_RTOL * (1.0 + best)
        ok, sn, t, u, v = _lsr(bx, by, db, eb, P, cut)
        if ok:
            L = _put(lens, segs, _LSR + k, fx, False, 3, t, u, v, 0.0, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
    for k in range(4):
        fx = 1.0 if (k & 1) == 0 else -1.0
        fy = 1.0 if k < 2 else -1.0
        P = phi if (k == 0 or k == 3) else -phi
        if k < 2:
            ax, ay, na, ta = llx, lly, n_ll, th_ll
            bx, by, nb, db, eb, tb = lrx, lry, n_lr, d_lr, e_lr, th_lr
            abx, aby, tab = llbx, llby, phi - th_ll
            bbx, bby, nbb, dbb, ebb, tbb = lrbx, lrby, n_rl, d_rl, e_rl, phi - th_rl
        else:
            ax, ay, na, ta = rrx, rry, n_rr, th_rr
            bx, by, nb, db, eb, tb = rlx, rly, n_rl, d_rl, e_rl, th_rl
            abx, aby, tab = rrbx, rrby, phi - th_rr
            bbx, bby, nbb, dbb, ebb, tbb = rlbx, rlby, n_lr, d_lr, e_lr, phi - th_lr
        ta = _variant_angle(ta, k)
        tb = _variant_angle(tb, k)
        tab = _variant_angle(_wrap(tab), k)
        tbb = _variant_angle(_wrap(tbb), k)
        ax *= fx
        ay *= fy
        bx *= fx
        by *= fy
        abx *= fx
        aby *= fy
        bbx *= fx
        bby *= fy
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        # C|C|C and C|CC, then CC|C from the backwards goal
        ok, sn, t, u, v = _lrl(ax, ay, ta, na, P, eps, cut)
        if ok:
            slot = _CCC + k if v >= 0.0 else _CCCM + k
            L = _put(lens, segs, slot, fx, False, 3, t, u, v, 0.0, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
        ok, sn, t, u, v = _lrl(abx, aby, tab, na, P, eps, cut)
        if ok:
            slot = _CCC + k if v >= 0.0 else _CCCB + k
            L = _put(lens, segs, slot, fx, True, 3, t, u, v, 0.0, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, sn, t, u, v = _lrlr_a(bx, by, nb, db, eb, P, cut)
        if ok:
            L = _put(lens, segs, _CCCCA + k, fx, False, 4, t, u, -u, v, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
        ok, sn, t, u, v = _lrlr_b(bx, by, db, eb, P, cut)
        if ok:
            L = _put(lens, segs, _CCCCB + k, fx, False, 4, t, u, u, v, 0.0, sn, x, y, phi, tol)
            best = min(best, L)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, sn, t, u, v = _lrsl(ax, ay, na, P, eps, cut)
        if ok:
            L = _put(
                lens, segs, _CCSCA + k, fx, False, 4, t, -HALF_PI, u, v, 0.0, sn, x, y, phi, tol
            )
            best = min(best, L)
        ok, sn, t, u, v = _lrsr(bx, by, tb, nb, db, eb, P, cut)
        if ok:
            L = _put(
                lens, segs, _CCSCB + k, fx, False, 4, t, -HALF_PI, u, v, 0.0, sn, x, y, phi, tol
            )
            best = min(best, L)
        ok, sn, t, u, v = _lrsl(abx, aby, na, P, eps, cut)
        if ok:
            L = _put(
                lens, segs, _CCSCC_ + k, fx, True, 4, t, -HALF_PI, u, v, 0.0, sn, x, y, phi, tol
            )
            best = min(best, L)
        ok, sn, t, u, v = _lrsr(bbx, bby, tbb, nbb, dbb, ebb, P, cut)
        if ok:
            L = _put(
                lens, segs, _CCSCD + k, fx, True, 4, t, -HALF_PI, u, v, 0.0, sn, x, y, phi, tol
            )
            best = min(best, L)
        if prune:
            cut = best + PRUNE_RTOL * (1.0 + best)
        ok, sn, t, u, v = _lrslr(bx, by, db, eb, P, cut)
        if ok:
            L = _put(
                lens, segs, _CCSCC + k, fx, False, 5, t, -HALF_PI, u, -HALF_PI, v, sn,
                x, y, phi, tol,
            )  # fmt: skip
            best = min(best, L)
    return best


@njit(cache=True, inline="always")
def _variant_angle(th, k):
    """Angle of the centre vector of variant k, given the angle of its source vector:
    k = 0 (ξ, η), 1 (-ξ, η), 2 (ξ, -η), 3 (-ξ, -η)."""
    if k == 0:
        return th
    if k == 1:
        return _wrap(PI - th)
    if k == 2:
        return _wrap(-th)
    return _wrap(th + PI)


@njit(cache=True, inline="always")
def _normalise(sx, sy, st, gx, gy, gt, r):
    """The goal in the start frame, positions divided by the radius, and the absolute
    rounding error of those positions and of the heading (from the size of the input
    coordinates, and of the heading difference where it must be reduced), the larger
    normalised offset ``max(|Δx|, |Δy|)/ρ`` (no squares to underflow) and whether the
    query is not the identity."""
    c = math.cos(st)
    s = math.sin(st)
    dx = gx - sx
    dy = gy - sy
    x = (c * dx + s * dy) / r
    y = (c * dy - s * dx) / r
    eps = 1e-15 * (abs(sx) + abs(sy) + abs(gx) + abs(gy)) / r
    dt = gt - st
    if abs(dt) > PI:  # reducing the heading difference rounds in proportion to it
        eps += 1e-15 * abs(dt)
    ax = max(abs(dx), abs(dy)) / r
    p = _wrap_any(dt)
    nz = (dx != 0.0) or (dy != 0.0) or (p != 0.0)
    return x, y, p, eps, ax, nz


@njit(cache=True, inline="always")
def _in_range(x, y, p, ax, nz, r):
    """Whether the query lies in the representable range (False for NaN)."""
    scale = max(max(math.sqrt(x * x + y * y), ax), abs(p))
    if nz and (scale < MIN_SCALE or scale * r < MIN_SIZE):
        return False
    return ax <= MAX_RATIO


@njit(cache=True, inline="always")
def _pick(lens, best, ties_row):
    """Mark ties in ``ties_row`` and return the representative: the lowest slot within
    ``REP_RTOL`` of the best (the shortest word up to rounding)."""
    lim = best + TIE_RTOL * best
    lim_rep = best + REP_RTOL * best
    rep = -1
    for k in range(NWORDS):
        ties_row[k] = lens[k] <= lim
        if rep < 0 and lens[k] <= lim_rep:
            rep = k
    return max(rep, 0)


# Queries per parallel work item; a batch of at most one block runs serially (a parallel
# launch costs about 10 µs).
_BLOCK = 512


@njit(cache=True)
def _distance_rows(start, goal, radius, out, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e, ax, nz = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        best = _solve(x, y, p, e, ax, lens, segs, True)
        out[i] = r * best if _in_range(x, y, p, ax, nz, r) else NAN


@njit(cache=True)
def _shortest_rows(start, goal, radius, length, word, segments, ties, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e, ax, nz = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        best = _solve(x, y, p, e, ax, lens, segs, True)
        rep = _pick(lens, best, ties[i])
        ok = _in_range(x, y, p, ax, nz, r)
        length[i] = r * best if ok else NAN
        word[i] = rep
        for j in range(NSEG):
            segments[i, j] = r * segs[rep, j] if ok else NAN


@njit(cache=True)
def _all_rows(start, goal, radius, lengths, segments, lo, hi):
    lens = np.empty(NWORDS)
    segs = np.zeros((NWORDS, NSEG))
    for i in range(lo, hi):
        r = radius[i]
        x, y, p, e, ax, nz = _normalise(
            start[i, 0], start[i, 1], start[i, 2], goal[i, 0], goal[i, 1], goal[i, 2], r
        )
        segs[:, :] = 0.0
        _solve(x, y, p, e, ax, lens, segs, False)
        f = r if _in_range(x, y, p, ax, nz, r) else NAN
        for k in range(NWORDS):
            lengths[i, k] = f * lens[k]
            for j in range(NSEG):
                segments[i, k, j] = f * segs[k, j]


@njit(cache=True, parallel=True)
def _distance_par(start, goal, radius, out):
    n = out.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _distance_rows(start, goal, radius, out, b * _BLOCK, min(n, (b + 1) * _BLOCK))


@njit(cache=True, parallel=True)
def _shortest_par(start, goal, radius, length, word, segments, ties):
    n = length.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _shortest_rows(
            start, goal, radius, length, word, segments, ties, b * _BLOCK, min(n, (b + 1) * _BLOCK)
        )


@njit(cache=True, parallel=True)
def _all_par(start, goal, radius, lengths, segments):
    n = lengths.shape[0]
    for b in prange((n + _BLOCK - 1) // _BLOCK):
        _all_rows(start, goal, radius, lengths, segments, b * _BLOCK, min(n, (b + 1) * _BLOCK))


def distance_kernel(start, goal, radius, out):
    """``out[i]`` = shortest length from ``start[i]`` to ``goal[i]``; flat contiguous
    ``(n, 3), (n, 3), (n,)`` inputs."""
    if out.shape[0] <= _BLOCK:
        _distance_rows(start, goal, radius, out, 0, out.shape[0])
    else:
        _distance_par(start, goal, radius, out)


def shortest_kernel(start, goal, radius, length, word, segments, ties):
    """Optimal length, representative word (first tied slot), its signed segments (length
    units) and the tie mask."""
    if length.shape[0] <= _BLOCK:
        _shortest_rows(start, goal, radius, length, word, segments, ties, 0, length.shape[0])
    else:
        _shortest_par(start, goal, radius, length, word, segments, ties)


def all_kernel(start, goal, radius, lengths, segments):
    """Every word's length ``(n, 48)`` (inf where infeasible) and signed segments
    ``(n, 48, 5)`` (0 where infeasible)."""
    if lengths.shape[0] <= _BLOCK:
        _all_rows(start, goal, radius, lengths, segments, 0, lengths.shape[0])
    else:
        _all_par(start, goal, radius, lengths, segments)


@njit(cache=True)
def distance_scalar(sx, sy, st, gx, gy, gt, r):
    """One query's length (NaN out of the representable range): the ``length`` of
    :func:`shortest_scalar` without the tuple (the scalar ``distance`` is latency-bound)."""
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    x, y, p, e, ax, nz = _normalise(sx, sy, st, gx, gy, gt, r)
    best = _solve(x, y, p, e, ax, lens, segs, True)
    return r * best if _in_range(x, y, p, ax, nz, r) else NAN


@njit(cache=True)
def distance_query(sx, sy, st, gx, gy, gt, r):
    """The scalar ``distance`` with its checks compiled in (latency-bound: the caller's only
    test is ``d >= 0``): NaN when an input is not finite, ``r`` is not > 0 or the query is
    out of the representable range (the caller's batch path then raises the error that
    names it), else :func:`distance_scalar` of the query, headings beyond ``MAX_ANGLE``
    first reduced with the exact ``fmod`` as the batch path reduces them (the same bits)."""
    ok = (
        math.isfinite(sx)
        and math.isfinite(sy)
        and math.isfinite(st)
        and math.isfinite(gx)
        and math.isfinite(gy)
        and math.isfinite(gt)
        and math.isfinite(r)
    )
    if not (ok and r > 0.0):
        return NAN
    if abs(st) > MAX_ANGLE:
        st = np.fmod(st, TWO_PI)
    if abs(gt) > MAX_ANGLE:
        gt = np.fmod(gt, TWO_PI)
    return distance_scalar(sx, sy, st, gx, gy, gt, r)


@njit(cache=True)
def shortest_scalar(sx, sy, st, gx, gy, gt, r):
    """One query: ``(word, length, s0, s1, s2, s3, s4, n_tied)`` (segments in length
    units; NaN out of the representable range; ``n_tied`` the number of tied words)."""
    lens = np.empty(NWORDS)
    segs = np.empty((NWORDS, NSEG))
    ties = np.empty(NWORDS, dtype=np.bool_)
    x, y, p, e, ax, nz = _normalise(sx, sy, st, gx, gy, gt, r)
    best = _solve(x, y, p, e, ax, lens, segs, True)
    rep = _pick(lens, best, ties)
    n_tied = 0
    for k in range(NWORDS):
        n_tied += ties[k]
    if not _in_range(x, y, p, ax, nz, r):
        return rep, NAN, NAN, NAN, NAN, NAN, NAN, n_tied
    row = segs[rep]
    return rep, r * best, r * row[0], r * row[1], r * row[2], r * row[3], r * row[4], n_tied
