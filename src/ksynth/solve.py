"""Shortest paths of any planar rigid body with a discrete control set (spatial systems are
handed to :mod:`ksynth.spatial_search`).

:func:`shortest_path` returns a time-optimal :class:`~ksynth.Path` between two poses for a
:class:`~ksynth.System` whose controls are rotations about body-fixed centres and
translations (the seed paper's class), polished to machine precision and certified with
:func:`ksynth.pmp.certify`.

Methods
-------
``"analytic"``
    The Dubins (Dubins 1957) or Reeds–Shepp (Reeds & Shepp 1990) closed form
    (:mod:`ksynth.dubins`, :mod:`ksynth.reeds_shepp`), for a system that *is* one of those
    cars up to a body frame, a turning radius and a speed. Detection looks at the twists
    only (:func:`closed_form_of`): the names are free, results use the user's names.
``"pmp"``
    The generic certified search below.
``"auto"`` (default)
    ``"analytic"`` when the system has a closed form, else ``"pmp"``.

The generic search
------------------
Left-invariance (references §1.1) puts the start at the identity. Pontryagin's principle
for a finite control set (references §2) says a time-optimal path follows a normal
extremal of a constant multiplier ``μ = (k1, k2, c)`` (or an abnormal one, ``H = 0``):
the active control maximises ``H_u = k·R(θ)v_u + ω_u (k × p + c)`` and ``max_u H_u`` is
constant. Since ``H_u = μ · ξ_u(q)`` (``ξ`` the spatial twist, references §2.2), a unit
multiplier whose extremal joins start and goal must satisfy

``max_u μ · ξ_u(start) = max_u μ · ξ_u(goal)`` (= ``H >= 0``),

a curve on the sphere of unit multipliers made of arcs of great circles, one arc per pair
(control maximal at the start ``i``, control maximal at the goal ``j``). This is the set
of control lines of Lyu & Balkcom (IJRR 2016, references §3.3) with ``H`` free, here
written without their normalisation ``|k| = 1``. On each arc:

* **regular extremals** (references §3.4, Algorithm C restricted to the arc): the extremal
  of each sampled multiplier is integrated from the start with the closed-form switching
  times of references §2.5. Each visit of ``j`` gives a scalar residual (both the
  segment's and the goal's centre of ``j`` lie at the same distance from the control
  line, so they differ only *along* it; for a translation ``j``, the perpendicular offset
  of the goal). Sign changes between neighbouring samples with the same word prefix are
  bisected to machine precision; where the prefixes differ the interval is halved a few
  times and the structure change is then located exactly; roots on or next to a structure
  change, folds and roots at the arc's ends seed Newton (step below).
* **singular extremals** (references §2.6): multipliers with ``|k| |v| = H`` for a
  translation speed ``|v|`` are isolated points of the arcs (roots of a quadratic). Their
  extremals branch at each singular encounter (pass, leave at once, or run the
  translation along the control line for a free time and leave into a tied rotation);
  the free time enters the residual linearly and is solved exactly (Dubins CSC, the
  straight segments of Reeds–Shepp and diff-drive paths, omni translations).
* **whirls** (``k = 0``, references §2.2): the rotations of the extreme rate tie, any
  sequence of them is extremal and the time is fixed by the total angle; solved in closed
  form for up to three segments (Reeds–Shepp C|C|C).

Every root is a feasible path (verified: its endpoint reaches the goal to ``1e-11`` of the
query's size before it may lower the time bound; a root that misses by up to ``1e-3`` is
first polished by Newton on its word) and its length lowers the time bound used by the
rest of the search. The candidates within ``1e-6`` of the best are polished by Newton's
method on the square Lagrange system of their word (references §3.2: endpoint = goal and
``A(t) μ = 1``), checked against the exact maximum condition, and the shortest is
certified with :func:`ksynth.pmp.certify`; a candidate whose certificate fails is never
returned.

Completeness. The search is complete up to: the time bound ``max_length`` (default: a
bound that doubles until a path is found, lowered by every path found); the sampling step
``dpsi`` of each arc (default 0.1 rad) with ``maxdepth`` (3) halvings and exact location of
word-structure changes, plus geometric samples (ratio 0.3, down to ``2e-15`` rad) towards
both ends of each arc and both sides of each singular multiplier, where far and
near-straight goals put their roots; an integration horizon of 1.5 times the bound;
extremals of at most ``max_segments`` (12) segments; at most
``max_events`` (4) singular encounters per extremal with at most one free singular arc;
whirls of at most three segments and ``max_revolutions`` (3) extra turns. Strictly
abnormal extremals (``H = 0``) are the ends of the arcs and are not searched on their own.
Beyond about ``1e4`` radii the certificate and margin tolerances grow with the query's
extent (``meta["certify_tol"]``). Near-coincident poses (within about ``1e-6`` radii) are
resolved to about ``1e-7`` relative. Completeness still rests on the sampling: a root that
dips through zero and back between two samples elsewhere can be missed. See
``docs/generic_search.md`` for the guarantee and the measured figures.

Structural cases are solved exactly: translations only (a 2-variable linear programme,
references §4.5), rotations about a single body point (the goal must share it), and
chattering (a translation that is an average of two rotations but not a control of the
system, references §2.6: Dubins with only ``L`` and ``R``), which raises
:class:`~ksynth.errors.NoMinimizerError` when the relaxed optimum needs it.

Departures from the seed paper (Wang & Li): the search is over all three multipliers
``(k1, k2, c)`` — ``c`` is not determined by ``k`` and the goal (references §0.2 item 4,
§3.1) — and the global answer is the minimum over all certified candidates, because the
certificate is necessary only (references §2.3).
"""

from __future__ import annotations

import math
import multiprocessing
import os
import subprocess
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate, spatial_search, systems
from ._kernels import load
from .controls import Control, System
from .errors import (
    ControlSetError,
    DimensionMismatchError,
    DomainError,
    NoMinimizerError,
    SearchFailedError,
    ShapeError,
    UnknownControlError,
    UnreachableGoalError,
)
from .geometry import se2
from .path import Path

__all__ = [
    "ClosedForm",
    "SearchFailedError",
    "closed_form_of",
    "shortest_path",
    "shortest_paths",
]

Array = NDArray[np.float64]

_METHODS = ("auto", "analytic", "pmp")
_TWO_PI = 2.0 * math.pi
#: Default options of the generic search (see the module docstring).
DEFAULTS: dict[str, Any] = {
    "dpsi": 0.1,
    "maxdepth": 3,
    "max_events": 4,
    "max_revolutions": 3,
    "max_segments": 12,
    "certify_tol": 1e-8,
}


# ---------------------------------------------------------------------------------------
# closed-form detection
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ClosedForm:
    """A system recognised as a Dubins or Reeds–Shepp car (see :func:`closed_form_of`).

    Attributes
    ----------
    kind : str
        ``"dubins"`` or ``"reeds_shepp"``.
    radius : float
        Turning radius ρ of the reference point.
    speed : float
        Speed of the reference point (time = length / speed).
    frame : ndarray, shape (3,)
        The reference frame in the body frame, ``(m_x, m_y, β)``: the closed form runs on
        the poses ``q ∘ frame``.
    index : dict of str to int
        Canonical control name (``"L" "S" "R"`` or ``"L+" ... "R-"``) → index in the
        user's system.
    """

    kind: str
    radius: float
    speed: float
    frame: Array
    index: dict[str, int]


def _ref_twist(tw: Array, m: Array, beta: float) -> Array:
    """A body twist seen at body point ``m`` in axes rotated by ``β``: ``Ad_{h⁻¹}``."""
    vx = tw[0] - tw[2] * m[1]
    vy = tw[1] + tw[2] * m[0]
    c, s = math.cos(beta), math.sin(beta)
    return np.array([c * vx + s * vy, -s * vx + c * vy, tw[2]])


def _dubins_triple(
    tw: Array, iS: int, iL: int, iR: int, rtol: float
) -> tuple[float, float, Array, float] | None:
    """``(ρ, v, m, β)`` when controls ``iS, iL, iR`` form a Dubins car, else None."""
    vS, vL, vR = tw[iS, :2], tw[iL, :2], tw[iR, :2]
    w = tw[iL, 2]
    if not (w > 0 and tw[iR, 2] < 0 and tw[iS, 2] == 0):
        return None
    scale = float(np.abs(tw[[iS, iL, iR]]).max())
    if abs(tw[iR, 2] + w) > rtol * scale:
        return None
    d = (vS - vL) / w  # ẑ × m = d  →  m = (d_y, -d_x)
    m = np.array([d[1], -d[0]])
    if np.abs(vR - (2 * vS - vL)).max() > rtol * scale:
        return None
    v = float(np.hypot(*vS))
    if v <= 0:
        return None
    beta = math.atan2(vS[1], vS[0])
    for idx, want in ((iS, (v, 0.0, 0.0)), (iL, (v, 0.0, w)), (iR, (v, 0.0, -w))):
        if np.abs(_ref_twist(tw[idx], m, beta) - want).max() > rtol * scale:
            return None
    return float(v / w), v, m, beta


def _find(tw: Array, t: Array, atol: float) -> int:
    d = np.abs(tw - t).max(axis=1)
    k = int(np.argmin(d))
    return k if d[k] <= atol else -1


def closed_form_of(system: System, rtol: float = 1e-12) -> ClosedForm | None:
    """Recognise a Dubins or Reeds–Shepp car from the twists, up to frame, radius and speed.

    A Dubins car is a translation ``S`` and two rotations of rates ``±w`` whose body-origin
    velocities average to that of ``S`` and whose centres are symmetric about the line of
    ``S`` through the reference point ``m``: seen from ``m`` in axes along ``S`` the
    twists are ``(v, 0, 0)``, ``(v, 0, ±w)``, a car of radius ``ρ = v / w`` and speed ``v``.
    A Reeds–Shepp car is a Dubins car together with the negated twists. Names are ignored.

    Parameters
    ----------
    system : System
    rtol : float
        Relative tolerance on the twist identities.

    Returns
    -------
    ClosedForm or None

    Examples
    --------
    >>> from ksynth import Control, System, systems
    >>> car = System([Control("go", (2.0, 0, 0)), Control("left", (2.0, 0, 0.8)),
    ...               Control("right", (2.0, 0, -0.8))])
    >>> cf = closed_form_of(car)
    >>> cf.kind, cf.radius, cf.speed
    ('dubins', 2.5, 2.0)
    >>> closed_form_of(systems.differential_drive()) is None
    True
    """
    if not isinstance(system, System) or system.dim != 2:
        return None
    tw = system.twists
    m = len(system)
    trans = [i for i in range(m) if tw[i, 2] == 0]
    pos = [i for i in range(m) if tw[i, 2] > 0]
    neg = [i for i in range(m) if tw[i, 2] < 0]
    if m == 3 and len(trans) == 1 and len(pos) == 1 and len(neg) == 1:
        got = _dubins_triple(tw, trans[0], pos[0], neg[0], rtol)
        if got is None:
            return None
        rho, v, mm, beta = got
        frame = np.array([mm[0], mm[1], beta])
        return ClosedForm("dubins", rho, v, frame, {"L": pos[0], "S": trans[0], "R": neg[0]})
    if m == 6 and len(trans) == 2 and len(pos) == 2 and len(neg) == 2:
        for iS in trans:
            for iL in pos:
                for iR in neg:
                    got = _dubins_triple(tw, iS, iL, iR, rtol)
                    if got is None:
                        continue
                    rho, v, mm, beta = got
                    scale = float(np.abs(tw).max())

                    jS, jL, jR = (_find(tw, -tw[k], rtol * scale) for k in (iS, iL, iR))
                    if min(jS, jL, jR) < 0:
                        continue
                    frame = np.array([mm[0], mm[1], beta])
                    index = {"L+": iL, "S+": iS, "R+": iR, "L-": jL, "S-": jS, "R-": jR}
                    return ClosedForm("reeds_shepp", rho, v, frame, index)
    return None


# ---------------------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------------------
_CF_CACHE: dict[int, tuple[System, ClosedForm | None]] = {}


def _closed_form_cached(system: System) -> ClosedForm | None:
    """:func:`closed_form_of`, cached per System object (Systems are immutable; the
    detection costs more than a closed-form query)."""
    hit = _CF_CACHE.get(id(system))
    if hit is not None and hit[0] is system:
        return hit[1]
    cf = closed_form_of(system)
    if len(_CF_CACHE) >= 256:
        _CF_CACHE.clear()
    _CF_CACHE[id(system)] = (system, cf)  # the reference keeps the id from being reused
    return cf


def _check_system(system: Any) -> System:
    if not isinstance(system, System):
        raise UnknownControlError(f"system must be a ksynth.System, got {system!r}")
    if system.dim != 2:
        raise DimensionMismatchError(
            f"shortest_path handles planar systems; system {system.name!r} is {system.dim}-D"
        )
    return system


def _check_pose(q: Any, name: str) -> Array:
    a = _validate.finite(q, name)
    if a.shape != (3,):
        raise ShapeError(f"{name} must be a planar pose of shape (3,), got shape {a.shape}")
    return a


def _check_method_3d(method: Any) -> None:
    if method not in ("auto", "pmp"):
        raise DomainError(
            f"a spatial system is solved by the search: method must be 'auto' or 'pmp', "
            f"got {method!r}"
        )


def _check_method(method: Any) -> str:
    if method not in _METHODS:
        raise DomainError(f"method must be one of {', '.join(map(repr, _METHODS))}, got {method!r}")
    return str(method)


def _check_options(options: Mapping[str, Any]) -> dict[str, Any]:
    if not options and DEFAULTS == _CHECKED_DEFAULTS:
        return dict(DEFAULTS)  # the defaults as checked at import (the common call)
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise DomainError(
            f"unknown option(s) {', '.join(unknown)}; known: {', '.join(sorted(DEFAULTS))}"
        )
    opts = dict(DEFAULTS)
    opts.update(options)
    for key in ("dpsi", "certify_tol"):
        _validate.positive(opts[key], key)
    for key in ("maxdepth", "max_events", "max_revolutions", "max_segments"):
        v = opts[key]
        if not isinstance(v, int | np.integer) or v < 0:
            raise DomainError(f"{key} must be an integer >= 0, got {v!r}")
    return opts


#: ``DEFAULTS`` as checked once at import: a call without options that finds ``DEFAULTS``
#: unchanged skips the checks (their verdict cannot differ).
_CHECKED_DEFAULTS: dict[str, Any] = {}
_CHECKED_DEFAULTS.update(_check_options({"dpsi": DEFAULTS["dpsi"]}))


# ---------------------------------------------------------------------------------------
# public entry points
# ---------------------------------------------------------------------------------------
def shortest_path(
    system: System,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    method: str = "auto",
    max_length: float | None = None,
    free_orientation: bool = False,
    **options: Any,
) -> Path:
    """A time-optimal path of a planar or spatial system from ``start`` to ``goal``, certified.

    Parameters
    ----------
    system : System
        Rotations about body-fixed centres and translations, planar or spatial. A spatial
        system is solved by the word search of :mod:`ksynth.spatial_search` (options
        ``max_segments``, ``starts``, ``seed``, ``certify_tol``; ``docs/spatial_search.md``
        says what it is complete up to).
    start, goal : array_like, shape (3,), or (4, 4) or an (R, p) pair
        Planar poses ``(x, y, θ)`` (θ in radians, CCW from +x); spatial poses as
        homogeneous matrices (:func:`ksynth.se3.pose` builds them from x, y, z, roll,
        pitch, yaw) or ``(R, p)`` pairs.
    free_orientation : bool
        Spatial systems only: reach the goal's position with any orientation. The
        transversality condition then asks the multiplier ``μ = (k, J)`` to exert no
        moment about the goal point: ``J = p_goal × k`` (``c = 0`` in the seed paper's
        ``(k, c)``), so ``H_u = k · (velocity of the goal point under u)``.
    method : {"auto", "analytic", "pmp"}
        See the module docstring. ``"analytic"`` needs a Dubins or Reeds–Shepp car
        (:func:`closed_form_of`).
    max_length : float, optional
        Time bound of the generic search (in the system's time unit). Paths longer than
        this are not searched; with none found, :class:`SearchFailedError` is raised.
        Default: grow the bound until a path is found.
    **options
        Resolution of the generic search: ``dpsi`` (sampling step on each arc of
        multipliers, radians; default 0.1), ``maxdepth`` (halvings where the word
        changes before the change is located exactly; 3), ``max_segments`` (segments per
        extremal; 12), ``max_events`` (singular encounters followed per extremal; 4),
        ``max_revolutions`` (extra turns of whirls; 3), ``certify_tol`` (1e-8).

    Returns
    -------
    Path
        Segments of the user's controls (by name), from ``start``; ``end()`` equals
        ``goal`` to rounding. ``path.certificate()`` holds: the search returns only
        certified candidates; a closed-form answer whose word is untied is the closed
        form's optimum and is certified on demand (cached), one whose word ties with
        others is the shortest tied word that certifies. ``path.meta`` records
        ``method`` (``"analytic"``, ``"pmp"``, ``"lp"``, ``"rotation"``), the search
        bounds it was complete up to, candidate counts, timing, and (where computed) a
        summary of the certificate.

    Raises
    ------
    UnknownControlError, DimensionMismatchError
        If ``system`` is not a planar :class:`~ksynth.System`.
    ShapeError, NonFiniteError
        For a bad ``start``, ``goal`` or ``max_length``.
    DomainError
        For an unknown ``method`` or option.
    ControlSetError
        ``method="analytic"`` on a system without a closed form.
    UnreachableGoalError
        No path reaches the goal: translations only and a different heading, or a goal
        outside their cone; rotations about one body point and a goal that moves it.
    NoMinimizerError
        The shortest time is an infimum no path attains (chattering, e.g. Dubins with only
        ``L`` and ``R`` and a goal whose relaxed optimum needs ``S``).
    SearchFailedError
        (an ``UnreachableGoalError``) nothing certified within ``max_length``.

    Examples
    --------
    >>> from ksynth import shortest_path, systems
    >>> p = shortest_path(systems.differential_drive(), (0, 1, 0), (0, 0, 0))
    >>> round(p.length, 9), p.meta["method"]
    (3.82644591, 'pmp')
    >>> p.certificate().ok
    True
    """
    t0 = time.perf_counter()
    if isinstance(system, System) and system.dim == 3:
        _check_method_3d(method)
        return spatial_search.shortest_path_3d(
            system, start, goal, free_orientation=free_orientation, max_length=max_length,
            **options,
        )  # fmt: skip
    if free_orientation:
        raise DomainError(
            "free_orientation applies to spatial systems; a planar goal is a full pose"
        )
    system = _check_system(system)
    st = _check_pose(start, "start")
    gl = _check_pose(goal, "goal")
    method = _check_method(method)
    opts = _check_options(options)
    bound = None
    if max_length is not None:
        bound = float(_validate.positive(max_length, "max_length"))
    cf = _closed_form_cached(system) if method in ("auto", "analytic") else None
    if method == "analytic" and cf is None:
        raise ControlSetError(
            f"method='analytic' needs a Dubins or Reeds–Shepp car (up to frame, radius and "
            f"speed); system {system.name!r} with controls {', '.join(system.names)} is "
            "neither. Use method='pmp'."
        )
    if cf is not None:
        path = _analytic(system, cf, st, gl, t0)
        if path is not None:
            return path
    return _pmp(system, st, gl, bound, opts, t0)


def shortest_paths(
    system: System,
    start: ArrayLike,
    goals: ArrayLike,
    *,
    method: str = "auto",
    max_length: float | None = None,
    workers: int | None = None,
    **options: Any,
) -> list[Path]:
    """Shortest paths of one system for many queries.

    Parameters
    ----------
    system : System
    start : array_like, shape (3,) or (N, 3); (4, 4) or (N, 4, 4) for a spatial system
        One start for all goals, or one per goal.
    goals : array_like, shape (N, 3) or (N, 4, 4)
    method, max_length, **options
        As :func:`shortest_path`.
    workers : int, optional
        Processes for the generic search (one query each at a time, in chunks). Default:
        every core (``os.cpu_count()``) for ``N >= 64`` queries, else 1. The processes are
        forked from this one (they inherit its compiled kernels), on Linux only; elsewhere
        the search runs in this process. The answers are the same either way.

    Returns
    -------
    list of Path
        ``N`` certified paths, in the order of ``goals``. Closed-form systems are solved in
        one vectorised call; the generic search runs once per goal (compiled).

    Raises
    ------
    As :func:`shortest_path` (the first failing goal in order); ``ShapeError`` if the
    shapes do not match; ``DomainError`` for ``workers < 1``.
    """
    if isinstance(system, System) and system.dim == 3:
        return _spatial_batch(system, start, goals, method, max_length, options)
    system = _check_system(system)
    gl = _validate.finite(goals, "goals", (3,))
    if gl.ndim != 2:
        raise ShapeError(f"goals must have shape (N, 3), got {gl.shape}")
    st = _validate.finite(start, "start", (3,))
    if st.ndim == 1:
        st = np.broadcast_to(st, gl.shape)
    elif st.shape != gl.shape:
        raise ShapeError(f"start must have shape (3,) or {gl.shape}, got {st.shape}")
    method = _check_method(method)
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise DomainError(f"workers must be a positive integer, got {workers!r}")
    cf = _closed_form_cached(system) if method in ("auto", "analytic") else None
    if method == "analytic" and cf is None:
        return [shortest_path(system, st[0], gl[0], method="analytic")]
    if cf is not None and len(gl):
        paths = _analytic_batch(system, cf, st, gl)
        if paths is not None:
            return paths
    n = len(gl)
    if workers is None:
        workers = (os.cpu_count() or 1) if n >= _PARALLEL_MIN else 1
    job = (system, max_length, options)
    # fork only on Linux: the workers inherit the compiled kernels (spawn would load them
    # again); macOS's fork is unsafe with its system frameworks
    if workers > 1 and n > 1 and sys.platform.startswith("linux"):
        from concurrent.futures import ProcessPoolExecutor

        chunks = [(job, a, b) for a, b in zip(np.array_split(st, 4 * workers),
                                              np.array_split(gl, 4 * workers), strict=True)]  # fmt: skip
        ctx = multiprocessing.get_context("fork")
        with ProcessPoolExecutor(min(workers, len(chunks)), mp_context=ctx) as pool:
            return [p for part in pool.map(_search_chunk, chunks) for p in part]
    return _search_chunk((job, st, gl))


def _spatial_batch(
    system: System,
    start: ArrayLike,
    goals: ArrayLike,
    method: str,
    max_length: float | None,
    options: Mapping[str, Any],
) -> list[Path]:
    """``shortest_paths`` of a spatial system: one search per goal, in order."""
    _check_method_3d(method)
    gl = _validate.finite(goals, "goals")
    if gl.ndim != 3 or gl.shape[1:] != (4, 4):
        raise ShapeError(f"goals of a spatial system must have shape (N, 4, 4), got {gl.shape}")
    st = _validate.finite(start, "start")
    if st.shape == (4, 4):
        st = np.broadcast_to(st, gl.shape)
    elif st.shape != gl.shape:
        raise ShapeError(f"start must have shape (4, 4) or {gl.shape}, got {st.shape}")
    return [
        spatial_search.shortest_path_3d(system, a, b, max_length=max_length, **options)
        for a, b in zip(st, gl, strict=True)
    ]


#: ``shortest_paths`` uses every core from this many generic-search queries on.
_PARALLEL_MIN = 64


def _search_chunk(
    args: tuple[tuple[System, float | None, dict[str, Any]], Array, Array],
) -> list[Path]:
    """The generic search on a chunk of queries (in a worker process or in this one)."""
    (system, max_length, options), st, gl = args
    return [
        shortest_path(system, s, g, method="pmp", max_length=max_length, **options)
        for s, g in zip(st, gl, strict=True)
    ]


# ---------------------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------------------
def _cf_module(kind: str) -> Any:
    import importlib

    try:
        return importlib.import_module(f"ksynth.{kind}")
    except ImportError:  # pragma: no cover - a closed form not installed: use the search
        return None


def _cert_summary(cert: Any) -> dict[str, Any]:
    return {
        "ok": bool(cert.ok),
        "normal": bool(cert.normal),
        "unique": bool(cert.unique),
        "k": [float(v) for v in np.asarray(cert.k)],
        "c": float(cert.c),
        "H": float(cert.H),
        "margin": float(cert.margin),
        "residual": float(np.abs(cert.residuals).max(initial=0.0)),
        "reason": str(cert.reason),
    }


def _finish(path: Path, tol: float) -> Path:
    """Attach the certificate (cached in the path) and its summary (in ``meta``)."""
    cert = path.certificate(tol)
    path._meta["certificate"] = _cert_summary(cert)
    return path


def _map_closed_form(
    system: System, cf: ClosedForm, start: Array, canon: Path, meta: dict[str, Any]
) -> Path:
    segs: list[tuple[Control, float]] = []
    for c, t in canon.segments:
        segs.append((system.controls[cf.index[c.name]], float(t) / cf.speed))
    return Path(system, start, segs, meta=meta)


def _analytic_path(
    system: System, cf: ClosedForm, res: Any, i: int | tuple[int, ...], start: Array
) -> Path:
    """Query ``i`` of a closed-form batch ``res`` as a path of ``system``.

    An untied word is the closed form's optimum (Dubins 1957, Reeds & Shepp 1990): its
    certificate is computed on demand (:meth:`Path.certificate`), which keeps a single
    query near the closed form's own latency. Where words tie, the shortest one whose
    certificate holds is returned (at extreme ratios of query to radius a tied word can
    be the same length to rounding without being an extremal).
    """
    meta = {
        "method": "analytic",
        "closed_form": cf.kind,
        "radius": cf.radius,
        "speed": cf.speed,
        "word": res.word_names[int(res.word[i])],
    }
    path = _map_closed_form(system, cf, start, res.path(i), meta)
    if int(res.ties[i].sum()) <= 1:
        return path
    tol = DEFAULTS["certify_tol"]
    if _finish(path, tol).certificate(tol).ok:
        return path
    for canon in res.tied_paths(i)[1:]:
        alt = _map_closed_form(system, cf, start, canon, {**meta, "word": canon.meta["word"]})
        if _finish(alt, tol).certificate(tol).ok:
            return alt
    return path  # none certifies (beyond what double precision resolves): the shortest


def _analytic(system: System, cf: ClosedForm, st: Array, gl: Array, t0: float) -> Path | None:
    mod = _cf_module(cf.kind)
    if mod is None:
        return None
    a, b = _to_frame(st, cf.frame), _to_frame(gl, cf.frame)
    canon = mod.shortest_path(a, b, cf.radius)  # the single-query fast path
    if canon.meta["tied"] > 1:  # ties: the shortest tied word that certifies
        path = _analytic_path(system, cf, mod.shortest(a, b, cf.radius), (), st)
    else:
        meta = {
            "method": "analytic",
            "closed_form": cf.kind,
            "radius": cf.radius,
            "speed": cf.speed,
            "word": canon.meta["word"],
        }
        controls = [system.controls[cf.index[c.name]] for c in canon.controls]
        durations = [t / cf.speed for t in canon.durations.tolist()]
        path = Path._trusted(system, st, controls, durations, meta)
    path._meta["seconds"] = time.perf_counter() - t0
    return path


def _to_frame(q: Array, h: Array) -> tuple[float, float, float]:
    """``q ∘ h`` for one pose (the closed form's reference frame), in plain floats."""
    x, y, th = q.tolist()
    hx, hy, hb = h.tolist()
    c, s = math.cos(th), math.sin(th)
    return (x + c * hx - s * hy, y + s * hx + c * hy, th + hb)


def _analytic_batch(system: System, cf: ClosedForm, st: Array, gl: Array) -> list[Path] | None:
    mod = _cf_module(cf.kind)
    if mod is None:
        return None
    h = cf.frame
    res = mod.shortest(se2.compose(st, h), se2.compose(gl, h), cf.radius)
    return [_analytic_path(system, cf, res, i, st[i]) for i in range(len(gl))]


# ---------------------------------------------------------------------------------------
# the generic search
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Norm:
    """A system in the search's units: fastest rotation rate 1, fastest point speed 1."""

    tw: Array
    cb: Array
    rot: NDArray[np.bool_]
    speed: Array
    classes: Array
    tscale: float  # time unit of the search, in the system's time unit
    lscale: float  # length unit of the search


_NORM_CACHE: dict[tuple[float, ...], _Norm] = {}


def _normalise(tw_user: Array) -> _Norm:
    key = tuple(tw_user.ravel().tolist())
    hit = _NORM_CACHE.get(key)
    if hit is not None:
        return hit
    w = np.abs(tw_user[:, 2])
    wmax = float(w.max())
    tscale = 1.0 / wmax if wmax > 0 else 1.0
    vmax = float(np.hypot(tw_user[:, 0], tw_user[:, 1]).max())
    lscale = vmax * tscale if vmax > 0 else 1.0
    tw = tw_user.copy()
    tw[:, :2] *= tscale / lscale
    tw[:, 2] *= tscale
    rot = tw[:, 2] != 0
    cb = np.zeros((len(tw), 2))
    ws = np.where(rot, tw[:, 2], 1.0)
    cb[:, 0] = np.where(rot, -tw[:, 1] / ws, 0.0)
    cb[:, 1] = np.where(rot, tw[:, 0] / ws, 0.0)
    speed = np.hypot(tw[:, 0], tw[:, 1])
    cls: list[float] = []
    for s in speed[~rot]:
        if not any(abs(s - c) <= 1e-12 * max(1.0, c) for c in cls):
            cls.append(float(s))
    norm = _Norm(
        np.ascontiguousarray(tw), cb, rot, speed, np.array(cls, dtype=np.float64), tscale, lscale
    )
    if len(_NORM_CACHE) > 256:
        _NORM_CACHE.clear()
    _NORM_CACHE[key] = norm
    return norm


_NORM_OF: dict[int, tuple[System, _Norm]] = {}


def _normalise_system(system: System) -> _Norm:
    """:func:`_normalise` of the system's twists, cached per System object."""
    hit = _NORM_OF.get(id(system))
    if hit is not None and hit[0] is system:
        return hit[1]
    nm = _normalise(system.twists)
    if len(_NORM_OF) >= 256:
        _NORM_OF.clear()
    _NORM_OF[id(system)] = (system, nm)  # the reference keeps the id from being reused
    return nm


def _path_from(
    system: System, st: Array, word: Sequence[int], durs: Sequence[float], meta: dict[str, Any]
) -> Path:
    segs = [(system.controls[int(u)], float(d)) for u, d in zip(word, durs, strict=True) if d > 0]
    return Path(system, st, segs, meta=meta)


@dataclass(frozen=True)
class _Prep:
    """What :func:`_pmp` needs of a system, independent of the query (cached per System).

    Attributes
    ----------
    kind : str
        ``"translations"`` (no rotation), ``"single-centre"`` (every control rotates about
        one body point) or ``"search"``.
    centre : ndarray, shape (2,)
        The common centre (``"single-centre"``), else zeros.
    virtual : ndarray, shape (k, 2)
        :meth:`System.chattering_translations`.
    relaxed : System or None
        The system with the averaged translations of ``virtual`` added (``k > 0``).
    """

    kind: str
    centre: Array
    virtual: Array
    relaxed: System | None


_PREP_CACHE: dict[int, tuple[System, _Prep]] = {}


def _prep(system: System) -> _Prep:
    """:class:`_Prep` of ``system``, cached per System object (Systems are immutable)."""
    hit = _PREP_CACHE.get(id(system))
    if hit is not None and hit[0] is system:
        return hit[1]
    tw_user = system.twists
    rot = tw_user[:, 2] != 0
    kind, centre = "search", np.zeros(2)
    relaxed = None
    virtual = np.zeros((0, 2))
    if not rot.any():
        kind = "translations"
    else:
        centres = np.stack(
            [-tw_user[rot, 1] / tw_user[rot, 2], tw_user[rot, 0] / tw_user[rot, 2]], -1
        )
        spread = np.abs(centres - centres[0]).max()
        if rot.all() and spread <= 1e-12 * (1.0 + np.abs(centres).max()):
            kind, centre = "single-centre", centres[0]
        else:
            virtual = system.chattering_translations()
            if len(virtual):
                avg = tuple(
                    Control(f"_avg{i}", (float(v[0]), float(v[1]), 0.0))
                    for i, v in enumerate(virtual)
                )
                relaxed = System(tuple(system.controls) + avg, name=f"relaxed {system.name}")
    prep = _Prep(kind, centre, virtual, relaxed)
    if len(_PREP_CACHE) >= 256:
        _PREP_CACHE.clear()
    _PREP_CACHE[id(system)] = (system, prep)  # the reference keeps the id from being reused
    return prep


def _pmp(
    system: System, st: Array, gl: Array, bound: float | None, opts: dict[str, Any], t0: float
) -> Path:
    tol = float(opts["certify_tol"])
    g = se2._relative(st, gl)  # goal in the start frame (both poses checked)
    base_meta: dict[str, Any] = {"method": "pmp"}
    if np.abs(g[:2]).max() == 0.0 and g[2] == 0.0:
        path = Path(system, st, [], meta={**base_meta, "family": "empty", "seconds": 0.0})
        path._meta["seconds"] = time.perf_counter() - t0
        return _finish(path, tol)
    prep = _prep(system)
    if prep.kind == "translations":
        return _translations_only(system, st, gl, g, t0, tol)
    if prep.kind == "single-centre":
        return _single_centre(system, st, gl, g, prep.centre, t0, tol)
    virtual = prep.virtual
    best = _search(system, st, g, bound, opts)
    if prep.relaxed is not None:
        rel = _search(prep.relaxed, st, g, bound, opts)
        if rel is not None:
            T_rel = rel[0]
            uses = any(c.name not in system.names for c in rel[1].controls)
            if uses and (best is None or T_rel < best[0] * (1 - 1e-9) - 1e-12):
                names = ", ".join(f"({v[0]:g}, {v[1]:g})" for v in virtual)
                err = NoMinimizerError(
                    f"no shortest path exists from {st.tolist()} to {gl.tolist()} for "
                    f"{system.name!r}: the infimum {T_rel:.12g} is reached only by chattering "
                    f"between rotations whose average translation {names} is not a control "
                    "(a singular arc of the relaxed problem, references §2.6); paths of the "
                    "system approach it but never attain it"
                )
                err.infimum = T_rel  # type: ignore[attr-defined]
                err.relaxed_path = rel[1]  # type: ignore[attr-defined]
                raise err
    if best is None:
        raise SearchFailedError(
            f"no certified path from {st.tolist()} to {gl.tolist()} found for {system.name!r} "
            f"within time {bound if bound is not None else 'bound'}; raise max_length or "
            "lower dpsi"
        )
    path = best[1]
    path._meta["seconds"] = time.perf_counter() - t0
    return path


_child_started = False


def _body(K: Any, nm: _Norm) -> Any:
    """The search kernels' record of a normalised system."""
    return K.Body(nm.tw, nm.cb, nm.rot, nm.speed, nm.classes)


def _start_parallel_compile(K: Any) -> subprocess.Popen[bytes] | None:
    """On a cold cache, compile the regular stage in a second process; ``None`` otherwise.

    Runs once per process. This process compiles the other stages meanwhile and waits for
    the child (:func:`_compile_rest`) before it calls the regular stage, which then loads
    from the cache; if the child fails, the regular stage simply compiles here.
    """
    global _child_started
    if _child_started:
        return None
    _child_started = True
    if os.environ.get("KSYNTH_COMPILE_CHILD") or (os.cpu_count() or 1) < 2:
        return None
    if not K.is_cold(K.regular_stage):
        return None
    code = "from ksynth.solve import _compile_regular_stage; _compile_regular_stage()"
    env = dict(os.environ, KSYNTH_COMPILE_CHILD="1")
    try:
        return subprocess.Popen(
            [sys.executable, "-c", code], env=env, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )  # fmt: skip
    except OSError:
        return None


def _compile_regular_stage() -> None:
    """The child of :func:`_start_parallel_compile`: compile the regular stage for exactly
    the argument types :func:`_search` passes (a car normalised by :func:`_normalise`)."""
    K = load("search.driver")
    nm = _normalise(systems.dubins().twists)
    body = _body(K, nm)
    gx, gy, gth = 1.0, 0.5, 0.3
    K.regular_stage(body, K.arcs_of(body, gx, gy, gth), gx, gy, gth, 20.0, 0.1, 3, 12,
                    K.new_store(), 0)  # fmt: skip


def _compile_rest(K: Any, body: Any, child: Any) -> None:
    """While the child compiles the regular stage: compile what comes after it here (the
    final polish and the certificate's kernels, on empty inputs), then wait for the child."""
    e = np.zeros(0)
    K.finish(body, 0.0, 0.0, 0.0, K.new_store(), 0, 1e-6, np.zeros(0, np.bool_), e, e.copy())
    load("pmp").warm()
    child.wait()


_STORES = threading.local()


def _fresh_store(K: Any) -> Any:
    """The candidate store for one search run, reused per thread with its counters zeroed.

    A store is about 0.6 MB (``MAXC`` slots of ``MAXN`` segments); allocating it on every
    run costs a fresh mapping and its page faults. Reuse is exact: the kernels write every
    slot they use (word, durations, length, multiplier, family) before any read, and every
    reader stops at the number of candidates of the current run. One per thread, because
    searches may run in threads.
    """
    store = getattr(_STORES, "store", None)
    if store is None or getattr(_STORES, "kernels", None) is not K:
        store = K.new_store()
        _STORES.store, _STORES.kernels = store, K
    else:
        store.counters[:] = 0
    return store


def _search(
    system: System, st: Array, g: Array, bound: float | None, opts: dict[str, Any]
) -> tuple[float, Path] | None:
    """Run the compiled search; return the shortest certified candidate (user units)."""
    K = load("search.driver")

    nm = _normalise_system(system)
    gx, gy = g[0] / nm.lscale, g[1] / nm.lscale
    gth = float(g[2])
    lb = max(math.hypot(gx, gy), abs(gth))
    if bound is not None:
        Tub = bound / nm.tscale
        tries = 1
    else:
        Tub = 2.0 * lb + 4.0 * math.pi + 2.0
        tries = 8
    tol = float(opts["certify_tol"])
    body = _body(K, nm)
    child = _start_parallel_compile(K)  # a cold cache: compile on both cores
    wait = None if child is None else (lambda: _compile_rest(K, body, child))
    for _attempt in range(tries):
        store = _fresh_store(K)
        counters = store.counters
        ncand, _Tfin = K.search(
            body, gx, gy, gth, Tub, float(opts["dpsi"]), int(opts["maxdepth"]),
            int(opts["max_events"]), int(opts["max_revolutions"]), int(opts["max_segments"]),
            store, wait,
        )  # fmt: skip
        wait = None
        if ncand:
            got = _pick(system, nm, st, g, body, store, int(ncand), tol, K)
            if got is not None:
                path = got
                info = path._meta
                info.update(
                    {
                        "time_bound": float(Tub * nm.tscale),
                        "dpsi": float(opts["dpsi"]),
                        "maxdepth": int(opts["maxdepth"]),
                        "max_segments": int(min(opts["max_segments"], K.MAXSEG)),
                        "max_events": int(opts["max_events"]),
                        "max_revolutions": int(opts["max_revolutions"]),
                        "arcs": int(counters[4]),
                        "extremals": int(counters[0]),
                        "bisection_steps": int(counters[1]),
                        "candidates": int(counters[2]),
                        "singular_runs": int(counters[3]),
                    }
                )
                return path.length, path
        if bound is not None:
            break
        Tub *= 2.0
    return None


_FAMILY = ("regular", "singular", "whirl")


def _pick(
    system: System, nm: _Norm, st: Array, g: Array, body: Any, store: Any, ncand: int,
    tol: float, K: Any,
) -> Path | None:  # fmt: skip
    """Polish, check and certify candidates in order of length; the first that passes."""
    cw, cd, cn, cT, cfam = store.cw, store.cd, store.cn, store.cT, store.cfam
    gx, gy, gth = g[0] / nm.lscale, g[1] / nm.lscale, float(g[2])
    # the Lagrange rows of a segment far from the start carry ω (k × p) with |p| large:
    # their rounding, amplified by the least-squares fit of the multiplier, grows with
    # the query's extent (1e-8 at 1e6 units), so the tolerances scale beyond 1e4 units
    reach = math.hypot(gx, gy) + float(np.min(cT[:ncand]))
    grow = max(1.0, 1e-4 * reach)
    tol = tol * grow
    ok = np.zeros(ncand, np.bool_)
    res = np.full(ncand, np.inf)
    marg = np.full(ncand, np.inf)
    done = np.zeros(ncand, np.bool_)
    rel = 1e-6
    while True:
        K.finish(body, gx, gy, gth, store, ncand, rel, ok, res, marg)
        order = np.argsort(cT[:ncand])
        tried_any = False
        for q in order:
            if done[q]:
                continue
            if not ok[q] and not np.isfinite(res[q]):
                continue
            done[q] = True
            tried_any = True
            if not ok[q] or marg[q] > 1e-7 * grow:
                continue
            n = int(cn[q])
            word = cw[q, :n].tolist()
            ts = nm.tscale
            durs = [d * ts for d in cd[q, :n].tolist()]
            meta = {"method": "pmp", "family": _FAMILY[int(cfam[q])], "n_candidates": ncand}
            ctrls = [system.controls[u] for u in word]
            if all(0.0 <= d < math.inf for d in durs):
                # the kernel's controls and finite durations >= 0, the checked start
                path = Path._trusted(system, st, ctrls, durs, meta)
            else:  # never seen; Path's own checks name the bad duration
                path = Path(system, st, list(zip(ctrls, durs, strict=True)), meta=meta)
            cert = path.certificate(tol)
            if not cert.ok:
                continue
            path._meta["certificate"] = _cert_summary(cert)
            path._meta["certify_tol"] = tol
            return path
        if not tried_any:
            # widen: polish the next band of candidates
            if rel >= 1e3:
                return None
            rel *= 100.0
            continue
        if rel >= 1e3:
            return None
        rel *= 100.0


def _translations_only(
    system: System, st: Array, gl: Array, g: Array, t0: float, tol: float
) -> Path:
    """Translations only: heading fixed; the LP ``min Σ t`` s.t. ``Σ t_i v_i = Δp`` (§4.5)."""
    if abs(float(se2.wrap(g[2]))) > 1e-12:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations, so the heading cannot change; "
            f"start heading {st[2]:g} and goal heading {gl[2]:g} differ"
        )
    v = system.twists[:, :2]
    d = g[:2]
    best: tuple[float, list[tuple[int, float]]] | None = None
    scale = 1.0 + float(np.abs(d).max())
    for i in range(len(v)):
        cr = v[i, 0] * d[1] - v[i, 1] * d[0]
        dot = float(v[i] @ d)
        if abs(cr) <= 1e-12 * scale * np.hypot(*v[i]) and dot > 0:
            t = dot / float(v[i] @ v[i])
            if best is None or t < best[0]:
                best = (t, [(i, t)])
        for j in range(i + 1, len(v)):
            M = np.array([[v[i, 0], v[j, 0]], [v[i, 1], v[j, 1]]])
            det = float(np.linalg.det(M))
            if abs(det) <= 1e-14:
                continue
            ti, tj = np.linalg.solve(M, d)
            if ti >= -1e-14 and tj >= -1e-14:
                T = max(ti, 0.0) + max(tj, 0.0)
                if best is None or T < best[0]:
                    best = (T, [(i, max(ti, 0.0)), (j, max(tj, 0.0))])
    if best is None:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations and the displacement "
            f"{d.tolist()} (start frame) is outside the cone of their velocities"
        )
    segs = [(system.controls[i], t) for i, t in best[1] if t > 0]
    path = Path(system, st, segs, meta={"method": "lp", "family": "translations"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)


def _single_centre(
    system: System, st: Array, gl: Array, g: Array, centre: Array, t0: float, tol: float
) -> Path:
    """Rotations about one body point: that point never moves; the goal must share it."""
    c, s = math.cos(g[2]), math.sin(g[2])
    moved = g[:2] + np.array([c * centre[0] - s * centre[1], s * centre[0] + c * centre[1]])
    if np.abs(moved - centre).max() > 1e-10 * (1.0 + float(np.abs(centre).max())):
        raise UnreachableGoalError(
            f"every control of {system.name!r} rotates about the body point "
            f"{centre.tolist()}, which therefore never moves; the goal {gl.tolist()} puts "
            "it elsewhere (the goal is off the rotation circle)"
        )
    best: tuple[float, int] | None = None
    for i, u in enumerate(system.controls):
        w = u.twist[2]
        ang = (math.copysign(1.0, w) * float(g[2])) % _TWO_PI
        if ang > _TWO_PI - 1e-13:
            ang = 0.0
        T = ang / abs(w)
        if best is None or T < best[0]:
            best = (T, i)
    assert best is not None
    segs = [(system.controls[best[1]], best[0])] if best[0] > 0 else []
    path = Path(system, st, segs, meta={"method": "rotation", "family": "single-centre"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)
