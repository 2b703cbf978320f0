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
"""

from __future__ import annotations

import math
import os
import pathlib
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from .._kernels import load
from ..controls import System
from ..errors import (
    ControlSetError,
    DimensionMismatchError,
    DomainError,
    NoMinimizerError,
    NonFiniteError,
    OutOfRangeError,
    ShapeError,
    UnreachableGoalError,
)
from ..path import Path
from ..tolerances import MAP_TIE_TOL
from . import curves as _curves
from .oracle import ClosedForm, Oracle, multipliers
from .regions import Region, mask_polygons

Array = NDArray[np.float64]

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

CONVENTION = "goal at the origin with heading 0; start (x, y, θ) varies"

#: Names of the per-cell codes of :attr:`SynthesisMap.status`:
#:
#: 0 ``"ok"``
#:     a shortest path exists and the cell holds it;
#: 1 ``"unreachable"``
#:     no path of the system reaches the goal from the cell's start
#:     (:class:`~ksynth.errors.UnreachableGoalError`); ``infimum`` is ``inf``;
#: 2 ``"no_minimizer"``
#:     the shortest time is an infimum that no path attains (chattering,
#:     :class:`~ksynth.errors.NoMinimizerError`); ``infimum`` holds it;
#: 3 ``"not_found"``
#:     the search found no certified path within its bounds
#:     (:class:`~ksynth.solve.SearchFailedError`), or the reason is not recorded;
#:     ``infimum`` is NaN (unknown).
STATUS = ("ok", "unreachable", "no_minimizer", "not_found")


class IncompleteSynthesisWarning(UserWarning):
    """A synthesis map has cells without a shortest path (see :data:`STATUS`)."""


@dataclass(frozen=True, eq=False)
class SynthesisMap:
    """The control synthesis of a system on one orientation slice.

    Attributes
    ----------
    system : System
    theta : float
        Start heading of the slice (radians); the goal is ``(0, 0, 0)``.
    x : ndarray, shape (nx,)
    y : ndarray, shape (ny,)
        Grid of start positions; arrays over the grid have shape ``(ny, nx)``.
    words : tuple of str
        The word table; ``word`` indexes it.
    word : ndarray of int16, shape (ny, nx)
        The representative optimal word of each node (the first tied word in table order).
    length : ndarray, shape (ny, nx)
        Optimal length (time) from each start to the goal.
    segments : ndarray, shape (ny, nx, K)
        Signed segment lengths of the representative word.
    tie : ndarray of int32, shape (ny, nx)
        Index into ``tie_classes``.
    tie_classes : tuple of frozenset of str
        The distinct labels: sets of words within the tie tolerance.
    k : ndarray, shape (ny, nx, 2)
    c : ndarray, shape (ny, nx)
        PMP multipliers ``(k1, k2, c)`` of the representative path (``H = 1``; with the
        goal at the origin, ``c`` is also the Lagrange ``c``). NaN where the multiplier is
        not unique (fewer than three active segments).
    regions : tuple of Region
        One per tie class.
    curves : tuple of SwitchingCurve
    unresolved : int
        Grid edges whose change of label could not be resolved into one boundary (two
        boundaries inside one cell); their points are not in ``curves``.
    status : ndarray of int8, shape (ny, nx)
        Why a cell has, or has not, a shortest path: an index into :data:`STATUS`
        (0 ``ok``, 1 ``unreachable``, 2 ``no_minimizer``, 3 ``not_found``). Cells that are
        not ``ok`` have ``length`` inf, ``word`` -1 and the empty tie class. Default (a
        map built without it): ``ok`` where ``length`` is finite, ``not_found`` elsewhere.
    infimum : ndarray, shape (ny, nx)
        The infimum of the time to the goal (time units) where known: ``length`` where
        ``ok``, ``inf`` where ``unreachable``, the chattering infimum where
        ``no_minimizer``, NaN where ``not_found``. Default: ``length`` where ``ok``, NaN
        elsewhere.
    """

    system: System
    theta: float
    x: Array = field(repr=False)
    y: Array = field(repr=False)
    words: tuple[str, ...] = field(repr=False)
    word: NDArray[np.int16] = field(repr=False)
    length: Array = field(repr=False)
    segments: Array = field(repr=False)
    tie: NDArray[np.int32] = field(repr=False)
    tie_classes: tuple[frozenset[str], ...] = field(repr=False)
    k: Array = field(repr=False)
    c: Array = field(repr=False)
    regions: tuple[Region, ...] = field(repr=False)
    curves: tuple[_curves.SwitchingCurve, ...] = field(repr=False)
    unresolved: int = 0
    status: NDArray[np.int8] = field(default_factory=lambda: np.zeros((0, 0), np.int8), repr=False)
    infimum: Array = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    def __post_init__(self) -> None:
        shape = np.shape(self.length)
        if np.shape(self.status) != shape:
            st = np.where(np.isfinite(self.length), 0, STATUS.index("not_found"))
            object.__setattr__(self, "status", st.astype(np.int8))
        else:
            object.__setattr__(self, "status", np.asarray(self.status, dtype=np.int8))
        if np.shape(self.infimum) != shape:
            inf = np.where(self.status == 0, self.length, np.nan)
            object.__setattr__(self, "infimum", inf)

    @property
    def ok(self) -> NDArray[np.bool_]:
        """``(ny, nx)`` bool: cells that hold a shortest path (``status == 0``)."""
        return np.asarray(self.status == 0)

    def status_counts(self) -> dict[str, int]:
        """Number of cells of each :data:`STATUS` name (names with no cell left out)."""
        codes, counts = np.unique(self.status, return_counts=True)
        return {STATUS[int(c)]: int(n) for c, n in zip(codes, counts, strict=True)}

    @property
    def convention(self) -> str:
        return CONVENTION

    @property
    def extent(self) -> tuple[float, float, float, float]:
        return (float(self.x[0]), float(self.x[-1]), float(self.y[0]), float(self.y[-1]))

    def label(self, j: int, i: int) -> frozenset[str]:
        """The tie class at node ``(j, i)`` (row ``j`` of ``y``, column ``i`` of ``x``)."""
        return self.tie_classes[int(self.tie[j, i])]

    def region(self, label: str | frozenset[str]) -> Region:
        """The region of a word (``"LSR"``) or tie class (``"LSL=RSR"`` or a frozenset)."""
        key = frozenset(label.split("=")) if isinstance(label, str) else frozenset(label)
        for r in self.regions:
            if r.label == key:
                return r
        raise KeyError(
            f"no region labelled {sorted(key)}; labels: {[r.name for r in self.regions]}"
        )

    def path(self, j: int, i: int) -> Path:
        """The optimal path from node ``(j, i)`` to the goal.

        Raises
        ------
        UnreachableGoalError
            If the cell's status is ``unreachable``.
        NoMinimizerError
            If it is ``no_minimizer`` (the message gives the infimum).
        SearchFailedError
            If it is ``not_found``.
        """
        start = np.array([self.x[i], self.y[j], self.theta])
        st = int(self.status[j, i])
        if st != 0:
            from ..solve import SearchFailedError

            err = {1: UnreachableGoalError, 2: NoMinimizerError}.get(st, SearchFailedError)
            raise err(
                f"no shortest path from start {start.tolist()} (node ({j}, {i})) to the goal: "
                f"status {STATUS[st]!r}, infimum {float(self.infimum[j, i])!r}"
            )
        w = int(self.word[j, i])
        try:
            oracle = ClosedForm.for_system(self.system)
        except ControlSetError:  # a map by continuation: words of control names
            from ..path import parse_word

            names = parse_word(self.system, self.words[w]) if self.words[w] != "∅" else ()
            segs = self.segments[j, i, : len(names)]
            return Path(
                self.system,
                start,
                [(n, float(t)) for n, t in zip(names, segs, strict=True) if t > 0],
            )
        return oracle.path(start, w, self.segments[j, i])

    def __repr__(self) -> str:
        kinds = {k: sum(c.kind == k for c in self.curves) for k in _curves.KINDS}
        cells = "" if self.ok.all() else f", cells {self.status_counts()}"
        return (
            f"SynthesisMap({self.system.name}, θ={self.theta:g}, grid {len(self.x)}×{len(self.y)}, "
            f"extent={self.extent}, {len(self.regions)} regions, curves {kinds}{cells}; "
            f"{CONVENTION})"
        )

    # -- drawing ----------------------------------------------------------------------
    def plot(
        self, ax: Any = None, *, legend: bool = True, curves: bool = True,
        vector: bool | None = None,
    ) -> Any:  # fmt: skip
        """Draw the regions coloured by label, the curves by kind, and the goal.

        Curves in the styles of :data:`ksynth.style.CURVE_STYLE`; regions as vector
        polygons bounded by the curves when shapely is installed (``vector=False``: the
        grid's labels as a raster). Returns the matplotlib Axes.
        """
        from .plotting import plot_map

        return plot_map(self, ax, legend=legend, curves=curves, vector=vector)

    def vector_regions(self) -> dict[frozenset[str], Any]:
        """The regions as shapely polygons bounded by the switching curves (needs shapely);
        see :func:`ksynth.synthesis.vector.vector_regions`."""
        from .vector import vector_regions

        return vector_regions(self)

    # -- data -------------------------------------------------------------------------
    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` (needs xarray); see :func:`ksynth.synthesis.io`."""
        from .io import to_xarray

        return to_xarray(self)

    def to_netcdf(self, path: str) -> None:
        """Write the map to a netCDF file (needs xarray + scipy or netCDF4)."""
        self.to_xarray().to_netcdf(path)

    def to_zarr(self, path: str) -> None:
        """Write the map to a zarr store (needs xarray + zarr)."""
        self.to_xarray().to_zarr(path, mode="w", consolidated=False)

    def to_html(self, path: str | os.PathLike[str], *, title: str | None = None) -> pathlib.Path:
        """Write an interactive, self-contained HTML page of this slice (needs plotly).

        See :func:`ksynth.view.to_html` (hover for word, length and multipliers; click a
        start for its optimal path). Returns the path written.
        """
        from ..view import to_html  # the viewer is a face above synthesis: imported on use

        return to_html(self, path, title=title)


#: Default of :func:`synthesis`'s ``max_memory``: 4 GiB.
DEFAULT_MAX_MEMORY = 4 * 2**30


class SynthesisTooLargeError(DomainError):
    """The grid asked of :func:`synthesis` would need more memory than ``max_memory``."""


def _resolution(resolution: Any) -> tuple[int, int]:
    """``(nx, ny)`` from an int or a pair of ints, each >= 2 (else a ksynth error)."""
    if isinstance(resolution, bool | np.bool_):
        raise DomainError(f"resolution must be an int >= 2 or (nx, ny), got {resolution!r}")
    try:
        res = np.atleast_1d(np.asarray(resolution))
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"resolution must be an int >= 2 or (nx, ny), got {resolution!r}") from exc
    if res.shape == (1,):
        res = np.array([res[0], res[0]])
    if res.shape != (2,):
        raise ShapeError(
            f"resolution must be an int >= 2 or a pair (nx, ny), got shape {res.shape}: "
            f"{resolution!r}"
        )
    if res.dtype.kind == "f" and not np.all(np.isfinite(res)):
        raise NonFiniteError(f"resolution must be finite, got {resolution!r}")
    if res.dtype.kind not in "iu" or any(isinstance(r, bool | np.bool_) for r in res.tolist()):
        raise DomainError(
            f"resolution must be an int >= 2 or (nx, ny) of ints, got {resolution!r} "
            f"(dtype {res.dtype})"
        )
    if np.any(res < 2):
        raise DomainError(f"resolution must be >= 2 nodes per axis, got {resolution!r}")
    return int(res[0]), int(res[1])


def _theta(theta: Any) -> float:
    th = _validate.finite(theta, "theta")
    if th.shape != ():
        raise ShapeError(f"theta must be one heading (a scalar, radians), got shape {th.shape}")
    turn = abs(math.remainder(float(th), 2 * math.pi))
    if 0.0 < turn < _MIN_TURN:
        # the node at the goal would be a turn in place by less than double precision
        # resolves in units of the radius (the closed forms refuse such a query)
        raise OutOfRangeError(
            f"theta = {float(th)!r} rad is within {_MIN_TURN:g} rad of a whole turn without "
            "being one: the start at the goal would turn in place by less than the closed "
            "forms resolve; round theta to 0"
        )
    return float(th)


#: The smallest heading change the closed forms resolve (their ``MIN_SCALE``, radians).
_MIN_TURN = 1e-150


def estimate_memory(system: System, resolution: int | Sequence[int]) -> int:
    """Peak memory (bytes) that :func:`synthesis` needs for ``system`` on this grid.

    Closed forms (``W`` words of at most ``K`` segments: Dubins 6 and 3, Reeds–Shepp 48
    and 5): ``(128 + 2 W)`` bytes per cell, plus the word-length temporaries of one block
    of :data:`CHUNK_CELLS` cells (``16 W (K + 1)`` bytes per cell of the block), plus
    :data:`BASE_BYTES`. Measured growth of the peak resident memory between 1001² and
    1601² grids (θ = 0, curves traced): 122 bytes per cell for Dubins, 159 for
    Reeds–Shepp (the estimate's 140 and 224 leave room for more tie classes, whose region
    masks take a byte per cell each), and a fixed part of about 53 MB for Reeds–Shepp.
    Maps by continuation: :data:`CONTINUATION_BYTES_PER_CELL` per cell (Python objects
    per node: tie sets, candidates; measured tracemalloc peak growth 680 bytes per cell
    for the differential drive between 17² and 33²).

    Parameters
    ----------
    system : System
    resolution : int or (nx, ny)

    Returns
    -------
    int
        Estimated peak bytes.
    """
    nx, ny = _resolution(resolution)
    try:
        closed = ClosedForm.for_system(system)
    except ControlSetError:
        return int(CONTINUATION_BYTES_PER_CELL * nx * ny) + BASE_BYTES
    w = len(closed.words)
    k = max(len(letters) for letters in closed.letters)
    block = min(CHUNK_CELLS, nx * ny) * 16 * w * (k + 1)
    return int(_bytes_per_cell(system) * nx * ny) + block + BASE_BYTES


#: Fixed part of :func:`estimate_memory` (curves, word tables, compiled kernels' buffers): bytes.
BASE_BYTES = 32 * 2**20
#: Bytes per cell of a map by continuation (see :func:`estimate_memory`).
CONTINUATION_BYTES_PER_CELL = 2048


def _bytes_per_cell(system: System) -> float:
    try:
        closed = ClosedForm.for_system(system)
    except ControlSetError:
        return CONTINUATION_BYTES_PER_CELL
    return 128.0 + 2.0 * len(closed.words)


def _check_memory(
    need: int, cells: int, system: System, resolution: Any, max_memory: float, what: str = ""
) -> None:
    """Raise :class:`SynthesisTooLargeError` if ``need`` bytes exceed ``max_memory``."""
    limit = _validate.positive(max_memory, "max_memory")
    if limit.shape != ():
        raise ShapeError(f"max_memory must be a scalar (bytes), got shape {limit.shape}")
    if need > float(limit):
        raise SynthesisTooLargeError(
            f"resolution {resolution!r}{what} ({cells:,} cells) needs about "
            f"{need / 2**30:.3g} GiB ({_bytes_per_cell(system):.0f} bytes per cell for "
            f"{system.name!r}), over the limit max_memory = {float(limit) / 2**30:.3g} GiB; "
            "lower resolution, or raise max_memory"
        )


def _grid(
    extent: Sequence[float],
    resolution: int | Sequence[int],
    system: System | None = None,
    max_memory: float = DEFAULT_MAX_MEMORY,
) -> tuple[Array, Array]:
    ext = _validate.finite(extent, "extent")
    if ext.shape != (4,):
        raise ShapeError(f"extent must be (xmin, xmax, ymin, ymax), got shape {ext.shape}")
    if not (ext[0] < ext[1] and ext[2] < ext[3]):
        raise DomainError(
            f"extent must have xmin < xmax and ymin < ymax, got {tuple(ext.tolist())}"
        )
    nx, ny = _resolution(resolution)
    if system is not None:
        _check_memory(estimate_memory(system, (nx, ny)), nx * ny, system, resolution, max_memory)
    dx, dy = (ext[1] - ext[0]) / (nx - 1), (ext[3] - ext[2]) / (ny - 1)
    if not (dx > 0 and dy > 0):  # an extent too narrow for the grid to have distinct nodes
        raise DomainError(
            f"extent {tuple(ext.tolist())} is too narrow for resolution {(nx, ny)}: nodes coincide"
        )
    return np.linspace(ext[0], ext[1], nx), np.linspace(ext[2], ext[3], ny)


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


#: Grid cells whose word lengths are evaluated at once (bounds the ``(cells, W, K)``
#: temporaries of the closed forms).
CHUNK_CELLS = 1 << 13


def _closed_form_cells(
    closed: ClosedForm, theta: float, x: Array, y: Array
) -> tuple[NDArray[np.int16], Array, Array, NDArray[np.bool_], Array]:
    """Per-cell representative word, length, segments, tie mask and multipliers.

    Evaluated over blocks of rows (:data:`CHUNK_CELLS` cells) so that only the reduced
    arrays are held for the whole grid: ``word (ny, nx)``, ``length (ny, nx)``,
    ``segments (ny, nx, K)``, ``tied (ny, nx, W)`` and ``mu (ny, nx, 3)``.
    """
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
