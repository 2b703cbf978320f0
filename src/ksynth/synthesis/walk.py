"""The walk of :func:`ksynth.boundary_along` on systems without a closed form.

The optimal word at the ray's start (from the full certified search) is continued along
``start + s · direction`` by Newton's method on its Lagrange system (as
:func:`ksynth.nearby`), with the exact maximum condition; the first failure — Newton no
longer converging, a vanishing segment, a control's ``H`` passing 1, a known rival
catching up, or (on a differential drive, whose optimal time is known in closed form:
:mod:`ksynth.synthesis.balkcom_mason`) the word's length exceeding the optimal time — is
located by bisection accelerated by secant estimates. The side beyond the point comes
from Newton candidates accepted by the known optimal time, else from a full search just
past the point. See ``docs/nearby.md`` for what is guaranteed.
"""

from __future__ import annotations

import math

import numpy as np

from ..path import Path
from ..tolerances import MAP_TIE_TOL, RESIDUAL_TOL
from .boundary import Boundary
from .newton import (
    Array,
    _continue,
    _converged,
    _mu_to_goal_frame,
    _reduce,
    _same,
    _Sys,
    _Word,
    _word_name,
    _word_of,
)
from .poses import _from_goal_frame_vec, _relative

__all__ = ["along_generic"]


#: Tolerances of the generic walk (tighter than :func:`nearby`'s, so that the point where
#: a segment vanishes or a control starts to exceed ``H`` is located to ~1e-11).
_WALK_SEG = 1e-12
_WALK_MARGIN = 1e-10
_WALK_LAG = 1e-8


class _GenRay:
    """Newton continuation of words along a ray in the goal frame (internal)."""

    def __init__(self, s: _Sys, p0: Array, d0: Array):
        self.s, self.p0, self.d0 = s, p0, d0
        self.evaluations = 0
        self.searches = 0

    def goal(self, sv: float) -> tuple[float, float, float]:
        """The goal (the origin) seen from the start ``p(sv)``: ``p(sv)⁻¹``."""
        p = self.p0 + sv * self.d0
        return _relative((float(p[0]), float(p[1]), float(p[2])), (0.0, 0.0, 0.0))

    def value(self, sv: float) -> float:
        """The optimal time from ``p(sv)`` (a differential drive: Balkcom–Mason)."""
        from .balkcom_mason import optimal_time

        p = self.p0 + sv * self.d0
        a, w = self.s.diff_drive  # type: ignore[misc]
        return optimal_time(float(p[0]), float(p[1]), float(p[2]), a, w)

    def cont(self, w: _Word, sv: float) -> tuple[_Word, Array, bool]:
        """``w`` continued to ``p(sv)``; whether it converged with every segment > 0 and
        satisfies the maximum condition."""
        g = self.goal(sv)
        nw, out = _continue(self.s, w, g)
        self.evaluations += 1
        ok = (
            _converged(out, g)
            and out[4] > _WALK_SEG * (1.0 + out[3])
            and (nw.n < 3 or (out[1] <= _WALK_MARGIN and out[2] <= _WALK_LAG))
        )
        return nw, out, ok

    def search(self, sv: float, bound: float | None = None) -> tuple[Path, _Word]:
        """The full certified search from ``p(sv)``; with ``bound`` (a length some path
        attains there) first within that time bound, which prunes the search."""
        from ..solve import SearchFailedError, shortest_path

        p = self.p0 + sv * self.d0
        self.searches += 1
        path = None
        if bound is not None:
            try:
                path = shortest_path(self.s.system, p, (0.0, 0.0, 0.0), max_length=bound)
            except SearchFailedError:
                path = None
        if path is None:
            path = shortest_path(self.s.system, p, (0.0, 0.0, 0.0))
        return path, _word_of(self.s, path)


def _follow(
    ray: _GenRay,
    w: _Word,
    s0: float,
    s1: float,
    rivals: list[tuple[float, _Word]],
    valued: bool = False,
) -> tuple[float, float, _Word, list[tuple[float, _Word]], str]:
    """Follow ``w`` from ``s0`` (where it holds) towards ``s1`` (``> s0``) until it fails,
    a rival is shorter, or (with ``valued``) it is longer than the system's known optimal
    time (:meth:`_GenRay.value`: a word never met is shorter).

    Returns ``(lo, hi, state at lo, states, why)``: ``why`` is ``"held"`` (``hi = nan``:
    ``w`` held to ``s1``), else what failed at ``hi`` — ``"change"`` (the continuation or
    a rival) or ``"value"`` — and ``[lo, hi]`` brackets the point to ~1e-12 of the ray's
    scale. ``states`` are the ``(s, state)`` of ``w`` along the way; ``rivals`` are
    ``(s, word state)`` of other words, continued along (dropped when they fail).

    A failed step is located by bisection, accelerated where what failed crosses its
    threshold linearly (:func:`_predict_change`): a secant estimate is tested on both
    sides at a distance that shrinks quadratically while the estimates are confirmed.
    """
    h = (s1 - s0) / 16.0
    cur, at = w, s0
    states = [(s0, w)]
    riv = list(rivals)
    # failures beyond the point: (s, what failed, how far past its threshold)
    bad: list[tuple[float, str, float]] = []

    def holds(sv: float, base: _Word) -> tuple[str, _Word, list[tuple[float, _Word]]]:
        nw, out, ok = ray.cont(base, sv)
        if not ok:
            past = math.nan
            if out[0] <= RESIDUAL_TOL and out[4] > 0.0 and out[1] > _WALK_MARGIN:
                past = float(out[1]) - _WALK_MARGIN  # a control's H passed 1: a birth
                bad.append((sv, "margin", past))
            else:
                bad.append((sv, "change", math.nan))
            return "change", nw, riv
        T = float(out[3])
        if valued:
            over = T - ray.value(sv) - MAP_TIE_TOL * (1.0 + T)
            if over > 0.0:
                bad.append((sv, "value", over))
                return "value", nw, riv
        keep = []
        for _rs, rw in riv:
            cw, co, cok = ray.cont(rw, sv)
            if cok:
                keep.append((sv, cw))
                if co[3] < T - MAP_TIE_TOL * (1.0 + T):
                    bad.append((sv, "change", math.nan))
                    return "change", nw, riv
        return "ok", nw, keep

    tol = 1e-12 * (abs(s0) + abs(s1) + 1.0)
    while True:
        nxt = min(at + h, s1)
        why, nw, keep = holds(nxt, cur)
        if why == "ok":
            cur, at, riv = nw, nxt, keep
            states.append((at, cur))
            if nxt == s1:
                return at, math.nan, cur, states, "held"
            h = min(2.0 * h, (s1 - s0) / 4.0)
            continue
        # locate the failure in [at, nxt] (the state moves with the good end)
        lo, hi = at, nxt
        frac = 1e-3
        while hi - lo > tol:
            x = _predict_change(states, bad, lo, hi)
            width = hi - lo
            if x is None:
                pts = [0.5 * (lo + hi)]
            else:
                dx = max(0.25 * tol, frac * width)
                pts = [x - dx, x + dx]
            for pt in pts:
                if not lo < pt < hi:
                    continue
                why, nw, keep = holds(pt, cur)
                if why == "ok":
                    lo, cur, riv = pt, nw, keep
                    states.append((lo, cur))
                else:
                    hi = pt
            if x is not None:
                if hi - lo <= 0.5 * width:
                    frac = max(frac * frac, 1e-12)  # confirmed: test closer next time
                else:  # the estimate was off: one bisection step, then estimate again
                    frac = 1e-3
                    mid = 0.5 * (lo + hi)
                    why, nw, keep = holds(mid, cur)
                    if why == "ok":
                        lo, cur, riv = mid, nw, keep
                        states.append((lo, cur))
                    else:
                        hi = mid
        # a change, or only Newton's reach (then the tiny step converges): go on
        why, nw, keep = holds(hi, cur)
        if why != "ok":
            return lo, hi, cur, states, why
        cur, at, riv = nw, hi, keep
        states.append((at, cur))
        bad.clear()
        h = max(h / 8.0, 1e-9 * (s1 - s0))


def _predict_change(
    states: list[tuple[float, _Word]], bad: list[tuple[float, str, float]], lo: float, hi: float
) -> float | None:
    """A secant estimate of where the walked word stops holding in ``(lo, hi)``, or None.

    Three causes cross their thresholds linearly in ``s``. Past a point where a control's
    ``H`` reaches 1 (a segment is born) the continued word still converges but its margin
    ``max H_u - 1`` grows from zero; past a cut into a word never met, the word's length
    exceeds the optimal time by a gap that grows from zero: the last two failures of the
    same cause beyond the point give a secant to where it reaches its threshold. Where a
    segment vanishes, its duration at the last two good states gives a secant to where it
    reaches the walk's shortest segment. Other failures (Newton's fold at a jump) get no
    estimate.
    """
    x = math.nan
    if len(bad) >= 2 and bad[-1][1] == bad[-2][1] and bad[-1][1] in ("margin", "value"):
        (sa, _, fa), (sb, _, fb) = bad[-2], bad[-1]
        if fa != fb:
            x = sb - fb * (sb - sa) / (fb - fa)
    elif len(states) >= 2 and states[-1][1].n == states[-2][1].n:
        (sa, wa), (sb, wb) = states[-2], states[-1]
        k = int(np.argmin(wb.dur))
        da, db = float(wa.dur[k]), float(wb.dur[k])
        if db < da and sb != sa:
            floor = _WALK_SEG * (1.0 + float(wb.dur.sum()))
            x = sb - (db - floor) * (sb - sa) / (db - da)
    if math.isfinite(x) and lo < x < hi:
        return x
    return None


def _follow_back(
    ray: _GenRay, b: _Word, end: float, states: list[tuple[float, _Word]]
) -> tuple[float, float, _Word, _Word] | None:
    """Follow ``b`` (shorter than the walked word at ``end``) back towards the start to
    where it stops being the shorter one (a cut into it, or where it stops existing).

    ``states`` are the walked word's states along the ray (:func:`_follow`). Returns
    ``(lo, hi, walked state at lo, b's state at hi)`` with ``[lo, hi]`` bracketing the
    point to ~1e-12 of the ray's scale, or None if ``b`` is shorter all the way back.
    """

    def cmp_at(sv: float, bw: _Word) -> tuple[bool, _Word]:
        nb, ob, okb = ray.cont(bw, sv)
        if not okb:
            return False, nb
        base = min(states, key=lambda t: abs(t[0] - sv))[1]
        _na, oa, oka = ray.cont(base, sv)
        return (not oka) or ob[3] < oa[3], nb

    b_lo, b_hi, bcur = end, 0.0, b  # b_lo: b shorter there; b_hi: not (or at 0)
    step = end / 16.0
    at = end
    while True:
        if at <= 0.0:
            return None
        nxt = max(0.0, at - step)
        ok, nb = cmp_at(nxt, bcur)
        if ok:
            at, bcur = nxt, nb
            step = min(2.0 * step, end / 4.0)
            continue
        b_lo, b_hi = at, nxt
        break
    tol = 1e-12 * (abs(end) + 1.0)
    while abs(b_lo - b_hi) > tol:
        mid = 0.5 * (b_lo + b_hi)
        ok, nb = cmp_at(mid, bcur)
        if ok:
            b_lo, bcur = mid, nb
        else:
            b_hi = mid
    lo, hi = b_hi, b_lo
    wlo = min(states, key=lambda t: abs(t[0] - lo))[1]
    wlo, _, _ = ray.cont(wlo, lo)
    return lo, hi, wlo, bcur


def _locate_cut(
    ray: _GenRay, a: _Word, lo: float, b: _Word, hi: float, states: list[tuple[float, _Word]]
) -> tuple[float, float, _Word, _Word] | None:
    """The point where ``b`` (shorter at ``hi``) ties the walked word (``a`` at ``lo``).

    ``[lo, hi]`` is where the walked word's excess over the optimal time passed its
    tolerance, so the tie lies just before ``lo``: it is bracketed by stepping back from
    ``lo`` (doubling) and located on the sign of ``T_b - T_a`` (smooth, crossing zero
    linearly) by the Illinois variant of regula falsi, to ~1e-12 of the ray's scale.
    Returns ``(lo, hi, a's state at lo, b's state at hi)``, or None where either word
    stops existing on the way.
    """

    def f(sv: float, wa: _Word, wb: _Word) -> tuple[float, _Word, _Word] | None:
        na, oa, oka = ray.cont(wa, sv)
        nb, ob, okb = ray.cont(wb, sv)
        if not (oka and okb):
            return None
        return float(ob[3] - oa[3]), na, nb

    tol = 1e-12 * (abs(lo) + abs(hi) + 1.0)
    fr = f(hi, a, b)
    if fr is None or fr[0] >= 0.0:
        return None
    sr, vr, br = hi, fr[0], fr[2]
    step = max(hi - lo, tol)
    left = lo
    while True:
        base = min(states, key=lambda t: abs(t[0] - left))[1]
        fl = f(left, base, br)
        if fl is None:
            return None
        if fl[0] > 0.0:
            break
        sr, vr, br = left, fl[0], fl[2]
        step *= 4.0
        if left <= 0.0:
            return None
        left = max(0.0, left - step)
    sl, vl, al, bl = left, fl[0], fl[1], fl[2]
    side = 0
    for _ in range(100):
        if sr - sl <= tol:
            break
        x = (sl * vr - sr * vl) / (vr - vl)
        if not sl < x < sr:
            x = 0.5 * (sl + sr)
        fx = f(x, al, bl)
        if fx is None:
            return None
        if fx[0] > 0.0:
            sl, vl, al, bl = x, fx[0], fx[1], fx[2]
            if side == -1:
                vr *= 0.5
            side = -1
        else:
            sr, vr, br = x, fx[0], fx[2]
            if side == 1:
                vl *= 0.5
            side = 1
    return sl, sr, al, br


def _candidates(w: _Word, n_controls: int) -> list[_Word]:
    """Words that may continue ``w`` across a degenerate curve, as Newton starts.

    ``w`` is the walked word's state just before the change. On a degenerate curve the
    optimal path is the same on both sides once vanishing segments are dropped, so the
    word beyond is ``w``'s path with its vanishing segments dropped (neighbours merged)
    and at most one segment born at zero duration: at either end, between two segments,
    or inside one (split at its middle). In that order; the multiplier is ``w``'s.
    """
    T = float(w.dur.sum())
    bw, bd = _reduce(w.word, w.dur, 1e-9 * (1.0 + T))
    n = len(bw)
    out: list[_Word] = []

    def add(word: list[int], dur: list[float]) -> None:
        out.append(_Word(np.array(word, dtype=np.int64), np.array(dur), w.mu.copy()))

    if n < w.n:
        add(bw.tolist(), bd.tolist())
    ws, ds = bw.tolist(), bd.tolist()
    for i in [0, n, *range(1, n)]:
        for c in range(n_controls):
            if (i > 0 and ws[i - 1] == c) or (i < n and ws[i] == c):
                continue
            add(ws[:i] + [c] + ws[i:], ds[:i] + [0.0] + ds[i:])
    for j in range(n):
        for c in range(n_controls):
            if c != ws[j]:
                half = 0.5 * ds[j]
                add(
                    ws[:j] + [ws[j], c, ws[j]] + ws[j + 1 :],
                    ds[:j] + [half, 0.0, half] + ds[j + 1 :],
                )
    return out


def _beyond_by_value(ray: _GenRay, w: _Word, sv: float) -> _Word | None:
    """The optimal word at ``p(sv)`` just beyond a change of ``w``, without a search.

    Each of :func:`_candidates` is continued to ``p(sv)`` by Newton; the first that reaches
    the goal to ``1e-12 (1 + |goal|)`` (``sv`` is only ~1e-7 beyond the point, so a word
    that does not reach it misses by more: Newton reaches a word's own goals to rounding)
    with every segment positive, the exact maximum condition (as the walk's) and a length
    within ``1e-9 (1 + T*)`` of the known optimal time ``T*`` (:meth:`_GenRay.value`) is
    optimal there. None if none is.
    """
    t_star = ray.value(sv)
    g = ray.goal(sv)
    reach = 1e-12 * (1.0 + abs(g[0]) + abs(g[1]))
    for c in _candidates(w, len(ray.s.tw)):
        nw, out = _continue(ray.s, c, g)
        ray.evaluations += 1
        if (
            out[0] <= reach
            and out[4] > _WALK_SEG * (1.0 + out[3])
            and (nw.n < 3 or (out[1] <= _WALK_MARGIN and out[2] <= _WALK_LAG))
            and out[3] <= t_star + MAP_TIE_TOL * (1.0 + t_star)
        ):
            return nw
    return None


def _generic_vanishing_tangent(
    ray: _GenRay, wa: _Word, lo: float, wb: _Word, hi: float, h: float
) -> Array | None:
    """Tangent of a degenerate curve of a system without a closed form: perpendicular to
    the gradient of the vanishing segment's duration, by differences of Newton
    continuations on the side where the segment exists (side a's word at ``lo`` when its
    shortest segment vanishes there, else side b's word at ``hi``, where a segment is born).
    """
    wa_min, wb_min = float(wa.dur.min()), float(wb.dur.min()) if wb.n else math.inf
    w, at, back = (wa, lo, -1.0) if wa_min <= wb_min else (wb, hi, 1.0)
    k = int(np.argmin(w.dur))
    u = ray.d0[:2] / (np.linalg.norm(ray.d0[:2]) or 1.0)
    if not np.any(ray.d0[:2]):
        u = np.array([1.0, 0.0])
    nrm = np.array([-u[1], u[0]])
    delta = 1e-5 * h * max(float(np.linalg.norm(ray.d0)), 1e-300)
    base = ray.p0 + at * ray.d0
    vals = []
    for off in (back * delta * u, back * delta * u + delta * nrm, back * delta * u - delta * nrm):
        q = base + np.array([off[0], off[1], 0.0])
        g = _relative((float(q[0]), float(q[1]), float(q[2])), (0.0, 0.0, 0.0))
        nw, out = _continue(ray.s, w, g)
        ray.evaluations += 1
        if not _converged(out, g):
            return None
        vals.append(float(nw.dur[k]))
    dn_ = (vals[1] - vals[2]) / (2.0 * delta)
    du_ = back * (vals[0] - float(w.dur[k])) / delta
    grad = du_ * u + dn_ * nrm
    if not np.all(np.isfinite(grad)) or not np.any(grad):
        return None
    return np.array([-grad[1], grad[0]]) / float(np.linalg.norm(grad))


def along_generic(
    s: _Sys, st: Array, d: Array, gl: Array, p0: Array, d0: Array, md: float
) -> Boundary:
    """:func:`ksynth.boundary_along` on a system without a closed form.

    Parameters
    ----------
    s : _Sys
        The system as the kernels see it (:func:`ksynth.synthesis.nearby._sys`).
    st, gl : ndarray, shape (3,)
        The ray's start and the goal, world frame ``(x, y, θ)``.
    d : ndarray, shape (3,)
        The ray's direction ``(dx, dy, dθ)``, world frame.
    p0, d0 : ndarray, shape (3,)
        The start and the direction in the goal frame (goal at the origin, heading 0).
    md : float
        The largest ``s`` searched.

    Returns
    -------
    Boundary
        As :func:`ksynth.boundary_along`.
    """
    from .curves import JUMP_RTOL, MIN_NORMAL

    ray = _GenRay(s, p0, d0)
    _, A = ray.search(0.0)
    # a differential drive's optimal time is known: the walk checks the word against it
    # at every point (trusted where it agrees with the search at the start)
    valued = False
    if s.diff_drive is not None:
        T0 = float(A.dur.sum())
        valued = abs(ray.value(0.0) - T0) <= 1e-7 * (1.0 + T0)
    lo, hi, wlo, states, why = _follow(ray, A, 0.0, md, [], valued)
    cut_from_b = False
    wb_state = wlo
    if why == "value":
        # a word never met is shorter at hi (the search there finds it); the cut into it
        # lies just before lo, located on the sign of the two words' length difference
        _, B = ray.search(hi, float(wlo.dur.sum()) * (1.0 + 1e-6) + 1e-9 * s.scale)
        _, oa, _ = ray.cont(wlo, hi)
        Ta_hi, Tb_hi = float(oa[3]), float(B.dur.sum())
        cut = None
        if Tb_hi < Ta_hi - MAP_TIE_TOL * (1.0 + Ta_hi) and not _same(B, wlo):
            cut = _locate_cut(ray, wlo, lo, B, hi, states)
            if cut is None:
                cut = _follow_back(ray, B, hi, states)
        if cut is not None:
            lo, hi, wlo, wb_state = cut
            cut_from_b = True
        else:  # the search does not confirm the optimal time: walk as without it
            valued = False
            lo, hi, wlo, states, why = _follow(ray, A, 0.0, md, [])
    if not valued:
        # a word never met: the full search at the end of the walk
        end = lo if math.isfinite(hi) else md
        # (the continued word reaches the goal from there: its length bounds the search)
        _, B = ray.search(end, float(wlo.dur.sum()) * (1.0 + 1e-6) + 1e-9 * s.scale)
        Tend = float(wlo.dur.sum())
        Tb = float(B.dur.sum())
        if Tb < Tend - 1e-9 * (1.0 + Tend) and not _same(B, wlo):
            cut = _follow_back(ray, B, end, states)
            if cut is not None:
                lo, hi, wlo, wb_state = cut
                cut_from_b = True
    if not math.isfinite(hi):
        return Boundary(False, math.nan, None, None, None, None, None, None, None, md,
                        ray.evaluations, ray.searches)  # fmt: skip
    dn = float(np.linalg.norm(d0[:2]) + abs(d0[2]) * s.scale)
    if not cut_from_b:
        eps = 1e-7 * s.scale / dn
        # (past a cut into a word never met, found by the value, only the search knows it)
        beyond = _beyond_by_value(ray, wlo, hi + eps) if valued and why != "value" else None
        if beyond is not None:
            wb_state = beyond
        else:
            # beyond the point the optimum is near the start's word's length unless it
            # jumps up; a bound that proves too small costs one more (unbounded) search
            bound = float(wlo.dur.sum()) * (1.0 + 1e-3) + 1e-3 * s.scale
            _, wb_state = ray.search(hi + eps, bound)
        # bring it back to hi where it continues (the limit from beyond)
        back, ob, _ = ray.cont(wb_state, hi)
        if _converged(ob, ray.goal(hi)):
            wb_state = back
    s_star = 0.5 * (lo + hi)
    Ta = float(wlo.dur.sum())
    Tb = float(wb_state.dur.sum())
    if abs(Ta - Tb) > JUMP_RTOL * (1.0 + min(Ta, Tb)) + 1e-6 * s.scale:
        kind = "jump"
    elif _same(wlo, wb_state):
        kind = "degenerate"
    else:
        kind = "cut"
    pa = p0 + lo * d0
    pb = p0 + hi * d0
    mua = _mu_to_goal_frame(wlo.mu, pa)
    mub = _mu_to_goal_frame(wb_state.mu, pb)
    tangent = None
    dk = mua[:2] - mub[:2]
    if kind == "cut" and np.all(np.isfinite(dk)) and np.linalg.norm(dk) >= MIN_NORMAL:
        tangent = _from_goal_frame_vec(np.array([-dk[1], dk[0]]) / np.linalg.norm(dk), gl)
    elif kind == "degenerate":
        t = _generic_vanishing_tangent(ray, wlo, lo, wb_state, hi, s.scale / dn)
        tangent = None if t is None else _from_goal_frame_vec(t, gl)
    name_a, name_b = _word_name(s, wlo.word), _word_name(s, wb_state.word)
    return Boundary(
        True, float(s_star), st + s_star * d, kind, (frozenset({name_a}), frozenset({name_b})),
        (name_a, name_b), tangent, (Ta, Tb), (mua, mub), md, ray.evaluations, ray.searches,
    )  # fmt: skip
