"""Exact shortest paths of the Reeds–Shepp car, batched and compiled.

The Reeds–Shepp car drives forward or backward at unit speed with turning radius ``ρ``;
its controls are ``L±``, ``S±``, ``R±`` (:func:`ksynth.systems.reeds_shepp`; ``+`` forward,
``-`` reverse). Reeds & Shepp (1990) showed that a shortest path is one of 48 words in nine
families; their §8 gives a closed form for each family (equations 8.1–8.11, restated in
references §4.2), and the timeflip, reflect and backwards symmetries generate the rest.

Conventions (references §0.1)
-----------------------------
* A pose is ``(x, y, θ)``, θ in radians CCW from +x. A query runs ``start → goal``; the
  answer depends only on ``start⁻¹ ∘ goal`` (left-invariance, references §1.1), and the
  kernels compute in the start frame, so coordinates near ``1e6`` cost no accuracy beyond
  that of ``goal - start``.
* Lengths, segment lengths and radii share one length unit; with unit speed a length is
  also a duration. The Reeds–Shepp distance is a metric: ``d(a, b) = d(b, a)``.
* Word codes index :data:`WORDS` (48 names such as ``"L+ | R- L-"``; ``|`` marks a cusp)
  and :data:`LETTERS` (``"LRL"``). Segments are *signed* lengths in execution order:
  negative = reverse gear; unused entries are 0.

The 48 words, in code order (four variants each: identity, timeflip ``+↔-``, reflect
``L↔R``, both)::

     0– 3  CSC        L+ S+ L+            (8.1)
     4– 7  CSC        L+ S+ R+            (8.2)
     8–11  C|C|C      L+ R- L+            (8.3, forward and backwards formula)
    12–15  C|CC       L+ R- L-            (8.4)
    16–19  CC|C       L- R- L+            (8.4 backwards)
    20–23  CCu|CuC    L+ R+ L- R-         (8.7)
    24–27  C|CuCu|C   L+ R- L- R+         (8.8)
    28–31  C|C½SC     L+ R- S- L-         (8.9;  the R arc is π/2)
    32–35  C|C½SC     L+ R- S- R-         (8.10)
    36–39  CSC½|C     L- S- R- L+         (8.9 backwards)
    40–43  CSC½|C     R- S- R- L+         (8.10 backwards)
    44–47  C|C½SC½|C  L+ R- S- L- R+      (8.11)

Exactness
---------
The feasibility tests of the formulas (``t >= 0``, ``u <= 0`` ...) accept a margin and clamp
the segment to its bound, so exactly degenerate goals are not lost to rounding: angles
within :data:`ANG_TOL` (``1e-12`` rad) and circle-centre distances within their rounding
error, ``1e-15`` times the size of the query and of its coordinates (in radii), but at
least ``5e-16 ρ`` (the rounding of a coordinate of order ρ). A straight segment shorter
than that rounding error is dropped, and the direction of a short one is taken as
uncertain by rounding error / length. So start = goal gives 0; the goal straight ahead or
behind gives ``|x|`` (OMPL 2.0.1 returns 0.0604 for ``(0, 0, 0) → (0.025, 1.3e-16, 0)``;
this module returns 0.025, references §4.7); a goal on a turning circle gives exactly one
arc ``a ρ``; a turn in place by ``|φ| <= π`` gives ``ρ |φ|``, at every scale down to about
``1e-14 ρ``.

The margins are absolute while a query can be smaller than they are, so a clamped
candidate need not reach its goal. Every candidate whose formula clamped something is
therefore simulated and kept only if it ends within ``1e-12 s + 8e-16 ρ`` of the goal (plus
the rounding of the input coordinates), where ``s = max(|Δp|, ρ |Δθ|)`` is the size of the
query, a lower bound on every path's length. The formulas compute ``1 - cos φ`` as
``sin²φ / (1 + cos φ)``, the circle-tangency quantities ``|w|² - 4`` without
cancellation, and each small first arc as the argument of a product of vectors rather
than as a sum of angles near π, so their rounding errors, too, are relative to the
query: every returned path ends within
about ``1e-9 s + 1e-15 ρ`` of the goal, and the length of a small query is accurate
relative to itself (the tests check the scaling ``d(λx, λ²y, λφ) / λ``, which converges
as ``λ → 0``, down to ``λ = 1e-6``). The floor remains: a path that ends within about
``1e-15 ρ`` of the goal may be returned, and since the distance grows like the square
root of a sideways offset, a query whose sideways offset is within a few times
``5e-16 ρ`` may be off in length by up to about ``6e-8 ρ``.

Ties
----
Word ``w`` is tied when ``L_w <= L* (1 + TIE_RTOL)`` with :data:`TIE_RTOL` ``= 1e-10``
(relative, so that the words of a tiny query are not all tied). All tied words are
reported in ``ShortestPaths.ties``; the representative ``word`` is the first word in
:data:`WORDS` order within ``1e-15`` (relative, a few units in the last place) of the
minimum — the shortest tied word. Far sideways goals ``(0, Y, 0)`` tie words to ``1e-13``
that are not the same path: ``L+ S+ R+`` is longer than ``R+ | L- S- R- | L+`` by
``~2e-9`` at ``Y = 1e5`` and is not an extremal (its certificate fails), so the tie
tolerance never picks the representative. Beyond ``Y ~ 1e5 ρ`` the two round to the same
length and either may be returned; ``meta["tied"]`` of :func:`shortest_path` counts the
tied words, and :func:`ksynth.shortest_path` returns the shortest tied word whose
certificate holds. ``length`` is the minimum over the words (the number :func:`distance`
returns and ``all_words(...).min(-1)``, bit for bit); ``segments`` are those of the
representative, whose absolute sum equals ``length`` to ``1e-15`` relative, and
:func:`shortest_path` returns that same word. Genuine ties are common: a straight line
or a single arc is reached by several CSC words with zero arcs, and C|C|C optima always
come in pairs (``L+ | R- | L+`` and ``R- | L+ | R-`` both turn counter-clockwise
throughout, so each has length ``ρ`` times the heading change; a turn in place by π ties
all four).

Examples
--------
>>> from ksynth import reeds_shepp as rs
>>> rs.distance((0, 0, 0), (-2, 0, 0))           # straight back
2.0
>>> sp = rs.shortest((0, 0, 0), [[0, 0, 3.141592653589793], [1, 1, 0]])
>>> [sp.word_names[w] for w in sp.word]
['L+ | R- | L+', 'R- | L+ R+ | L-']
>>> sp.length.round(6).tolist()
[3.141593, 2.180531]
"""

from __future__ import annotations

from collections.abc import Callable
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
from .path import Path, format_word
from .tolerances import WORD_TIE_RTOL

__all__ = [
    "ANG_TOL",
    "FAMILIES",
    "LETTERS",
    "SIGNS",
    "TIE_RTOL",
    "WORDS",
    "OutOfRangeError",
    "all_words",
    "distance",
    "interpolate",
    "shortest",
    "shortest_path",
]

Array = NDArray[np.float64]

#: Angular margin (radians) of the feasibility tests; a candidate it clamps is checked
#: against the goal (module docstring, Exactness).
ANG_TOL = 1e-12
#: Relative tie tolerance: ``L_w <= L* * (1 + TIE_RTOL)`` counts as tied
#: (:data:`ksynth.tolerances.WORD_TIE_RTOL`, under the name the closed forms use).
TIE_RTOL = WORD_TIE_RTOL

# (family, base letters, base gears, Reeds–Shepp equation), one row per block of 4 codes.
_BASE: tuple[tuple[str, str, str, str], ...] = (
    ("CSC", "LSL", "+++", "8.1"),
    ("CSC", "LSR", "+++", "8.2"),
    ("C|C|C", "LRL", "+-+", "8.3"),
    ("C|CC", "LRL", "+--", "8.4"),
    ("CC|C", "LRL", "--+", "8.4 backwards"),
    ("CCu|CuC", "LRLR", "++--", "8.7"),
    ("C|CuCu|C", "LRLR", "+--+", "8.8"),
    ("C|C(pi/2)SC", "LRSL", "+---", "8.9"),
    ("C|C(pi/2)SC", "LRSR", "+---", "8.10"),
    ("CSC(pi/2)|C", "LSRL", "---+", "8.9 backwards"),
    ("CSC(pi/2)|C", "RSRL", "---+", "8.10 backwards"),
    ("C|C(pi/2)SC(pi/2)|C", "LRSLR", "+---+", "8.11"),
)
_SWAP = str.maketrans("LR", "RL")
_FLIP = str.maketrans("+-", "-+")


def _table() -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    letters: list[str] = []
    signs: list[str] = []
    families: list[str] = []
    for fam, let, sg, _ in _BASE:
        for k in range(4):
            letters.append(let.translate(_SWAP) if k >= 2 else let)
            signs.append(sg.translate(_FLIP) if k % 2 else sg)
            families.append(fam)
    car = systems.reeds_shepp(1.0)
    names = tuple(
        format_word(car, [a + b for a, b in zip(let, sg, strict=True)])
        for let, sg in zip(letters, signs, strict=True)
    )
    return names, tuple(letters), tuple(signs)


_names, _letters, _signs = _table()
#: The 48 signed words, in the order of the word codes and of :func:`all_words`.
WORDS: tuple[str, ...] = _names
#: Letters of each word (``"LSL"``, ``"LRSLR"`` ...), aligned with :data:`WORDS`.
LETTERS: tuple[str, ...] = _letters
#: Gear of each segment of each word (``"+-+"`` ...), aligned with :data:`WORDS`.
SIGNS: tuple[str, ...] = _signs
#: Family of each word (``"CSC"``, ``"C|C|C"``, ...), aligned with :data:`WORDS`.
FAMILIES: tuple[str, ...] = tuple(row[0] for row in _BASE for _ in range(4))
del _names, _letters, _signs

_kernels: ModuleType | None = None


def _k() -> ModuleType:
    """The numba kernels, imported (and loaded from numba's cache) on first use."""
    global _kernels
    if _kernels is None:
        _kernels = load("reeds_shepp")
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
def _system(radius: float) -> tuple[System, dict[str, tuple[Control, Control]]]:
    """``systems.reeds_shepp(radius)`` and, per letter, its (forward, reverse) controls,
    cached (a System is immutable)."""
    system = systems.reeds_shepp(radius)
    by_name = {c.name: c for c in system.controls}
    return system, {a: (by_name[a + "+"], by_name[a + "-"]) for a in "LSR"}


def distance(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> Any:
    """Length of the shortest Reeds–Shepp path from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``, θ in radians CCW from +x (any finite value; wrapped).
    radius : float or array_like, shape (...)
        Turning radius ρ > 0. ``start``, ``goal`` and ``radius`` broadcast together over
        the leading dimensions.

    Returns
    -------
    float or ndarray of float64, shape (...)
        Shortest lengths (length units); a Python ``float`` when the broadcast leading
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
    The minimum over the 48 words of Reeds & Shepp (1990) §8 (references §4.2). A word
    whose cheap lower bound (its straight and fixed parts plus the net turn it must still
    make) exceeds the best length found by more than ``1e-8`` relative is not evaluated;
    the result equals ``all_words(...).min(-1)`` exactly. One query (two poses as tuples,
    lists or ``(3,)`` arrays and a scalar radius) goes straight to one compiled float64
    kernel that makes the checks itself: about 1.5 µs a call from Python
    (``benchmarks/bench_single_query.py``), the same bits as the batch.

    Examples
    --------
    >>> from ksynth import reeds_shepp as rs
    >>> import numpy as np
    >>> round(rs.distance((0, 0, 0), (np.sin(1), 1 - np.cos(1), 1)), 12)  # one arc
    1.0
    >>> rs.distance(np.zeros(3), [[4, 0, 0], [-4, 0, 0], [0, 0, np.pi]]).round(6)
    array([4.      , 4.      , 3.141593])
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
    _k().distance_kernel(st, gl, rho, out)
    check_batch(int(np.isnan(out).sum()), out, st, gl, rho, lead)
    if not lead:
        return float(out[0])
    return out.reshape(lead)


def _all_words_segments(
    start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0
) -> tuple[Array, Array]:
    """Lengths ``(..., 48)`` and signed segments ``(..., 48, 5)`` of every word (internal).

    Segments are in length units and execution order; an infeasible word has length
    ``inf`` and segments 0. Used by the tests to simulate every candidate.
    """
    lead, _, _, _, st, gl, rho = prepare(start, goal, radius)
    n = rho.shape[0]
    lens = np.empty((n, 48))
    segs = np.empty((n, 48, 5))
    _k().all_kernel(st, gl, rho, lens, segs)
    check_batch(int(np.isnan(lens[:, 0]).sum()), lens[:, 0], st, gl, rho, lead)
    return lens.reshape((*lead, 48)), segs.reshape((*lead, 48, 5))


def all_words(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> Array:
    """Length of every Reeds–Shepp word from ``start`` to ``goal``.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0; broadcasts with the leading dimensions.

    Returns
    -------
    ndarray of float64, shape (..., 48)
        Lengths (length units) in :data:`WORDS` order; ``inf`` where the word's formula
        has no solution.

    Raises
    ------
    ShapeError, NonFiniteError, NonPositiveError
        As :func:`distance`.

    Notes
    -----
    Each entry is the candidate of Reeds & Shepp (1990) §8 (references §4.2) for that signed
    word, the one solution of the word that can be optimal; it is not a minimum over every
    path of that word. The C|C|C words get the shorter of the forward and the backwards
    formula. A candidate that needed a clamp and then misses the goal (module docstring,
    Exactness) is reported as ``inf``.

    Examples
    --------
    >>> from ksynth import reeds_shepp as rs
    >>> lens = rs.all_words((0, 0, 0), (-2, 0, 0))
    >>> lens.shape, rs.WORDS[int(lens.argmin())], float(lens.min())
    ((48,), 'L- S- L-', 2.0)
    >>> rs.all_words((0, 0, 0), [[4, 0, 0], [0, 0, 0]]).shape
    (2, 48)
    """
    lens, _ = _all_words_segments(start, goal, radius)
    return lens


def shortest(start: ArrayLike, goal: ArrayLike, radius: ArrayLike = 1.0) -> ShortestPaths:
    """Shortest Reeds–Shepp paths for a batch of queries.

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0; broadcasts with the leading dimensions.

    Returns
    -------
    ShortestPaths
        ``word`` (int8 codes into :data:`WORDS`, shape (...)), ``word_names``
        (= :data:`WORDS`), ``segments`` (shape (..., 5): signed lengths in length units,
        execution order, negative = reverse, unused entries 0), ``length`` (shape (...),
        equal to :func:`distance`), ``ties`` (bool, shape (..., 48): the words within
        the tie tolerance of the module docstring; ``word`` is the first of them), and
        ``.path(i)``.

    Raises
    ------
    ShapeError, NonFiniteError, NonPositiveError
        As :func:`distance`.

    Notes
    -----
    Reeds & Shepp (1990) §8, references §4.2. Words that cannot come within the tie
    tolerance of the optimum are skipped (see :func:`distance`), so ``ties`` is complete.

    Examples
    --------
    >>> from ksynth import reeds_shepp as rs
    >>> sp = rs.shortest((0, 0, 0), (-3, 1.5, 0.7))
    >>> sp.word_names[sp.word], round(float(sp.length), 6)
    ('L- S- R- | L+', 3.756782)
    >>> sp.path().end().round(12).tolist()
    [-3.0, 1.5, 0.7]
    >>> sp = rs.shortest([[0, 0, 0], [0, 0, 1]], (2, 0, 0), radius=[1.0, 2.0])
    >>> sp.length.shape, sp.segments.shape, sp.ties.shape
    ((2,), (2, 5), (2, 48))
    """
    lead, st_b, gl_b, rho_b, st, gl, rho = prepare(start, goal, radius)
    n = rho.shape[0]
    length = np.empty(n)
    word = np.empty(n, dtype=np.int8)
    segs = np.empty((n, 5))
    ties = np.empty((n, 48), dtype=np.bool_)
    _k().shortest_kernel(st, gl, rho, length, word, segs, ties)
    check_batch(int(np.isnan(length).sum()), length, st, gl, rho, lead)
    return ShortestPaths(
        start=st_b,
        goal=gl_b,
        radius=rho_b,
        word=word.reshape(lead),
        word_names=WORDS,
        segments=segs.reshape((*lead, 5)),
        length=length.reshape(lead),
        ties=ties.reshape((*lead, 48)),
        _letters=LETTERS,
        _system=lambda r: _system(r)[0],
        _all_segments=_all_words_segments,
        _gear=True,
    )


def interpolate(start: ArrayLike, goal: ArrayLike, t: ArrayLike, radius: ArrayLike = 1.0) -> Array:
    return shortest(start, goal, radius).interpolate(t)


interpolate.__doc__ = INTERPOLATE_DOC.format(car="Reeds–Shepp", module="reeds_shepp")


def shortest_path(start: ArrayLike, goal: ArrayLike, radius: float = 1.0) -> Path:
    """The shortest Reeds–Shepp path of one query, as a :class:`~ksynth.Path`.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        Poses ``(x, y, θ)``.
    radius : float
        Turning radius ρ > 0.

    Returns
    -------
    Path
        Segments ``("L+", length)``, ``("R-", length)`` ... of the representative optimal
        word (zero-length segments dropped; ``meta["word"]`` is the full word). Its exact
        ``end()`` reaches ``goal`` to rounding.

    Raises
    ------
    ShapeError
        If ``start`` or ``goal`` is not a single pose ``(3,)``, or ``radius`` not a scalar.
    NonFiniteError, NonPositiveError
        As :func:`distance`.

    Notes
    -----
    Reeds & Shepp (1990) §8, references §4.2.

    Examples
    --------
    >>> from ksynth import reeds_shepp as rs
    >>> p = rs.shortest_path((0, 0, 0), (2, 2, -2.0))
    >>> p.word, round(p.length, 6)
    ('R+ | L- S- R-', 3.919481)
    >>> p.end().round(12).tolist()
    [2.0, 2.0, -2.0]
    """
    fast = scalar_query(start, goal, radius)
    if fast is None:
        lead, _, _, _, st, gl, rho = prepare(start, goal, radius)
        if lead:
            raise ShapeError(
                "shortest_path takes one query (start (3,), goal (3,), scalar radius); "
                f"the leading shape is {lead}: use shortest() for batches"
            )
        q: tuple[float, ...] = (*map(float, st[0]), *map(float, gl[0]), float(rho[0]))
    else:
        q = fast
    w, d, s0, s1, s2, s3, s4, n_tied = (_shortest_entry or _entries()[1])(*q)
    if d != d:
        raise_out_of_range(q[:3], q[3:6], q[6])
    system, gears = _system(q[6])
    controls: list[Control] = []
    durs: list[float] = []
    for letter, s in zip(LETTERS[w], (s0, s1, s2, s3, s4), strict=False):
        if s > 0.0:
            controls.append(gears[letter][0])
            durs.append(s)
        elif s < 0.0:
            controls.append(gears[letter][1])
            durs.append(-s)
    return trusted_path(system, q[:3], controls, durs, WORDS[w], n_tied)
