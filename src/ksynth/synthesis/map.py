"""Control synthesis on an orientation slice: :func:`synthesis` and :class:`SynthesisMap`.

Convention (references §0.1, §5.1; the seed paper; Bui et al. 1994; Souères & Laumond
1996): the **goal is the origin with heading 0**, the start heading θ is fixed, and the
start position ``(x, y)`` varies over a grid. A cell's label is the optimal word from that
start, or the *tie class* (set of words) reaching the optimum within
:data:`~ksynth.tolerances.MAP_TIE_TOL`.

Cells without a shortest path. For a system that is not controllable (rotations about a
single centre) some starts cannot reach the goal; for a chattering system (the Dubins car
with only ``L`` and ``R``) the shortest time from some starts is an infimum that no path
attains. Such cells have ``length`` ``inf``, ``word`` -1 and the empty tie class; their
reason is ``SynthesisMap.status`` (codes :data:`STATUS`) and the infimum, where known,
``SynthesisMap.infimum``. :func:`synthesis` warns (:class:`IncompleteSynthesisWarning`)
once per map when any cell is not ``ok``.

The pieces: :mod:`ksynth.synthesis.synthesis_map` (the :class:`SynthesisMap` record, its
convention and :data:`STATUS`) and :mod:`ksynth.synthesis.grid` (the grid's arguments and
its memory bound); this module computes a slice and re-exports their names.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import System
from ..errors import ControlSetError, DimensionMismatchError, DomainError
from ..tolerances import MAP_TIE_TOL
from . import curves as _curves
from .grid import _MIN_TURN as _MIN_TURN
from .grid import BASE_BYTES as BASE_BYTES
from .grid import CHUNK_CELLS, DEFAULT_MAX_MEMORY, _grid, _theta
from .grid import CONTINUATION_BYTES_PER_CELL as CONTINUATION_BYTES_PER_CELL
from .grid import SynthesisTooLargeError as SynthesisTooLargeError
from .grid import _bytes_per_cell as _bytes_per_cell
from .grid import _check_memory as _check_memory
from .grid import _resolution as _resolution
from .grid import estimate_memory as estimate_memory
from .oracle import ClosedForm, Oracle, multipliers
from .regions import Region, mask_polygons
from .synthesis_map import CONVENTION as CONVENTION
from .synthesis_map import STATUS, Array, SynthesisMap

__all__ = [
    "CONVENTION",
    "DEFAULT_MAX_MEMORY",
    "STATUS",
    "IncompleteSynthesisWarning",
    "SynthesisMap",
    "SynthesisTooLargeError",
    "estimate_memory",
    "synthesis",
]


class IncompleteSynthesisWarning(UserWarning):
    """A synthesis map has cells without a shortest path (see :data:`STATUS`)."""


def synthesis(
    system: System,
    theta: float | None = None,
    *,
    extent: Sequence[float] = (-4.0, 4.0, -4.0, 4.0),
    resolution: int | Sequence[int] = 201,
    progress: Callable[[float, str], None] | None = None,
    curves: bool = True,
    trace: bool = True,
    max_memory: float = DEFAULT_MAX_MEMORY,
    plane: str = "xz",
    orientation: Any = (0.0, 0.0, 0.0),
    free_orientation: bool = False,
) -> SynthesisMap:
    """The control synthesis of ``system`` on the slice of start heading ``theta``.

    Goal at the origin with heading 0; the start ``(x, y, theta)`` varies over the grid
    (references §0.1, §5.1).

    Parameters
    ----------
    system : System
        A planar system that is, up to frame, radius and speed, the Dubins or Reeds–Shepp
        car (detected from the twists by :func:`ksynth.solve.closed_form_of`): the map is
        computed from the exact closed forms.
    theta : float
        Start heading (radians).
    extent : (xmin, xmax, ymin, ymax)
    resolution : int or (nx, ny)
        Grid nodes per axis (ints >= 2).
    progress : callable, optional
        ``progress(fraction, message)`` is called as the stages finish.
    curves : bool
        Locate and type the switching curves (default True).
    trace : bool
        Trace cut curves by predictor–corrector between their grid crossings.
    max_memory : float
        Limit (bytes) on the estimated peak memory, checked before anything is allocated
        (:func:`estimate_memory`); default :data:`DEFAULT_MAX_MEMORY` (4 GiB).
    plane, orientation, free_orientation
        Spatial systems only (no ``theta``): the plane of start positions through the goal,
        the start orientation and whether only the goal position counts; the result is a
        :class:`ksynth.synthesis.spatial.SpatialSlice` computed by
        :func:`ksynth.synthesis.spatial.spatial_synthesis` (continuation and verifying
        searches).

    Returns
    -------
    SynthesisMap

    Raises
    ------
    DimensionMismatchError
        If ``system`` is not a planar system.
    NonFiniteError, ShapeError, DomainError
        For a non-finite or non-scalar ``theta``; an ``extent`` that is not four finite
        numbers with ``xmin < xmax`` and ``ymin < ymax``; a ``resolution`` that is not an
        int >= 2 or a pair of them; a ``max_memory`` that is not positive.
    SynthesisTooLargeError
        (a ``DomainError``) If the estimated memory exceeds ``max_memory``.

    Examples
    --------
    >>> from ksynth import synthesis, systems
    >>> m = synthesis(systems.dubins(), 0.0, extent=(-4, 4, -4, 4), resolution=41)
    >>> sorted(r.name for r in m.regions if r.area > 2)   # the 2-D regions; the rest lie on curves
    ['LRL=RLR', 'LSL=RSR', 'LSR', 'RSL']
    >>> sorted({c.kind for c in m.curves})
    ['cut', 'degenerate', 'jump']
    """
    if isinstance(system, System) and system.dim == 3:
        from .spatial import spatial_synthesis

        if theta is not None:
            raise DimensionMismatchError(
                f"a heading theta slices planar systems; {system.name!r} is spatial: its "
                "slice is a plane of start positions (plane=, orientation=, no theta)"
            )
        return spatial_synthesis(  # type: ignore[return-value]
            system, plane=plane, extent=extent, resolution=resolution,
            orientation=orientation, free_orientation=free_orientation, progress=progress,
        )  # fmt: skip
    if theta is None:
        raise DomainError("theta (the start heading of the slice) is required for a planar system")
    if not isinstance(system, System) or system.dim != 2:
        raise DimensionMismatchError(
            f"synthesis maps orientation slices of planar systems; got {getattr(system, 'name', system)!r}"
        )
    th = _theta(theta)
    x, y = _grid(extent, resolution, system, max_memory)
    report = progress or (lambda f, m: None)
    oracle: Oracle
    closed: ClosedForm | None
    try:
        closed = ClosedForm.for_system(system)
    except ControlSetError:
        closed = None
    if closed is not None:
        oracle = closed
        word, best, rep_segs, tied, mu = _closed_form_cells(closed, th, x, y)
        report(0.3, "word lengths")
        tie, class_masks = _tie_classes(tied)
        del tied
        status = np.zeros(best.shape, dtype=np.int8)  # every start reaches the goal
        infimum = best
    else:
        from .continuation import ContinuationOracle, continuation_labels

        xx, yy = np.meshgrid(x, y)
        solved = continuation_labels(system, th, x, y, progress=report)
        oracle = ContinuationOracle(system, th, x, y, solved)
        word = solved.word.astype(np.int16)
        best = solved.length
        rep_segs = solved.dur
        tied = np.zeros((*best.shape, len(oracle.words)), dtype=bool)
        for j in range(len(y)):
            for i in range(len(x)):
                tied[j, i, list(solved.ties[j][i])] = True
        tie, class_masks = _tie_classes(tied)
        mu = _world_multipliers(solved.mu, xx, yy, th)
        status, infimum = solved.status, solved.infimum
    tie_classes = tuple(frozenset(np.array(oracle.words)[m].tolist()) for m in class_masks)
    report(0.5, "multipliers")

    dx, dy = x[1] - x[0], y[1] - y[0]
    regions = tuple(
        Region(lab, tie == j, mask_polygons(tie == j, x, y), float((tie == j).sum() * dx * dy))
        for j, lab in enumerate(tie_classes)
    )
    curve_list: list[_curves.SwitchingCurve] = []
    unresolved = 0
    if curves:
        curve_list, unresolved = _find_curves(
            oracle, th, x, y, tie, class_masks, tie_classes, trace
        )
    report(1.0, "curves")
    if np.any(status != 0):
        counts = {STATUS[int(c)]: int((status == c).sum()) for c in np.unique(status) if c}
        warnings.warn(
            f"synthesis of {system.name!r} at θ={th:g}: {int((status != 0).sum())} of "
            f"{status.size} cells have no shortest path ({counts}); their length is inf, see "
            "SynthesisMap.status and SynthesisMap.infimum",
            IncompleteSynthesisWarning,
            stacklevel=2,
        )
    return SynthesisMap(
        system=system,
        theta=th,
        x=x,
        y=y,
        words=oracle.words,
        word=word,
        length=best,
        segments=rep_segs,
        tie=tie,
        tie_classes=tie_classes,
        k=mu[..., :2],
        c=mu[..., 2],
        regions=regions,
        curves=tuple(curve_list),
        unresolved=unresolved,
        status=status,
        infimum=infimum,
    )


def _closed_form_cells(
    closed: ClosedForm,
    theta: float,
    x: Array,
    y: Array,
    out: tuple[NDArray[Any], ...] | None = None,
) -> tuple[NDArray[np.int16], Array, Array, NDArray[np.bool_], Array]:
    """Per-cell representative word, length, segments, tie mask and multipliers.

    One compiled pass over the slice (``ksynth._kernels.synthesis.dubins_cells`` or
    ``reeds_shepp_cells``): each cell's word lengths are computed and reduced at once, so
    only the reduced arrays are held: ``word (ny, nx)``, ``length (ny, nx)``, ``segments
    (ny, nx, K)``, ``tied (ny, nx, W)`` and ``mu (ny, nx, 3)`` (a view of ``(3, ny, nx)``).
    The same bits as :func:`_closed_form_cells_batched`, the route through the all-word
    arrays, which also names the error of a start out of the representable range.

    ``out``: C-contiguous ``(word, length, segments, tied, k1, k2, c)`` to write into
    (the last three ``(ny, nx)``); then the returned ``mu`` is ``None``.
    """
    from .._closed_form import _headings_reduced

    ny, nx, nw = len(y), len(x), len(closed.words)
    table = closed.slot_table
    k = table.shape[1]
    mu = None
    res: tuple[NDArray[Any], ...]
    if out is None:
        mu = np.empty((3, ny, nx))
        res = (np.empty((ny, nx), dtype=np.int16), np.empty((ny, nx)), np.empty((ny, nx, k)),
               np.empty((ny, nx, nw), dtype=bool), mu[0], mu[1], mu[2])  # fmt: skip
    else:
        res = out
    n = ny * nx
    flat = []
    for a, shape in zip(res, ((n,), (n,), (n, k), (n, nw), (n,), (n,), (n,)), strict=True):
        if not a.flags.c_contiguous:
            raise ValueError("_closed_form_cells: out arrays must be C-contiguous")
        flat.append(a.reshape(shape))
    st = np.empty((ny, nx, 3))
    st[..., 0] = x
    st[..., 1] = y[:, None]
    st[..., 2] = theta
    world = st.reshape(n, 3)
    ref = _headings_reduced(np.require(closed._reference(world), np.float64, ("C", "W")))
    kern = load("synthesis")
    cells = kern.reeds_shepp_cells if closed.gear else kern.dubins_cells
    bad = cells(ref, world, float(closed.radius), float(closed.speed), table,
                closed.system.twists, MAP_TIE_TOL, *flat)  # fmt: skip
    if bad:  # raises the batch route's error (a start out of the representable range)
        w, b, s, t, m = _closed_form_cells_batched(closed, theta, x, y)
        for a, v in zip(res, (w, b, s, t, m[..., 0], m[..., 1], m[..., 2]), strict=True):
            a[...] = v
    if out is not None:
        return res[0], res[1], res[2], res[3], None  # type: ignore[return-value]
    assert mu is not None
    return res[0], res[1], res[2], res[3], np.moveaxis(mu, 0, -1)


def _closed_form_cells_batched(
    closed: ClosedForm, theta: float, x: Array, y: Array
) -> tuple[NDArray[np.int16], Array, Array, NDArray[np.bool_], Array]:
    """:func:`_closed_form_cells` through the all-word arrays of
    ``ClosedForm.lengths_segments`` and ``closed_form_cells``, over blocks of rows
    (:data:`CHUNK_CELLS` cells): the earlier route, kept as the reference of the tests."""
    ny, nx, nw = len(y), len(x), len(closed.words)
    table = closed.slot_table
    word = np.empty((ny, nx), dtype=np.int16)
    best = np.empty((ny, nx))
    tied = np.empty((ny, nx, nw), dtype=bool)
    mu = np.empty((ny, nx, 3))
    rep_segs = np.empty((ny, nx, table.shape[1]))
    cells = load("synthesis").closed_form_cells
    rows = max(1, CHUNK_CELLS // nx)
    for j0 in range(0, ny, rows):
        j1 = min(ny, j0 + rows)
        n = (j1 - j0) * nx
        st = np.empty((j1 - j0, nx, 3))
        st[..., 0] = x
        st[..., 1] = y[j0:j1, None]
        st[..., 2] = theta
        lens, segs = closed.lengths_segments(st)  # (r, nx, W), (r, nx, W, K)
        cells(st.reshape(n, 3), lens.reshape(n, nw), segs.reshape(n, nw, -1), table,
              closed.system.twists, MAP_TIE_TOL, word[j0:j1].reshape(n), best[j0:j1].reshape(n),
              rep_segs[j0:j1].reshape(n, -1), tied[j0:j1].reshape(n, nw),
              mu[j0:j1].reshape(n, 3))  # fmt: skip
    return word, best, rep_segs, tied, mu


def _tie_classes(tied: NDArray[np.bool_]) -> tuple[NDArray[np.int32], list[NDArray[np.bool_]]]:
    """Tie-class index per node and the word mask of each class, from ``tied (ny, nx, W)``."""
    w = tied.shape[-1]
    if w <= 64:  # pack each node's tie set into one integer, a word at a time
        bits = np.zeros(tied.shape[:-1], dtype=np.uint64)
        for b in range(w):
            bits |= tied[..., b].astype(np.uint64) << np.uint64(b)
        codes, inverse = np.unique(bits, return_inverse=True)
        masks = [((int(cd) >> np.arange(w)) & 1).astype(bool) for cd in codes]
    else:
        classes, inverse = np.unique(tied.reshape(-1, w), axis=0, return_inverse=True)
        masks = [c.astype(bool) for c in classes]
    return inverse.reshape(tied.shape[:-1]).astype(np.int32), masks


def _world_multipliers(mu_id: Array, xx: Array, yy: Array, theta: float) -> Array:
    """Multipliers of paths from the starts ``(x, y, θ)`` given in their start frames.

    ``k_world = R(θ) k``; ``λ3`` at the start is the start-frame ``c``, and
    ``λ3 = k × p + c`` (references §2.1), so ``c_world = c - k_world × p``.
    """
    ct, st = np.cos(theta), np.sin(theta)
    k1 = ct * mu_id[..., 0] - st * mu_id[..., 1]
    k2 = st * mu_id[..., 0] + ct * mu_id[..., 1]
    c = mu_id[..., 2] - (k1 * yy - k2 * xx)
    return np.stack([k1, k2, c], axis=-1)


def _slice_functions(oracle: Oracle, theta: float) -> tuple[_curves.Lengths, _curves.WordK]:
    """Word lengths and word multipliers ``k`` at start positions ``(n, 2)`` on the slice."""

    def starts(p: Array) -> Array:
        return np.concatenate([p, np.full((len(p), 1), theta)], axis=1)

    def lengths(p: Array) -> Array:
        return oracle.lengths(starts(p))

    def word_k(p: Array, w: NDArray[np.intp]) -> Array:
        st = starts(p)
        _, segs = oracle.lengths_segments(st)
        idx, dur = oracle.slots(w, segs[np.arange(len(p)), w])
        mu, _ = multipliers(oracle.system, st, idx, dur)
        return mu[:, :2]

    return lengths, word_k


def _find_curves(
    oracle: Oracle,
    theta: float,
    x: Array,
    y: Array,
    tie: NDArray[np.int32],
    class_masks: list[NDArray[np.bool_]],
    tie_classes: tuple[frozenset[str], ...],
    trace: bool,
) -> tuple[list[_curves.SwitchingCurve], int]:
    codes = np.array(
        [sum(1 << int(w) for w in np.flatnonzero(m)) for m in class_masks], dtype=np.uint64
    )
    labels = _curves.boundary_labels(tie.astype(np.intp), codes)
    cr = _curves.locate(oracle.lengths_segments, theta, x, y, labels, class_masks, oracle.same_path)
    cr = _curves.refine_degenerate(
        cr, oracle.lengths_segments, theta, oracle.segment_root, oracle.slot_count
    )
    unresolved = int((cr.kind < 0).sum())
    out: list[_curves.SwitchingCurve] = []
    words = np.array(oracle.words)

    def label(bits: np.uint64) -> frozenset[str]:
        return frozenset(words[(int(bits) >> np.arange(len(words))) & 1 == 1].tolist())

    lengths, word_k = _slice_functions(oracle, theta)
    for chain in _curves.chains(cr):
        i0 = int(chain[0])
        kind = _curves.KINDS[int(cr.kind[i0])]
        sides = (label(cr.side_a[i0]), label(cr.side_b[i0]))
        pts = cr.points[chain]
        traced = False
        normals = None
        if kind == "cut":
            wa, wb = int(cr.word_a[i0]), int(cr.word_b[i0])
            if trace:
                pts, mask = _curves.densify_cut(lengths, word_k, pts, wa, wb)
                traced = bool(mask.any())
            n = len(pts)
            normals = _curves.robust_cut_normal(
                lengths, word_k, pts, np.full(n, wa, dtype=np.intp), np.full(n, wb, dtype=np.intp)
            )
        tang, known = _curves.curve_tangents(kind, pts, normals)
        out.append(_curves.SwitchingCurve(kind, sides, pts, tang, traced, known))
    return out, unresolved
