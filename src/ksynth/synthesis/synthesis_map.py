"""The record of one synthesis slice: :class:`SynthesisMap`, its convention and cell codes."""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import ControlSetError, DomainError, NoMinimizerError, UnreachableGoalError
from ..path import Path, parse_word
from . import curves as _curves
from .oracle import ClosedForm
from .regions import Region

Array = NDArray[np.float64]

__all__ = ["CONVENTION", "STATUS", "SynthesisMap"]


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
        oracle = self._oracle()
        if oracle is None:  # a map by continuation: words of control names
            names = parse_word(self.system, self.words[w]) if self.words[w] != "∅" else ()
            segs = self.segments[j, i, : len(names)]
            return Path(
                self.system,
                start,
                [(n, float(t)) for n, t in zip(names, segs, strict=True) if t > 0],
            )
        return oracle.path(start, w, self.segments[j, i])

    def control_at(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.str_]:
        """The feedback law of the slice: the control to run now from start ``(x, y, θ)``.

        The first control (of positive duration) of the optimal path from the nearest
        grid node, so it is exact inside a region (the first control is constant on a
        region of one word) and resolves a switching curve to the grid's spacing; for
        starts on a curve itself use :func:`ksynth.synthesis.classify` or
        :func:`ksynth.shortest_path`.

        Parameters
        ----------
        x, y : array_like
            Start positions (length units), broadcast together, inside :attr:`extent`
            (up to half a grid step).

        Returns
        -------
        ndarray of str, the broadcast shape of ``x`` and ``y``
            Control names (of :attr:`system`); ``""`` where the node has no shortest path
            (:attr:`status` not ``ok``) or its path is empty (the start is the goal).

        Raises
        ------
        NonFiniteError
            NaN or inf in ``x`` or ``y``.
        DomainError
            A start outside the grid (by more than half a step), naming ``x`` or ``y``.
        ShapeError
            ``x`` and ``y`` do not broadcast.

        Examples
        --------
        >>> import ksynth
        >>> from ksynth import systems
        >>> m = ksynth.synthesis(systems.dubins(), theta=0.0, extent=(-3, 3, -3, 3), resolution=61)
        >>> m.control_at(-2.0, 1.5).item(), m.path(m.y.searchsorted(1.5), m.x.searchsorted(-2.0)).names[0]
        ('R', 'R')
        >>> m.control_at([-2.0, 2.5], [1.5, 0.0]).tolist()
        ['R', 'L']
        """
        xs = _validate.finite(x, "x")
        ys = _validate.finite(y, "y")
        shape = _validate.broadcast(("x", xs, 0), ("y", ys, 0))
        i = _nearest(self.x, np.broadcast_to(xs, shape), "x")
        j = _nearest(self.y, np.broadcast_to(ys, shape), "y")
        w = self.word[j, i].astype(np.intp)
        segs = self.segments[j, i]
        ok = (self.status[j, i] == 0) & (w >= 0)
        oracle = self._oracle()
        moving = segs > 0 if oracle is None else segs != 0
        first = np.argmax(moving, axis=-1)
        ok &= moving.any(axis=-1)
        sign = np.take_along_axis(segs, first[..., None], axis=-1)[..., 0] > 0
        out = np.full(shape, "", dtype=object)
        keys = np.stack([np.where(ok, w, -1), first, sign], axis=-1).reshape(-1, 3)
        uniq, inv = np.unique(keys, axis=0, return_inverse=True)
        names = [
            ""
            if a < 0
            else parse_word(self.system, self.words[a])[b]
            if oracle is None  # a map by continuation: words of control names
            else self.system.names[oracle._user(oracle.letters[a][b], bool(c))]
            for a, b, c in uniq.tolist()
        ]
        out.reshape(-1)[:] = np.asarray(names, dtype=object)[inv.reshape(-1)]
        return out.astype(str)

    def _oracle(self) -> ClosedForm | None:
        """The closed form whose words (signed segments) the map holds, or ``None`` for a
        map by continuation (words of control names)."""
        try:
            return ClosedForm.for_system(self.system)
        except ControlSetError:
            return None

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


def _nearest(grid: Array, v: Array, name: str) -> NDArray[np.intp]:
    """Indices of the grid nodes nearest to ``v`` (a sorted 1-D grid), checked in range."""
    half = 0.5 * float(grid[1] - grid[0]) if len(grid) > 1 else 0.0
    if v.size and (v.min() < grid[0] - half or v.max() > grid[-1] + half):
        raise DomainError(
            f"{name} must lie on the map's grid [{float(grid[0]):g}, {float(grid[-1]):g}] "
            f"(to half a step), got values from {float(v.min()):g} to {float(v.max()):g}"
        )
    k = np.clip(np.searchsorted(grid, v), 1, max(len(grid) - 1, 1))
    lo = np.maximum(k - 1, 0)
    k = np.minimum(k, len(grid) - 1)
    return np.where(np.abs(v - grid[lo]) <= np.abs(grid[k] - v), lo, k).astype(np.intp)
