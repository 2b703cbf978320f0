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

The pieces: :mod:`ksynth.solve_detect` (:func:`closed_form_of` and :class:`ClosedForm`),
:mod:`ksynth.solve_options` (input checks, ``DEFAULTS``), :mod:`ksynth.solve_finish` (a
returned path's certificate summary), :mod:`ksynth.solve_analytic` (closed-form answers),
:mod:`ksynth.solve_norm` (a system in the search's units, cached per System),
:mod:`ksynth.solve_structural` (translations only, a single centre),
:mod:`ksynth.solve_compile` (the kernels' first compile over two processes) and
:mod:`ksynth.solve_search` (the compiled search and its candidates). This module holds
:func:`shortest_path`, :func:`shortest_paths` and the dispatch of the generic search, and
re-exports every moved name but the flag ``_child_started`` (which
:mod:`ksynth.solve_compile` rebinds; read it there).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate, spatial_planar, spatial_search
from .controls import System
from .errors import (
    ControlSetError,
    DomainError,
    NoMinimizerError,
    SearchFailedError,
    ShapeError,
    UnreachableGoalError,
)
from .geometry import se2
from .path import Path
from .solve_analytic import _analytic, _analytic_batch
from .solve_analytic import _analytic_path as _analytic_path
from .solve_analytic import _cf_module as _cf_module
from .solve_analytic import _map_closed_form as _map_closed_form
from .solve_analytic import _to_frame as _to_frame
from .solve_compile import _body as _body
from .solve_compile import _compile_regular_stage as _compile_regular_stage
from .solve_compile import _compile_rest as _compile_rest
from .solve_compile import _start_parallel_compile as _start_parallel_compile
from .solve_detect import ClosedForm, _closed_form_cached, closed_form_of
from .solve_detect import _dubins_triple as _dubins_triple
from .solve_detect import _find as _find
from .solve_detect import _ref_twist as _ref_twist
from .solve_finish import _cert_summary as _cert_summary
from .solve_finish import _finish
from .solve_norm import _NORM_CACHE as _NORM_CACHE
from .solve_norm import _NORM_OF as _NORM_OF
from .solve_norm import _Norm as _Norm
from .solve_norm import _normalise as _normalise
from .solve_norm import _normalise_system as _normalise_system
from .solve_norm import _Prep as _Prep
from .solve_norm import _prep
from .solve_options import _CHECKED_DEFAULTS as _CHECKED_DEFAULTS
from .solve_options import _METHODS as _METHODS
from .solve_options import DEFAULTS as DEFAULTS
from .solve_options import (
    _check_method,
    _check_method_3d,
    _check_options,
    _check_pose,
    _check_system,
)
from .solve_search import _FAMILY as _FAMILY
from .solve_search import _STORES as _STORES
from .solve_search import _fresh_store as _fresh_store
from .solve_search import _path_from as _path_from
from .solve_search import _pick as _pick
from .solve_search import _search
from .solve_structural import _TWO_PI as _TWO_PI
from .solve_structural import _single_centre, _translations_only

__all__ = [
    "ClosedForm",
    "SearchFailedError",
    "closed_form_of",
    "shortest_path",
    "shortest_paths",
]

Array = NDArray[np.float64]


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
        system that moves the body in parallel planes (every rotation axis along one body
        direction, every velocity perpendicular to it: a planar car written in 3-D) is
        solved as the planar system it is (:mod:`ksynth.spatial_planar`); any other by the
        word search of :mod:`ksynth.spatial_search` (options ``max_segments``, ``starts``,
        ``seed``, ``samples``, ``seeds``, ``certify_tol``; ``docs/spatial_search.md`` says
        what it is complete up to).
    start, goal : array_like, shape (3,), or (4, 4) or an (R, p) pair
        Planar poses ``(x, y, θ)`` (θ in radians, CCW from +x); spatial poses as
        homogeneous matrices (:func:`ksynth.se3.pose` builds them from x, y, z, roll,
        pitch, yaw) or ``(R, p)`` pairs.
    free_orientation : bool
        Spatial systems only: reach the goal's position with any orientation. The
        transversality condition then asks the multiplier ``μ = (k, J)`` to exert no
        moment about the goal point: ``J = p_goal × k`` (``c = 0`` in the seed paper's
        ``(k, c)``), so ``H_u = k · (velocity of the goal point under u)``.
    method : {"auto", "analytic", "pmp", "words"}
        See the module docstring. ``"analytic"`` needs a Dubins or Reeds–Shepp car
        (:func:`closed_form_of`). For a spatial system that moves in parallel planes the
        method applies to its planar reduction; ``"words"`` (spatial systems only) runs
        the spatial word search on any spatial system.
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
        outside their cone; rotations about one body point and a goal that moves it; a
        spatial set that moves in parallel planes and a goal off the start's plane.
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
        return _spatial(system, start, goal, method, max_length, free_orientation, options)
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
        _spatial(system, a, b, method, max_length, False, options)
        for a, b in zip(st, gl, strict=True)
    ]


def _spatial(
    system: System, start: Any, goal: Any, method: str, max_length: float | None,
    free_orientation: bool, options: Mapping[str, Any],
) -> Path:  # fmt: skip
    """A spatial query: the planar search for a set that moves in parallel planes
    (:mod:`ksynth.spatial_planar`), the spatial word search otherwise."""
    _check_method_3d(method)
    red = None
    if method != "words" and free_orientation is False:
        red = spatial_planar.planar_reduction(system)
    if red is None:
        if method == "analytic":
            raise ControlSetError(
                f"method='analytic' on a spatial system needs a Dubins or Reeds–Shepp car "
                f"moving in parallel planes; {system.name!r} does not move in parallel planes"
            )
        return spatial_search.shortest_path_3d(
            system, start, goal, free_orientation=free_orientation, max_length=max_length,
            **options,
        )  # fmt: skip
    t0 = time.perf_counter()
    query = spatial_search.spatial_query(
        system, start, goal, max_length=max_length, options=options
    )
    st, gl, opts = query.start, query.goal, query.options
    unused = sorted(k for k in options if k != "certify_tol")
    if unused:
        raise DomainError(
            f"option(s) {', '.join(unused)} belong to the spatial word search, but "
            f"{system.name!r} moves in parallel planes and is solved by the planar search; "
            "pass method='words' to run the word search"
        )
    g2 = red.planar_goal(st, gl)
    if g2 is None:
        raise UnreachableGoalError(
            f"system {system.name!r} moves the body in parallel planes (every rotation axis "
            f"along the body axis n, every velocity perpendicular to it), so it reaches only "
            f"poses in the start's plane with n unchanged; {red.off_plane(st, gl)}"
        )
    tol = float(opts["certify_tol"])
    by_name = dict(zip(system.names, system.controls, strict=True))
    try:
        p2 = shortest_path(
            red.planar, (0.0, 0.0, 0.0), g2, method=method, max_length=max_length,
            certify_tol=tol,
        )  # fmt: skip
    except NoMinimizerError as e:
        rp = e.relaxed_path  # type: ignore[attr-defined]
        lifted = [by_name.get(c.name) or red.lift(c) for c in rp.system.controls]
        relaxed = System(tuple(lifted), name=f"relaxed {system.name}")
        rel_by = dict(zip(relaxed.names, relaxed.controls, strict=True))
        err = NoMinimizerError(
            f"{system.name!r} moves the body in parallel planes; in the start's plane "
            f"(planar coordinates of the start frame): {e}"
        )
        err.infimum = e.infimum  # type: ignore[attr-defined]
        err.relaxed_path = Path(  # type: ignore[attr-defined]
            relaxed, st, [(rel_by[n], float(t)) for n, t in zip(rp.names, rp.durations, strict=True)],
            meta={**rp.meta, "plane_normal": red.normal.tolist()},
        )  # fmt: skip
        raise err from None
    segs = [(by_name[n], float(t)) for n, t in zip(p2.names, p2.durations, strict=True)]
    meta = {
        **p2.meta,
        "method": "planar",
        "planar_method": p2.meta.get("method"),
        "plane_normal": red.normal.tolist(),
        "lie_dimension": 3,
        "free_orientation": False,
    }
    meta.pop("certificate", None)
    path = Path(system, st, segs, meta=meta)
    path._meta["seconds"] = time.perf_counter() - t0
    return spatial_search._finish(path, tol)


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
