"""Control synthesis of a spatial system on a plane of start positions, by continuation.

The start orientation is fixed and the start position varies over a plane through the
goal (``plane="xz"``: ``(x, 0, z)`` in the goal's frame). Each node's optimum is carried
to its grid neighbours by Newton on the word's square Lagrange system in ``(t, μ)``
(references §3.2, §6.2; the same kernels as :func:`ksynth.shortest_path`), every solved
neighbour's word is tried at every node and the shortest that passes the maximum
condition wins; where none does, the word is lengthened where the condition fails, and
a full search runs only where that fails too.

Chattering: the continuation runs on :func:`ksynth.spatial_search.relaxed_system`, so a
node whose shortest relaxed path turns about a meeting point of two axes (a relaxed
control) is marked ``no_minimizer`` with that time as its ``infimum``.

What it misses: a word that no neighbour carries and that appears inside the slice (a
region born away from the seeds) is found only where the carried words all fail the
maximum condition.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _kernels, _validate
from ..controls import System
from ..errors import DimensionMismatchError, DomainError, NoMinimizerError, UnreachableGoalError
from ..geometry import se3
from ..path import Path
from ..solve import shortest_path
from ..spatial_planar import planar_reduction
from ..spatial_search import (
    drop_short_segments,
    kernel_arrays,
    length_unit,
    relaxed_system,
    shortest_path_3d,
    without_segment,
)
from .map import STATUS

__all__ = ["PLANES", "SpatialSlice", "spatial_synthesis"]

Array = NDArray[np.float64]

#: The planes through the goal a slice can take, as the goal-frame axes they span.
PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


@dataclass(frozen=True)
class SpatialSlice:
    """The control synthesis of a spatial system on a plane of start positions.

    Attributes
    ----------
    system : System
    plane : str
        ``"xy"``, ``"xz"`` or ``"yz"``: the goal-frame axes spanned by the grid.
    orientation : ndarray, shape (3, 3)
        The start orientation (goal frame) at every node.
    free_orientation : bool
        Whether only the goal position counts.
    x, y : ndarray, shape (nx,), (ny,)
        Grid coordinates along the plane's first and second axis; arrays over the grid
        have shape ``(ny, nx)``.
    words : tuple of str
        The word table (words of the relaxed system; a relaxed control is named ``a+b``).
    word : ndarray of int16, shape (ny, nx)
        Index into ``words`` (-1 where unsolved).
    length : ndarray, shape (ny, nx)
        Shortest time where ``status`` is ``ok``, inf elsewhere.
    infimum : ndarray, shape (ny, nx)
        ``length`` where ``ok``; the relaxed time where ``no_minimizer``; NaN elsewhere.
    status : ndarray of int8, shape (ny, nx)
        Index into :data:`ksynth.synthesis.STATUS`.
    durations : ndarray, shape (ny, nx, K)
        Segment durations of ``word`` (zero padded).
    mu : ndarray, shape (ny, nx, 6)
        The multiplier ``(k, J)`` (``H = 1``) in the goal frame, lengths in the system's
        length unit ``ℓ``; ``J = 0`` with a free orientation.
    searches : int
        Nodes where a full search ran.
    """

    system: System
    plane: str
    orientation: Array = field(repr=False)
    free_orientation: bool
    x: Array = field(repr=False)
    y: Array = field(repr=False)
    words: tuple[str, ...] = field(repr=False)
    word: NDArray[np.int16] = field(repr=False)
    length: Array = field(repr=False)
    infimum: Array = field(repr=False)
    status: NDArray[np.int8] = field(repr=False)
    durations: Array = field(repr=False)
    mu: Array = field(repr=False)
    searches: int = 0

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` (needs xarray); see :mod:`ksynth.synthesis.spatial_io`."""
        from .spatial_io import to_xarray

        return to_xarray(self)

    def write(self, path: str) -> None:
        """Write the slice to a zarr store (``.zarr``) or a netCDF file (needs xarray);
        :func:`ksynth.synthesis.spatial_io.read` reads it back."""
        from .spatial_io import write

        write(self, path)

    def start(self, j: int, i: int) -> Array:
        """The start pose (goal frame, 4×4) of node ``(j, i)``."""
        a, b = PLANES[self.plane]
        q = np.eye(4)
        q[:3, :3] = self.orientation
        q[a, 3] = self.x[i]
        q[b, 3] = self.y[j]
        return q

    def path(self, j: int, i: int) -> Path:
        """The (relaxed, where ``no_minimizer``) path of node ``(j, i)``, goal at the
        identity."""
        w = int(self.word[j, i])
        if w < 0:
            raise DomainError(f"node ({j}, {i}) has no path (status {STATUS[self.status[j, i]]})")
        relaxed = relaxed_system(self.system)
        names = self.words[w].split()
        segs = [(relaxed[nm], float(t)) for nm, t in zip(names, self.durations[j, i], strict=False)]
        return Path(relaxed, self.start(j, i), segs)

    def labels(self) -> dict[str, NDArray[np.bool_]]:
        """Node masks by word."""
        return {w: self.word == k for k, w in enumerate(self.words) if (self.word == k).any()}

    def plot(self, ax: Any = None) -> Any:
        """Regions coloured by word (cells), ``no_minimizer`` cells hatched, goal marked
        (:func:`ksynth.synthesis.plotting.plot_spatial_slice`)."""
        from .plotting import plot_spatial_slice

        return plot_spatial_slice(self, ax)


def _grid(extent: Sequence[float], resolution: int | Sequence[int]) -> tuple[Array, Array]:
    ext = _validate.finite(extent, "extent")
    if ext.shape != (4,) or not (ext[0] < ext[1] and ext[2] < ext[3]):
        raise DomainError(f"extent must be (amin, amax, bmin, bmax) with min < max, got {extent!r}")
    res: tuple[Any, ...] = (
        (resolution, resolution) if np.ndim(resolution) == 0 else tuple(resolution)  # type: ignore[arg-type]
    )
    if len(res) != 2 or any(
        isinstance(r, bool) or not isinstance(r, int | np.integer) or r < 2 for r in res
    ):
        raise DomainError(f"resolution must be an int >= 2 or a pair of them, got {resolution!r}")
    return np.linspace(ext[0], ext[1], int(res[0])), np.linspace(ext[2], ext[3], int(res[1]))


def spatial_synthesis(
    system: System,
    *,
    plane: str = "xz",
    extent: Sequence[float] = (-3.0, 3.0, -3.0, 3.0),
    resolution: int | Sequence[int] = 41,
    orientation: ArrayLike = (0.0, 0.0, 0.0),
    free_orientation: bool = False,
    seeds_per_axis: int = 3,
    verify: str = "all",
    progress: Callable[[float, str], None] | None = None,
    **options: Any,
) -> SpatialSlice:
    """The synthesis of a spatial system on a plane of start positions through the goal.

    Parameters
    ----------
    system : System
        A spatial system.
    plane : {"xz", "xy", "yz"}
        The goal-frame plane of start positions.
    extent : (amin, amax, bmin, bmax)
        Range along the plane's first and second axis (length units of the system).
    resolution : int or (na, nb)
        Nodes per axis (>= 2).
    orientation : array_like, shape (3,) or (3, 3)
        The start orientation: ``(roll, pitch, yaw)`` (intrinsic z-y'-x'', radians, as
        :func:`ksynth.se3.pose`) or a rotation matrix.
    free_orientation : bool
        Reach the goal position with any orientation.
    seeds_per_axis : int
        Full searches on a ``seeds_per_axis²`` lattice of nodes start the continuation.
    verify : {"all", "boundary"}
        ``"all"``: a full search at every node as well (each node's answer is the shorter
        of the search's and the continued words'; as complete as
        :func:`ksynth.shortest_path` there, and as slow). ``"boundary"``: full searches on
        lattices up to half the grid and at the nodes beside every change of word, until a
        round finds nothing better; much faster, but a region whose nodes are all reached
        by a longer word that stays an extremal, and that no verified node falls in, keeps
        the wrong word (measured: the airplane's corners at 5²).
    progress : callable, optional
        ``progress(fraction, message)``.
    **options
        Options of the full searches (:func:`ksynth.shortest_path`).

    Returns
    -------
    SpatialSlice
    """
    if not isinstance(system, System) or system.dim != 3:
        raise DimensionMismatchError("spatial_synthesis needs a spatial (3-D) system")
    if plane not in PLANES:
        raise DomainError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    if verify not in ("all", "boundary"):
        raise DomainError(f"verify must be 'all' or 'boundary', got {verify!r}")
    verify_mode = verify
    x, y = _grid(extent, resolution)
    o = _validate.finite(orientation, "orientation")
    if o.shape == (3,):
        R = se3.pose(0, 0, 0, *o)[:3, :3]
    elif o.shape == (3, 3) and np.abs(o.T @ o - np.eye(3)).max() < 1e-9 and np.linalg.det(o) > 0:
        R = o
    else:
        raise DomainError("orientation must be (roll, pitch, yaw) or a (3, 3) rotation")
    free = bool(free_orientation)
    report = progress or (lambda f, m: None)
    K = _kernels.load("spatial")
    relaxed = relaxed_system(system)
    m_real = len(system.controls)
    # a set that moves in parallel planes: full searches by its planar reduction (exact;
    # the word search's own options, if given, keep the word search)
    planar = planar_reduction(system) if not free and not options else None
    ell = length_unit(system)
    V, W, rate, ax, cen, _opp = kernel_arrays(relaxed, ell)
    a, b = PLANES[plane]
    ny, nx = len(y), len(x)
    MAXN = int(K.MAXN)
    word_of: dict[tuple[int, ...], int] = {}
    word = np.full((ny, nx), -1, np.int16)
    length = np.full((ny, nx), np.inf)
    infimum = np.full((ny, nx), np.nan)
    status = np.full((ny, nx), STATUS.index("not_found"), np.int8)
    durs = np.zeros((ny, nx, MAXN))
    mus = np.zeros((ny, nx, 6))
    sol: dict[tuple[int, int], tuple[NDArray[np.int64], int, Array, Array]] = {}
    out = np.zeros(3)
    searches = 0
    searched = np.zeros((ny, nx), bool)

    def start_of(j: int, i: int) -> tuple[Array, Array]:
        p = np.zeros(3)
        p[a] = x[i] / ell
        p[b] = y[j] / ell
        return np.ascontiguousarray(R), p

    def simplest(
        j: int, i: int, w: NDArray[np.int64], n: int, t: Array, mu: Array
    ) -> tuple[NDArray[np.int64], int, Array, Array]:
        """The word with its short segments dropped wherever the shorter word ties (to
        1e-10) and still passes the maximum condition: one label for one path (a planar
        set in 3-D has families of tied longer words)."""
        R0, p0 = start_of(j, i)
        w, n, t, mu, _ = drop_short_segments(
            (V, W, rate, ax, cen), R0, p0, free, (w, n, t, mu), float(t[:n].sum()),
            lambda Lv, L: Lv > L * (1 + 1e-10) + 1e-15, out,
        )  # fmt: skip
        return w, n, t, mu

    def record(j: int, i: int, w: NDArray[np.int64], n: int, t: Array, mu: Array) -> None:
        w, n, t, mu = simplest(j, i, w, n, t, mu)
        w2, t2, mu2 = w.copy(), t.copy(), mu.copy()
        n2 = K.tidy(w2, n, t2, rate)  # no slivers, no whole turns: a clean label
        if n2 != n:
            R0, p0 = start_of(j, i)
            if K.lagrange(w2, n2, t2[:n2], mu2, R0, p0, V, W, rate, ax, cen, free, 30) < 1e-9:
                w, n, t, mu = w2, n2, t2, mu2
        key = tuple(int(v) for v in w[:n])
        if key not in word_of:
            word_of[key] = len(word_of)
        L = float(t[:n].sum())
        sol[(j, i)] = (w.copy(), n, t.copy(), mu.copy())
        word[j, i] = word_of[key]
        durs[j, i] = 0.0
        durs[j, i, :n] = t[:n]
        mus[j, i] = mu
        relaxed_used = any(v >= m_real and t[k] > 1e-9 for k, v in enumerate(key))
        infimum[j, i] = L
        if relaxed_used:
            status[j, i] = STATUS.index("no_minimizer")
        else:
            status[j, i] = STATUS.index("ok")
            length[j, i] = L

    def full_search(j: int, i: int) -> bool:
        nonlocal searches
        searches += 1
        searched[j, i] = True
        q = np.eye(4)
        q[:3, :3] = R
        q[a, 3], q[b, 3] = x[i], y[j]
        try:
            p = None
            if planar is not None:  # moves in parallel planes: the planar search, exact
                try:
                    p = shortest_path(system, q, np.eye(4))
                except NoMinimizerError:
                    pass  # its relaxed controls are planar averages: the word search below
            if p is None:
                p = shortest_path_3d(system, q, np.eye(4), free_orientation=free, **options)
        except NoMinimizerError as e:
            p = e.relaxed_path  # type: ignore[attr-defined]
        except UnreachableGoalError:
            status[j, i] = STATUS.index("unreachable")
            infimum[j, i] = np.inf
            return False
        w = np.zeros(MAXN, np.int64)
        t = np.zeros(MAXN)
        n = len(p.segments)
        for k, (c, d) in enumerate(p.segments):
            w[k] = relaxed.index(c.name)
            t[k] = d
        R0, p0 = start_of(j, i)
        mu = np.zeros(6)
        L = K.solve_word(w, n, t[:n], mu, R0, p0, V, W, rate, ax, cen, free)
        if not np.isfinite(L):
            return False
        record(j, i, w, n, t, mu)
        return True

    def continue_to(j: int, i: int) -> bool:
        R0, p0 = start_of(j, i)

        def _continued(
            w0: NDArray[np.int64], n0: int, t0: Array, mu0: Array
        ) -> tuple[float, NDArray[np.int64], int, Array, Array, float] | None:
            """Newton from a neighbour's word, durations and multiplier; whole turns and
            slivers dropped; ``(length, word, n, t, μ, max-condition violation)``."""
            w = w0.copy()
            t = t0.copy()
            mu = mu0.copy()
            g = K.lagrange(w, n0, t[:n0], mu, R0, p0, V, W, rate, ax, cen, free, 30)
            if not g < 1e-9:
                return None
            n1 = K.tidy(w, n0, t, rate)
            if n1 != n0:
                g = K.lagrange(w, n1, t[:n1], mu, R0, p0, V, W, rate, ax, cen, free, 30)
                if not g < 1e-9:
                    return None
            v = K.violation(w, n1, t, mu, R0, p0, V, W, rate, ax, cen, free, out)
            return float(t[:n1].sum()), w, n1, t, mu, float(v)

        best: tuple[float, NDArray[np.int64], int, Array, Array] | None = None
        fallback = None
        for dj, di in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            nb = sol.get((j + dj, i + di))
            if nb is None:
                continue
            w_nb, n_nb, t_nb, mu_nb = nb
            # the neighbour's word, and the same without each of its short segments (a
            # segment that vanishes on the way is where the word changes)
            variants = [(w_nb, n_nb, t_nb)]
            total = float(t_nb[:n_nb].sum())
            for drop in range(n_nb):
                if t_nb[drop] < 0.05 * total and n_nb > 1:
                    variants.append(without_segment(w_nb, n_nb, t_nb, drop, rate))
            for w0, n0, t0 in variants:
                cand = _continued(w0, n0, t0, mu_nb)
                if cand is None:
                    continue
                L, w, n0, t, mu, v = cand
                if v <= 1e-7:
                    key = tuple(int(x_) for x_ in w[:n0])
                    # ties (1e-10 relative) go to the first word in table order
                    if (
                        best is None
                        or L < best[0] * (1 - 1e-10)
                        or (
                            L <= best[0] * (1 + 1e-10)
                            and key < tuple(int(x_) for x_ in best[1][: best[2]])
                        )
                    ):
                        best = (L, w, n0, t, mu)
                elif fallback is None or L < fallback[0]:
                    fallback = (L, w, n0, t)
        if best is None and fallback is not None:
            sn = np.array([fallback[2]], np.int64)
            r = K.refine(R0, p0, V, W, rate, ax, cen, free, sn, fallback[1][None, :],
                         fallback[3][None, :])  # fmt: skip
            if np.isfinite(r[0][0]):
                n = int(r[1][0])
                w, t, mu = r[2][0].copy(), r[3][0].copy(), r[4][0].copy()
                if K.violation(w, n, t, mu, R0, p0, V, W, rate, ax, cen, free, out) <= 1e-7:
                    best = (float(r[0][0]), w, n, t, mu)
        if best is None:
            return False
        record(j, i, best[1], best[2], best[3], best[4])
        return True

    # full searches on a coarse lattice of nodes, then breadth first from all of them
    queue: deque[tuple[int, int]] = deque()
    seen = np.zeros((ny, nx), bool)
    ks = max(int(seeds_per_axis), 1)
    for j0 in sorted({round(v) for v in np.linspace(0, ny - 1, ks + 2)[1:-1]}):
        for i0 in sorted({round(v) for v in np.linspace(0, nx - 1, ks + 2)[1:-1]}):
            seen[j0, i0] = True
            if full_search(j0, i0):
                queue.append((j0, i0))
    report(0.2, "seeds")
    done = int(seen.sum())
    while queue:
        j, i = queue.popleft()
        for dj, di in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            jj, ii = j + dj, i + di
            if not (0 <= jj < ny and 0 <= ii < nx) or seen[jj, ii]:
                continue
            seen[jj, ii] = True
            done += 1
            if continue_to(jj, ii) or full_search(jj, ii):
                queue.append((jj, ii))
            if done % max(1, (nx * ny) // 10) == 0:
                report(0.2 + 0.4 * done / (nx * ny), "continuation")

    def sweeps() -> None:
        # alternating in direction, until no node improves: every node tries its
        # neighbours' current words, so a shorter word spreads across the region it wins
        for sweep in range(2 * (nx + ny)):
            changed = 0
            order = [(j, i) for j in range(ny) for i in range(nx)]
            if sweep % 2:
                order.reverse()
            for j, i in order:
                if (j, i) not in sol:
                    continue
                before = infimum[j, i]
                keep = sol[(j, i)]
                if continue_to(j, i):
                    if infimum[j, i] < before * (1 - 1e-12) - 1e-15:
                        changed += 1
                    else:
                        record(j, i, *keep)
            if not changed:
                break

    sweeps()

    # verification: full searches on finer and finer lattices; a node the search beats
    # seeds its word, which the sweeps then spread; stop when a lattice finds nothing
    def boundary() -> list[tuple[int, int]]:
        """Unsearched nodes next to a change of word: where a carried word is least sure."""
        out_: list[tuple[int, int]] = []
        for j in range(ny):
            for i in range(nx):
                if searched[j, i]:
                    continue
                for dj, di in ((0, 1), (0, -1), (1, 0), (-1, 0)):
                    jj, ii = j + dj, i + di
                    if 0 <= jj < ny and 0 <= ii < nx and word[jj, ii] != word[j, i]:
                        out_.append((j, i))
                        break
        return out_

    def verify_nodes(nodes: list[tuple[int, int]]) -> int:
        """Full searches at ``nodes``; returns how many beat the carried word."""
        improved = 0
        for j0, i0 in nodes:
            if searched[j0, i0]:
                continue
            before = infimum[j0, i0]
            keep = sol.get((j0, i0))
            if full_search(j0, i0):
                if not before <= infimum[j0, i0] * (1 + 1e-9):
                    improved += 1
                elif keep is not None:
                    record(j0, i0, *keep)
        return improved

    # verification: full searches on finer lattices (up to half the grid); a node the
    # search beats seeds its word, which the sweeps spread; then rounds on the nodes beside
    # every change of word, until a round finds nothing
    if verify_mode == "all":
        verify_nodes([(j, i) for j in range(ny) for i in range(nx)])
        sweeps()
    k = ks
    while verify_mode == "boundary" and 2 * k + 1 <= max(nx, ny) // 2:
        k = 2 * k + 1
        lat = [(round(u), round(v)) for u in np.linspace(0, ny - 1, k)
               for v in np.linspace(0, nx - 1, k)]  # fmt: skip
        improved = verify_nodes(lat)
        report(0.7, f"verified on a {k}² lattice: {improved} improved")
        if not improved:
            break
        sweeps()
    for _round in range(max(nx, ny) if verify_mode == "boundary" else 0):
        nodes = boundary()
        if not nodes:
            break
        improved = verify_nodes(nodes)
        report(0.9, f"searched {len(nodes)} boundary nodes: {improved} improved")
        if not improved:
            break
        sweeps()
    report(1.0, "done")
    words = tuple(" ".join(relaxed.names[v] for v in key) for key in word_of)
    return SpatialSlice(
        system=system,
        plane=plane,
        orientation=R,
        free_orientation=free,
        x=x,
        y=y,
        words=words,
        word=word,
        length=length,
        infimum=infimum,
        status=status,
        durations=durs,
        mu=mus,
        searches=searches,
    )
