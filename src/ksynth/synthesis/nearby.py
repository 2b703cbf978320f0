"""Re-planning from a nearby start, and walking to the first switching curve along a ray.

The seed paper's local promise — "given the shortest path and its multipliers at one
configuration, the optimal control sequence for nearby configurations can be derived, if
and only if they belong to the same region", and "a procedure to quickly walk towards a
switching curve" — in the precise form of references §2.9: fix the word and solve its
square Lagrange system ``end(t) = goal``, ``A(t) μ = 1`` (references §3.2) by Newton's
method from the known ``(t, μ)``; the implicit function theorem keeps the solution
continuous inside a region. Continuation alone cannot see a cut curve (a continued path
can satisfy the PMP certificate beyond it while being longer, references §7 item 25), so
the continued path is always compared with competing words.

:func:`nearby`
    One step: continue the word, check the exact maximum condition, compare with the
    competitors (all words of the closed form for Dubins and Reeds–Shepp cars; for other
    systems the words met on the way, with the full certified search as the fallback).
:func:`boundary_along`
    Follow the optimal word along ``start + s · direction`` by such steps and locate the
    first point where it changes, by bisection on what changed.

See ``docs/nearby.md`` for what is guaranteed and what is not.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._kernels import load
from ..controls import System
from ..errors import (
    DimensionMismatchError,
    DomainError,
    NonFiniteError,
    ShapeError,
    UnknownControlError,
)
from ..path import Path, format_word
from ..tolerances import LAGRANGE_TOL, MAP_TIE_TOL, MARGIN_TOL, RESIDUAL_TOL, VANISHED

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["Boundary", "boundary_along", "nearby"]

#: Newton iterations per continuation: a first try (from a step of 1e-3 the error is about
#: 1e-6 after one and 1e-12 after two), then more from where it stopped while the
#: residual exceeds ``1e-12 (1 + |goal|)``.
MAXIT_FIRST = 2
MAXIT = 30
#: Competitor words kept per path (systems without a closed form).
MAX_COMPETITORS = 8
#: Paths whose continuation state is remembered (the oldest is forgotten first).
_MAX_STATES = 4096


# ---------------------------------------------------------------------------------------
# per-system and per-path state
# ---------------------------------------------------------------------------------------
@dataclass
class _Sys:
    """A planar system as the kernels see it, and its closed form if it has one."""

    system: System
    tw: Array
    cb: Array
    rot: NDArray[np.bool_]
    cf: Any  # ksynth.solve.ClosedForm or None
    mod: Any  # ksynth.dubins / ksynth.reeds_shepp or None
    frame: tuple[float, float, float]
    scale: float  # length unit: fastest point speed / fastest rotation rate
    # symmetries of the control set: (control permutation, reversed order, mirrored)
    symmetries: list[tuple[IntArray, bool, bool]] = field(default_factory=list)
    # (speed, spin rate) of a differential drive: its optimal time is known in closed form
    diff_drive: tuple[float, float] | None = None


@dataclass
class _Word:
    """One word continued to one goal: control indices, durations, multiplier (identity frame)."""

    word: IntArray
    dur: Array
    mu: Array

    @property
    def n(self) -> int:
        return len(self.word)

    def copy(self) -> _Word:
        return _Word(self.word, self.dur.copy(), self.mu.copy())


@dataclass
class _State:
    """What :func:`nearby` remembers of a path it returned (or was given)."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    cur: _Word
    competitors: list[_Word] = field(default_factory=list)


_SYSTEMS: dict[int, tuple[System, _Sys]] = {}
_STATES: OrderedDict[int, tuple[Path, _State]] = OrderedDict()


def _sys(system: System) -> _Sys:
    hit = _SYSTEMS.get(id(system))
    if hit is not None and hit[0] is system:
        return hit[1]
    from ..solve import closed_form_of

    tw = np.ascontiguousarray(system.twists, dtype=np.float64)
    rot = tw[:, 2] != 0
    ws = np.where(rot, tw[:, 2], 1.0)
    cb = np.ascontiguousarray(
        np.stack([np.where(rot, -tw[:, 1] / ws, 0.0), np.where(rot, tw[:, 0] / ws, 0.0)], -1)
    )
    cf = closed_form_of(system)
    mod = None
    frame = (0.0, 0.0, 0.0)
    if cf is not None:
        from .. import dubins, reeds_shepp

        mod = dubins if cf.kind == "dubins" else reeds_shepp
        frame = (float(cf.frame[0]), float(cf.frame[1]), float(cf.frame[2]))
    wmax = float(np.abs(tw[:, 2]).max())
    vmax = float(np.hypot(tw[:, 0], tw[:, 1]).max())
    scale = vmax / wmax if wmax > 0 and vmax > 0 else 1.0
    from .balkcom_mason import diff_drive_rates

    s = _Sys(system, tw, cb, rot, cf, mod, frame, scale, _symmetries(tw), diff_drive_rates(tw))
    if len(_SYSTEMS) >= 256:
        _SYSTEMS.clear()
    _SYSTEMS[id(system)] = (system, s)
    return s


def _symmetries(tw: Array) -> list[tuple[IntArray, bool, bool]]:
    """Symmetries of a control set that map optimal paths to optimal paths.

    *Reversal* (every control's negated twist is a control, as for the differential drive):
    a path read backwards with inverted controls runs from the goal to the start, so the
    reversed word solves the goal ``g⁻¹``. *Mirror* (``(vx, vy, ω) → (vx, -vy, -ω)``
    permutes the controls): the mirrored word solves the mirrored goal. Where a query is
    its own image (a fixed set: ``θ = π`` for reversal, the x axis at ``θ = 0`` for the
    mirror) the two words tie, so these fixed sets carry cut curves between a word and its
    image; the images are the competitors :func:`nearby` checks there.
    """
    scale = float(np.abs(tw).max()) or 1.0

    def perm(f: Array) -> IntArray | None:
        out = []
        for t in f:
            d = np.abs(tw - t).max(axis=1)
            k = int(np.argmin(d))
            if d[k] > 1e-12 * scale:
                return None
            out.append(k)
        return np.array(out, dtype=np.int64)

    rev = perm(-tw)
    mir = perm(tw * np.array([1.0, -1.0, -1.0]))
    out: list[tuple[IntArray, bool, bool]] = []
    if rev is not None:
        out.append((rev, True, False))
    if mir is not None:
        out.append((mir, False, True))
        if rev is not None:
            out.append((mir[rev], True, True))
    return out


def _image_goal(
    g: tuple[float, float, float], rev: bool, mirrored: bool
) -> tuple[float, float, float]:
    """The goal that the image of a path to ``g`` reaches (identity frame)."""
    x, y, th = g
    if rev:
        c, sn = math.cos(th), math.sin(th)
        x, y, th = -(c * x + sn * y), -(-sn * x + c * y), -th
    if mirrored:
        y, th = -y, -th
    return (x, y, _wrap(th))


def _remember(path: Path, state: _State) -> None:
    if len(_STATES) >= _MAX_STATES:
        _STATES.popitem(last=False)
    _STATES[id(path)] = (path, state)


def _recall(path: Path) -> _State | None:
    hit = _STATES.get(id(path))
    if hit is not None and hit[0] is path:
        return hit[1]
    return None


# ---------------------------------------------------------------------------------------
# small pose helpers (plain floats: these run on every call)
# ---------------------------------------------------------------------------------------
def _wrap(a: float) -> float:
    if -math.pi < a <= math.pi:
        return a
    a = math.pi - ((math.pi - a) % (2.0 * math.pi))
    return a + 2.0 * math.pi if a <= -math.pi else a


def _relative(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> tuple[float, float, float]:
    """``a⁻¹ ∘ b``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, _wrap(b[2] - a[2]))


def _compose(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> tuple[float, float, float]:
    """``a ∘ b``."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def _pose(x: Any, name: str) -> tuple[float, float, float]:
    """A planar pose as three finite floats, or a clear error naming ``name``."""
    if isinstance(x, np.ndarray):
        if x.shape != (3,):
            raise ShapeError(f"{name} must be a planar pose of shape (3,), got shape {x.shape}")
        x = x.tolist()
    if isinstance(x, str | bytes):
        raise ShapeError(f"{name} must be a planar pose (x, y, θ), got {x!r}")
    try:
        a, b, c = x
        q = (float(a), float(b), float(c))
    except (TypeError, ValueError):
        arr = np.asarray(x, dtype=object)
        raise ShapeError(
            f"{name} must be a planar pose of three numbers (x, y, θ), got {x!r} "
            f"(shape {arr.shape})"
        ) from None
    t = q[0] + q[1] + q[2]
    if t - t != 0.0:
        for v in q:
            if not math.isfinite(v):
                raise NonFiniteError(f"{name} must be finite, got {v!r} in {list(q)}")
        if not all(abs(v) < 1e300 for v in q):  # pragma: no cover - overflowing sum
            raise DomainError(f"{name} is too large: {list(q)}")
    return q


# ---------------------------------------------------------------------------------------
# continuation
# ---------------------------------------------------------------------------------------
_KERNELS: Any = None


def _kern() -> Any:
    """The compiled kernels (imported, hence compiled or loaded, on first use)."""
    global _KERNELS
    if _KERNELS is None:
        _KERNELS = load("nearby")
    return _KERNELS


def _reduce(word: IntArray, dur: Array, drop: float) -> tuple[IntArray, Array]:
    """Drop segments ``<= drop`` and merge equal neighbours."""
    ws: list[int] = []
    ds: list[float] = []
    for u, t in zip(word.tolist(), dur.tolist(), strict=True):
        if t <= drop:
            continue
        if ws and ws[-1] == u:
            ds[-1] += t
        else:
            ws.append(u)
            ds.append(t)
    return np.array(ws, dtype=np.int64), np.array(ds, dtype=np.float64)


def _word_of(s: _Sys, path: Path) -> _Word:
    """The (reduced) word of a path with its multiplier from ``A(t) μ = 1``."""
    idx = np.array([s.system.index(c) for c in path.controls], dtype=np.int64)
    d = np.asarray(path.durations, dtype=np.float64)
    # segments at the rounding level of the path's length are dropped (Newton restores
    # the endpoint); kept, they would count as vanishing at every step
    word, dur = _reduce(idx, d, 1e-13 * (1.0 + float(d.sum())))
    mu = np.full(3, np.nan)
    if len(word) >= 3:
        _kern().lagrange_mu(s.tw, word, dur, len(word), mu)
    return _Word(word, dur, mu)


def _state_of(s: _Sys, path: Path) -> _State:
    st = _recall(path)
    if st is not None:
        return st
    start = tuple(float(v) for v in path.start)
    w = _word_of(s, path)
    ex, ey, eth = _kern().end_pose(s.tw, w.word, w.dur, w.n) if w.n else (0.0, 0.0, 0.0)
    goal = _compose(start, (ex, ey, eth))  # type: ignore[arg-type]
    st = _State(start, (goal[0], goal[1], _wrap(goal[2])), w)  # type: ignore[arg-type]
    _remember(path, st)
    return st


def _continue(s: _Sys, w: _Word, g: tuple[float, float, float]) -> tuple[_Word, Array]:
    """Newton from ``w`` to the goal ``g`` (identity frame); the new word state and ``out``."""
    k = _kern()
    nw = w.copy()
    out = np.empty(6)
    mu = nw.mu
    if not math.isfinite(float(mu[0])):
        mu[:] = 0.0
    k.continue_word(s.tw, s.cb, s.rot, nw.word, nw.n, nw.dur, mu, g[0], g[1], g[2], MAXIT_FIRST,
                    out)  # fmt: skip
    if out[0] > 1e-12 * (1.0 + abs(g[0]) + abs(g[1])):
        k.continue_word(s.tw, s.cb, s.rot, nw.word, nw.n, nw.dur, mu, g[0], g[1], g[2], MAXIT,
                        out)  # fmt: skip
    return nw, out


#: A word's image under a symmetry is tried where the query lies within this fraction of
#: ``(length unit + |goal|)`` of its own image (near the symmetry's fixed set).
_SYM_REACH = 0.25


def _image(s: _Sys, w: _Word, perm: IntArray, rev: bool) -> _Word:
    """The image of a continued word under a symmetry (it reaches the image goal)."""
    word = perm[w.word]
    dur = w.dur.copy()
    if rev:
        word, dur = word[::-1].copy(), dur[::-1].copy()
    mu = np.full(3, np.nan)
    if len(word) >= 3:
        _kern().lagrange_mu(s.tw, word, dur, len(word), mu)
    return _Word(np.ascontiguousarray(word), np.ascontiguousarray(dur), mu)


def _mu_list(w: _Word) -> list[float]:
    """The multiplier for ``meta`` (NaN where fewer than three segments leave it free)."""
    return w.mu.tolist() if w.n >= 3 else [math.nan] * 3


def _converged(out: Array, g: tuple[float, float, float]) -> bool:
    return bool(out[0] <= RESIDUAL_TOL * (1.0 + abs(g[0]) + abs(g[1])))


def _vanished(out: Array) -> bool:
    return bool(out[4] <= VANISHED * (1.0 + out[3]))


def _certified(out: Array) -> bool:
    return bool(out[1] <= MARGIN_TOL and out[2] <= LAGRANGE_TOL)


def _word_name(s: _Sys, word: IntArray) -> str:
    return format_word(s.system, [s.system.names[u] for u in word.tolist()]) or "∅"


def _path(s: _Sys, start: tuple[float, float, float], w: _Word, meta: dict[str, Any]) -> Path:
    controls = s.system.controls
    return Path._trusted(
        s.system, np.array(start), [controls[u] for u in w.word.tolist()], w.dur.tolist(), meta
    )


def _check_path(path: Any) -> None:
    if not isinstance(path, Path):
        raise UnknownControlError(f"path must be a ksynth.Path, got {type(path).__name__}")
    if path.system.dim != 2:
        raise DimensionMismatchError(
            f"nearby handles planar paths; the path's system {path.system.name!r} is "
            f"{path.system.dim}-D"
        )


def _closed_form_length(s: _Sys, start: tuple[float, ...], goal: tuple[float, ...]) -> float:
    """The closed form's optimal time from ``start`` to ``goal`` (user time units)."""
    fx, fy, fb = s.frame
    a = _compose(start, (fx, fy, fb))  # type: ignore[arg-type]
    b = _compose(goal, (fx, fy, fb))  # type: ignore[arg-type]
    canon = s.mod.shortest_path(a, b, s.cf.radius)
    return float(canon.length) / float(s.cf.speed)


def nearby(path: Path, start: ArrayLike, *, goal: ArrayLike | None = None) -> Path:
    """The optimal path from a new start (and goal), continued from a known optimal path.

    Newton's method on the square Lagrange system of ``path``'s word (references §3.2:
    ``end(t) = goal`` and ``A(t) μ = 1``, unknowns the durations and the multiplier),
    started from the path's durations and multiplier; then the exact maximum condition
    (references §2.3); then the competitors: for a Dubins or Reeds–Shepp car (up to
    frame, radius and speed) the closed form's optimum over all words, for other systems
    the words met on the way (those :func:`nearby` saw optimal or continued on earlier
    calls of the chain), and the full certified search (:func:`ksynth.shortest_path`)
    wherever the continuation fails (Newton does not converge, a segment vanishes, or the
    maximum condition fails).

    Parameters
    ----------
    path : Path
        An optimal planar path (from :func:`ksynth.shortest_path`, or from an earlier
        :func:`nearby`, which also remembers its multiplier and competitors).
    start : array_like, shape (3,)
        The new start ``(x, y, θ)``.
    goal : array_like, shape (3,), optional
        The new goal; default the end of ``path``.

    Returns
    -------
    Path
        The optimal path from ``start`` to ``goal``. ``meta["same_region"]`` is True when
        ``path``'s word stayed optimal (its continuation is returned), False otherwise;
        then ``meta["crossed"]`` is a dict ``{"kind": "cut" | "jump" | "degenerate",
        "sides": (old word, new word)}`` (the kind judged from the one step: see
        :func:`boundary_along` for located, typed curves). ``meta["mu"]`` is the
        multiplier ``(k1, k2, λ3)`` in the new start's frame (NaN for fewer than three
        segments), ``meta["method"]`` ``"nearby"`` for a continued path, else that of the
        answer's solver.

    Raises
    ------
    UnknownControlError
        ``path`` is not a :class:`~ksynth.Path`.
    DimensionMismatchError
        ``path``'s system is not planar.
    ShapeError, NonFiniteError
        ``start`` or ``goal`` is not a finite pose of shape (3,).
    UnreachableGoalError, NoMinimizerError
        From the full search, where it runs and no shortest path exists.

    Examples
    --------
    >>> import ksynth
    >>> car = ksynth.systems.dubins()
    >>> p = ksynth.shortest_path(car, (-3.0, -1.5, 0.0), (0, 0, 0))
    >>> q = ksynth.nearby(p, (-3.0, -1.49, 0.0))
    >>> q.word, q.meta["same_region"], round(q.length, 10)
    ('LSR', True, 3.3910048505)
    >>> round(ksynth.dubins.distance((-3.0, -1.49, 0.0), (0, 0, 0)), 10)  # the closed form
    3.3910048505
    """
    _check_path(path)
    st = _pose(start, "start")
    s = _sys(path.system)
    state = _state_of(s, path)
    gl = state.goal if goal is None else _pose(goal, "goal")
    g = _relative(st, gl)
    cur = state.cur
    if cur.n == 0:  # the empty path: nothing to continue
        return _fallback(s, state, st, gl, None, None)
    w, out = _continue(s, cur, g)
    ok = _converged(out, g) and not _vanished(out)
    if s.cf is not None:
        best = _closed_form_length(s, st, gl)
        if ok and out[3] <= best + MAP_TIE_TOL * (1.0 + best):
            meta = {"method": "nearby", "same_region": True, "crossed": None,
                    "mu": _mu_list(w), "margin": float(out[1])}  # fmt: skip
            p = _path(s, st, w, meta)
            _remember(p, _State(st, gl, w))
            return p
        return _fallback(s, state, st, gl, w if ok else None, out)
    if not (ok and _certified(out)):
        return _fallback(s, state, st, gl, w if ok else None, out)
    # competitors met on the way
    comps: list[_Word] = []
    best_w, best_T = w, float(out[3])
    for c in state.competitors:
        cw, co = _continue(s, c, g)
        if _converged(co, g) and not _vanished(co) and _certified(co):
            comps.append(cw)
            if co[3] < best_T - MAP_TIE_TOL * (1.0 + best_T):
                best_w, best_T = cw, float(co[3])
    # images of the word under the system's symmetries, near their fixed sets
    reach = _SYM_REACH * (s.scale + math.hypot(g[0], g[1]))
    for perm, rev, mirrored in s.symmetries:
        gi = _image_goal(g, rev, mirrored)
        if math.hypot(gi[0] - g[0], gi[1] - g[1]) + s.scale * abs(_wrap(gi[2] - g[2])) > reach:
            continue
        iw = _image(s, w, perm, rev)
        cw, co = _continue(s, iw, g)
        if _converged(co, g) and not _vanished(co) and _certified(co):
            if co[3] < best_T - MAP_TIE_TOL * (1.0 + best_T):
                best_w, best_T = cw, float(co[3])
    if best_w is w:
        meta = {"method": "nearby", "same_region": True, "crossed": None,
                "mu": _mu_list(w), "margin": float(out[1])}  # fmt: skip
        p = _path(s, st, w, meta)
        _remember(p, _State(st, gl, w, comps))
        return p
    others = [c for c in comps if c is not best_w] + [w]
    meta = {"method": "nearby", "same_region": False,
            "crossed": {"kind": "cut", "sides": (_word_name(s, cur.word),
                                                  _word_name(s, best_w.word))},
            "mu": _mu_list(best_w), "margin": float("nan")}  # fmt: skip
    p = _path(s, st, best_w, meta)
    _remember(p, _State(st, gl, best_w, others[:MAX_COMPETITORS]))
    return p


def _fallback(
    s: _Sys,
    state: _State,
    st: tuple[float, float, float],
    gl: tuple[float, float, float],
    cont: _Word | None,
    out: Array | None,
) -> Path:
    """The full answer (closed form or certified search) where the word did not stay."""
    from ..solve import shortest_path

    p = shortest_path(s.system, st, gl)
    new = _word_of(s, p)
    old = state.cur
    same = new.word.shape == old.word.shape and bool(np.all(new.word == old.word))
    kind = None
    if not same:
        T = p.length
        if out is None or cont is None:
            # Newton did not converge: the word stopped existing, or a segment went
            # through zero (clipped there)
            kind = "degenerate" if out is not None and _vanished(out) else "jump"
        elif _vanished(out):
            kind = "degenerate"
        else:
            Tc = float(out[3])
            gap = abs(Tc - T)
            step = math.hypot(st[0] - state.start[0], st[1] - state.start[1]) + abs(
                _wrap(st[2] - state.start[2])
            ) * (1.0 + math.hypot(st[0], st[1]))
            lip = 4.0 * (1.0 + float(np.nan_to_num(np.abs(old.mu).max())))
            kind = "jump" if gap > lip * step / s.scale + 1e-6 * (1.0 + T) else "cut"
            if not _certified(out) and kind == "cut":
                kind = "degenerate"  # the old word's maximum condition failed: a segment is born
    meta = p._meta
    meta["same_region"] = same
    meta["crossed"] = (
        None
        if same
        else {"kind": kind, "sides": (_word_name(s, old.word), _word_name(s, new.word))}
    )
    meta["mu"] = new.mu.tolist()
    comps: list[_Word] = []
    if s.cf is None:
        if cont is not None and not same and out is not None and _certified(out):
            comps.append(cont)
        comps.extend(state.competitors)
    _remember(p, _State(st, gl, new, comps[:MAX_COMPETITORS]))
    return p


# ---------------------------------------------------------------------------------------
# boundary_along
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Boundary:
    """The first change of the optimal word along a ray (:func:`boundary_along`).

    Attributes
    ----------
    found : bool
        Whether the word changes within ``max_distance``; the other fields below are
        ``None`` (or NaN) when it does not.
    s : float
        Parameter of the point on the ray ``start + s · direction`` (NaN if not found).
    point : ndarray, shape (3,) or None
        ``start + s · direction`` (world frame), located to ``1e-10 (1 + |point|)`` in
        ``s · |direction|``.
    kind : {"cut", "jump", "degenerate"} or None
        As the curves of :func:`ksynth.synthesis` (references §5.1): a cut has equal
        lengths and different optimal paths on the two sides, a jump a discontinuous
        optimal length, a degenerate curve the same path on both sides (a segment
        vanishes).
    sides : tuple of two frozensets of str, or None
        The optimal word or tie class before the point (the start's side) and after it,
        in the word names of :attr:`ksynth.SynthesisMap.words` (the closed form's table
        for Dubins and Reeds–Shepp cars, :func:`ksynth.path.format_word` otherwise).
    words : tuple of two str, or None
        A representative word of each side.
    tangent : ndarray, shape (2,) or None
        Unit tangent of the curve in the orientation slice of the point (world axes):
        perpendicular to ``k_a - k_b`` for a cut (references §2.9); on a degenerate curve
        perpendicular to the gradient of the vanishing segment's duration; on a jump curve
        (closed forms) the line through the curve's crossings of two nearby lines. None
        where it is not determined (jumps of systems without a closed form).
    lengths : tuple of two float, or None
        Both sides' optimal lengths (times) at the point (limits from each side).
    multipliers : tuple of two ndarray (3,), or None
        Both sides' PMP multipliers ``(k1, k2, c)`` at the point, in the goal frame (the
        synthesis convention: goal at the origin with heading 0), as
        :class:`ksynth.synthesis.Side`; NaN where not unique.
    max_distance : float
        The length of the ray searched (in ``s``).
    evaluations : int
        Start poses at which word lengths were evaluated (closed forms) or Newton
        continuations run.
    searches : int
        Full certified searches run (systems without a closed form).
    """

    found: bool
    s: float
    point: Array | None = field(repr=False)
    kind: str | None
    sides: tuple[frozenset[str], frozenset[str]] | None
    words: tuple[str, str] | None = field(repr=False)
    tangent: Array | None = field(repr=False)
    lengths: tuple[float, float] | None
    multipliers: tuple[Array, Array] | None = field(repr=False)
    max_distance: float = field(repr=False, default=float("nan"))
    evaluations: int = field(repr=False, default=0)
    searches: int = field(repr=False, default=0)


def _ray_args(
    system: Any, start: Any, direction: Any, goal: Any, max_distance: Any
) -> tuple[System, Array, Array, Array, float | None]:
    from .. import _validate
    from ..errors import NonPositiveError

    if not isinstance(system, System):
        raise UnknownControlError(f"system must be a ksynth.System, got {system!r}")
    if system.dim != 2:
        raise DimensionMismatchError(
            f"boundary_along handles planar systems; system {system.name!r} is {system.dim}-D"
        )
    st = np.array(_pose(start, "start"))
    gl = np.array(_pose(goal, "goal"))
    d = _validate.finite(direction, "direction")
    if d.shape not in ((2,), (3,)):
        raise ShapeError(f"direction must have shape (2,) (x, y) or (3,) (x, y, θ), got {d.shape}")
    if d.shape == (2,):
        d = np.array([d[0], d[1], 0.0])
    if not np.any(d != 0):
        raise DomainError(f"direction must not be zero, got {d.tolist()}")
    md = None
    if max_distance is not None:
        m = _validate.positive(max_distance, "max_distance")
        if m.shape != ():
            raise ShapeError(f"max_distance must be a number, got shape {m.shape}")
        md = float(m)
        if not md > 0:  # pragma: no cover - positive() already refuses
            raise NonPositiveError(f"max_distance must be > 0, got {md}")
    return system, st, d.astype(np.float64), gl, md


def _to_goal_frame(st: Array, d: Array, gl: Array) -> tuple[Array, Array]:
    """Start and direction in the goal frame (goal at the origin with heading 0)."""
    c, s = math.cos(gl[2]), math.sin(gl[2])
    dx, dy = st[0] - gl[0], st[1] - gl[1]
    p0 = np.array([c * dx + s * dy, -s * dx + c * dy, st[2] - gl[2]])
    d0 = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
    return p0, d0


def _from_goal_frame_vec(v: Array, gl: Array) -> Array:
    c, s = math.cos(gl[2]), math.sin(gl[2])
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def boundary_along(
    system: System,
    start: ArrayLike,
    direction: ArrayLike,
    *,
    goal: ArrayLike = (0.0, 0.0, 0.0),
    max_distance: float | None = None,
) -> Boundary:
    """The first point along ``start + s · direction`` where the optimal word changes.

    The optimal word at ``start`` is followed along the ray by continuation and the first
    change is located by bisection on what changed — not by sampling a grid:

    * **Dubins and Reeds–Shepp cars** (up to frame, radius and speed): every word's
      exact closed-form length is known, so a change is a competitor catching up or the
      word ceasing to exist. Steps are bounded by the smallest gap to a competitor
      (lengths are Lipschitz in the start while a word exists) and by ``max_distance /
      64``; a change is located by bisection on the sign of the gap (cut and jump
      curves), and on a degenerate curve (where the gap vanishes to high order) by
      bisection on the vanishing segment's duration, which crosses zero linearly.
    * **Other systems**: the word is continued by Newton's method on its Lagrange system
      (as :func:`nearby`) with the exact maximum condition; a change is the continuation
      failing (no convergence, a vanishing segment, the maximum condition violated) or a
      known competitor catching up. A full certified search at the end of the walk checks
      for a word that was never met (a cut curve into it); that word is then followed
      back to the point where it ties or stops existing. The side beyond the point comes
      from a full search just past it.

    Parameters
    ----------
    system : System
        A planar system.
    start : array_like, shape (3,)
        ``(x, y, θ)``; the ray's origin.
    direction : array_like, shape (2,) or (3,)
        ``(dx, dy)`` (θ fixed: the ray stays in the orientation slice) or
        ``(dx, dy, dθ)``; not zero. Not normalised: ``s`` is in its units.
    goal : array_like, shape (3,)
        The goal pose (default the origin with heading 0, the synthesis convention).
    max_distance : float, optional
        Largest ``s`` searched (default: ``max(4, 2 |p|) · ℓ / |direction|``, with ``|p|``
        the start's distance to the goal and ``ℓ`` the system's length unit, the fastest
        point speed over the fastest rotation rate).

    Returns
    -------
    Boundary
        ``found=False`` if the word does not change within ``max_distance``.

    Raises
    ------
    UnknownControlError, DimensionMismatchError
        ``system`` is not a planar :class:`~ksynth.System`.
    ShapeError, NonFiniteError
        A bad ``start``, ``goal``, ``direction`` or ``max_distance``.
    DomainError
        A zero ``direction`` (``NonPositiveError``, a subclass, for ``max_distance <= 0``).
    UnreachableGoalError, NoMinimizerError
        (systems without a closed form) No shortest path from ``start``, or from a point
        of the ray where the walk runs the full search (the ray enters a set without a
        shortest path).

    Examples
    --------
    >>> import ksynth
    >>> b = ksynth.boundary_along(ksynth.systems.dubins(), (-1.5, -4.0, 0.0), (0.0, 1.0))
    >>> b.kind, sorted(b.sides[0]), sorted(b.sides[1]), round(float(b.point[1]), 9)
    ('jump', ['LSR'], ['LRL', 'RLR'], -3.322875656)
    """
    system, st, d, gl, md = _ray_args(system, start, direction, goal, max_distance)
    s = _sys(system)
    p0, d0 = _to_goal_frame(st, d, gl)
    dn = float(np.linalg.norm(d[:2]) + abs(d[2]) * s.scale)
    if md is None:
        md = max(4.0, 2.0 * math.hypot(p0[0], p0[1]) / s.scale) * s.scale / dn
    if s.cf is not None:
        return _along_closed_form(s, st, d, gl, p0, d0, md)
    from .walk import along_generic

    return along_generic(s, st, d, gl, p0, d0, md)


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


def _goal_frame_mu(s: _Sys, p: Array, idx: NDArray[np.intp], dur: Array) -> Array:
    """PMP multiplier ``(k1, k2, c)`` (goal frame) of the path ``idx, dur`` from start ``p``.

    From ``A(t) μ = 1`` in the start's frame (:func:`ksynth._kernels.nearby.lagrange_mu`), moved to
    the goal frame: ``k = R(θ) k'``, ``c = λ3 - (k1 y - k2 x)``. NaN if not unique.
    """
    keep = (np.asarray(idx) >= 0) & (np.asarray(dur) > 0)
    word = np.ascontiguousarray(idx[keep], dtype=np.int64)
    d = np.ascontiguousarray(dur[keep], dtype=np.float64)
    mu = np.full(3, np.nan)
    if len(word) >= 3:
        _kern().lagrange_mu(s.tw, word, d, len(word), mu)
    return _mu_to_goal_frame(mu, p)


def _mu_to_goal_frame(mu: Array, p: Array) -> Array:
    c, sn = math.cos(p[2]), math.sin(p[2])
    k1 = c * mu[0] - sn * mu[1]
    k2 = sn * mu[0] + c * mu[1]
    return np.array([k1, k2, mu[2] - (k1 * p[1] - k2 * p[0])])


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


def _same(a: _Word, b: _Word) -> bool:
    from .oracle import SAME_PATH_TOL

    wa, da = _reduce(a.word, a.dur, SAME_PATH_TOL)
    wb, db = _reduce(b.word, b.dur, SAME_PATH_TOL)
    return bool(
        len(wa) == len(wb) and np.all(wa == wb) and np.all(np.abs(da - db) <= SAME_PATH_TOL)
    )
