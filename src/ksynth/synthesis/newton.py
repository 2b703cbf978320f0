"""Newton continuation of a fixed word on its square Lagrange system, and the state it runs on.

A word's durations and multiplier solve ``end(t) = goal``, ``A(t) μ = 1`` (references
§3.2); :func:`_continue` follows them to a new goal by Newton's method from the known
``(t, μ)`` (the compiled kernels of :mod:`ksynth._kernels.nearby`). The per-system record
(:class:`_Sys`: twists, closed form, symmetries) and the per-path memory of
:func:`ksynth.nearby` (:class:`_State`: word, multiplier, competitors) live here, shared by
:mod:`ksynth.synthesis.nearby`, :mod:`ksynth.synthesis.walk_closed_form` and
:mod:`ksynth.synthesis.walk`.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import System
from ..path import Path, format_word
from ..path_words import merge_segments
from ..tolerances import LAGRANGE_TOL, MARGIN_TOL, RESIDUAL_TOL, VANISHED
from .poses import _compose, _wrap

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["MAXIT", "MAXIT_FIRST", "MAX_COMPETITORS"]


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
    """Drop segments ``<= drop`` and merge equal neighbours (:func:`merge_segments`)."""
    ws, ds = merge_segments(word.tolist(), dur.tolist(), drop)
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


def _same(a: _Word, b: _Word) -> bool:
    from .oracle import SAME_PATH_TOL

    wa, da = _reduce(a.word, a.dur, SAME_PATH_TOL)
    wb, db = _reduce(b.word, b.dur, SAME_PATH_TOL)
    return bool(
        len(wa) == len(wb) and np.all(wa == wb) and np.all(np.abs(da - db) <= SAME_PATH_TOL)
    )
