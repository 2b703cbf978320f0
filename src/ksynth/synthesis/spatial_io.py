"""Spatial synthesis slices as self-describing data: :class:`~ksynth.synthesis.spatial.SpatialSlice`
to and from an ``xarray.Dataset`` (zarr or netCDF).

Layout (CF-1.10 attributes, as :mod:`ksynth.synthesis.io` for planar maps): coordinates
``y``, ``x`` (the start position along the plane's second and first goal-frame axis),
``slot`` (segment slots) and ``component`` (the multiplier's ``k1 k2 k3 J1 J2 J3``);
variables ``length``, ``infimum``, ``status`` (flags :data:`~ksynth.synthesis.map.STATUS`),
``optimal_word`` (flags over the word table, -1 none), ``durations (y, x, slot)`` and
``mu (y, x, component)``; the word table is the coordinate ``word``; the global attributes
hold the format, the system (JSON), the plane, the start orientation (row-major 3×3), whether
the orientation is free, the number of full searches and the ksynth version. Needs xarray.
"""

from __future__ import annotations

import json
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from ..controls import System
from .io import flag_name
from .map import STATUS
from .spatial import SpatialSlice

__all__ = ["FORMAT", "from_xarray", "read", "to_xarray"]

#: The ``format`` attribute of a stored spatial slice.
FORMAT = "ksynth-spatial-slice-1"
_AXES = "xyz"


def to_xarray(s: SpatialSlice) -> Any:
    """The slice as an ``xarray.Dataset`` (layout in the module docstring)."""
    import xarray as xr

    from .. import __version__

    a, b = (_AXES[k] for k in _plane_axes(s.plane))
    unit = {"units": "1", "comment": "length units of the system"}
    coords = {
        "y": ("y", s.y, {"long_name": f"start position {b} (goal frame)", **unit}),
        "x": ("x", s.x, {"long_name": f"start position {a} (goal frame)", **unit}),
        "slot": ("slot", np.arange(s.durations.shape[-1]), {"long_name": "segment slot"}),
        "component": (
            "component",
            np.array(["k1", "k2", "k3", "J1", "J2", "J3"], dtype=object),
            {"long_name": "multiplier component (k, J), goal frame"},
        ),
        "word": (
            "word",
            np.array(list(s.words), dtype=object),
            {"long_name": "control word (relaxed controls named a+b)"},
        ),
    }
    d2 = ("y", "x")
    data = {
        "length": (
            d2,
            s.length,
            {
                "long_name": "optimal time to the goal",
                **unit,
                "comment": "inf where no shortest path",
            },
        ),
        "infimum": (d2, s.infimum, {"long_name": "infimum of the time where known", **unit}),
        "status": (
            d2,
            s.status.astype(np.int8),
            {
                "long_name": "whether the node has a shortest path",
                "flag_values": np.arange(len(STATUS), dtype=np.int8),
                "flag_meanings": " ".join(STATUS),
            },
        ),
        "optimal_word": (
            d2,
            s.word.astype(np.int16),
            {
                "long_name": "representative word (index into word)",
                "flag_values": np.arange(-1, len(s.words), dtype=np.int16),
                "flag_meanings": " ".join(["none", *(flag_name(w) for w in s.words)]),
            },
        ),
        "durations": ((*d2, "slot"), s.durations, {"long_name": "segment durations", **unit}),
        "mu": ((*d2, "component"), s.mu, {"long_name": "PMP multiplier (H = 1)"}),
    }
    attrs = {
        "Conventions": "CF-1.10",
        "title": f"spatial control synthesis of {s.system.name} on the {s.plane} plane",
        "format": FORMAT,
        "source": f"ksynth {__version__}",
        "ksynth_version": __version__,
        "system": json.dumps(s.system.to_dict()),
        "system_name": s.system.name,
        "plane": s.plane,
        "orientation": [float(v) for v in np.asarray(s.orientation).ravel()],
        "free_orientation": int(bool(s.free_orientation)),
        "searches": int(s.searches),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def from_xarray(ds: Any) -> SpatialSlice:
    """Rebuild a :class:`SpatialSlice` from :func:`to_xarray`'s dataset.

    Raises
    ------
    ValueError
        If ``ds`` is not a stored spatial slice.
    """
    if ds.attrs.get("format") != FORMAT:
        raise ValueError(f"not a ksynth spatial slice (format {ds.attrs.get('format')!r})")
    ds = ds.load()
    return SpatialSlice(
        system=System.from_dict(json.loads(ds.attrs["system"])),
        plane=str(ds.attrs["plane"]),
        orientation=np.asarray(ds.attrs["orientation"], dtype=float).reshape(3, 3),
        free_orientation=bool(int(ds.attrs["free_orientation"])),
        x=np.asarray(ds["x"].values, dtype=float),
        y=np.asarray(ds["y"].values, dtype=float),
        words=tuple(str(w) for w in np.asarray(ds["word"].values).tolist()),
        word=np.asarray(ds["optimal_word"].values).astype(np.int16),
        length=np.asarray(ds["length"].values, dtype=float),
        infimum=np.asarray(ds["infimum"].values, dtype=float),
        status=np.asarray(ds["status"].values).astype(np.int8),
        durations=np.asarray(ds["durations"].values, dtype=float),
        mu=np.asarray(ds["mu"].values, dtype=float),
        searches=int(ds.attrs.get("searches", 0)),
    )


def write(s: SpatialSlice, path: str | FsPath) -> FsPath:
    """Write the slice to ``path``: a zarr store when it ends in ``.zarr``, else netCDF."""
    p = FsPath(path)
    ds = to_xarray(s)
    enc = {k: {"_FillValue": None} for k, v in ds.data_vars.items() if v.dtype.kind in "iub"}
    if p.suffix == ".zarr":
        ds.to_zarr(p, mode="w", consolidated=False, encoding=enc)
    else:
        for v in ("word", "component"):  # netCDF stores text coordinates as fixed strings
            ds[v] = ds[v].astype(str)
        ds.to_netcdf(p, encoding=enc)
    return p


def read(path: str | FsPath) -> SpatialSlice:
    """Read a slice written by :func:`write` (a ``.zarr`` directory or a netCDF file)."""
    import xarray as xr

    p = FsPath(path)
    ds = xr.open_zarr(p, consolidated=False) if p.is_dir() else xr.open_dataset(p)
    with ds:
        return from_xarray(ds)


def _plane_axes(plane: str) -> tuple[int, int]:
    from .spatial import PLANES

    a, b = PLANES[plane]
    return int(a), int(b)
