"""Shortest paths of spatial rigid bodies (SE(3)) with a discrete control set.

:func:`ksynth.shortest_path` comes here for a 3-D system. The search (``docs/spatial_search.md``
says what it is complete up to):

1. **Exact families.** Translations only: the linear programme ``min Σ t`` subject to
   ``Σ t_i v_i = Δp`` in the start frame (references §6.5, item 2; the orientation cannot
   change). One control: the angle of the goal on its orbit over the rate (item 3).
2. **Words.** Every word of up to ``max_segments`` segments (no control twice in a row,
   none next to its reverse) is a serial chain whose joints are the durations: its reach
   equations (6, or 3 with a free orientation) are solved by Levenberg–Marquardt from a
   Latin hypercube of seeds, and the length is minimised on the solution set by Newton on
   the square Lagrange system ``(end(t) = goal, A(t) μ = 1)`` (references §3.2, §6.2).
3. **Insertion.** Where the maximum condition fails on one of the shortest candidates (a
   control ``u`` with ``H_u > H`` somewhere), inserting ``u`` there shortens the path to
   first order: the longer word is solved again, until the condition holds.
4. The shortest candidate gets its certificate (:func:`ksynth.pmp.certify`).

The answer is the shortest path among those found: optimal if the optimum's word is among
the words tried and a seed converged to it. The certificate is a necessary condition.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels, _validate
from .controls import Control, System
from .errors import (
    DimensionMismatchError,
    DomainError,
    NoMinimizerError,
    SearchFailedError,
    ShapeError,
    UnreachableGoalError,
)
from .path import Path

__all__ = [
    "DEFAULTS",
    "SpatialQuery",
    "WordSearch",
    "drop_short_segments",
    "kernel_arrays",
    "length_unit",
    "lie_dimension",
    "relaxed_pairs",
    "relaxed_system",
    "shortest_path_3d",
    "spatial_query",
    "without_segment",
]

Array = NDArray[np.float64]

#: Options of the spatial search (``shortest_path(..., **options)``).
DEFAULTS: dict[str, Any] = {
    "max_segments": None,  # default: see _default_segments
    "starts": 8,
    "samples": 0,
    "seeds": 48,
    "seed": 0,
    "certify_tol": 1e-8,
}

#: The default ``max_segments`` is the largest that keeps the number of words under this.
WORD_BUDGET = 8000


def _as_pose(q: Any, name: str) -> Array:
    """A (4, 4) pose from a homogeneous matrix or an ``(R, p)`` pair, checked."""
    if isinstance(q, tuple | list) and len(q) == 2 and np.ndim(q[0]) == 2:
        R = _validate.finite(q[0], f"{name}[0]")
        p = _validate.finite(q[1], f"{name}[1]")
        if R.shape != (3, 3) or p.shape != (3,):
            raise ShapeError(
                f"{name} as (R, p) needs R of shape (3, 3) and p of shape (3,), got "
                f"{R.shape} and {p.shape}"
            )
        m = np.eye(4)
        m[:3, :3] = R
        m[:3, 3] = p
    else:
        m = _validate.finite(q, name)
        if m.shape == (3,):
            raise DimensionMismatchError(
                f"{name} is a planar pose (x, y, θ) but the system is spatial: give a (4, 4) "
                "pose (ksynth.se3.pose(x, y, z, roll, pitch, yaw)) or an (R, p) pair"
            )
        if m.shape != (4, 4):
            raise ShapeError(
                f"{name} must be a spatial pose: a (4, 4) homogeneous matrix or an (R, p) "
                f"pair, got shape {m.shape}"
            )
    R = m[:3, :3]
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
        raise DomainError(f"{name}'s rotation block is not a rotation (RᵀR ≠ I or det R < 0)")
    if np.abs(m[3] - (0.0, 0.0, 0.0, 1.0)).max() > 0:
        raise DomainError(f"{name}'s last row must be (0, 0, 0, 1), got {m[3].tolist()}")
    return m


def _check_options(options: Mapping[str, Any]) -> dict[str, Any]:
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise DomainError(
            f"unknown option(s) {', '.join(unknown)} for a spatial system; known: "
            f"{', '.join(sorted(DEFAULTS))}"
        )
    opts = dict(DEFAULTS)
    opts.update(options)
    ms = opts["max_segments"]
    if ms is not None and (
        isinstance(ms, bool) or not isinstance(ms, int | np.integer) or not 1 <= ms <= 12
    ):
        raise DomainError(f"max_segments must be an integer in [1, 12], got {ms!r}")
    st = opts["starts"]
    if isinstance(st, bool) or not isinstance(st, int | np.integer) or st < 1:
        raise DomainError(f"starts must be a positive integer, got {st!r}")
    if (
        isinstance(opts["seed"], bool)
        or not isinstance(opts["seed"], int | np.integer)
        or opts["seed"] < 0
    ):
        raise DomainError(f"seed must be an integer >= 0, got {opts['seed']!r}")
    _validate.positive(opts["certify_tol"], "certify_tol")
    return opts


@dataclass(frozen=True)
class SpatialQuery:
    """A spatial query checked by :func:`spatial_query`: what the search and
    :func:`ksynth.classify` both start from.

    Attributes
    ----------
    system : System
        The spatial system.
    start, goal : ndarray, shape (4, 4)
        The checked poses.
    rel : ndarray, shape (4, 4)
        The start in the goal frame, where the goal is the identity (with a free
        orientation the goal's rotation only fixes the frame's axes).
    free : bool
        Whether the goal's orientation is free.
    options : dict
        :data:`DEFAULTS` updated with the checked options.
    max_length : float or None
        The checked bound on the length, if any.
    """

    system: System
    start: Array
    goal: Array
    rel: Array
    free: bool
    options: dict[str, Any]
    max_length: float | None

    @property
    def family(self) -> str | None:
        """``"translations"`` (no rotations) or ``"single-control"``, the exact families
        solved without a word search; None where the words are searched."""
        if np.abs(self.system.twists[:, 3:]).max() == 0.0:
            return "translations"
        if len(self.system.controls) == 1:
            return "single-control"
        return None

    def search(self, rel: Array | None = None) -> WordSearch:
        """The kernel's word search from the goal-frame start ``rel`` (default
        :attr:`rel`), with these options; for a system whose :attr:`family` is None."""
        rel = self.rel if rel is None else rel
        system, opts = self.system, self.options
        ell = length_unit(system)
        V, W, rate, ax, cen, opp = kernel_arrays(system, ell)
        dof = lie_dimension(system)
        nmax = opts["max_segments"] or _default_segments(len(system.twists), opp, dof)
        R0 = np.ascontiguousarray(rel[:3, :3])
        p0 = np.ascontiguousarray(rel[:3, 3] / ell)
        vmax = float(np.linalg.norm(V, axis=1).max())
        wmax = float(rate.max())
        dist = float(np.linalg.norm(p0))
        tscale = max(2 * math.pi / wmax, 2.0 * dist / vmax if vmax > 0 else 0.0)
        K = _kernels.load("spatial")
        lens, ns, words, durs, mus, counts = K.search(
            R0, p0, V, W, rate, ax, cen, opp, self.free, np.int64(nmax), np.int64(opts["starts"]),
            np.int64(dof), float(tscale), np.uint64(opts["seed"]), np.int64(opts["samples"]),
            np.int64(opts["seeds"]),
        )  # fmt: skip
        return WordSearch(ell, (V, W, rate, ax, cen, opp), dof, int(nmax), R0, p0,
                          lens, ns, words, durs, mus, counts)  # fmt: skip


@dataclass(frozen=True)
class WordSearch:
    """The result of :meth:`SpatialQuery.search`: the kernel's inputs and its candidates.

    Attributes
    ----------
    ell : float
        The length unit (:func:`length_unit`).
    arrays : tuple of ndarray
        ``(V, W, rate, ax, cen, opp)`` of :func:`kernel_arrays`.
    dof : int
        :func:`lie_dimension` of the system.
    max_segments : int
        The longest word tried (the option, or the default for the system).
    R0, p0 : ndarray
        The start's rotation and position (in units of ``ell``) in the goal frame.
    lens, ns, words, durs, mus, counts : ndarray
        The kept candidates, shortest first (lengths, segment counts, control indices,
        durations, multipliers; infinite lengths past the last) and the search's counts
        (words tried, solutions, insertions, extremals).
    """

    ell: float
    arrays: tuple[Any, ...]
    dof: int
    max_segments: int
    R0: Array
    p0: Array
    lens: Array
    ns: Array
    words: Array
    durs: Array
    mus: Array
    counts: Array


def spatial_query(
    system: System,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    free_orientation: bool = False,
    max_length: float | None = None,
    options: Mapping[str, Any] | None = None,
    names: tuple[str, str] = ("start", "goal"),
) -> SpatialQuery:
    """The front end of :func:`shortest_path_3d`: the poses, ``free_orientation``, the
    options and ``max_length`` checked, in that order, and the start put in the goal frame.

    Parameters
    ----------
    system : System
        A spatial system.
    start, goal : array_like
        (4, 4) homogeneous matrices or ``(R, p)`` pairs.
    free_orientation : bool
        Whether the goal's orientation is free.
    max_length : float, optional
        A positive bound on the length.
    options : mapping, optional
        Options of the search (keys of :data:`DEFAULTS`).
    names : (str, str)
        The names of ``start`` and ``goal`` in error messages.

    Returns
    -------
    SpatialQuery

    Raises
    ------
    ShapeError, DimensionMismatchError, DomainError
        On a pose of the wrong shape, a planar pose, a bad rotation block or last row, a
        ``free_orientation`` that is not a bool, an unknown or bad option, or a
        ``max_length`` that is not positive.
    """
    st = _as_pose(start, names[0])
    gl = _as_pose(goal, names[1])
    if not isinstance(free_orientation, bool | np.bool_):
        raise DomainError(f"free_orientation must be True or False, got {free_orientation!r}")
    free = bool(free_orientation)
    opts = _check_options({} if options is None else options)
    bound = None if max_length is None else float(_validate.positive(max_length, "max_length"))
    # the goal frame: the goal is the identity (with a free orientation its rotation only
    # fixes the frame's axes)
    rel: Array = np.asarray(np.linalg.solve(gl, st), dtype=np.float64)
    rel[3] = (0.0, 0.0, 0.0, 1.0)
    return SpatialQuery(system, st, gl, rel, free, opts, bound)


def _bracket(a: Array, b: Array) -> Array:
    """Lie bracket of twists ``(v, ω)``: ``(ω_a × v_b - ω_b × v_a, ω_a × ω_b)``."""
    return np.concatenate([np.cross(a[3:], b[:3]) - np.cross(b[3:], a[:3]), np.cross(a[3:], b[3:])])


def lie_dimension(system: System, tol: float = 1e-9) -> int:
    """Dimension of the Lie algebra the controls' twists generate (brackets included).

    By the orbit theorem (Sussmann 1973) the set reachable from a pose is a manifold of this
    dimension: 6 for a body that can reach every nearby pose (the airplane), 3 for a planar
    control set written in 3-D, 3 for translations in three directions.
    """
    basis: list[Array] = []

    def add(x: Array) -> bool:
        M = np.array([*basis, x])
        s = np.linalg.svd(M, compute_uv=False)
        if s[-1] > tol * max(1.0, s[0]):
            basis.append(x)
            return True
        return False

    for x in system.twists:
        if np.abs(x).max() > 0:
            add(np.asarray(x, float))
    grew = True
    while grew and len(basis) < 6:
        grew = False
        for a, b in itertools.combinations(list(basis), 2):
            if add(_bracket(a, b)):
                grew = True
            if len(basis) == 6:
                break
    return len(basis)


def kernel_arrays(system: System, ell: float) -> tuple[Any, ...]:
    """The kernel's control arrays (lengths in units of ``ell``) and reverse indices."""
    tw = np.asarray(system.twists, float)
    V = np.ascontiguousarray(tw[:, :3] / ell)
    W = np.ascontiguousarray(tw[:, 3:])
    rate = np.linalg.norm(W, axis=1)
    ax = np.zeros_like(W)
    cen = np.zeros_like(W)
    rot = rate > 0
    ax[rot] = W[rot] / rate[rot, None]
    cen[rot] = np.cross(W[rot], V[rot]) / (rate[rot, None] ** 2)
    opp = np.full(len(tw), -1, np.int64)
    for i, j in itertools.permutations(range(len(tw)), 2):
        if np.allclose(tw[i], -tw[j], rtol=0.0, atol=1e-14 * (1.0 + np.abs(tw[i]).max())):
            opp[i] = j
    return V, W, rate, ax, cen, opp


def relaxed_pairs(system: System, tol: float = 1e-9) -> list[tuple[str, str]]:
    """Pairs of rotations whose axes meet at one point without being parallel.

    Their convex combinations are rotations about that point with axes between theirs:
    relaxed controls that no control of the set is, reached only by chattering between the
    pair (the airplane's ``L`` and ``U`` average to a turn of radius ``√2 ρ`` about the
    diagonal axis through ``(0, ρ, ρ)``). Where an optimum needs one, the shortest time
    is an infimum that no path attains.
    """
    out = []
    cs = system.controls
    for i, j in itertools.combinations(range(len(cs)), 2):
        a, b = cs[i], cs[j]
        if not (a.is_rotation and b.is_rotation):
            continue
        wa, wb = np.asarray(a.omega, float), np.asarray(b.omega, float)
        n = np.cross(wa, wb)
        if np.linalg.norm(n) <= tol * np.linalg.norm(wa) * np.linalg.norm(wb):
            continue
        d = np.asarray(a.center, float) - np.asarray(b.center, float)
        if abs(float(d @ n)) <= tol * (1.0 + float(np.linalg.norm(d))) * float(np.linalg.norm(n)):
            out.append((a.name, b.name))
    return out


def relaxed_system(system: System) -> System:
    """``system`` with the relaxed rotation of every :func:`relaxed_pair` added.

    For rotations ``a``, ``b`` about one point ``P``, a singular arc on which ``H_a = H_b``
    stays the maximum needs the momentum about ``P`` (in the body) to stay put, so the
    relaxed control turns about it: ``Ω = λ ω_a + (1 - λ) ω_b`` with ``Ω ⟂ ω_a - ω_b``,
    ``λ = (|ω_b|² - ω_a·ω_b) / |ω_a - ω_b|²`` (½ for equal rates: the airplane's ``L`` and
    ``U`` give a turn of rate ``1/√2`` about the diagonal through ``(0, ρ, ρ)``). Its twist
    is ``λ ξ_a + (1 - λ) ξ_b``; its name is ``"a+b"``. By the relaxation theorem
    (Filippov 1962; Ważewski 1962) paths of ``system`` approach any path of the relaxed
    one arbitrarily closely in time.
    """
    extra = []
    for a, b in relaxed_pairs(system):
        ca, cb = system[a], system[b]
        wa, wb = np.asarray(ca.omega, float), np.asarray(cb.omega, float)
        lam = float((wb @ wb - wa @ wb) / ((wa - wb) @ (wa - wb)))
        tw = lam * np.asarray(ca.twist, float) + (1.0 - lam) * np.asarray(cb.twist, float)
        extra.append(Control(f"{a}+{b}", tuple(float(x) for x in tw)))
    return System(tuple(system.controls) + tuple(extra), name=f"relaxed {system.name}")


def _relaxed_seeds(
    system: System,
    relaxed: System,
    lens: Array,
    ns: Array,
    words: Array,
    durs: Array,
    source: System | None = None,
) -> tuple[Any, Any, Any]:
    """Seed words of the relaxed system: each found word with every alternating run of a
    relaxed pair (two segments or more) replaced by that pair's relaxed rotation for the
    run's time; the same with runs of three or more only; and with those runs' first and
    last segments kept around the relaxed rotation. ``words`` index ``source`` (default
    ``system``; ``relaxed`` for words already partly relaxed)."""
    K = _kernels.load("spatial")
    src = system if source is None else source
    pairs = {frozenset(p): f"{p[0]}+{p[1]}" for p in relaxed_pairs(system)}
    out: list[tuple[list[int], list[float]]] = []
    for c in range(len(lens)):
        if not np.isfinite(lens[c]):
            break
        names = [src.names[int(words[c, j])] for j in range(int(ns[c]))]
        dur = [float(durs[c, j]) for j in range(int(ns[c]))]
        for least, ends in ((2, False), (3, False), (3, True)):
            w: list[int] = []
            t: list[float] = []
            i = 0
            while i < len(names):
                pair = frozenset(names[i : i + 2]) if i + 1 < len(names) else None
                if pair in pairs:
                    # extend while the word keeps alternating the pair
                    j = i + 2
                    while j < len(names) and names[j] == names[j - 2]:
                        j += 1
                    if j - i >= least:
                        if ends:  # keep the run's first and last segments
                            w += [relaxed.index(names[i]), relaxed.index(pairs[pair]),
                                  relaxed.index(names[j - 1])]  # fmt: skip
                            t += [dur[i], sum(dur[i + 1 : j - 1]), dur[j - 1]]
                        else:
                            w.append(relaxed.index(pairs[pair]))
                            t.append(sum(dur[i:j]))
                        i = j
                        continue
                w.append(relaxed.index(names[i]))
                t.append(dur[i])
                i += 1
            if len(w) <= K.MAXN:
                out.append((w, t))
    n = np.array([len(w) for w, _ in out], np.int64)
    W = np.zeros((len(out), K.MAXN), np.int64)
    T = np.zeros((len(out), K.MAXN))
    for k, (w, t) in enumerate(out):
        W[k, : len(w)] = w
        T[k, : len(t)] = t
    return n, W, T


def _chatters(names: list[str], pairs: list[tuple[str, str]]) -> bool:
    """Whether the word alternates one relaxed pair five segments in a row."""
    pairset = {frozenset(p) for p in pairs}
    run = 1
    for k in range(1, len(names)):
        if k >= 2 and names[k] == names[k - 2] and frozenset(names[k - 1 : k + 1]) in pairset:
            run += 1
            if run >= 4:
                return True
        elif frozenset(names[k - 1 : k + 1]) in pairset:
            run = 2
        else:
            run = 1
    return False


def length_unit(system: System) -> float:
    """``ℓ = max |v| / max |ω|`` over the controls (1 without rotations or translations)."""
    tw = system.twists
    v = float(np.linalg.norm(tw[:, :3], axis=1).max())
    w = float(np.linalg.norm(tw[:, 3:], axis=1).max())
    return v / w if v > 0 and w > 0 else 1.0


def without_segment(
    w: NDArray[np.int64], n: int, t: Array, d: int, rate: Array
) -> tuple[NDArray[np.int64], int, Array]:
    """The word ``w[:n]`` (durations ``t``) without segment ``d``, tidied by the kernel
    (neighbours merged, whole turns dropped; ``rate`` of :func:`kernel_arrays`): the new
    word, its number of segments and its durations (new arrays)."""
    K = _kernels.load("spatial")
    keep_ = [k_ for k_ in range(n) if k_ != d]
    wv = np.zeros_like(w)
    tv = np.zeros_like(t)
    wv[: n - 1] = w[keep_]
    tv[: n - 1] = t[keep_]
    return wv, int(K.tidy(wv, n - 1, tv, rate)), tv


def drop_short_segments(
    arrays: tuple[Any, ...],
    R0: Array,
    p0: Array,
    free: bool,
    word: tuple[NDArray[np.int64], int, Array, Array],
    length: float,
    longer: Callable[[float, float], bool],
    viol: Array,
    *,
    follow: bool = False,
) -> tuple[NDArray[np.int64], int, Array, Array, float]:
    """A word with its short segments dropped where the shorter word is the same path.

    ``word`` is ``(w, n, t, mu)``: control indices, segment count, durations and
    multipliers of a solution from the goal-frame start ``(R0, p0)`` (``arrays`` begin
    with ``V, W, rate, ax, cen`` of :func:`kernel_arrays`). Segments of at most 5 % of
    ``length`` are tried shortest first: the word without one (:func:`without_segment`) is
    solved again from these durations by Newton on its Lagrange system and kept where that
    converges (residual below ``1e-9``), ``longer(its length, length)`` is false and it
    passes the maximum condition (violation at most ``1e-7``; ``viol`` is the kernel's
    scratch); then again, until no segment drops. With ``follow`` each kept word's length
    becomes ``length``. Returns ``(w, n, t, mu, length)``.
    """
    K = _kernels.load("spatial")
    V, W, rate, ax, cen = arrays[:5]
    w, n, t, mu = word
    L = length
    changed = True
    while changed and n > 1:
        changed = False
        for d in sorted(range(n), key=lambda k_: float(t[k_])):
            if t[d] > 0.05 * L:
                break
            wv, nv, tv = without_segment(w, n, t, d, rate)
            mv = mu.copy()
            g = K.lagrange(wv, nv, tv[:nv], mv, R0, p0, V, W, rate, ax, cen, free, 30)
            Lv = float(tv[:nv].sum())
            if not g < 1e-9 or longer(Lv, L):
                continue
            if K.violation(wv, nv, tv, mv, R0, p0, V, W, rate, ax, cen, free, viol) > 1e-7:
                continue
            w, n, t, mu = wv, nv, tv, mv
            if follow:
                L = Lv
            changed = True
            break
    return w, n, t, mu, L


def _default_segments(m: int, opp: Array, dof: int) -> int:
    """``dof + 2`` segments (a planar set embedded in 3-D: 5, as the Reeds–Shepp car's
    longest optimal word), fewer where the count of words would pass :data:`WORD_BUDGET`."""
    choices = m - 1 - (1 if (opp >= 0).any() else 0)
    total, n = 0, 0
    while n < 12:
        count = m * max(choices, 1) ** n
        if total + count > WORD_BUDGET and n > 0:
            break
        total += count
        n += 1
    return max(min(n, dof + 2), 1)


def _finish(path: Path, tol: float) -> Path:
    cert = path.certificate(tol)
    path._meta["certificate"] = {
        "ok": bool(cert.ok),
        "normal": bool(cert.normal),
        "unique": bool(cert.unique),
        "mu": [float(v) for v in np.asarray(cert.mu)],
        "H": float(cert.H),
        "margin": float(cert.margin),
        "reason": str(cert.reason),
    }
    return path


def _translations_only(
    system: System, start: Array, rel: Array, free: bool, t0: float, tol: float
) -> Path:
    """The LP ``min Σ t`` s.t. ``Σ t_i v_i = Δp`` (start frame), by its basic solutions."""
    if not free and np.abs(rel[:3, :3] - np.eye(3)).max() > 1e-12:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations, so the orientation cannot "
            "change; start and goal orientations differ"
        )
    v = system.twists[:, :3]
    d = rel[:3, 3]
    scale = 1.0 + float(np.abs(d).max())
    best: tuple[float, list[tuple[int, float]]] | None = None
    if np.abs(d).max() == 0.0:
        best = (0.0, [])
    for size in (1, 2, 3):
        for idx in itertools.combinations(range(len(v)), size):
            M = v[list(idx)].T  # (3, size)
            x, *_ = np.linalg.lstsq(M, d, rcond=None)
            if np.abs(M @ x - d).max() > 1e-12 * scale or (x < -1e-14 * scale).any():
                continue
            x = np.maximum(x, 0.0)
            T = float(x.sum())
            if best is None or T < best[0] - 1e-15 * scale:
                best = (T, [(i, float(t)) for i, t in zip(idx, x, strict=True)])
    if best is None:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations and the displacement "
            f"{d.tolist()} (start frame) is outside the cone of their velocities"
        )
    segs = [(system.controls[i], t) for i, t in best[1] if t > 0]
    path = Path(system, start, segs, meta={"method": "lp", "family": "translations"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)


def _single_control(
    system: System, start: Array, rel: Array, free: bool, t0: float, tol: float
) -> Path:
    """One control: the goal must lie on its orbit; the time is angle / rate (or
    distance / speed)."""
    u = system.controls[0]
    v, w = np.asarray(u.twist[:3], float), np.asarray(u.twist[3:], float)
    rate = float(np.linalg.norm(w))
    d = rel[:3, 3]
    scale = 1.0 + float(np.abs(d).max())
    if rate == 0.0:
        T = float(d @ v) / float(v @ v)
        ok = T >= 0 and np.abs(T * v - d).max() <= 1e-12 * scale
        ok = ok and (free or np.abs(rel[:3, :3] - np.eye(3)).max() <= 1e-12)
        candidates = [T] if ok else []
    else:
        axis = w / rate
        centre = np.cross(w, v) / rate**2
        # the body point on the axis stays put; angles from the goal's rotation (or, with a
        # free orientation, from where the body origin lands on its circle)
        R = rel[:3, :3]
        if free:
            a = -centre - axis * (axis @ -centre)
            b = (d - centre) - axis * (axis @ (d - centre))
            ang = math.atan2(float(axis @ np.cross(a, b)), float(a @ b))
        else:
            ang = math.atan2(
                float(axis @ np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
                / 2.0,
                (float(np.trace(R)) - 1.0) / 2.0,
            )
        ang %= 2 * math.pi
        T = ang / rate
        q = Path(system, np.eye(4), [(u, T)] if T > 0 else []).end()
        err = np.abs(q[:3, 3] - d).max() / scale
        if not free:
            err = max(err, float(np.abs(q[:3, :3] - R).max()))
        candidates = [T] if err <= 1e-10 else []
    if not candidates:
        raise UnreachableGoalError(
            f"system {system.name!r} has the single control {u.name!r}; the goal is not on "
            "its orbit from the start"
        )
    T = candidates[0]
    segs = [(u, T)] if T > 0 else []
    path = Path(system, start, segs, meta={"method": "rotation" if rate else "lp",
                                           "family": "single-control"})  # fmt: skip
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)


def _relaxed_check(
    system: System,
    st: Array,
    R0: Array,
    p0: Array,
    ell: float,
    free: bool,
    lens: Array,
    ns: Array,
    words: Array,
    durs: Array,
    best: float,
    opts: Mapping[str, Any],
    tol: float,
    dof: int,
) -> None:
    """Raise :class:`NoMinimizerError` where a path of the relaxed system (seeded by the
    found words with their chattering runs relaxed, and all its words of up to 3 segments)
    is shorter than every path found: the time is then an infimum approached only by
    chattering."""
    relaxed = relaxed_system(system)
    K = _kernels.load("spatial")
    V, W, rate, ax, cen, opp = kernel_arrays(relaxed, ell)
    runs = []
    src, found = system, (lens, ns, words, durs)
    for _round in range(3):  # relax the runs the last round left chattering
        sn, sw, stt = _relaxed_seeds(system, relaxed, *found, source=src)
        if not len(sn):
            break
        r = K.refine(R0, p0, V, W, rate, ax, cen, free, sn, sw, stt)
        runs.append(r)
        src, found = relaxed, r[:4]
    runs.append(
        K.search(R0, p0, V, W, rate, ax, cen, opp, free, np.int64(3), np.int64(opts["starts"]),
                 np.int64(dof), float(2 * math.pi / float(rate.max())), np.uint64(opts["seed"]),
                 np.int64(0), np.int64(0))
    )  # fmt: skip
    m = len(system.controls)
    cands = []
    for r_len, r_n, r_w, r_t, _mu, _counts in runs:
        for c in range(len(r_len)):
            if not np.isfinite(r_len[c]):
                break
            n = int(r_n[c])
            if any(int(r_w[c, j]) >= m and r_t[c, j] > 1e-9 for j in range(n)):
                cands.append((float(r_len[c]), [(relaxed.controls[int(r_w[c, j])], float(r_t[c, j])) for j in range(n)]))  # fmt: skip
    if not cands:
        return
    T_rel, segs = min(cands, key=lambda x: x[0])
    if T_rel >= best * (1 - 1e-9) - 1e-12:
        return
    path = Path(relaxed, st, segs, meta={"method": "pmp", "family": "relaxed"})
    cert = path.certificate(tol)
    names = ", ".join(c.name for c in relaxed.controls[m:])
    err = NoMinimizerError(
        f"no shortest path of {system.name!r} found to this goal: the relaxed path "
        f"{path.word} of time {T_rel:.12g} (certificate {'ok' if cert.ok else 'not ok'}) "
        f"is shorter than every path found ({best:.12g}), and paths of the system approach "
        f"it arbitrarily closely by chattering (it turns about points where two rotation "
        f"axes meet: {names}). The shortest time is at most {T_rel:.12g}, an infimum no "
        "path attains if the relaxed path is optimal (references §2.6)"
    )
    err.infimum = T_rel  # type: ignore[attr-defined]
    err.certified = bool(cert.ok)  # type: ignore[attr-defined]
    err.relaxed_path = path  # type: ignore[attr-defined]
    err.best_path_length = best  # type: ignore[attr-defined]
    raise err


def shortest_path_3d(
    system: System,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    free_orientation: bool = False,
    max_length: float | None = None,
    **options: Any,
) -> Path:
    """The shortest path found of a spatial system (see :func:`ksynth.shortest_path`)."""
    t0 = time.perf_counter()
    query = spatial_query(
        system, start, goal, free_orientation=free_orientation, max_length=max_length,
        options=options,
    )  # fmt: skip
    st, rel, free, opts = query.start, query.rel, query.free, query.options
    bound = query.max_length
    tol = float(opts["certify_tol"])
    if query.family is not None:  # exact families, given the goal in the start frame
        inv: Array = np.asarray(np.linalg.inv(rel), dtype=np.float64)
        if query.family == "translations":
            return _translations_only(system, st, inv, free, t0, tol)
        return _single_control(system, st, inv, free, t0, tol)
    found_words = query.search()
    ell, dof, nmax = found_words.ell, found_words.dof, found_words.max_segments
    R0, p0 = found_words.R0, found_words.p0
    lens, ns, words, durs = found_words.lens, found_words.ns, found_words.words, found_words.durs
    counts = found_words.counts
    found = [c for c in range(len(lens)) if np.isfinite(lens[c])]
    if bound is not None:
        found = [c for c in found if lens[c] <= bound]
    if not found:
        raise SearchFailedError(
            f"no word of up to {nmax} segments of {system.name!r} reaches the goal"
            + (f" within max_length={bound:g}" if bound is not None else "")
            + f" from {opts['starts']} seeds each; raise max_segments or starts"
            + (
                ""
                if dof == 6 or free
                else f" (the controls generate a {dof}-dimensional "
                "set of motions: the goal may be off the start's orbit)"
            )
        )
    # among ties (1e-10 relative) the fewest segments: a tied longer word only adds slivers
    tied = [k for k in found if lens[k] <= lens[found[0]] * (1 + 1e-10) + 1e-15]
    c = min(tied, key=lambda k: (int(ns[k]), float(lens[k])))
    pairs = relaxed_pairs(system)
    if pairs:
        _relaxed_check(system, st, R0, p0, ell, free, lens, ns, words, durs, float(lens[c]),
                       opts, tol, dof)  # fmt: skip
    n = int(ns[c])
    segs = [(system.controls[int(words[c, j])], float(durs[c, j])) for j in range(n)]
    meta = {
        "method": "pmp",
        "family": "spatial-words",
        "max_segments": int(nmax),
        "starts": int(opts["starts"]),
        "words_tried": int(counts[0]),
        "solutions": int(counts[1]),
        "insertions": int(counts[2]),
        "extremals": int(counts[3]),
        "lie_dimension": dof,
        "free_orientation": free,
    }
    if pairs:
        meta["relaxed_pairs"] = ", ".join("/".join(p) for p in pairs)
        meta["chattering"] = _chatters([c.name for c, _ in segs], pairs)
    path = Path(system, st, segs, meta=meta)
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)
