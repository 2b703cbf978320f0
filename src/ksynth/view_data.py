"""What the viewer draws from: its inputs checked, and the per-node tables of a synthesis map."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._validate import writable_path
from .errors import ControlSetError, DomainError, FileFormatError, ShapeError
from .style import palette
from .synthesis.map import SynthesisMap

__all__ = ["path_slots"]


# -- input -----------------------------------------------------------------------------
def _is_atlas(maps: Any) -> bool:
    """Whether ``maps`` is an atlas: an xarray Dataset with a ``theta`` dimension."""
    return type(maps).__name__ == "Dataset" and "theta" in getattr(maps, "dims", ())


def _maps(maps: Any) -> list[SynthesisMap]:
    """``maps`` as a non-empty list of maps of one system (or a clear error); an atlas
    (``ksynth.atlas``, ``open_atlas`` or ``xr.concat`` of ``to_xarray`` maps along
    ``theta``) gives one map per slice, in its θ order (no curves: an atlas has none)."""
    if isinstance(maps, SynthesisMap):
        return [maps]
    if _is_atlas(maps):
        from .synthesis.io import from_xarray

        n = int(maps.sizes["theta"])
        if n == 0:
            raise ShapeError("the atlas has no slices (theta is empty)")
        ds = maps.load()
        try:
            return [from_xarray(ds, k) for k in range(n)]
        except (KeyError, ValueError) as exc:
            raise DomainError(f"maps is not a ksynth atlas: {exc}") from exc
    if isinstance(maps, str | bytes) or not isinstance(maps, Sequence):
        raise DomainError(
            f"maps must be a SynthesisMap or a sequence of them, got {type(maps).__name__}"
        )
    ms = list(maps)
    if not ms:
        raise ShapeError("maps is an empty sequence; give at least one SynthesisMap")
    for n, m in enumerate(ms):
        if not isinstance(m, SynthesisMap):
            raise DomainError(f"maps[{n}] must be a SynthesisMap, got {type(m).__name__}")
    first = ms[0].system
    for n, m in enumerate(ms[1:], 1):
        if m.system.controls != first.controls:
            raise ControlSetError(
                f"maps must be slices of one system: maps[0] is {first.name!r}, "
                f"maps[{n}] is {m.system.name!r} with other controls"
            )
    return ms


def _out_path(path: Any) -> FsPath:
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise FileFormatError(f"path must be a file name (str or os.PathLike), got {path!r}")
    return writable_path(path, "path")


# -- per-map tables --------------------------------------------------------------------
def _label(words: Iterable[str]) -> str:
    return "=".join(sorted(words))


def path_slots(m: SynthesisMap) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Control indices and durations of the optimal path of every node of ``m``.

    Parameters
    ----------
    m : SynthesisMap

    Returns
    -------
    controls : ndarray of int, shape (ny, nx, K)
        Indices into ``m.system.controls`` in execution order, -1 for an unused slot (a
        zero segment, or a node without a path).
    durations : ndarray, shape (ny, nx, K)
        Durations (time, >= 0) of the slots; the path of node ``(j, i)`` starts at
        ``(x[i], y[j], θ)`` and ends at the goal. Same segments as ``m.path(j, i)``.
    """
    from .errors import ControlSetError as _CSE
    from .synthesis.oracle import ClosedForm

    segs = np.asarray(m.segments, dtype=float)
    word = m.word.astype(np.intp)
    try:
        cf = ClosedForm.for_system(m.system)
    except _CSE:  # a map by continuation: words of control names, positive durations
        from .path import parse_word

        k = segs.shape[-1]
        idx = np.full((*word.shape, k), -1, dtype=np.intp)
        for w, text in enumerate(m.words):
            names = parse_word(m.system, text) if text != "∅" else ()
            sel = word == w
            for s, name in enumerate(names[:k]):
                idx[sel, s] = m.system.index(name)
        dur = np.where(segs > 0, segs, 0.0)
        idx = np.where(dur > 0, idx, -1)
    else:
        idx, dur = cf.slots(word, segs)
        dur = np.where(idx >= 0, dur, 0.0)
    bad = ~np.isfinite(m.length) | (word < 0) | ~np.isfinite(dur).all(axis=-1)
    idx[bad] = -1
    dur = np.where(bad[..., None], 0.0, dur)
    return idx, np.ascontiguousarray(dur, dtype=np.float64)


class _Labels:
    """The labels of all slices, in one colour order (largest total area first)."""

    def __init__(self, ms: list[SynthesisMap]) -> None:
        area: dict[str, float] = {}
        for m in ms:
            for r in m.regions:
                name = _label(r.label)
                area[name] = area.get(name, 0.0) + r.area
        self.names = sorted(area, key=lambda s: (-area[s], s))
        self.index = {s: n for n, s in enumerate(self.names)}
        self.colours = palette(len(self.names))

    def of(self, m: SynthesisMap) -> NDArray[np.int32]:
        """Global label index per tie class of ``m``."""
        return np.array([self.index[_label(t)] for t in m.tie_classes], dtype=np.int32)


def _hover_text(m: SynthesisMap) -> list[list[str]]:
    texts = []
    for t in m.tie_classes:
        word = min(t, key=m.words.index) if t else "∅"
        line = f"<b>{word}</b>"
        if len(t) > 1:
            ordered = sorted(t, key=m.words.index)
            line += "<br>tie set {" + ", ".join(ordered) + "}"
        texts.append(line)
    table = np.array(texts, dtype=object)
    out: list[list[str]] = table[m.tie].tolist()
    return out


def _theta_text(theta: float) -> str:
    return f"θ = {theta:.4g} rad ({math.degrees(theta):.1f}°)"


def _title(m: SynthesisMap) -> str:
    return (
        f"<b>{m.system.name}</b>: start heading {_theta_text(m.theta)}"
        "<br><sup>goal (0, 0) with heading 0 · hover a start for its word, length and "
        "multipliers · click it for its optimal path</sup>"
    )
