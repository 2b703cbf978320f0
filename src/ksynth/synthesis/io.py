"""Synthesis maps and atlases as self-describing xarray datasets, netCDF and zarr (``data`` extra).

One layout for a single slice (:func:`to_xarray`) and for an atlas of many
(:func:`ksynth.atlas`), following the CF conventions (``Conventions = "CF-1.10"``):

coordinates
    ``theta (theta)`` start heading (rad), ``y (y)``, ``x (x)`` start position (length units
    of the system), ``word (word)`` the word table (str), ``slot (slot)`` segment slots.
cells, on ``(theta, y, x)``
    ``length`` optimal time to the goal; ``optimal_word`` (int16, index into ``word``, -1
    where no shortest path; ``flag_values``/``flag_meanings``); ``k1``, ``k2``, ``c`` the PMP
    multipliers of the representative path (NaN where not unique); ``status`` (int8, codes
    :data:`~ksynth.synthesis.map.STATUS` as ``flag_values``/``flag_meanings``);
    ``infimum``; ``segments (theta, y, x, slot)`` the representative word's signed segment
    durations; ``tied (theta, y, x, word)`` (bool) which words reach the optimum within the
    tie tolerance — the node's label is its tie set.
curves (one slice only)
    the switching curves as a CF *contiguous ragged array*: ``curve_point_count (curve)``
    (``sample_dimension = "curve_point"``), ``curve_x``, ``curve_y``, ``curve_tangent_x``,
    ``curve_tangent_y``, ``curve_tangent_known`` on ``curve_point``; ``curve_kind (curve)``
    (int8 flags ``cut jump degenerate``), ``curve_traced (curve)``, and the two sides' tie
    sets ``curve_side_a``, ``curve_side_b (curve, word)`` (bool).
attributes
    ``format``, ``convention``, ``system`` (the controls as JSON), ``ksynth_version``,
    ``method`` and its tolerances (``tie_rtol``, ...), ``source``, ``history``.

``theta`` is a length-1 dimension of a slice, so ``xr.concat([m.to_xarray() for m in maps],
"theta", join="outer")`` is an atlas (the curve arrays are padded with NaN to the longest
slice; :func:`from_xarray` drops the padding). :func:`read` reads one slice back as a
:class:`SynthesisMap` (``theta_index`` picks the slice of an atlas);
:func:`ksynth.synthesis.atlas.open_atlas` opens an atlas lazily. Files of the first format
(``ksynth.synthesis/1``: labels and curves as JSON attributes) are still read.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..controls import System
from ..tolerances import MAP_TIE_TOL, MARGIN_TOL, RESIDUAL_TOL, VANISHED
from .curves import KINDS, SwitchingCurve
from .map import CONVENTION, STATUS
from .regions import Region, mask_polygons

if TYPE_CHECKING:
    from .map import SynthesisMap

__all__ = ["FORMAT", "from_xarray", "read", "to_xarray"]

#: ``format`` attribute of the layout described in the module docstring.
FORMAT = "ksynth.synthesis/2"
_FORMAT_1 = "ksynth.synthesis/1"
_LENGTH_UNITS = "1"  # lengths and times are in the system's own units (radius, speed)


def flag_name(word: str) -> str:
    """A word as a CF flag meaning (letters, digits, ``+ - _ .`` only): ``"L+ | R-"`` →
    ``"L+.R-"``, ``"L+ S+ L+"`` → ``"L+S+L+"``, ``"∅"`` → ``"empty"``."""
    if word == "∅":
        return "empty"
    s = word.replace(" | ", ".").replace(" ", "")
    return re.sub(r"[^A-Za-z0-9+\-_.]", "_", s) or "empty"


def coordinate_attrs() -> dict[str, dict[str, Any]]:
    """CF attributes of the coordinates ``theta``, ``y``, ``x``, ``word``, ``slot``."""
    return {
        "theta": {"long_name": "start heading (goal heading 0)", "units": "rad"},
        "y": {
            "long_name": "start position y (goal at the origin)",
            "units": _LENGTH_UNITS,
            "axis": "Y",
            "comment": "length units of the system",
        },
        "x": {
            "long_name": "start position x (goal at the origin)",
            "units": _LENGTH_UNITS,
            "axis": "X",
            "comment": "length units of the system",
        },
        "word": {"long_name": "control word (sequence of constant controls)"},
        "slot": {"long_name": "segment slot of the representative word"},
    }


def variable_attrs(words: Sequence[str]) -> dict[str, dict[str, Any]]:
    """CF attributes of the cell variables for the word table ``words``."""
    unit = {"units": _LENGTH_UNITS}
    return {
        "length": {
            "long_name": "optimal time from the start to the goal",
            **unit,
            "comment": "time = length at unit speed; inf where no shortest path",
        },
        "optimal_word": {
            "long_name": "representative optimal word (index into word)",
            "flag_values": np.arange(-1, len(words), dtype=np.int16),
            "flag_meanings": " ".join(["none", *(flag_name(w) for w in words)]),
        },
        "tied": {
            "long_name": "word reaches the optimum within the tie tolerance",
            "comment": "the node's label is its set of tied words",
        },
        "k1": {"long_name": "PMP multiplier k1 (world frame)", **unit},
        "k2": {"long_name": "PMP multiplier k2 (world frame)", **unit},
        "c": {"long_name": "PMP constant c (H = 1)", **unit},
        "status": {
            "long_name": "whether the cell has a shortest path",
            "flag_values": np.arange(len(STATUS), dtype=np.int8),
            "flag_meanings": " ".join(STATUS),
        },
        "infimum": {"long_name": "infimum of the time to the goal where known", **unit},
        "segments": {"long_name": "signed segment durations of the representative word", **unit},
    }


def global_attrs(system: System, *, closed_form: bool) -> dict[str, Any]:
    """Provenance: format, convention, system, ksynth version, method and tolerances."""
    from .. import __version__

    attrs: dict[str, Any] = {
        "Conventions": "CF-1.10",
        "title": f"control synthesis of {system.name}",
        "format": FORMAT,
        "convention": CONVENTION,
        "source": f"ksynth {__version__}",
        "ksynth_version": __version__,
        "system": json.dumps(system.to_dict()),
        "system_name": system.name,
    }
    if closed_form:
        attrs |= {"method": "closed form", "tie_rtol": MAP_TIE_TOL}
    else:
        attrs |= {
            "method": "continuation",
            "tie_rtol": MAP_TIE_TOL,
            "residual_tol": RESIDUAL_TOL,
            "margin_tol": MARGIN_TOL,
            "segment_drop": VANISHED,
        }
    return attrs


def _class_tied(
    tie: NDArray[np.int32], classes: Sequence[frozenset[str]], words: Sequence[str]
) -> NDArray[np.bool_]:
    """``tied (..., W)`` from tie-class indices and the classes."""
    table = np.array([[w in c for w in words] for c in classes], dtype=bool).reshape(
        len(classes), len(words)
    )
    return table[tie]


def to_xarray(m: SynthesisMap, *, curves: bool = True) -> Any:
    """The map as an ``xarray.Dataset`` in the layout of the module docstring.

    Parameters
    ----------
    m : SynthesisMap
    curves : bool
        Include the switching curves (ragged arrays on ``curve``, ``curve_point``).
    """
    import xarray as xr

    from .oracle import ClosedForm

    try:
        ClosedForm.for_system(m.system)
        closed = True
    except ValueError:
        closed = False
    words = list(m.words)
    d3 = ("theta", "y", "x")
    va = variable_attrs(words)
    cells: dict[str, NDArray[Any]] = {
        "length": m.length,
        "optimal_word": m.word.astype(np.int16),
        "k1": m.k[..., 0],
        "k2": m.k[..., 1],
        "c": m.c,
        "status": m.status.astype(np.int8),
        "infimum": m.infimum,
    }
    data: dict[str, Any] = {k: (d3, v[None], va[k]) for k, v in cells.items()}
    data["segments"] = ((*d3, "slot"), m.segments[None], va["segments"])
    data["tied"] = ((*d3, "word"), _class_tied(m.tie, m.tie_classes, words)[None], va["tied"])
    ca = coordinate_attrs()
    coords: dict[str, Any] = {
        "theta": ("theta", [m.theta], ca["theta"]),
        "y": ("y", m.y, ca["y"]),
        "x": ("x", m.x, ca["x"]),
        "word": ("word", np.array(words, dtype=object), ca["word"]),
        "slot": ("slot", np.arange(m.segments.shape[-1]), ca["slot"]),
    }
    attrs = global_attrs(m.system, closed_form=closed) | {"unresolved": m.unresolved}
    if curves:
        data |= _curve_vars(m.curves, words)
        coords["curve"] = ("curve", np.arange(len(m.curves)))
        coords["curve_point"] = ("curve_point", np.arange(sum(len(c.points) for c in m.curves)))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _curve_vars(cs: Sequence[SwitchingCurve], words: Sequence[str]) -> dict[str, Any]:
    pts = np.concatenate([c.points for c in cs]) if cs else np.zeros((0, 2))
    tan = np.concatenate([c.tangents for c in cs]) if cs else np.zeros((0, 2))
    known = np.concatenate([c.tangent_known for c in cs]) if cs else np.zeros(0, bool)
    count = np.array([len(c.points) for c in cs], dtype=np.int32)
    unit = {"units": _LENGTH_UNITS}
    p, n = ("curve_point",), ("curve",)
    return {
        "curve_point_count": (
            n,
            count,
            {"long_name": "points of each switching curve", "sample_dimension": "curve_point"},
        ),
        "curve_x": (p, pts[:, 0], {"long_name": "switching curve point x", **unit}),
        "curve_y": (p, pts[:, 1], {"long_name": "switching curve point y", **unit}),
        "curve_tangent_x": (p, tan[:, 0], {"long_name": "unit tangent x (NaN unknown)"}),
        "curve_tangent_y": (p, tan[:, 1], {"long_name": "unit tangent y (NaN unknown)"}),
        "curve_tangent_known": (p, known.astype(bool), {"long_name": "tangent is known"}),
        "curve_kind": (
            n,
            np.array([KINDS.index(c.kind) for c in cs], dtype=np.int8),
            {
                "long_name": "kind of switching curve",
                "flag_values": np.arange(len(KINDS), dtype=np.int8),
                "flag_meanings": " ".join(KINDS),
            },
        ),
        "curve_traced": (
            n,
            np.array([c.traced for c in cs], dtype=bool),
            {"long_name": "traced by predictor-corrector"},
        ),
        "curve_side_a": ((*n, "word"), _sides(cs, words, 0), {"long_name": "tie set on side a"}),
        "curve_side_b": ((*n, "word"), _sides(cs, words, 1), {"long_name": "tie set on side b"}),
    }


def _sides(cs: Sequence[SwitchingCurve], words: Sequence[str], k: int) -> NDArray[np.bool_]:
    return np.array([[w in c.sides[k] for w in words] for c in cs], dtype=bool).reshape(
        len(cs), len(words)
    )


def from_xarray(ds: Any, theta_index: int = 0) -> SynthesisMap:
    """Rebuild a :class:`SynthesisMap` from :func:`to_xarray`'s dataset (or one slice of an
    atlas: ``theta_index``). Regions are derived from ``tied`` again; an atlas has no
    curves."""
    fmt = ds.attrs.get("format")
    if fmt == _FORMAT_1:
        return _from_xarray_1(ds)
    if fmt != FORMAT:
        raise ValueError(f"not a ksynth synthesis dataset (format {fmt!r})")
    from .map import SynthesisMap, _tie_classes

    one = ds.isel(theta=theta_index)
    words = tuple(str(w) for w in np.asarray(ds["word"].values).tolist())
    x, y = np.asarray(ds["x"].values), np.asarray(ds["y"].values)
    tied = np.asarray(one["tied"].values).astype(bool)
    tie, masks = _tie_classes(tied)
    wa = np.array(words, dtype=object)
    classes = tuple(frozenset(wa[mk].tolist()) for mk in masks)
    dx, dy = x[1] - x[0], y[1] - y[0]
    regions = tuple(
        Region(lab, tie == j, mask_polygons(tie == j, x, y), float((tie == j).sum() * dx * dy))
        for j, lab in enumerate(classes)
    )
    curves: tuple[SwitchingCurve, ...] = ()
    if "curve_point_count" in one:
        curves = _read_curves(one, words)
    k = np.stack([np.asarray(one["k1"].values), np.asarray(one["k2"].values)], axis=-1)
    return SynthesisMap(
        system=System.from_dict(json.loads(ds.attrs["system"])),
        theta=float(one["theta"].values),
        x=x,
        y=y,
        words=words,
        word=np.asarray(one["optimal_word"].values).astype(np.int16),
        length=np.asarray(one["length"].values),
        segments=np.asarray(one["segments"].values),
        tie=tie,
        tie_classes=classes,
        k=k,
        c=np.asarray(one["c"].values),
        regions=regions,
        curves=curves,
        unresolved=int(ds.attrs.get("unresolved", 0)),
        status=np.asarray(one["status"].values).astype(np.int8),
        infimum=np.asarray(one["infimum"].values),
    )


def _read_curves(one: Any, words: tuple[str, ...]) -> tuple[SwitchingCurve, ...]:
    count = np.asarray(one["curve_point_count"].values, dtype=float)
    keep = np.isfinite(count)  # padding of a concatenated atlas is NaN
    count = count[keep].astype(np.intp)
    pts = np.stack([one["curve_x"].values, one["curve_y"].values], -1)
    tan = np.stack([one["curve_tangent_x"].values, one["curve_tangent_y"].values], -1)
    known = np.asarray(one["curve_tangent_known"].values)
    kind = np.asarray(one["curve_kind"].values)[keep].astype(np.intp)
    traced = np.asarray(one["curve_traced"].values)[keep]
    sa = np.asarray(one["curve_side_a"].values)[keep].astype(bool)
    sb = np.asarray(one["curve_side_b"].values)[keep].astype(bool)
    wa = np.array(words, dtype=object)
    out = []
    start = 0
    for n in range(len(count)):
        sl = slice(start, start + int(count[n]))
        start += int(count[n])
        out.append(
            SwitchingCurve(
                KINDS[int(kind[n])],
                (frozenset(wa[sa[n]].tolist()), frozenset(wa[sb[n]].tolist())),
                np.asarray(pts[sl], dtype=float).reshape(-1, 2),
                np.asarray(tan[sl], dtype=float).reshape(-1, 2),
                bool(traced[n]),
                np.asarray(known[sl]).astype(bool),
            )
        )
    return tuple(out)


def _from_xarray_1(ds: Any) -> SynthesisMap:
    """A map of the first format (JSON attributes)."""
    from .map import SynthesisMap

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
    cells: dict[str, Any] = {}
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


def read(path: str | FsPath, theta_index: int = 0) -> SynthesisMap:
    """Read a map written by ``to_netcdf`` (a file) or ``to_zarr`` (a directory); of an
    atlas store, the slice ``theta_index``."""
    import xarray as xr

    p = FsPath(path)
    if p.is_dir():
        ds = xr.open_zarr(p, consolidated=(p / ".zmetadata").exists())
    else:
        ds = xr.open_dataset(p)
    with ds:
        if "theta" in ds.dims:
            ds = ds.isel(theta=[theta_index])
        return from_xarray(ds.load())
