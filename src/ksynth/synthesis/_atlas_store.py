"""The work of one atlas chunk and its resumable zarr store (internal; runs on dask workers).

A chunk is a block ``(θ block, y block, x block)`` of the atlas grid; its zarr chunks are
exactly that block in every variable, so no two chunks share a stored zarr chunk and a
chunk's writes can be redone without touching another's. A chunk is *complete* when its
marker ``<store>/.ksynth/done/<id>.npz`` exists: the marker is written after all of the
chunk's data, to a temporary name first and then hard-linked into place (``os.link`` is
atomic and fails when the marker exists), so a killed worker leaves either no marker (the
chunk is computed again, its partial writes overwritten) or a complete one.

Systems without a closed form have no word table before they are solved: their chunks
(whole slices) store the word-independent variables in zarr and their local word table,
representative word and tie sets in the marker; :func:`finalize` maps them onto the sorted
union of the words once every chunk is complete.

Each chunk appends ``begin <id> <pid>`` and ``done <id> <pid>`` lines to
``<store>/.ksynth/log`` (``O_APPEND``), the record of who computed and wrote what.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..controls import System

Array = NDArray[np.float64]

#: Segment slots of a chunk by continuation (the continuation's ``kmax``).
CONTINUATION_SLOTS = 8
#: Variables on ``(theta, y, x)`` that every chunk writes, with their dtypes.
CELL_VARS: dict[str, str] = {
    "length": "f8",
    "k1": "f8",
    "k2": "f8",
    "c": "f8",
    "status": "i1",
    "infimum": "f8",
}
#: Variables whose last axis is a word or slot axis, or that index the word table.
WORD_VARS = ("optimal_word", "tied")
SLOT_VAR = "segments"


@dataclass(frozen=True)
class Plan:
    """What to compute: the system, the grid, the chunking and the word table if known.

    Attributes
    ----------
    system : System
    theta : ndarray, shape (nθ,)
        Start headings (radians).
    y, x : ndarray, shape (ny,), (nx,)
        Start positions (length units of the system).
    chunks : (cθ, cy, cx)
        Nodes per chunk along each axis.
    words : tuple of str, or None
        The closed form's word table; None for a system solved by continuation.
    slots : int
        Segment slots per node.
    """

    system: System
    theta: Array
    y: Array
    x: Array
    chunks: tuple[int, int, int]
    words: tuple[str, ...] | None
    slots: int

    @property
    def shape(self) -> tuple[int, int, int]:
        return (len(self.theta), len(self.y), len(self.x))

    @property
    def closed(self) -> bool:
        return self.words is not None

    def blocks(self) -> list[tuple[int, int, int]]:
        """Block indices ``(bθ, by, bx)`` of every chunk, in θ-major order."""
        n = [math.ceil(s / c) for s, c in zip(self.shape, self.chunks, strict=True)]
        return [(a, b, c) for a in range(n[0]) for b in range(n[1]) for c in range(n[2])]

    def region(self, block: tuple[int, int, int]) -> tuple[slice, slice, slice]:
        """The ``(θ, y, x)`` slices of a block."""
        out = []
        for b, c, s in zip(block, self.chunks, self.shape, strict=True):
            out.append(slice(b * c, min(s, (b + 1) * c)))
        return out[0], out[1], out[2]


def block_id(block: tuple[int, int, int]) -> str:
    """The name of a block's marker: ``t<bθ>.y<by>.x<bx>``."""
    return f"t{block[0]}.y{block[1]}.x{block[2]}"


def meta_dir(store: str | os.PathLike[str]) -> FsPath:
    return FsPath(store) / ".ksynth"


def marker(store: str | os.PathLike[str], block: tuple[int, int, int]) -> FsPath:
    return meta_dir(store) / "done" / f"{block_id(block)}.npz"


def done_blocks(store: str | os.PathLike[str]) -> set[str]:
    """Ids of the complete blocks of a store."""
    d = meta_dir(store) / "done"
    if not d.is_dir():
        return set()
    return {p.name[: -len(".npz")] for p in d.iterdir() if p.name.endswith(".npz")}


def _log(store: str | os.PathLike[str], line: str) -> None:
    fd = os.open(meta_dir(store) / "log", os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, (line + "\n").encode())
    finally:
        os.close(fd)


def _single_thread() -> None:
    """One numba and one blosc thread per dask worker thread: the cluster is the parallelism."""
    try:
        import numba

        numba.set_num_threads(1)
    except (ImportError, ValueError):  # pragma: no cover - numba is a dependency
        pass
    try:
        from numcodecs import blosc

        blosc.set_nthreads(1)
    except (ImportError, AttributeError):  # pragma: no cover - zarr brings numcodecs
        pass


def compute_block(plan: Plan, block: tuple[int, int, int]) -> dict[str, Any]:
    """The arrays of one block.

    Returns
    -------
    dict
        ``length``, ``k1``, ``k2``, ``c``, ``infimum`` (float64, shape ``(cθ, cy, cx)``),
        ``status`` (int8), ``segments`` (float64, ``(cθ, cy, cx, slots)``),
        ``word`` (int16, index into ``words``, -1 where no shortest path), ``tied``
        (bool, ``(cθ, cy, cx, len(words))``) and ``words`` (tuple of str: the plan's
        table for a closed form, the block's own table by continuation).
    """
    from .map import _closed_form_cells, _world_multipliers
    from .oracle import ClosedForm

    st, sy, sx = plan.region(block)
    theta, y, x = plan.theta[st], plan.y[sy], plan.x[sx]
    nt, ny, nx = len(theta), len(y), len(x)
    out: dict[str, Any] = {
        "length": np.empty((nt, ny, nx)),
        "k1": np.empty((nt, ny, nx)),
        "k2": np.empty((nt, ny, nx)),
        "c": np.empty((nt, ny, nx)),
        "infimum": np.empty((nt, ny, nx)),
        "status": np.zeros((nt, ny, nx), dtype=np.int8),
        "segments": np.zeros((nt, ny, nx, plan.slots)),
        "word": np.empty((nt, ny, nx), dtype=np.int16),
    }
    if plan.closed:
        closed = ClosedForm.for_system(plan.system)
        tied = np.empty((nt, ny, nx, len(closed.words)), dtype=bool)
        out["segments"] = np.empty((nt, ny, nx, plan.slots))  # every slot is written
        for q, th in enumerate(theta.tolist()):  # the kernel writes into the block's arrays
            _closed_form_cells(closed, th, x, y, out=(out["word"][q], out["length"][q],
                               out["segments"][q], tied[q], out["k1"][q], out["k2"][q],
                               out["c"][q]))  # fmt: skip
        out["infimum"] = out["length"]  # the same values (only written, never changed)
        out["tied"] = tied
        out["words"] = closed.words
        out["block"] = block
        return out
    import warnings

    from ..path import format_word
    from .continuation import continuation_labels
    from .map import IncompleteSynthesisWarning

    names: dict[str, int] = {}
    per_slice: list[tuple[NDArray[np.int16], list[list[set[int]]], list[str]]] = []
    xx, yy = np.meshgrid(x, y)
    for q, th in enumerate(theta.tolist()):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IncompleteSynthesisWarning)
            solved = continuation_labels(plan.system, th, x, y)
        table = [
            format_word(plan.system, [plan.system.names[u] for u in w]) or "∅" for w in solved.words
        ]
        for w in table:
            names.setdefault(w, len(names))
        mu = _world_multipliers(solved.mu, xx, yy, th)
        out["length"][q] = solved.length
        out["k1"][q], out["k2"][q], out["c"][q] = mu[..., 0], mu[..., 1], mu[..., 2]
        out["status"][q] = solved.status
        out["infimum"][q] = solved.infimum
        out["segments"][q] = solved.dur
        per_slice.append((solved.word.astype(np.int16), solved.ties, table))
    words = tuple(sorted(names))
    pos = {w: k for k, w in enumerate(words)}
    tied = np.zeros((nt, ny, nx, len(words)), dtype=bool)
    for q, (word, ties, table) in enumerate(per_slice):
        remap = np.array([pos[w] for w in table] + [-1], dtype=np.int16)  # -1 stays -1
        out["word"][q] = remap[word]
        for j in range(ny):
            for i in range(nx):
                for t in ties[j][i]:
                    tied[q, j, i, pos[table[t]]] = True
    out["tied"] = tied
    out["words"] = words
    out["block"] = block
    return out


def put(group: Any, name: str, region: tuple[slice, ...], value: NDArray[Any]) -> None:
    """Write ``value`` into ``region`` of the zarr array ``name`` of ``group``."""
    arr: Any = group[name]
    arr[region] = value


def put_chunk(store: str, name: str, region: tuple[slice, ...], value: NDArray[Any]) -> bool:
    """Write ``value``, exactly one zarr chunk of the array ``name``, as its chunk file.

    The bytes zarr writes for ``arr[region] = value`` (zarr format 2: the chunk padded
    with the fill value to the chunk shape where it crosses the array's end, C order, the
    array's compressor, no chunk file where every value is the fill value — zarr's
    ``write_empty_chunks=False``), without zarr's per-call machinery (3–4 times the CPU
    of the encoding itself for an atlas block). Returns False, having written nothing,
    where the array is not of that form (another format, filters, another order or
    dtype, a region that is not one chunk): the caller then writes through zarr.
    """
    import json

    d = FsPath(store) / name
    try:
        meta = json.loads((d / ".zarray").read_text())
    except (OSError, ValueError):
        return False
    sep = meta.get("dimension_separator", ".")
    if (meta.get("zarr_format") != 2 or meta.get("order") != "C" or meta.get("filters")
            or sep not in (".", "/") or np.dtype(meta["dtype"]) != value.dtype
            or len(meta["shape"]) != value.ndim):  # fmt: skip
        return False
    shape, chunks = meta["shape"], meta["chunks"]
    full = [slice(0, n) for n in shape[len(region) :]]
    key = []
    for sl, c, n, v in zip((*region, *full), chunks, shape, value.shape, strict=True):
        a, b = sl.indices(n)[:2]
        if a % c or b != min(n, a + c) or b - a != v:
            return False
        key.append(str(a // c))
    fill = meta.get("fill_value")
    if isinstance(fill, str):  # "NaN", "Infinity", "-Infinity"
        fill = float(fill)
    fill_v = np.array(0 if fill is None else fill, dtype=value.dtype)
    if tuple(value.shape) != tuple(chunks):  # an edge chunk: padded as zarr pads it
        chunk = np.full(chunks, fill_v, dtype=value.dtype)
        chunk[tuple(slice(0, v) for v in value.shape)] = value
    else:
        chunk = np.ascontiguousarray(value)
    path = d / sep.join(key)
    nan_fill = bool(fill_v != fill_v)
    first = chunk.reshape(-1)[:1]  # a chunk of data seldom starts with the fill value
    empty = bool(np.isnan(first).all() if nan_fill else (first == fill_v).all())
    if empty and bool(np.isnan(chunk).all() if nan_fill else (chunk == fill_v).all()):
        path.unlink(missing_ok=True)  # zarr keeps no chunk of fill values only
        return True
    comp = meta.get("compressor")
    if comp is None:
        data = chunk.tobytes()
    else:
        from numcodecs import get_codec

        data = bytes(get_codec(comp).encode(chunk))
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
    return True


def run_block(store: str, plan: Plan, block: tuple[int, int, int]) -> dict[str, Any]:
    """Compute one block and write it to ``store`` unless it is complete (on a worker).

    Returns ``{"id", "skipped", "seconds"}``.
    """
    import time

    import zarr

    cid = block_id(block)
    mk = marker(store, block)
    if mk.exists():
        return {"id": cid, "skipped": True, "seconds": 0.0}
    _single_thread()
    t0 = time.perf_counter()
    _log(store, f"begin {cid} {os.getpid()}")
    out = compute_block(plan, block)
    reg = plan.region(block)
    values = {name: out[name] for name in CELL_VARS}
    values[SLOT_VAR] = out["segments"]
    if plan.closed:
        values["optimal_word"] = out["word"]
        values["tied"] = out["tied"]
    g = None
    for name, value in values.items():
        if not put_chunk(store, name, reg, value):
            if g is None:
                g = zarr.open_group(str(store), mode="r+", zarr_format=2, use_consolidated=False)
            put(g, name, reg, value)
    extra: dict[str, Any] = {}
    if not plan.closed:
        # the word table is known once every slice is solved: keep the block's own
        extra = {"words": np.array(out["words"], dtype=str), "word": out["word"],
                 "tied": out["tied"]}  # fmt: skip
    tmp = mk.with_name(f".{mk.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        np.savez(f, **extra)
        f.flush()
        os.fsync(f.fileno())
    try:
        os.link(tmp, mk)  # atomic; fails if another run completed the block meanwhile
    except FileExistsError:
        _log(store, f"duplicate {cid} {os.getpid()}")
    else:
        _log(store, f"done {cid} {os.getpid()}")
    finally:
        os.unlink(tmp)
    return {"id": cid, "skipped": False, "seconds": time.perf_counter() - t0}


def block_words(store: str | os.PathLike[str], block: tuple[int, int, int]) -> dict[str, Any]:
    """The staged word table, representative word and tie sets of a continuation block."""
    with np.load(marker(store, block)) as z:
        return {"words": tuple(z["words"].tolist()), "word": z["word"], "tied": z["tied"]}


def remap_words(
    local: tuple[str, ...], word: NDArray[np.int16], tied: NDArray[np.bool_], words: tuple[str, ...]
) -> tuple[NDArray[np.int16], NDArray[np.bool_]]:
    """A block's ``word`` and ``tied`` on its own table ``local``, moved onto ``words``."""
    pos = {w: k for k, w in enumerate(words)}
    remap = np.array([pos[w] for w in local] + [-1], dtype=np.int16)
    out = np.zeros((*word.shape, len(words)), dtype=bool)
    if local:
        out[..., remap[:-1]] = tied
    return remap[word], out
