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

The pieces: :mod:`ksynth.spatial_system` (:func:`lie_dimension`, :func:`kernel_arrays`,
:func:`length_unit`, :func:`relaxed_pairs`, :func:`relaxed_system`),
:mod:`ksynth.spatial_words` (:func:`without_segment`, :func:`drop_short_segments`),
:mod:`ksynth.spatial_front` (:func:`spatial_query`, :class:`SpatialQuery`,
:class:`WordSearch`, :data:`DEFAULTS`), :mod:`ksynth.spatial_exact` (translations only, one
control) and :mod:`ksynth.spatial_relaxed` (the relaxed check for chattering); this module
keeps :func:`shortest_path_3d` and re-exports their names.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import spatial_front
from .controls import System
from .errors import SearchFailedError
from .path import Path
from .spatial_exact import _finish, _single_control, _translations_only
from .spatial_front import WORD_BUDGET as WORD_BUDGET
from .spatial_front import SpatialQuery as SpatialQuery
from .spatial_front import WordSearch as WordSearch
from .spatial_front import _as_pose as _as_pose
from .spatial_front import _check_options as _check_options
from .spatial_front import _default_segments as _default_segments
from .spatial_front import spatial_query
from .spatial_relaxed import _chatters, _relaxed_check
from .spatial_relaxed import _relaxed_seeds as _relaxed_seeds
from .spatial_system import _bracket as _bracket
from .spatial_system import kernel_arrays as kernel_arrays
from .spatial_system import length_unit as length_unit
from .spatial_system import lie_dimension as lie_dimension
from .spatial_system import relaxed_pairs
from .spatial_system import relaxed_system as relaxed_system
from .spatial_words import drop_short_segments as drop_short_segments
from .spatial_words import without_segment as without_segment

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

#: Options of the spatial search (``shortest_path(..., **options)``): the very dict of
#: :mod:`ksynth.spatial_front`, which checks options against it.
DEFAULTS: dict[str, Any] = spatial_front.DEFAULTS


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
