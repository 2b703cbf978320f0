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

The pieces: :mod:`ksynth.synthesis.poses` (planar poses as floats),
:mod:`ksynth.synthesis.newton` (a word continued by Newton's method, and the per-system
and per-path state), :mod:`ksynth.synthesis.boundary` (the :class:`Boundary` record),
:mod:`ksynth.synthesis.walk_closed_form` and :mod:`ksynth.synthesis.walk` (the walks of
:func:`boundary_along`). This module holds the two public functions and re-exports the
moved names that were public or imported from it by other modules before the split.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..controls import System
from ..errors import (
    DimensionMismatchError,
    DomainError,
    ShapeError,
    UnknownControlError,
)
from ..path import Path
from ..tolerances import MAP_TIE_TOL
from .boundary import Boundary
from .newton import (
    MAX_COMPETITORS,
    Array,
    _certified,
    _continue,
    _converged,
    _image,
    _image_goal,
    _mu_list,
    _path,
    _remember,
    _State,
    _state_of,
    _Sys,
    _sys,
    _vanished,
    _Word,
    _word_name,
    _word_of,
)
from .newton import MAXIT as MAXIT
from .newton import MAXIT_FIRST as MAXIT_FIRST
from .newton import IntArray as IntArray
from .newton import _mu_to_goal_frame as _mu_to_goal_frame
from .newton import _reduce as _reduce
from .newton import _same as _same
from .poses import _compose, _pose, _relative, _to_goal_frame, _wrap
from .poses import _from_goal_frame_vec as _from_goal_frame_vec
from .walk_closed_form import _along_closed_form

__all__ = ["Boundary", "boundary_along", "nearby"]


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


#: A word's image under a symmetry is tried where the query lies within this fraction of
#: ``(length unit + |goal|)`` of its own image (near the symmetry's fixed set).
_SYM_REACH = 0.25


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
