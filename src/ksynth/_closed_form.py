"""The batched result shared by the closed-form solvers (:mod:`ksynth.dubins`, :mod:`ksynth.reeds_shepp`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .controls import System
from .errors import DomainError, OutOfRangeError, ShapeError
from .geometry import se2
from .path import Path

__all__ = [
    "OutOfRangeError",
    "ShortestPaths",
    "check_batch",
    "float_entry",
    "prepare",
    "raise_out_of_range",
    "scalar_query",
    "trusted_path",
]

#: Representable range of the closed forms (the kernels hold the same numbers): the
#: offset ``|goal - start|`` at most ``MAX_RATIO`` turning radii (the kernels square it),
#: and a query that is not the identity at least ``MIN_SCALE`` radii (below, squares
#: underflow). A path much longer than its query (a full loop around a goal ``1e-12 ρ``
#: to the side) is answered: its end carries the rounding ``~1e-16 L`` of its own length,
#: as any computed path of length ``L`` does.
MAX_RATIO = 1e150
MIN_SCALE = 1e-150
#: and at least this size in length units (smaller lengths are subnormal numbers)
MIN_SIZE = 1e-290


Array = NDArray[np.float64]

#: Headings beyond this (rad) are reduced with exact ``fmod`` before the kernels see them:
#: the Dubins kernels' sine and cosine reduce arguments exactly only up to about 1e6 rad.
_MAX_ANGLE = 1e6
_TWO_PI = 2.0 * math.pi


def prepare(
    start: ArrayLike, goal: ArrayLike, radius: ArrayLike
) -> tuple[tuple[int, ...], Array, Array, Array, Array, Array, Array]:
    """Validate, broadcast, and flatten to contiguous ``(n, 3), (n, 3), (n,)``.

    Returns the leading shape, the broadcast (read-only views of the) inputs, and the
    flat C-contiguous arrays handed to a kernel (copies only where needed).
    """
    st = _validate.finite(start, "start", (3,))
    gl = _validate.finite(goal, "goal", (3,))
    rho = _validate.positive(radius, "radius")
    lead = _validate.broadcast(("start", st, 1), ("goal", gl, 1), ("radius", rho, 0))
    st_b = np.broadcast_to(st, (*lead, 3))  # read-only views, for the result
    gl_b = np.broadcast_to(gl, (*lead, 3))
    rho_b = np.broadcast_to(rho, lead)
    n = math.prod(lead)
    st_f = _flat(st, st_b, (n, 3))
    gl_f = _flat(gl, gl_b, (n, 3))
    rho_f = _flat(rho, rho_b, (n,))
    return lead, st_b, gl_b, rho_b, _headings_reduced(st_f), _headings_reduced(gl_f), rho_f


def _flat(a: Array, a_b: Array, shape: tuple[int, ...]) -> Array:
    """``a`` broadcast and reshaped to ``shape``: C-contiguous and writeable (a read-only
    array would make numba compile a second specialization); copied only if needed."""
    src = a if a.shape == a_b.shape else a_b
    return np.require(src.reshape(shape), requirements=("C", "W"))


def _headings_reduced(q: Array) -> Array:
    """``q`` with headings ``|θ| > _MAX_ANGLE`` replaced by ``fmod(θ, 2π)`` (a copy if so)."""
    big = np.abs(q[:, 2]) > _MAX_ANGLE
    if big.any():
        q = q.copy()
        q[big, 2] = np.fmod(q[big, 2], _TWO_PI)
    return q


def float_entry(kernel: Any, n_args: int = 7) -> Callable[..., Any]:
    """The compiled ``(float64,) * n_args`` specialisation of a numba kernel, callable.

    Parameters
    ----------
    kernel : numba dispatcher
        An ``njit`` kernel of float arguments.
    n_args : int
        Its number of arguments.

    Returns
    -------
    callable
        numba's own wrapper of that one compiled version (``Dispatcher.compile`` loads it
        from the disk cache or compiles it). Calling it skips the dispatcher's type
        resolution, most of the cost of a scalar call, and can never compile at run time:
        every argument is converted as ``float(x)`` converts it (ints, bools and numpy
        scalars run the one float64 version), and one that ``float`` refuses raises its
        ``TypeError`` or ``ValueError``.
    """
    from numba import types

    entry: Callable[..., Any] = kernel.compile((types.float64,) * n_args)
    return entry


def scalar_query(
    start: Any, goal: Any, radius: Any
) -> tuple[float, float, float, float, float, float, float] | None:
    """The seven floats of a single query, or None when the slow path must decide.

    The latency of one query from Python is mostly this check, so it is written for
    speed: one unpacking, seven ``float`` calls, and one finiteness test of the sum (a
    NaN or an infinity, or an overflowing sum, makes ``s - s`` differ from 0; the slow
    path then names the argument or handles the magnitudes).
    """
    seq = (tuple, list)
    if type(start) not in seq or type(goal) not in seq:  # arrays, strings, other objects
        pair = []
        for a in (start, goal):  # "abc" unpacks into three characters; (3, 1) arrays too
            if isinstance(a, str | bytes):
                return None
            if isinstance(a, np.ndarray):
                if a.shape != (3,):
                    return None
                a = a.tolist()  # plain floats: cheaper to unpack and convert
            pair.append(a)
        start, goal = pair
    try:
        x0, y0, t0 = start
        x1, y1, t1 = goal
        q = (float(x0), float(y0), float(t0), float(x1), float(y1), float(t1), float(radius))
    except (TypeError, ValueError):  # not three numbers each, or an array radius
        return None
    total = q[0] + q[1] + q[2] + q[3] + q[4] + q[5] + q[6]
    if total - total != 0.0 or not q[6] > 0.0:
        return None
    if abs(q[2]) > _MAX_ANGLE or abs(q[5]) > _MAX_ANGLE:
        t0, t1 = (math.fmod(t, _TWO_PI) if abs(t) > _MAX_ANGLE else t for t in (q[2], q[5]))
        q = (q[0], q[1], t0, q[3], q[4], t1, q[6])
    return q


#: The docstring of ``dubins.interpolate`` and ``reeds_shepp.interpolate`` (one text for
#: the two parallel entries; ``{car}`` and ``{module}`` filled in by each module).
INTERPOLATE_DOC = """Poses at fractions ``t`` of the shortest {car} paths (OMPL's ``interpolate``).

    Parameters
    ----------
    start, goal : array_like, shape (..., 3)
        Poses ``(x, y, θ)``.
    t : array_like, shape broadcastable with ``(...)``
        Fractions in ``[0, 1]`` of each path's length: 0 is the start, 1 the goal.
    radius : float or array_like, shape (...)
        Turning radius ρ > 0.

    Returns
    -------
    ndarray, shape (broadcast of ``(...)`` and ``t.shape``) + (3,)
        The exact poses (the flow of each segment's constant twist, not a polyline), on
        the representative optimal word of :func:`shortest`. The path is computed once
        per query, however many fractions ``t`` broadcast against it: for ``M`` fractions
        of ``N`` queries pass ``start[:, None]``, ``goal[:, None]`` (or a goal shared by
        all) and ``t`` of shape ``(M,)``, for a result of shape ``(N, M, 3)``.

    Raises
    ------
    ShapeError, NonFiniteError, NonPositiveError, OutOfRangeError
        As :func:`shortest`; ``DomainError`` for ``t`` outside ``[0, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import {module}
    >>> {module}.interpolate((0, 0, 0), (4, 0, 0), 0.25)      # a straight line
    array([1., 0., 0.])
    >>> {module}.interpolate(np.zeros((2, 1, 3)), [[[0, 2, np.pi]], [[3, 0, 0]]], [0, 0.5, 1]).shape
    (2, 3, 3)
    """


def trusted_path(
    system: System,
    start: tuple[float, ...],
    controls: Sequence[Any],
    durations: list[float],
    word: str,
    tied: int,
) -> Path:
    """A :class:`Path` from a kernel's trusted output (see :meth:`Path._trusted`):
    ``controls`` are the system's own (looked up by the caller from tables cached per
    radius). ``meta`` holds the method, the word and ``tied``, the number of words tied
    with it. The latency of one closed-form query is mostly Python object creation, so
    the path is built once, without copies."""
    p = Path._trusted(system, start, controls, durations)
    p._meta = {"method": "analytic", "word": word, "tied": tied}
    return p


def raise_out_of_range(start: Any, goal: Any, radius: float, where: str = "") -> None:
    """Raise :class:`OutOfRangeError` for one query the kernels flagged (NaN length)."""
    x0, y0, t0 = (float(v) for v in start)
    x1, y1, t1 = (float(v) for v in goal)
    r = float(radius)
    dx, dy = x1 - x0, y1 - y0
    dp = math.hypot(dx, dy) if math.isfinite(dx) and math.isfinite(dy) else math.inf
    dth = abs(math.remainder(t1 - t0, _TWO_PI))
    ratio = dp / r
    scale = max(ratio, dth)
    q = f"start {(x0, y0, t0)!r}, goal {(x1, y1, t1)!r}, radius {r!r}{where}"
    if not ratio <= MAX_RATIO:
        msg = (
            f"|goal - start| = {dp:.3g} is {ratio:.3g} times the radius: beyond the "
            f"representable range |goal - start| / radius <= {MAX_RATIO:g} ({q})"
        )
    else:
        msg = (
            f"the query (|goal - start| = {dp:.3g}, heading change {dth:.3g} rad) is "
            f"{scale:.3g} radii: below the representable range of {MIN_SCALE:g} radii and {MIN_SIZE:g} length units ({q})"
        )
    raise OutOfRangeError(msg)


def check_batch(
    bad: int, length: NDArray[np.float64], st: Array, gl: Array, rho: Array, lead: tuple[int, ...]
) -> None:
    """Raise :class:`OutOfRangeError` naming the first query a batch kernel flagged
    (``bad`` of them; their ``length`` is NaN). The whole batch is refused."""
    if not bad:
        return
    i = int(np.flatnonzero(np.isnan(length))[0]) if length.size else 0
    idx = tuple(int(v) for v in np.unravel_index(i, lead)) if lead else ()
    where = (
        f"; at index {idx}, {bad} of {max(1, math.prod(lead))} queries out of range" if lead else ""
    )
    raise_out_of_range(st[i], gl[i], float(rho[i]), where)


@dataclass(frozen=True, eq=False)
class ShortestPaths:
    """Shortest paths of a closed-form system for a batch of queries.

    All arrays share the broadcast leading shape ``(...)`` of the queries.

    Attributes
    ----------
    start, goal : ndarray, shape (..., 3)
        The queries.
    radius : ndarray, shape (...)
        Turning radius of each query.
    word : ndarray of int8, shape (...)
        Code of the optimal word: an index into :attr:`word_names`.
    word_names : tuple of str
        The word table, in the documented order of the module.
    segments : ndarray, shape (..., K)
        Signed segment lengths in length units, in execution order (``K = 3`` for Dubins,
        5 for Reeds–Shepp); negative means reverse gear; unused entries are 0.
    length : ndarray, shape (...)
        Optimal lengths.
    ties : ndarray of bool, shape (..., n_words)
        ``ties[..., w]`` is True when word ``w`` reaches the optimal length within the
        module's tie tolerance; the representative :attr:`word` is always True.
    """

    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    radius: NDArray[np.float64]
    word: NDArray[np.int8]
    word_names: tuple[str, ...]
    segments: NDArray[np.float64]
    length: NDArray[np.float64]
    ties: NDArray[np.bool_]
    _letters: tuple[str, ...]
    _system: Callable[[float], System]
    _gear: bool
    #: ``(start, goal, radius) -> (lengths (n_words,), segments (n_words, K))`` of one query
    _all_segments: Callable[[Array, Array, float], tuple[Array, Array]]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.length.shape)

    def __len__(self) -> int:
        return self.shape[0] if self.shape else 1

    def tie_names(self, i: int | tuple[int, ...] = ()) -> tuple[str, ...]:
        """Names of the words tied at query ``i`` (the representative first)."""
        mask = self.ties[i]
        rep = int(self.word[i])
        others = [self.word_names[w] for w in np.flatnonzero(mask) if w != rep]
        return (self.word_names[rep], *others)

    def path(self, i: int | tuple[int, ...] = ()) -> Path:
        """Query ``i`` as a :class:`~ksynth.Path` (zero-length segments dropped).

        The path's exact ``end()`` reaches the goal to rounding.
        """
        seg = self.segments[i]
        if seg.ndim != 1:
            raise IndexError(f"index {i!r} does not select a single query")
        return self._word_path(i, int(self.word[i]), seg)

    def tied_paths(self, i: int | tuple[int, ...] = ()) -> list[Path]:
        """The paths of every word tied at query ``i``, shortest first (the representative
        first among equal lengths).

        Tied words reach the optimal length within the tie tolerance; at extreme ratios of
        query to radius some are the same length to rounding but not the same path (see
        the module docstring), which is why :func:`ksynth.shortest_path` certifies them in
        this order.
        """
        if self.segments[i].ndim != 1:
            raise IndexError(f"index {i!r} does not select a single query")
        lens, segs = self._all_segments(self.start[i], self.goal[i], float(self.radius[i]))
        rep = int(self.word[i])
        words = sorted(np.flatnonzero(self.ties[i]).tolist(), key=lambda w: (lens[w], w != rep))
        return [self._word_path(i, w, segs[w]) for w in words]

    def _word_path(self, i: int | tuple[int, ...], w: int, seg: Array) -> Path:
        system = self._system(float(self.radius[i]))
        segs = []
        for letter, s in zip(self._letters[w], seg, strict=False):
            if s == 0.0:
                continue
            name = letter + ("+" if s > 0 else "-") if self._gear else letter
            segs.append((name, abs(float(s))))  # unit speed: duration = length
        meta = {"method": "analytic", "word": self.word_names[w], "tied": int(self.ties[i].sum())}
        return Path(system, self.start[i], segs, meta=meta)

    def pose_at(self, s: ArrayLike) -> Array:
        """Poses at arc lengths ``s`` along each optimal path (exact flow, not a polyline).

        Parameters
        ----------
        s : array_like, shape broadcastable with ``(...)``
            Arc length (= time at unit speed) from the start, clipped to ``[0, length]``.

        Returns
        -------
        ndarray, shape (broadcast of ``(...)`` and ``s.shape``) + (3,)
            ``s = 0`` gives the start, ``s = length`` the end of the path (the goal to
            rounding). Each pose is the exact flow of the constant body twists of the
            segments covered so far (:func:`ksynth.se2.flow`).
        """
        sv = _validate.finite(s, "s")
        try:
            shape = np.broadcast_shapes(self.shape, sv.shape)
        except ValueError:
            raise ShapeError(
                f"s of shape {sv.shape} does not broadcast with the queries' shape {self.shape}"
            ) from None
        curv = self._curvatures()[self.word.astype(np.intp)]  # (..., K): +1 L, 0 S, -1 R
        seg = np.broadcast_to(self.segments, (*shape, curv.shape[-1]))
        curv = np.broadcast_to(curv, seg.shape)
        rho = np.broadcast_to(self.radius, shape)
        q = np.array(np.broadcast_to(self.start, (*shape, 3)))
        left = np.clip(np.broadcast_to(sv, shape), 0.0, np.broadcast_to(self.length, shape))
        twist = np.zeros((*shape, 3))
        twist[..., 0] = 1.0
        for k in range(seg.shape[-1]):
            step = np.minimum(left, np.abs(seg[..., k]))
            twist[..., 2] = curv[..., k] / rho
            q = se2._flow(q, twist, np.copysign(step, seg[..., k]))
            left = left - step
        return q

    def interpolate(self, t: ArrayLike) -> Array:
        """Poses at fractions ``t`` in ``[0, 1]`` of each optimal path's length.

        As :meth:`pose_at` with ``s = t * length``; ``t = 0`` is the start and ``t = 1``
        the goal (to rounding).

        Raises
        ------
        NonFiniteError, DomainError
            If ``t`` is not finite or lies outside ``[0, 1]``.
        """
        tv = _validate.finite(t, "t")
        bad = (tv < 0) | (tv > 1)
        if bad.any():
            raise DomainError(f"t must lie in [0, 1], got {float(tv[bad].flat[0])!r}")
        try:
            length = np.broadcast_to(self.length, np.broadcast_shapes(self.shape, tv.shape))
        except ValueError:
            raise ShapeError(
                f"t of shape {tv.shape} does not broadcast with the queries' shape {self.shape}"
            ) from None
        # t = 1 lands exactly on the total length (no rounding short of the last segment)
        return self.pose_at(np.where(tv == 1.0, length, tv * length))

    def _curvatures(self) -> NDArray[np.float64]:
        """Per word, the signed curvature of each slot in units of 1/ρ, shape (n_words, K)."""
        k = self.segments.shape[-1]
        table = {"L": 1.0, "R": -1.0, "S": 0.0}
        return np.array(
            [[table[c] for c in w] + [0.0] * (k - len(w)) for w in self._letters], dtype=float
        )
