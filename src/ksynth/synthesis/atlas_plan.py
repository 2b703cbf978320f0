"""An atlas's plan and zarr store: chunks checked, the request recorded, the layout made."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Sequence
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate
from ..controls import System
from ..errors import ControlSetError, DimensionMismatchError, DomainError, ShapeError
from . import _atlas_store as _st
from .map import _grid, _theta
from .oracle import ClosedForm

#: Default number of nodes per chunk for the closed forms (about 0.15–0.3 s of work for
#: Dubins on one core; dask needs >= ~0.1 s per task to be worth scheduling).
CHUNK_NODES = 1 << 18


def _chunks(chunks: Any, shape: tuple[int, int, int], closed: bool) -> tuple[int, int, int]:
    """``(cθ, cy, cx)`` from None, an int (slices per chunk), a triple or a dict."""
    nt, ny, nx = shape
    if chunks is None:
        if not closed:
            return (1, ny, nx)
        cy, cx = min(ny, 256), min(nx, 256)
        return (max(1, min(nt, CHUNK_NODES // (cy * cx))), cy, cx)
    if isinstance(chunks, dict):
        unknown = set(chunks) - {"theta", "y", "x"}
        if unknown:
            raise DomainError(f"chunks keys must be theta, y, x; got {sorted(unknown)}")
        dflt = _chunks(None, shape, closed)
        chunks = (chunks.get("theta", dflt[0]), chunks.get("y", dflt[1]), chunks.get("x", dflt[2]))
    elif isinstance(chunks, int | np.integer) and not isinstance(chunks, bool):
        chunks = (
            (int(chunks), ny, nx)
            if not closed
            else (int(chunks), *_chunks(None, shape, closed)[1:])
        )
    if not isinstance(chunks, tuple | list) or len(chunks) != 3:
        raise ShapeError(f"chunks must be an int, (cθ, cy, cx) or a dict, got {chunks!r}")
    out = []
    for c, n, name in zip(chunks, shape, ("theta", "y", "x"), strict=True):
        if isinstance(c, bool) or not isinstance(c, int | np.integer) or c < 1:
            raise DomainError(f"chunks along {name} must be a positive int, got {c!r}")
        out.append(min(int(c), n))
    if not closed and (out[1] < ny or out[2] < nx):
        raise DomainError(
            "a system solved by continuation is chunked by whole slices (continuation needs "
            f"each node's neighbours): chunks along y and x must cover the grid {(ny, nx)}, "
            f"got {tuple(out)}"
        )
    return out[0], out[1], out[2]


def _plan(
    system: System, theta: ArrayLike, extent: Sequence[float], resolution: Any, chunks: Any
) -> _st.Plan:
    if not isinstance(system, System) or system.dim != 2:
        raise DimensionMismatchError(
            f"an atlas maps orientation slices of planar systems; got {getattr(system, 'name', system)!r}"
        )
    th = np.atleast_1d(_validate.finite(theta, "theta"))
    if th.ndim != 1:
        raise ShapeError(f"theta must be one heading or a 1-D array of them, got shape {th.shape}")
    th = np.array([_theta(t) for t in th.tolist()])
    if len(np.unique(th)) != len(th):
        raise DomainError("theta must not repeat a heading")
    x, y = _grid(extent, resolution)
    try:
        words: tuple[str, ...] | None = ClosedForm.for_system(system).words
    except ControlSetError:
        words = None
    shape = (len(th), len(y), len(x))
    ch = _chunks(chunks, shape, words is not None)
    slots = _st.CONTINUATION_SLOTS
    if words is not None:
        slots = max(len(letters) for letters in ClosedForm.for_system(system).letters)
    return _st.Plan(system, th, y, x, ch, words, slots)


def _request(plan: _st.Plan) -> dict[str, Any]:
    """What a store must have been asked for to be resumed by this call."""
    from .. import __version__

    return {
        "system": plan.system.to_dict(),
        "theta": [float.hex(t) for t in plan.theta.tolist()],
        "x": [float.hex(float(plan.x[0])), float.hex(float(plan.x[-1])), len(plan.x)],
        "y": [float.hex(float(plan.y[0])), float.hex(float(plan.y[-1])), len(plan.y)],
        "chunks": list(plan.chunks),
        "closed_form": plan.closed,
        "ksynth": __version__,
    }


def _template(plan: _st.Plan, words: Sequence[str] | None) -> Any:
    """The dataset of a store (lazy zeros), with every coordinate and attribute."""
    import dask.array as da
    import xarray as xr

    from . import io

    shape, ch = plan.shape, plan.chunks
    va = io.variable_attrs(list(words or ()))
    ca = io.coordinate_attrs()
    d3 = ("theta", "y", "x")
    data: dict[str, Any] = {}
    for name, dt in _st.CELL_VARS.items():
        data[name] = (d3, da.zeros(shape, chunks=ch, dtype=dt), va[name])
    data["segments"] = (
        (*d3, "slot"),
        da.zeros((*shape, plan.slots), chunks=(*ch, plan.slots)),
        va["segments"],
    )
    coords: dict[str, Any] = {
        "theta": ("theta", plan.theta, ca["theta"]),
        "y": ("y", plan.y, ca["y"]),
        "x": ("x", plan.x, ca["x"]),
        "slot": ("slot", np.arange(plan.slots), ca["slot"]),
    }
    if words is not None:
        w = len(words)
        data["optimal_word"] = (d3, da.zeros(shape, chunks=ch, dtype=np.int16), va["optimal_word"])
        data["tied"] = ((*d3, "word"), da.zeros((*shape, w), chunks=(*ch, w), dtype=bool),
                        va["tied"])  # fmt: skip
        coords["word"] = ("word", np.array(list(words), dtype=object), ca["word"])
    attrs = io.global_attrs(plan.system, closed_form=plan.closed)
    attrs["history"] = f"ksynth.atlas, chunks (theta, y, x) = {plan.chunks}"
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _encoding(ds: Any) -> dict[str, dict[str, Any]]:
    # no fill value on ints and bools (-1 is a meaning of optimal_word, not missing data)
    return {k: {"_FillValue": None} for k, v in ds.data_vars.items() if v.dtype.kind in "iub"}


def _prepare(store: FsPath, plan: _st.Plan) -> None:
    """Create the store's layout, or check that it holds this very request."""
    meta = _st.meta_dir(store)
    req = _request(plan)
    layout = meta / "layout.json"
    if layout.exists():
        have = json.loads(layout.read_text())
        if have != req:
            diff = sorted(k for k in req if have.get(k) != req[k])
            raise DomainError(
                f"store {str(store)!r} holds another atlas (different {', '.join(diff)}); "
                "give another store, or delete this one to start again"
            )
        return
    if store.exists() and any(store.iterdir()) and not meta.is_dir():
        raise DomainError(f"store {str(store)!r} exists and is not a ksynth atlas store")
    ds = _template(plan, plan.words)
    ds.to_zarr(store, mode="w", compute=False, zarr_format=2, consolidated=True,
               encoding=_encoding(ds))  # fmt: skip
    (meta / "done").mkdir(parents=True, exist_ok=True)
    tmp = meta / "layout.json.tmp"
    tmp.write_text(json.dumps(req))
    os.replace(tmp, layout)  # the layout is complete: blocks may now be marked


def _finalize(store: FsPath, plan: _st.Plan) -> None:
    """Continuation stores: the word table, ``optimal_word`` and ``tied`` once all is solved."""
    import zarr

    final = _st.meta_dir(store) / "final"
    if plan.closed or final.exists():
        return
    blocks = plan.blocks()
    words = tuple(sorted({w for b in blocks for w in _st.block_words(store, b)["words"]}))
    full = _template(plan, words)
    extra = full[["optimal_word", "tied"]]
    with warnings.catch_warnings():  # zarr notes the .ksynth folder, which it does not know
        warnings.filterwarnings("ignore", message="Object at .ksynth is not recognized")
        extra.to_zarr(store, mode="a", compute=False, zarr_format=2, consolidated=False,
                      encoding=_encoding(extra))  # fmt: skip
        g = zarr.open_group(str(store), mode="r+", zarr_format=2, use_consolidated=False)
        for b in blocks:
            staged = _st.block_words(store, b)
            word, tied = _st.remap_words(staged["words"], staged["word"], staged["tied"], words)
            reg = plan.region(b)
            _st.put(g, "optimal_word", reg, word)
            _st.put(g, "tied", reg, tied)
        zarr.consolidate_metadata(str(store), zarr_format=2)
    final.write_text("complete\n")
