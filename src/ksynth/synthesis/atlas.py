"""Atlases: the synthesis over a whole ``(θ, y, x)`` grid of starts, on dask, stored as zarr.

Goal at the origin with heading 0 (references §0.1). Names:

* :func:`atlas` (also ``ksynth.atlas``) — any planar system, computed chunk by chunk on a
  dask.distributed cluster, an ``xarray.Dataset`` in the layout of
  :mod:`ksynth.synthesis.io`; with ``store=`` written to a zarr store as it goes and
  resumable. This module, ``ksynth.synthesis.atlas``, is callable as that function.
* :func:`open_atlas` — a stored atlas, opened lazily (dask-backed).
* :func:`closed_form_atlas` → :class:`Atlas` — the earlier in-memory path for the closed
  forms only (one process, numpy arrays, no multipliers): the quickest for small grids.

Chunks. A chunk is a block of ``(cθ, cy, cx)`` nodes and is the unit of work, of storage
(every variable's zarr chunk is the block) and of resumption. Closed forms (Dubins,
Reeds–Shepp up to frame, radius and speed) are computed in compiled batches per block with
the very functions :func:`~ksynth.synthesis.synthesis` uses, so each node equals the
slice's map bit for bit. Other systems are solved by continuation
(:func:`~ksynth.synthesis.continuation.continuation_labels`, as ``synthesis`` does), one
whole slice per block: continuation needs the slice's neighbours, so ``cy``/``cx`` must
cover the grid; slices are not seeded from each other.

Resumption: see :mod:`ksynth.synthesis._atlas_store` (a marker per complete block, written
after its data and linked into place atomically). Running the same call (same system,
θ, extent, resolution, chunks and ksynth version) on the same store computes only the
blocks without a marker; a store of another request is refused.

The pieces: :mod:`ksynth.synthesis.atlas_plan` (chunks checked, the request, the store's
layout and its finalization) and :mod:`ksynth.synthesis.atlas_dask` (:func:`local_cluster`,
the client, the progress line); this module re-exports their names.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import DomainError, ShapeError
from . import _atlas_store as _st
from .atlas_dask import MALLOC_TRIM as MALLOC_TRIM
from .atlas_dask import _client, _Progress
from .atlas_dask import local_cluster as local_cluster
from .atlas_plan import CHUNK_NODES as CHUNK_NODES
from .atlas_plan import _chunks as _chunks
from .atlas_plan import _encoding as _encoding
from .atlas_plan import _finalize, _plan, _prepare, _template
from .atlas_plan import _request as _request
from .map import (
    BASE_BYTES,
    CONVENTION,
    DEFAULT_MAX_MEMORY,
    _bytes_per_cell,
    _check_memory,
    _grid,
    _resolution,
)
from .oracle import ClosedForm

Array = NDArray[np.float64]

__all__ = ["Atlas", "AtlasInterruptedError", "atlas", "closed_form_atlas", "open_atlas"]

#: Bytes per node of an atlas held in memory (``store=None``) besides ``W`` bytes of
#: ``tied`` and 8 per segment slot: six float64 variables, int16 word, int8 status.
ATLAS_BYTES_PER_NODE = 6 * 8 + 2 + 1


class AtlasInterruptedError(RuntimeError):
    """The cluster went away before every chunk was computed; run the same call again."""


# -- the in-memory closed-form path ------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Atlas:
    """Optimal words and lengths on a ``(θ, y, x)`` grid of starts (goal at the origin).

    Attributes
    ----------
    system : System
    theta : ndarray, shape (nθ,)
    y : ndarray, shape (ny,)
    x : ndarray, shape (nx,)
    words : tuple of str
    word : ndarray of int8, shape (nθ, ny, nx)
        Representative optimal word (index into ``words``).
    length : ndarray, shape (nθ, ny, nx)
    ties : ndarray of bool, shape (nθ, ny, nx, W)
        Which words reach the optimum within the closed form's own tie tolerance (the
        closed-form module's, not the synthesis map's: see :func:`atlas` for the latter).
    """

    system: System
    theta: Array = field(repr=False)
    y: Array = field(repr=False)
    x: Array = field(repr=False)
    words: tuple[str, ...] = field(repr=False)
    word: NDArray[np.int8] = field(repr=False)
    length: Array = field(repr=False)
    ties: NDArray[np.bool_] = field(repr=False)

    @property
    def convention(self) -> str:
        return CONVENTION

    def __repr__(self) -> str:
        return (
            f"Atlas({self.system.name}, grid {len(self.theta)}×{len(self.y)}×{len(self.x)} "
            f"(θ, y, x); {CONVENTION})"
        )


def closed_form_atlas(
    system: System,
    theta: ArrayLike,
    *,
    extent: Sequence[float] = (-4.0, 4.0, -4.0, 4.0),
    resolution: int | Sequence[int] = 101,
    max_memory: float = DEFAULT_MAX_MEMORY,
) -> Atlas:
    """Exact optimal words and lengths for every start of a ``(θ, y, x)`` grid, in memory.

    Parameters
    ----------
    system : System
        Up to scale the Dubins or Reeds–Shepp car.
    theta : array_like, shape (nθ,)
        Start headings of the slices (radians).
    extent : (xmin, xmax, ymin, ymax)
    resolution : int or (nx, ny)
        Grid nodes per axis (ints >= 2).
    max_memory : float
        Limit (bytes) on the estimated peak memory, checked before anything is allocated:
        ``(128 + 2 W)`` bytes per start (``W`` words) plus
        :data:`~ksynth.synthesis.map.BASE_BYTES`; measured peak resident growth 119 bytes
        per start for Dubins, 177 for Reeds–Shepp (8 slices of 401² and 801²). Default
        4 GiB.

    Returns
    -------
    Atlas

    Raises
    ------
    NonFiniteError, ShapeError, DomainError
        For bad ``theta``, ``extent`` or ``resolution`` (see :func:`~ksynth.synthesis.synthesis`).
    ControlSetError
        If ``system`` is not, up to scale, the Dubins or Reeds–Shepp car.
    SynthesisTooLargeError
        If the estimate exceeds ``max_memory``.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import systems
    >>> from ksynth.synthesis.atlas import closed_form_atlas
    >>> a = closed_form_atlas(systems.dubins(), np.linspace(-np.pi, np.pi, 8, endpoint=False),
    ...                       resolution=21)
    >>> a.length.shape, a.words[a.word[4, 10, 0]]      # θ = 0, start (-4, 0): straight ahead
    ((8, 21, 21), 'LSL')
    """
    th = _validate.finite(theta, "theta")
    th = np.atleast_1d(th)
    if th.ndim != 1:
        raise ShapeError(f"theta must be 1-D, got shape {th.shape}")
    oracle = ClosedForm.for_system(system)
    nx, ny = _resolution(resolution)
    cells = len(th) * nx * ny
    need = int(_bytes_per_cell(system) * cells) + BASE_BYTES
    _check_memory(need, cells, system, resolution, max_memory, f" × {len(th)} slices")
    x, y = _grid(extent, resolution)
    tt, yy, xx = np.meshgrid(th, y, x, indexing="ij")
    sp = oracle.module.shortest(np.stack([xx, yy, tt], axis=-1), np.zeros(3), oracle.radius)
    return Atlas(system, th, y, x, oracle.words, sp.word, sp.length, sp.ties)


# -- the chunked atlas on dask -----------------------------------------------------------


def _run(client: Any, fn: Any, args: list[tuple[Any, ...]], progress: _Progress) -> Iterator[Any]:
    """Submit ``fn(*a)`` for each ``a``; yield the results as they complete."""
    from distributed import as_completed

    futures = [client.submit(fn, *a, pure=False) for a in args]
    try:
        for f in as_completed(futures):
            out = f.result()
            progress.step()
            yield out
    except Exception as exc:
        from distributed.client import FutureCancelledError

        lost = (FutureCancelledError, OSError, TimeoutError)
        if (
            isinstance(exc, lost)
            or "cancel" in type(exc).__name__.lower()
            or client.status != "running"
        ):
            raise AtlasInterruptedError(
                f"the dask cluster went away after {progress.done} of {progress.total} "
                f"chunks: {type(exc).__name__}: {exc}"
            ) from exc
        raise
    finally:
        for f in futures:
            f.release()


def atlas(
    system: System,
    theta: ArrayLike,
    *,
    extent: Sequence[float] = (-4.0, 4.0, -4.0, 4.0),
    resolution: int | Sequence[int] = 101,
    chunks: int | Sequence[int] | dict[str, int] | None = None,
    client: Any = None,
    store: str | os.PathLike[str] | None = None,
    progress: bool = True,
    workers: int | None = None,
    max_memory: float = DEFAULT_MAX_MEMORY,
) -> Any:
    """The synthesis of ``system`` over a ``(θ, y, x)`` grid of starts, as an xarray Dataset.

    Goal at the origin with heading 0; the start ``(x, y, θ)`` varies (references §0.1).
    Every node gets the optimal length, the representative word, its tie set and the
    multipliers ``(k1, k2, c)``, exactly as :func:`~ksynth.synthesis.synthesis` gives them
    on each slice (see the module docstring); the layout is that of
    :mod:`ksynth.synthesis.io`.

    Parameters
    ----------
    system : System
        Any planar system: closed forms (Dubins, Reeds–Shepp up to frame, radius, speed)
        are computed directly, others by continuation one slice per chunk.
    theta : array_like, shape (nθ,)
        Start headings of the slices (radians, distinct).
    extent : (xmin, xmax, ymin, ymax)
    resolution : int or (nx, ny)
        Grid nodes per axis (ints >= 2).
    chunks : int, (cθ, cy, cx) or dict, optional
        Nodes per chunk (an int: slices per chunk). Default: closed forms ``(cθ, 256, 256)``
        with about :data:`CHUNK_NODES` nodes a chunk; continuation ``(1, ny, nx)``.
    client : distributed.Client or str, optional
        The cluster to compute on (a client, or a scheduler address ``"tcp://HOST:PORT"``;
        its workers must import ksynth and reach ``store``). Default: a
        ``LocalCluster`` of ``workers`` processes on this machine, closed on return.
    store : path, optional
        A zarr store (directory) to write chunk by chunk; running the same call again on
        it resumes (only chunks without a completion marker are computed). The return
        value is then the store opened lazily. Without a store the atlas is gathered into
        memory (guarded by ``max_memory``) and returned as dask-backed arrays.
    progress : bool
        Report progress on stderr: chunks done of all, elapsed time and an ETA; the count
        only grows (a resumed run starts at the chunks already stored).
    workers : int, optional
        Worker processes of the default LocalCluster (default: the CPU count).
    max_memory : float
        Limit (bytes) on an in-memory atlas (``store=None``): ``51 + W + 8 K`` bytes per
        node (``W`` words, ``K`` segment slots; ``W`` taken as 64 by continuation).

    Returns
    -------
    xarray.Dataset
        Dask-backed, on ``(theta, y, x)`` (and ``word``, ``slot``).

    Raises
    ------
    DimensionMismatchError
        If ``system`` is not planar.
    NonFiniteError, ShapeError, DomainError
        For bad ``theta``, ``extent``, ``resolution`` or ``chunks``, or a store that holds
        another atlas.
    SynthesisTooLargeError
        If an in-memory atlas would exceed ``max_memory``.
    AtlasInterruptedError
        If the cluster goes away (the stored chunks are kept: run the call again).

    Examples
    --------
    >>> import numpy as np, ksynth
    >>> ds = ksynth.atlas(ksynth.systems.dubins(), [0.0, 1.0], resolution=21,
    ...                   workers=1, progress=False)
    >>> ds["length"].dims, str(ds["word"][int(ds["optimal_word"][0, 10, 0])].values)
    (('theta', 'y', 'x'), 'LSL')
    """
    plan = _plan(system, theta, extent, resolution, chunks)
    blocks = plan.blocks()
    label = f"atlas {system.name}"
    if store is None:
        w = len(plan.words) if plan.words is not None else 64
        nodes = int(np.prod(plan.shape))
        need = nodes * (ATLAS_BYTES_PER_NODE + w + 8 * plan.slots) + BASE_BYTES
        _check_memory(need, nodes, system, resolution, max_memory, f" × {len(plan.theta)} slices")
        with _client(client, workers) as c:
            bar = _Progress(len(blocks), 0, progress, label)
            results = list(_run(c, _st.compute_block, [(plan, b) for b in blocks], bar))
        return _assemble(plan, blocks, results)
    path = FsPath(store)
    _prepare(path, plan)
    have = _st.done_blocks(path)
    todo = [b for b in blocks if _st.block_id(b) not in have]
    if progress and not todo:
        print(f"{label}: all {len(blocks)} chunks already in {str(path)!r}", file=sys.stderr)
    if todo:
        with _client(client, workers) as c:
            bar = _Progress(len(blocks), len(blocks) - len(todo), progress, label)
            for _ in _run(c, _st.run_block, [(str(path), plan, b) for b in todo], bar):
                pass
    _finalize(path, plan)
    return open_atlas(path)


def _assemble(plan: _st.Plan, blocks: list[tuple[int, int, int]], results: list[Any]) -> Any:
    """The in-memory atlas from the blocks' arrays (any order)."""
    by_id = {tuple(r["block"]): r for r in results}
    words = plan.words
    if words is None:
        words = tuple(sorted({w for r in results for w in r["words"]}))
    ds = _template(plan, words)
    arrays = {k: np.empty(v.shape, v.dtype) for k, v in ds.data_vars.items()}
    for b in blocks:
        r = by_id[b]
        reg = plan.region(b)
        word, tied = r["word"], r["tied"]
        if plan.words is None:
            word, tied = _st.remap_words(r["words"], word, tied, words)
        for k in _st.CELL_VARS:
            arrays[k][reg] = r[k]
        arrays["segments"][reg] = r["segments"]
        arrays["optimal_word"][reg] = word
        arrays["tied"][reg] = tied
    out = ds.copy(data={k: arrays[k] for k in ds.data_vars})
    return out.chunk(dict(zip(("theta", "y", "x"), plan.chunks, strict=True)))


def open_atlas(store: str | os.PathLike[str], *, partial: bool = False) -> Any:
    """A stored atlas as a lazy, dask-backed ``xarray.Dataset``.

    Parameters
    ----------
    store : path
        A zarr store written by :func:`atlas` (or by ``SynthesisMap.to_zarr``).
    partial : bool
        Open an unfinished store too (its missing chunks read as zeros / NaN).

    Raises
    ------
    DomainError
        If the store is unfinished (and not ``partial``): run :func:`atlas` again on it.
    """
    import xarray as xr

    path = FsPath(store)
    meta = _st.meta_dir(path)
    if (meta / "layout.json").exists() and not partial:
        req = json.loads((meta / "layout.json").read_text())
        n = math.prod(math.ceil(a / b) for a, b in zip(
            (len(req["theta"]), req["y"][2], req["x"][2]), req["chunks"], strict=True))  # fmt: skip
        got = len(_st.done_blocks(path))
        if got < n:
            raise DomainError(
                f"atlas store {str(path)!r} is unfinished ({got} of {n} chunks): run the same "
                "ksynth.atlas call (or `ksynth atlas` command) again to complete it"
            )
        if not req["closed_form"] and not (meta / "final").exists():
            raise DomainError(f"atlas store {str(path)!r} is not finalized: run atlas again")
    return xr.open_zarr(path, consolidated=(path / ".zmetadata").exists())


class _CallableModule(type(sys)):  # type: ignore[misc]
    """This module, callable as :func:`atlas` (as ``ksynth.synthesis`` calls as synthesis)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return atlas(*args, **kwargs)


def _callable_module() -> None:
    import inspect

    me = sys.modules[__name__]
    me.__class__ = _CallableModule
    me.__signature__ = inspect.signature(atlas)  # type: ignore[attr-defined]


_callable_module()
