"""Exact shortest paths of the Dubins car, batched and compiled.

The Dubins car moves forward at unit speed with turning radius ``ρ``; its controls are
``L`` (CCW about the body point ``(0, ρ)``), ``S`` and ``R`` (CW about ``(0, -ρ)``), see
:func:`ksynth.systems.dubins`. Dubins (1957) showed that a shortest path is one of six
words, CSC (``LSL, RSR, LSR, RSL``) or CCC (``RLR, LRL``); the closed forms are those of
Shkel & Lumelsky (2001) and LaValle (2006, §15.3.1), references §4.1, written here as a
tangent-circle construction in the start frame (see :mod:`ksynth._kernels.dubins`).

Conventions (references §0.1)
-----------------------------
* A pose is ``(x, y, θ)``, θ in radians CCW from +x. A query runs ``start → goal``; the
  answer depends only on ``start⁻¹ ∘ goal`` (left-invariance, references §1.1), and the
  kernels compute in the start frame, so large coordinates cost no accuracy beyond that
  of ``goal - start``.
* Lengths, segment lengths and radii are in the same length unit; the car has unit
  speed, so a length is also a duration.
* Word codes index :data:`WORDS` = ``("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")``.
  Segments are given in execution order; an infeasible word has length ``inf``.

Exactness
---------
Arc lengths are heading differences reduced to ``[0, 2π)``; a reduced angle close to 0 or
2π is taken as 0, and a straight segment between turning circles that coincide to their
rounding error (``1e-15`` times the size of the query and of its coordinates, in radii,
but at least ``5e-16 ρ``) is taken as absent. So start = goal gives 0, a goal on the
start's turning circle gives exactly the arc, and the goal straight ahead gives ``|x|``.
"Close" is relative to the query: an arc is snapped only by up to :data:`ANG_TOL`
(``1e-12`` rad) and only as far as moves the end point by at most ``1e-12 s + 8e-16 ρ``
(plus the rounding of the input coordinates), ``s = max(|Δp|, ρ |Δθ|)`` the size of the
query, so a tiny query is not answered by a path that misses it. The circle-centre
vectors use ``1 - cos θ = sin²θ / (1 + cos θ)`` and the inner tangents ``|w|² - 4``
without cancellation, so their rounding, too, is relative to the query. Every returned
path ends within about ``1e-9 s + 1e-15 (ρ + L)`` of the goal (``L`` its length: a loop
of ``2πρ`` carries the rounding of its arcs). The Dubins distance is discontinuous
(references §5.3): a goal ``1e-9 ρ`` (or ``1e-14 ρ``) to the side of the start costs about
``2πρ``, and so does a turn in place by a tiny angle; they are not rounded to the
straight-line distance.

Ties
----
Word ``w`` is tied when its length ``L_w`` satisfies ``L_w <= L* (1 + TIE_RTOL)`` with
:data:`TIE_RTOL` ``= 1e-10`` (relative, so that the words of a tiny query are not all
tied). All tied words are reported in ``ShortestPaths.ties``; the representative ``word``
is the first word in :data:`WORDS` order within ``1e-13`` (relative) of the minimum — the
shortest tied word up to rounding, so a word that the tie tolerance admits but that is
longer by rounding of its own formula is never returned. ``length`` is the minimum over
the words (the same number :func:`distance` returns); ``segments`` are those of the
representative, whose sum equals ``length`` to ``1e-13`` relative.

Examples
--------
>>> from ksynth import dubins
>>> round(dubins.distance((0, 0, 0), (4, 0, 0)), 12)
4.0
>>> sp = dubins.shortest([0, 0, 0], [[0, 1, 0], [-4, 0, 0]])
>>> [sp.word_names[w] for w in sp.word]
['LSL', 'LSL']
>>> sp.ties[0].tolist()
[True, True, False, False, False, False]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import systems
from ._closed_form import (
    INTERPOLATE_DOC,
    OutOfRangeError,
    ShortestPaths,
    check_batch,
    float_entry,
    prepare,
    raise_out_of_range,
    scalar_query,
    trusted_path,
)
from ._kernels import load
from .controls import Control, System
from .errors import ShapeError
from .path import Path
from .tolerances import WORD_TIE_RTOL

__all__ = [
    "ANG_TOL",
    "TIE_RTOL",
    "WORDS",
    "OutOfRangeError",
    "all_words",
    "distance",
    "interpolate",
    "shortest",
    "shortest_path",
]

#: The six Dubins words, in the order of the word codes and of :func:`all_words`.
WORDS: tuple[str, ...] = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")
#: Relative tie tolerance: ``L_w <= L* * (1 + TIE_RTOL)`` counts as tied
#: (:data:`ksynth.tolerances.WORD_TIE_RTOL`, under the name the closed forms use).
TIE_RTOL = WORD_TIE_RTOL
#: Reduced angles (radians) within this of 0 or 2π are taken as 0.
ANG_TOL = 1e-12

Array = NDArray[np.float64]

_kernels: ModuleType | None = None
# size-0 placeholders for the outputs a kernel mode does not write
_E1 = np.empty(0)
_E2 = np.empty((0, 6))
_E3 = np.empty((0, 6, 3))
_EI = np.empty(0, dtype=np.int8)
_EB = np.empty((0, 6), dtype=np.bool_)


def _k() -> ModuleType:
    """The numba kernels, imported (and loaded from numba's cache) on first use."""
    global _kernels
    if _kernels is None:
        _kernels = load("dubins")
    return _kernels


#: The compiled float64 versions of ``distance_query`` and ``shortest_scalar`` as plain
#: callables (:func:`~ksynth._closed_form.float_entry`), bound on first use.
_distance_entry: Callable[..., float] | None = None
_shortest_entry: Callable[..., tuple[Any, ...]] | None = None
#: The pose types of the first tier of :func:`distance` (and ``(3,)`` arrays).
_SEQ = (tuple, list)


def _entries() -> tuple[Callable[..., float], Callable[..., tuple[Any, ...]]]:
    """Bind (once) and return the float64 entry points of the scalar kernels."""
    global _distance_entry, _shortest_entry
    if _distance_entry is None or _shortest_entry is None:
        k = _k()
        _distance_entry = float_entry(k.distance_query)
        _shortest_entry = float_entry(k.shortest_scalar)
    return _distance_entry, _shortest_entry


@lru_cache(maxsize=64)
def _system(radius: float) -> tuple[System, tuple[tuple[Control, Control, Control], ...]]:
    """``systems.dubins(radius)`` and the controls of each word of :data:`WORDS`, cached
    (a System is immutable)."""
    system = systems.dubins(radius)
    by_name = {c.name: c for c in system.controls}
    table = tuple((by_name[w[0]], by_name[w[1]], by_name[w[2]]) for w in WORDS)
    return system, table


def distance(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> Any:
    """Length of the shortest Dubins path from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``, θ in radians CCW from +x.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0. ``start``, ``goal`` and ``radius`` broadcast together over
        the leading dimensions.

    Returns
    -------
    float or ndarray of float64, shape (...)
        Shortest lengths (length units). A Python ``float`` when the broadcast leading
        shape is ``()``.

    Raises
    ------
    ShapeError
        If ``start`` or ``goal`` is not ``(..., 3)`` or the shapes do not broadcast.
    NonFiniteError
        If an entry is NaN or inf.
    NonPositiveError
        If a radius is <= 0.

    Notes
    -----
    The minimum over the six words of Shkel & Lumelsky (2001) / LaValle (2006, §15.3.1),
    references §4.1. All six words are evaluated by the same branch-free, vectorized code
    as :func:`all_words` and :func:`shortest`, so the result equals
    ``all_words(...).min(-1)`` and ``shortest(...).length`` exactly (bit for bit).
    About 40–50 ns per query on the 2-core development machine (``benchmarks/bench_dubins.py``).
    One query (two poses as tuples, lists or ``(3,)`` arrays and a scalar radius) goes
    straight to one compiled float64 kernel that makes the checks itself: about 0.6 µs a
    call from Python (``benchmarks/bench_single_query.py``), the same bits as the batch.

    Examples
    --------
    >>> from ksynth import dubins
    >>> import numpy as np
    >>> round(dubins.distance((0, 0, 0), (np.sin(1), 1 - np.cos(1), 1)), 12)
    1.0
    >>> dubins.distance(np.zeros(3), [[4, 0, 0], [-4, 0, 0]], radius=1.0).round(6)
    array([ 4.      , 10.283185])
    """
    # first tier, a planner's call: two poses (tuples, lists or (3,) arrays) and a number,
    # every check in the kernel (NaN for a non-finite input, a radius <= 0 or a query out
    # of range: the second tier then names the error)
    s: Any = start
    g: Any = goal
    if type(s) not in _SEQ:
        if type(s) is not np.ndarray or s.shape != (3,):
            return _distance(start, goal, radius)
        s = s.tolist()  # plain numbers: cheaper to unpack and convert
    if type(g) not in _SEQ:
        if type(g) is not np.ndarray or g.shape != (3,):
            return _distance(start, goal, radius)
        g = g.tolist()
    f = _distance_entry or _entries()[0]
    try:
        x0, y0, t0 = s
        x1, y1, t1 = g
        d = f(x0, y0, t0, x1, y1, t1, radius)
    except (TypeError, ValueError):  # not three numbers each, or an array radius
        return _distance(start, goal, radius)
    if d >= 0.0:
        return d
    return _distance(start, goal, radius)


def _distance(start: ArrayLike, goal: ArrayLike, radius: ArrayLike) -> Any:
    """:func:`distance` past its first tier: numpy arrays, errors, batches."""
    q = scalar_query(start, goal, radius)
    if q is not None:
        d = (_kernels or _k()).distance_scalar(*q)
        if d != d:
            raise_out_of_range(q[:3], q[3:6], q[6])
        return float(d)
    lead, _, _, _, st, gl, rho = prepare(start, goal, radius)
    out = np.empty(rho.shape[0])
    k = _k()
    bad = k.batch_kernel(k.DISTANCE, st, gl, rho, out, _E2, _E3, _EI, _E2, _EB)
    check_batch(bad, out, st, gl, rho, lead)
    if not lead:
        return float(out[0])
    return out.reshape(lead)


def all_words(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> Array:
    """Length of every Dubins word from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0; broadcasts with the leading dimensions.

    Returns
    -------
    ndarray of float64, shape (..., 6)
        Lengths (length units) in :data:`WORDS` order ``LSL, RSR, LSR, RSL, RLR, LRL``;
        ``inf`` where a word does not exist (LSR/RSL when the circles overlap, CCC when
        they are more than ``4ρ`` apart).

    Raises
    ------
    ShapeError, NonFiniteError, NonPositiveError
        As :func:`distance`.

    Notes
    -----
    Formulas of references §4.1 (Shkel & Lumelsky 2001; LaValle 2006 §15.3.1). For CCC
    the root with the middle arc in ``[π, 2π]`` is taken (the only one that can be
    optimal).

    Examples
    --------
    >>> from ksynth import dubins
    >>> dubins.all_words((-3, -1.5, 0), (0, 0, 0)).round(6)
    array([ 9.637287,  9.637287,  3.396237, 15.89289 ,  8.588085,  8.588085])
    >>> dubins.all_words((0, 0, 0), [[4, 0, 0], [0, 0, 0]]).shape
    (2, 6)
    """
    lens, _ = _all_words_segments(start, goal, radius)
    return lens


def _all_words_segments(
    start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0
) -> tuple[Array, Array]:
    """Lengths ``(..., 6)`` and segments ``(..., 6, 3)`` of every word (internal, tests).

    Segments are in length units and execution order; an infeasible word has length
    ``inf`` and segments 0.
    """
    lead, _, _, _, st, gl, rho = prepare(start, goal, radius)
    n = rho.shape[0]
    lens = np.empty((n, 6))
    segs = np.empty((n, 6, 3))
    k = _k()
    bad = k.batch_kernel(k.ALL_WORDS, st, gl, rho, _E1, lens, segs, _EI, _E2, _EB)
    check_batch(bad, lens[:, 0], st, gl, rho, lead)
    return lens.reshape((*lead, 6)), segs.reshape((*lead, 6, 3))


def shortest(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> ShortestPaths:
    """Shortest Dubins paths for a batch of queries.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0; broadcasts with the leading dimensions.

    Returns
    -------
    ShortestPaths
        ``word`` (int8 codes into :data:`WORDS`, shape (...)), ``word_names`` (=
        :data:`WORDS`), ``segments`` (shape (..., 3), lengths >= 0 in length units, in
        execution order), ``length`` (shape (...), equal to :func:`distance`), ``ties``
        (bool, shape (..., 6): words within the tie tolerance of the module docstring;
        ``word`` is the first of them in :data:`WORDS` order), and ``.path(i)``.

    Raises
    ------
    ShapeError, NonFiniteError, NonPositiveError
        As :func:`distance`.

    Notes
    -----
    All six words of references §4.1 (Shkel & Lumelsky 2001; LaValle 2006 §15.3.1) are
    evaluated for every query, so ``ties`` is complete.

    Examples
    --------
    >>> from ksynth import dubins
    >>> sp = dubins.shortest((0, 0, 0), (0, 0, 3.141592653589793))
    >>> sp.tie_names()
    ('RLR', 'LRL')
    >>> sp.path().word
    'RLR'
    >>> sp = dubins.shortest([[-3, -1.5, 0], [-6, -3, 0]], (0, 0, 0), radius=[1.0, 2.0])
    >>> [sp.word_names[w] for w in sp.word], sp.length.round(4).tolist()
    (['LSR', 'LSR'], [3.3962, 6.7925])
    """
    lead, st_b, gl_b, rho_b, st, gl, rho = prepare(start, goal, radius)
    n = rho.shape[0]
    word = np.empty(n, dtype=np.int8)
    segs = np.empty((n, 3))
    length = np.empty(n)
    ties = np.empty((n, 6), dtype=np.bool_)
    k = _k()
    bad = k.batch_kernel(k.SHORTEST, st, gl, rho, length, _E2, _E3, word, segs, ties)
    check_batch(bad, length, st, gl, rho, lead)
    return ShortestPaths(
        start=st_b,
        goal=gl_b,
        radius=rho_b,
        word=word.reshape(lead),
        word_names=WORDS,
        segments=segs.reshape((*lead, 3)),
        length=length.reshape(lead),
        ties=ties.reshape((*lead, 6)),
        _letters=WORDS,
        _system=lambda r: _system(r)[0],
        _all_segments=_all_words_segments,
        _gear=False,
    )


def interpolate(start: ArrayLike, goal: ArrayLike, t: ArrayLike, radius: ArrayLike = 1.0) -> Array:
    return shortest(start, goal, radius).interpolate(t)


interpolate.__doc__ = INTERPOLATE_DOC.format(car="Dubins", module="dubins")


def shortest_path(start: ArrayLike, goal: ArrayLike, radius: float = 1.0) -> Path:
    """The shortest Dubins path of one query, as a :class:`~ksynth.Path`.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        Poses ``(x, y, θ)``.
    radius : float
        Turning radius ρ > 0.

    Returns
    -------
    Path
        Segments ``(letter, length)`` of the representative optimal word (zero-length
        segments dropped; ``meta["word"]`` is the full word). Its exact ``end()`` reaches
        ``goal`` to rounding (about ``1e-12 (ρ + length)``).

    Raises
    ------
    ShapeError
        If ``start`` or ``goal`` is not a single pose ``(3,)``, or ``radius`` not a scalar.
    NonFiniteError, NonPositiveError
        As :func:`distance`.

    Examples
    --------
    >>> from ksynth import dubins
    >>> p = dubins.shortest_path((0, 0, 0), (0, 2, 3.141592653589793))  # a half turn
    >>> p.word, p.meta["word"], p.length
    ('L', 'LSL', 3.141592653589793)
    >>> p = dubins.shortest_path((0, 0, 0), (3, -1.5, 0))
    >>> p.word, round(p.length, 6), p.end().round(12).tolist()
    ('RSL', 3.396237, [3.0, -1.5, 0.0])
    """
    fast = scalar_query(start, goal, radius)
    if fast is not None:
        q: tuple[float, ...] = fast
    else:
        lead, _, _, _, st, gl, rho = prepare(start, goal, radius)
        if lead:
            raise ShapeError(
                f"shortest_path takes one query: start (3,), goal (3,), scalar radius; "
                f"the leading shape is {lead} (use shortest() for batches)"
            )
        q = (*map(float, st[0]), *map(float, gl[0]), float(rho[0]))
    w, t, p, s, d, bits = (_shortest_entry or _entries()[1])(*q)
    if d != d:
        raise_out_of_range(q[:3], q[3:6], q[6])
    system, table = _system(q[6])
    c = table[w]
    if t != 0.0 and p != 0.0 and s != 0.0:
        controls: Sequence[Control] = c
        durs = [t, p, s]
    else:  # zero-length segments dropped
        keep = [k for k, v in enumerate((t, p, s)) if v != 0.0]
        controls = [c[k] for k in keep]
        durs = [(t, p, s)[k] for k in keep]
    return trusted_path(system, q[:3], controls, durs, WORDS[w], int(bits).bit_count())
