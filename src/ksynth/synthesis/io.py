"""Synthesis maps as xarray datasets, netCDF files and zarr stores (the ``data`` extra).

The dataset holds the grid arrays (``word``, ``length``, ``tie``, ``k1``, ``k2``, ``c``,
``segments``, ``status``, ``infimum``) on coordinates ``y``, ``x`` (and ``slot`` for
segments); ``status`` is int8 with the code names in its ``flag_meanings`` attribute
(:data:`ksynth.synthesis.map.STATUS`). Everything else —
the system, θ, the word table, the tie classes and the switching curves — is stored as
JSON in the attributes, so :func:`from_xarray` rebuilds the same map. Regions are derived
from ``tie`` again on reading.
"""

from __future__ import annotations

import json
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any

import numpy as np

from ..controls import System
from .curves import SwitchingCurve
from .map import STATUS
from .regions import Region, mask_polygons

if TYPE_CHECKING:
    from .map import SynthesisMap

__all__ = ["from_xarray", "read", "to_xarray"]

FORMAT = "ksynth.synthesis/1"


def to_xarray(m: SynthesisMap) -> Any:
    """The map as an ``xarray.Dataset`` (see the module docstring)."""
    import xarray as xr

    curves = [
        {
            "kind": c.kind,
            "sides": [sorted(s) for s in c.sides],
            "points": c.points.tolist(),
            "tangents": np.nan_to_num(c.tangents, nan=0.0).tolist(),
            "tangent_known": c.tangent_known.tolist(),
            "traced": c.traced,
        }
        for c in m.curves
    ]
    dims = ("y", "x")
    ds = xr.Dataset(
        {
            "word": (dims, m.word.astype(np.int16), {"description": "index into attrs words"}),
            "length": (dims, m.length, {"description": "optimal time to the goal"}),
            "tie": (dims, m.tie.astype(np.int32), {"description": "index into attrs tie_classes"}),
            "k1": (dims, m.k[..., 0]),
            "k2": (dims, m.k[..., 1]),
            "c": (dims, m.c),
            "segments": ((*dims, "slot"), m.segments, {"description": "signed segment lengths"}),
            "status": (
                dims,
                m.status.astype(np.int8),
                {
                    "description": "why a cell has or has not a shortest path",
                    "flag_values": list(range(len(STATUS))),
                    "flag_meanings": " ".join(STATUS),
                },
            ),
            "infimum": (dims, m.infimum, {"description": "infimum of the time where known"}),
        },
        coords={"x": m.x, "y": m.y},
        attrs={
            "format": FORMAT,
            "convention": m.convention,
            "theta": m.theta,
            "system": json.dumps(m.system.to_dict()),
            "words": json.dumps(list(m.words)),
            "tie_classes": json.dumps([sorted(t) for t in m.tie_classes]),
            "curves": json.dumps(curves),
            "unresolved": m.unresolved,
        },
    )
    return ds


def from_xarray(ds: Any) -> SynthesisMap:
    """Rebuild a :class:`SynthesisMap` from :func:`to_xarray`'s dataset."""
    from .map import SynthesisMap

    if ds.attrs.get("format") != FORMAT:
        raise ValueError(f"not a ksynth synthesis dataset (format {ds.attrs.get('format')!r})")
    x, y = np.asarray(ds["x"].values), np.asarray(ds["y"].values)
    tie = np.asarray(ds["tie"].values).astype(np.int32)
    classes = tuple(frozenset(t) for t in json.loads(ds.attrs["tie_classes"]))
    dx, dy = x[1] - x[0], y[1] - y[0]
    regions = tuple(
        Region(lab, tie == j, mask_polygons(tie == j, x, y), float((tie == j).sum() * dx * dy))
        for j, lab in enumerate(classes)
    )
    curves = tuple(
        SwitchingCurve(
            c["kind"],
            (frozenset(c["sides"][0]), frozenset(c["sides"][1])),
            np.array(c["points"], dtype=float).reshape(-1, 2),
            np.array(c["tangents"], dtype=float).reshape(-1, 2),
            bool(c["traced"]),
            np.array(c.get("tangent_known", []), dtype=bool),
        )
        for c in json.loads(ds.attrs["curves"])
    )
    cells: dict[str, Any] = {}  # absent from older stores: SynthesisMap derives them
    if "status" in ds:
        cells["status"] = np.asarray(ds["status"].values).astype(np.int8)
    if "infimum" in ds:
        cells["infimum"] = np.asarray(ds["infimum"].values)
    k = np.stack([np.asarray(ds["k1"].values), np.asarray(ds["k2"].values)], axis=-1)
    return SynthesisMap(
        system=System.from_dict(json.loads(ds.attrs["system"])),
        theta=float(ds.attrs["theta"]),
        x=x,
        y=y,
        words=tuple(json.loads(ds.attrs["words"])),
        word=np.asarray(ds["word"].values).astype(np.int16),
        length=np.asarray(ds["length"].values),
        segments=np.asarray(ds["segments"].values),
        tie=tie,
        tie_classes=classes,
        k=k,
        c=np.asarray(ds["c"].values),
        regions=regions,
        curves=curves,
        unresolved=int(ds.attrs.get("unresolved", 0)),
        **cells,
    )


def read(path: str | FsPath) -> SynthesisMap:
    """Read a map written by ``to_netcdf`` (a file) or ``to_zarr`` (a directory)."""
    import xarray as xr

    p = FsPath(path)
    ds = xr.open_zarr(p, consolidated=False) if p.is_dir() else xr.open_dataset(p)
    with ds:
        return from_xarray(ds.load())
