"""The spatial search's front end: poses and options checked, the query, the word search."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels, _validate
from .controls import System
from .errors import (
    DimensionMismatchError,
    DomainError,
    ShapeError,
)
from .spatial_system import kernel_arrays, length_unit, lie_dimension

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
