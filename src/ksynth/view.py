"""HTML export of synthesis maps: a self-contained interactive viewer (the ``view`` extra).

:func:`to_html` writes one page for one :class:`~ksynth.synthesis.SynthesisMap` or for
several slices of one system at different start headings θ; :func:`figure` returns the
same picture as a plotly ``Figure`` (it displays inline in Jupyter). Convention as in
:mod:`ksynth.synthesis`: the **goal is the origin with heading 0**, the start heading θ is
fixed on a slice and the start position ``(x, y)`` varies.

The page shows

* the regions, coloured by label (the optimal word, or the tie class of words within the
  tie tolerance), with a legend; colours from :func:`palette`;
* the switching curves by kind: ``cut`` solid black, ``jump`` dashed vermilion,
  ``degenerate`` dotted blue (distinct by dash pattern as well as by colour);
* the goal pose, a black triangle at the origin pointing along +x;
* a θ slider over the slices (the title shows the current θ);
* on hover: the start, its optimal word and tie set, the optimal length and the PMP
  multipliers ``(k1, k2, c)`` of :class:`~ksynth.synthesis.SynthesisMap` (``nan`` where the
  multiplier is not unique);
* on click (page only, not :func:`figure`): the optimal path from the clicked grid node to
  the goal, computed in the browser from the embedded control indices and durations of that
  node with the exact flow of a constant body twist (``pose · exp(t u)``, as
  :func:`ksynth.geometry.se2.flow`), drawn as a fine polyline with the body outline at a
  few poses, and its segments listed under the plot.

The page embeds plotly.js (about 4.7 MB) and the data, so it opens with no network. The
data are one JSON block (``<script type="application/json" id="ksynth-data">``) whose grid
arrays are base64 little-endian (``{"dtype", "shape", "b64"}``); per slice they are
``word`` (int16, ``(ny, nx)``, into ``words``), ``tie`` (int16 or int32, into
``tie_classes``), ``length`` (float64), and the paths as ``code`` (into the row table
``table`` of control indices, -1 for an unused slot) and ``dur`` (float64 durations,
``(ny, nx, K)``); the multipliers travel as the heatmap's ``customdata`` (float32). Sizes
grow with the nodes: about 100 bytes per node per slice on top of plotly.js (a 201 × 201
slice adds about 4 MB).
"""

from __future__ import annotations

import base64
import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._validate import writable_path
from .errors import ControlSetError, DomainError, FileFormatError, ShapeError
from .style import CURVE_STYLE, SAFE_PALETTE, control_colours, palette
from .synthesis.map import SynthesisMap

__all__ = [
    "CURVE_STYLE",
    "SAFE_PALETTE",
    "figure",
    "palette",
    "path_figure",
    "path_to_html",
    "to_html",
]

# the colours are shared with the matplotlib figures (ksynth.style); re-exported here

_GOAL_COLOUR = "#000000"
_PATH_COLOUR = "#3B0F70"
_BODY_POSES = 6  # body outlines drawn along a clicked path, start and end included
_LEGEND_AREA = 0.002  # labels covering less of the window (rays sampled exactly) get no entry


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


#: Layout shared by both axes of a slice: a framed plot without grid, ticks outside.
_AXIS: dict[str, Any] = {
    "constrain": "domain",
    "showgrid": False,
    "zeroline": False,
    "ticks": "outside",
    "mirror": True,
    "showline": True,
    "linecolor": "#333",
}


def _out_path(path: Any) -> FsPath:
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise FileFormatError(f"path must be a file name (str or os.PathLike), got {path!r}")
    return writable_path(path, "path")


def _plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError as exc:  # pragma: no cover - exercised without the extra
        raise ImportError(
            "ksynth.view needs plotly: pip install 'ksynth[view]' (or plotly>=5.18)"
        ) from exc
    return go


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


def _b64(a: NDArray[Any], dtype: str) -> dict[str, Any]:
    arr = np.ascontiguousarray(a, dtype=np.dtype(dtype).newbyteorder("<"))
    return {
        "dtype": dtype.lstrip("<"),
        "shape": list(arr.shape),
        "b64": base64.b64encode(arr.tobytes()).decode("ascii"),
    }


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


# -- the figure ------------------------------------------------------------------------
def _first(ms: list[SynthesisMap]) -> int:
    """The slice shown first: the one whose θ is nearest 0 (mod 2π)."""
    return int(np.argmin([abs(math.remainder(m.theta, 2 * math.pi)) for m in ms]))


def _build(ms: list[SynthesisMap], interactive: bool) -> tuple[Any, dict[str, Any]]:
    go = _plotly()
    labels = _Labels(ms)
    first = _first(ms)
    n_lab = len(labels.names)
    scale: list[list[Any]] = []
    for n, colour in enumerate(labels.colours):
        scale += [[n / n_lab, colour], [(n + 1) / n_lab, colour]]
    if n_lab == 1:
        scale = [[0.0, labels.colours[0]], [1.0, labels.colours[0]]]
    fig = go.Figure()
    heat: list[int] = []
    curve_idx: list[list[int]] = []
    for k, m in enumerate(ms):
        gidx = labels.of(m)[m.tie]
        custom = np.stack([m.length, m.k[..., 0], m.k[..., 1], m.c], axis=-1).astype(np.float32)
        heat.append(len(fig.data))
        fig.add_trace(
            go.Heatmap(
                x=m.x,
                y=m.y,
                z=gidx.astype(np.int16),
                zmin=-0.5,
                zmax=n_lab - 0.5,
                colorscale=scale,
                showscale=False,
                zsmooth=False,
                text=_hover_text(m),
                customdata=custom,
                hovertemplate=(
                    "start (%{x:.4f}, %{y:.4f}), " + _theta_text(m.theta) + "<br>"
                    "word %{text}<br>length %{customdata[0]:.6f}<br>"
                    "k = (%{customdata[1]:.5f}, %{customdata[2]:.5f}), "
                    "c = %{customdata[3]:.5f}<extra></extra>"
                ),
                name=f"slice {k}",
                meta={"slice": k},
                visible=k == first,
                showlegend=False,
            )
        )
        ids = []
        for kind, (colour, dash, width) in CURVE_STYLE.items():
            xs: list[float | None] = []
            ys: list[float | None] = []
            hover: list[str] = []
            sizes: list[float] = []
            for c in m.curves:
                if c.kind != kind:
                    continue
                text = f"{kind} curve<br>{_label(c.sides[0])} | {_label(c.sides[1])}"
                xs += [*c.points[:, 0].tolist(), None]
                ys += [*c.points[:, 1].tolist(), None]
                hover += [text] * len(c.points) + [""]
                sizes += [5.0 if len(c.points) == 1 else 0.0] * len(c.points) + [0.0]
            ids.append(len(fig.data))
            fig.add_trace(
                go.Scatter(
                    x=xs,
                    y=ys,
                    mode="lines+markers" if any(sizes) else "lines",
                    line={"color": colour, "dash": dash, "width": width},
                    marker={"size": sizes, "color": colour},  # one-point curves as dots
                    hovertext=hover,
                    hovertemplate="%{hovertext}<extra></extra>",
                    name=f"{kind} curve",
                    legendgroup="curves",
                    legendgrouptitle={"text": "switching curves"},
                    visible=k == first,
                    showlegend=bool(xs),
                    connectgaps=False,
                )
            )
        curve_idx.append(ids)
    legend_idx = []
    window = [(m.x[-1] - m.x[0]) * (m.y[-1] - m.y[0]) for m in ms]
    shown = [
        {_label(r.label) for r in m.regions if r.area >= _LEGEND_AREA * window[k]}
        for k, m in enumerate(ms)
    ]
    for name, colour in zip(labels.names, labels.colours, strict=True):
        legend_idx.append(len(fig.data))
        fig.add_trace(
            go.Scatter(
                x=[None],
                y=[None],
                mode="markers",
                marker={
                    "symbol": "square",
                    "size": 13,
                    "color": colour,
                    "line": {"width": 0.6, "color": "#555"},
                },
                name=name,
                legendgroup="regions",
                legendgrouptitle={"text": "optimal word (= tie class)"},
                visible=name in shown[first],
                hoverinfo="skip",
            )
        )
    extra: dict[str, Any] = {}
    if interactive:
        styles = [
            ("path-halo", {"color": "rgba(255,255,255,0.85)", "width": 6.5}, "lines", False),
            ("optimal path", {"color": _PATH_COLOUR, "width": 2.8}, "lines", True),
            ("body", {"color": "#222", "width": 1.2}, "lines", True),
            ("switches", {"color": _PATH_COLOUR, "width": 0}, "markers", False),
        ]
        for name, line, mode, legend in styles:
            extra[name] = len(fig.data)
            fig.add_trace(
                go.Scatter(
                    x=[],
                    y=[],
                    mode=mode,
                    line=line,
                    marker={
                        "size": 7,
                        "color": "white",
                        "line": {"width": 2, "color": _PATH_COLOUR},
                    },
                    fill="toself" if name == "body" else "none",
                    fillcolor="rgba(60,60,60,0.35)",
                    name=name,
                    legendgroup="path",
                    legendgrouptitle={"text": "clicked start"},
                    showlegend=legend,
                    hoverinfo="skip",
                )
            )
    fig.add_trace(
        go.Scatter(
            x=[0.0],
            y=[0.0],
            mode="markers",
            marker={
                "symbol": "triangle-right",
                "size": 15,
                "color": _GOAL_COLOUR,
                "line": {"width": 1.5, "color": "white"},
            },
            name="goal (0, 0, 0)",
            legendgroup="goal",
            legendgrouptitle={"text": " "},
            hovertemplate="goal (0, 0), heading 0<extra></extra>",
        )
    )
    toggled = heat + [i for ids in curve_idx for i in ids] + legend_idx
    steps = []
    for k, m in enumerate(ms):
        on = {heat[k], *curve_idx[k]} | {
            legend_idx[n] for n, s in enumerate(labels.names) if s in shown[k]
        }
        steps.append(
            {
                "method": "update",
                "label": f"{m.theta:.3g}",
                "value": str(k),
                "args": [
                    {"visible": [i in on for i in toggled]},
                    {"title.text": _title(m)},
                    toggled,
                ],
            }
        )
    x0 = min(float(m.x[0] - (m.x[1] - m.x[0]) / 2) for m in ms)
    x1 = max(float(m.x[-1] + (m.x[-1] - m.x[-2]) / 2) for m in ms)
    y0 = min(float(m.y[0] - (m.y[1] - m.y[0]) / 2) for m in ms)
    y1 = max(float(m.y[-1] + (m.y[-1] - m.y[-2]) / 2) for m in ms)
    layout: dict[str, Any] = {
        "title": {"text": _title(ms[first]), "x": 0.5, "xanchor": "center", "font": {"size": 17}},
        "width": 1040,
        "height": 860 if len(ms) > 1 else 790,
        "margin": {"l": 70, "r": 20, "t": 90, "b": 150 if len(ms) > 1 else 60},
        "plot_bgcolor": "white",
        "xaxis": {**_AXIS, "title": {"text": "start x"}, "range": [x0, x1]},
        "yaxis": {
            **_AXIS,
            "title": {"text": "start y"},
            "range": [y0, y1],
            "scaleanchor": "x",
            "scaleratio": 1,
        },
        "legend": {
            "x": 1.02,
            "y": 1.0,
            "xanchor": "left",
            "tracegroupgap": 14,
            "itemclick": False,
            "itemdoubleclick": False,
            "font": {"size": 12},
        },
        "hovermode": "closest",
        "hoverlabel": {"bgcolor": "white", "font": {"family": "monospace", "size": 12}},
        "font": {"family": "Helvetica, Arial, sans-serif"},
    }
    if len(ms) > 1:
        layout["sliders"] = [
            {
                "active": first,
                "steps": steps,
                "currentvalue": {"prefix": "start heading θ (rad) = ", "font": {"size": 14}},
                "pad": {"t": 60, "b": 10},
                "len": 0.9,
                "x": 0.05,
            }
        ]
    fig.update_layout(**layout)
    meta = {"heat": heat, "traces": extra, "steps": steps, "active": first}
    return fig, meta


def figure(maps: SynthesisMap | Sequence[SynthesisMap]) -> Any:
    """The synthesis map(s) as a plotly ``Figure``: regions, curves, goal, θ slider, hover.

    In Jupyter the returned figure displays inline; drawing a clicked start's path needs
    the page of :func:`to_html`.

    Parameters
    ----------
    maps : SynthesisMap or sequence of SynthesisMap
        One slice, or slices of one system (the slider follows the sequence order).

    Returns
    -------
    plotly.graph_objects.Figure

    Raises
    ------
    DomainError, ShapeError, ControlSetError
        ``maps`` is not a map or a sequence of maps, is empty, or mixes systems.
    """
    fig, _ = _build(_maps(maps), interactive=False)
    return fig


def _int_dtype(n: int) -> str:
    return "<i2" if n < 2**15 else "<i4"


def _page_data(ms: list[SynthesisMap], meta: dict[str, Any]) -> dict[str, Any]:
    s = ms[0].system
    slices = []
    for m in ms:
        idx, dur = path_slots(m)
        ny, nx, k = idx.shape
        table, code = np.unique(idx.reshape(-1, k), axis=0, return_inverse=True)
        slices.append(
            {
                "theta": m.theta,
                "x": m.x.tolist(),
                "y": m.y.tolist(),
                "words": list(m.words),
                "tie_classes": [sorted(t, key=m.words.index) for t in m.tie_classes],
                "word": _b64(m.word, "<i2"),
                "tie": _b64(m.tie, _int_dtype(len(m.tie_classes))),
                "length": _b64(m.length, "<f8"),
                "table": table.tolist(),
                "code": _b64(code.reshape(ny, nx), _int_dtype(len(table))),
                "dur": _b64(dur, "<f8"),
            }
        )
    span = max(max(m.x[-1] - m.x[0], m.y[-1] - m.y[0]) for m in ms)
    return {
        "format": "ksynth.view/1",
        "convention": ms[0].convention,
        "system": {
            "name": s.name,
            "controls": [{"name": c.name, "twist": list(c.twist)} for c in s.controls],
        },
        "slices": slices,
        "heat": meta["heat"],
        "active": meta["active"],
        "traces": meta["traces"],
        "body_length": 0.045 * float(span),
        "body_poses": _BODY_POSES,
        "step": float(span) / 600.0,
    }


_DIV = "ksynth-view"

_JS = r"""
(function () {
  "use strict";
  const gd = document.getElementById("__DIV__");
  const D = JSON.parse(document.getElementById("ksynth-data").textContent);
  const TYPES = {f8: Float64Array, f4: Float32Array, i4: Int32Array, i2: Int16Array, i1: Int8Array};
  function decode(spec) {
    const bin = atob(spec.b64);
    const bytes = new Uint8Array(bin.length);
    for (let n = 0; n < bin.length; n++) bytes[n] = bin.charCodeAt(n);
    return new TYPES[spec.dtype](bytes.buffer);
  }
  const twists = D.system.controls.map(c => c.twist);
  const names = D.system.controls.map(c => c.name);
  const slices = D.slices.map(s => ({
    theta: s.theta, x: s.x, y: s.y, words: s.words, ties: s.tie_classes,
    word: decode(s.word), tie: decode(s.tie), length: decode(s.length),
    table: s.table, code: decode(s.code), dur: decode(s.dur), K: s.dur.shape[2],
  }));
  let current = D.active;

  // the exact flow of a constant body twist u = (vx, vy, w) for time t from pose p
  function flow(p, u, t) {
    const phi = u[2] * t;
    let S = 1, C = 0;
    if (phi !== 0) { S = Math.sin(phi) / phi; C = 2 * Math.sin(phi / 2) ** 2 / phi; }
    const bx = t * (u[0] * S - u[1] * C), by = t * (u[0] * C + u[1] * S);
    const c = Math.cos(p[2]), s = Math.sin(p[2]);
    return [p[0] + c * bx - s * by, p[1] + s * bx + c * by, p[2] + phi];
  }

  function nearest(arr, v) {
    const n = arr.length, d = (arr[n - 1] - arr[0]) / (n - 1);
    return Math.min(n - 1, Math.max(0, Math.round((v - arr[0]) / d)));
  }

  // segments and poses of the optimal path of node (j, i) of slice k
  function pathOf(k, j, i) {
    const s = slices[k], nx = s.x.length, node = j * nx + i;
    const start = [s.x[i], s.y[j], s.theta];
    const row = s.code[node], segs = [];
    for (let m = 0; m < s.K; m++) {
      const ctrl = s.table[row][m], t = s.dur[node * s.K + m];
      if (ctrl >= 0 && t > 0) segs.push([ctrl, t]);
    }
    const poses = [start];
    for (const [ctrl, t] of segs) poses.push(flow(poses[poses.length - 1], twists[ctrl], t));
    return {start, segs, poses, word: s.words[s.word[node]], ties: s.ties[s.tie[node]],
            length: s.length[node], node};
  }

  function poseAt(path, t) {
    let acc = 0;
    for (let m = 0; m < path.segs.length; m++) {
      const [ctrl, d] = path.segs[m];
      if (t <= acc + d || m === path.segs.length - 1)
        return flow(path.poses[m], twists[ctrl], Math.min(t - acc, d));
      acc += d;
    }
    return path.start;
  }

  function bodyOutline(p, L) {
    const pts = [[0.5, 0], [0.2, 0.3], [-0.5, 0.3], [-0.5, -0.3], [0.2, -0.3], [0.5, 0]];
    const c = Math.cos(p[2]), s = Math.sin(p[2]);
    return pts.map(([u, v]) => [p[0] + L * (c * u - s * v), p[1] + L * (s * u + c * v)]);
  }

  function wrap(a) {  // heading in (-pi, pi]
    const w = a - 2 * Math.PI * Math.ceil((a - Math.PI) / (2 * Math.PI));
    return w === -Math.PI ? Math.PI : w;
  }

  function fmt(v, n) { return Number.isFinite(v) ? v.toFixed(n) : "nan"; }

  function draw(k, j, i) {
    const path = pathOf(k, j, i);
    const xs = [], ys = [];
    path.segs.forEach(([ctrl, d], m) => {
      const n = Math.max(2, Math.ceil(d / D.step));
      const lo = m === 0 ? 0 : 1;
      for (let q = lo; q <= n; q++) {
        const p = q === n ? path.poses[m + 1] : flow(path.poses[m], twists[ctrl], d * q / n);
        xs.push(p[0]); ys.push(p[1]);
      }
    });
    if (!path.segs.length) { xs.push(path.start[0]); ys.push(path.start[1]); }
    const T = path.segs.reduce((a, sg) => a + sg[1], 0);
    const bx = [], by = [];
    for (let q = 0; q < D.body_poses; q++) {
      const p = q === D.body_poses - 1 ? path.poses[path.poses.length - 1]
                                         : poseAt(path, T * q / (D.body_poses - 1));
      for (const [u, v] of bodyOutline(p, D.body_length)) { bx.push(u); by.push(v); }
      bx.push(null); by.push(null);
    }
    const sx = path.poses.slice(0, -1).map(p => p[0]);
    const sy = path.poses.slice(0, -1).map(p => p[1]);
    const tr = D.traces;
    Plotly.restyle(gd, {x: [xs, xs, bx, sx], y: [ys, ys, by, sy]},
                   [tr["path-halo"], tr["optimal path"], tr["body"], tr["switches"]]);
    const end = path.poses[path.poses.length - 1];
    const segText = path.segs.map(([c, d]) => `${names[c]} ${d.toFixed(6)}`).join(", ");
    document.getElementById("ksynth-info").innerHTML =
      `<b>start</b> (${fmt(path.start[0], 4)}, ${fmt(path.start[1], 4)}, ${fmt(path.start[2], 4)})` +
      ` &nbsp; <b>word</b> ${path.word}` +
      (path.ties.length > 1 ? ` (tie set {${path.ties.join(", ")}})` : "") +
      ` &nbsp; <b>length</b> ${fmt(T, 6)}<br><b>segments</b> (control, duration): ${segText}` +
      `<br><b>end</b> (${end[0].toExponential(2)}, ${end[1].toExponential(2)}, ` +
      `${wrap(end[2]).toExponential(2)}) — goal (0, 0, 0)`;
    window.ksynthView.last = path;
    return path;
  }

  gd.on("plotly_click", ev => {
    if (!ev || !ev.points || !ev.points.length) return;
    const pt = ev.points[0], s = slices[current];
    draw(current, nearest(s.y, pt.y), nearest(s.x, pt.x));
  });
  gd.on("plotly_sliderchange", ev => {
    current = Number(ev.step.value);
    const tr = D.traces;
    Plotly.restyle(gd, {x: [[], [], [], []], y: [[], [], [], []]},
                   [tr["path-halo"], tr["optimal path"], tr["body"], tr["switches"]]);
    document.getElementById("ksynth-info").textContent =
      "Click a start position to draw its optimal path.";
  });
  window.ksynthView = {data: D, slices, flow, pathOf, draw, get current() { return current; }};
})();
"""

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ font-family: Helvetica, Arial, sans-serif; margin: 18px 24px; color: #222; }}
h1 {{ font-size: 20px; margin: 0 0 4px 0; }}
p.note {{ font-size: 13px; color: #555; margin: 2px 0 8px 0; max-width: 1040px; }}
#ksynth-info {{ font-family: monospace; font-size: 13px; background: #f6f6f6;
  border: 1px solid #ddd; padding: 8px 10px; width: 1020px; min-height: 3.6em; }}
</style>
</head>
<body>
<h1>{title}</h1>
<p class="note">Control synthesis: the goal is the origin with heading 0, the start heading θ
is fixed on each slice and the start position varies. A region's colour is its optimal word,
or the set of words tied within the tie tolerance; curves are typed cut (the value has a
kink), jump (the value is discontinuous) and degenerate (a segment vanishes). Multipliers
(k1, k2, c) are the PMP multipliers of the start's optimal path (nan: not unique).</p>
{plot}
<div id="ksynth-info">Click a start position to draw its optimal path.</div>
<script type="application/json" id="ksynth-data">{data}</script>
<script>{js}</script>
</body>
</html>
"""


def to_html(
    maps: SynthesisMap | Sequence[SynthesisMap],
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
) -> FsPath:
    """Write an interactive, self-contained HTML page of one or more synthesis slices.

    The page needs no network: plotly.js and the data are embedded (see the module
    docstring for what it shows and how the data are stored).

    Parameters
    ----------
    maps : SynthesisMap, sequence of SynthesisMap, or xarray.Dataset
        One slice, or slices of one system at different start headings θ; the θ slider
        follows the sequence order. An atlas (the Dataset of :func:`ksynth.atlas` or
        ``open_atlas``, or maps' ``to_xarray()`` concatenated along ``theta``) shows each
        of its slices (regions, hover and paths; an atlas stores no switching curves).
    path : str or os.PathLike
        The HTML file to write (its folder must exist).
    title : str, optional
        Page title; defaults to ``"<system name>: control synthesis"``.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    DomainError, ShapeError, ControlSetError
        ``maps`` is not a map or a sequence of maps, is empty, or mixes systems.
    FileFormatError
        ``path`` is not a file name, is a directory, or its folder does not exist.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from ksynth import synthesis, systems
    >>> from ksynth.view import to_html
    >>> m = synthesis(systems.dubins(), 0.0, resolution=21)
    >>> out = to_html(m, pathlib.Path(tempfile.mkdtemp()) / "view.html")
    >>> out.suffix, out.stat().st_size > 1_000_000      # plotly.js is embedded
    ('.html', True)
    """
    ms = _maps(maps)
    out = _out_path(path)
    if title is not None and not isinstance(title, str):
        raise DomainError(f"title must be a string, got {type(title).__name__}")
    import html as _html

    import plotly.io as pio

    fig, meta = _build(ms, interactive=True)
    plot = pio.to_html(
        fig,
        include_plotlyjs=True,
        full_html=False,
        div_id=_DIV,
        config={
            "displaylogo": False,
            "responsive": False,
            "toImageButtonOptions": {"format": "svg", "filename": "ksynth-synthesis"},
        },
    )
    data = json.dumps(_page_data(ms, meta), allow_nan=False, separators=(",", ":"))
    data = data.replace("</", "<\\/")
    text = _PAGE.format(
        title=_html.escape(title or f"{ms[0].system.name}: control synthesis"),
        plot=plot,
        data=data,
        js=_JS.replace("__DIV__", _DIV),
    )
    out.write_text(text, encoding="utf-8")
    return out


# -- one spatial path in 3-D ---------------------------------------------------------------


def path_figure(path: Any, *, frames: int = 6) -> Any:
    """A plotly 3-D figure of a spatial path: one colour per control, body frames along it.

    Parameters
    ----------
    path : Path
        A spatial path (``path.dim == 3``), e.g. from ``ksynth.shortest_path(airplane, …)``.
    frames : int
        Body frames (x red, y green, z blue) at this many evenly spaced times, both ends
        included (>= 2).

    Returns
    -------
    plotly.graph_objects.Figure
        One ``Scatter3d`` line per segment (the exact flow sampled, not a polyline through
        the switching poses: :meth:`ksynth.Path.sample`), the start and end marked, equal
        axis scales; hover shows the control and the time along the path.

    Raises
    ------
    DimensionMismatchError
        If the path is planar (draw those with :func:`ksynth.plot.plot_path`).
    """
    import plotly.graph_objects as go

    from .errors import DimensionMismatchError
    from .path import Path

    if not isinstance(path, Path):
        raise DomainError(f"path must be a ksynth Path, got {type(path).__name__}")
    if path.dim != 3:
        raise DimensionMismatchError("path_figure draws spatial paths; use ksynth.plot.plot_path")
    if int(frames) != frames or frames < 2:
        raise DomainError(f"frames must be an integer >= 2, got {frames!r}")
    names = path.system.names
    colours = control_colours(len(names))
    fig = go.Figure()
    poses = path.poses()
    t0 = 0.0
    shown: set[str] = set()
    for i, (c, t) in enumerate(path.segments):
        if t <= 0:
            continue
        seg = Path(path.system, poses[i], [(c, t)]).sample()
        p = seg[:, :3, 3]
        times = t0 + np.linspace(0.0, t, len(p))
        fig.add_trace(
            go.Scatter3d(
                x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines",
                line={"color": colours[names.index(c.name)], "width": 6},
                name=f"control {c.name}", legendgroup=c.name, showlegend=c.name not in shown,
                customdata=times, hovertemplate=f"{c.name}<br>t = %{{customdata:.4g}}<extra></extra>",
            )
        )  # fmt: skip
        shown.add(c.name)
        t0 += t
    pts = path.sample()[:, :3, 3]
    size = 0.08 * max(float(np.ptp(pts, axis=0).max()), 1e-3)
    axes_colour = ("#d62728", "#2ca02c", "#1f77b4")
    for k, col in enumerate(axes_colour):
        xs: list[float | None] = []
        ys: list[float | None] = []
        zs: list[float | None] = []
        for q in path.sample(n=int(frames)):
            a, b = q[:3, 3], q[:3, 3] + size * q[:3, k]
            xs += [float(a[0]), float(b[0]), None]
            ys += [float(a[1]), float(b[1]), None]
            zs += [float(a[2]), float(b[2]), None]
        fig.add_trace(go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", line={"color": col, "width": 3},
                                   name=f"body {'xyz'[k]} axis", hoverinfo="skip"))  # fmt: skip
    ends = np.stack([poses[0][:3, 3], path.end()[:3, 3]])
    fig.add_trace(go.Scatter3d(x=ends[:, 0], y=ends[:, 1], z=ends[:, 2], mode="markers+text",
                               text=["start", "end"], marker={"size": 4, "color": "black"},
                               name="start, end"))  # fmt: skip
    fig.update_layout(
        scene={
            "aspectmode": "data",
            "xaxis_title": "x",
            "yaxis_title": "y",
            "zaxis_title": "z",
            "camera": {"eye": {"x": 1.25, "y": -1.9, "z": 1.1}},
        },
        title=f"{path.system.name}: {path.word}, length {path.length:.6g}",
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
    )
    return fig


def path_to_html(path: Any, out: str | os.PathLike[str], *, frames: int = 6) -> FsPath:
    """Write :func:`path_figure` as a self-contained HTML page (plotly.js embedded, no network).

    Returns the file written; raises as :func:`path_figure`, and :class:`FileFormatError`
    when ``out`` is not a writable file name.
    """
    import plotly.io as pio

    fig = path_figure(path, frames=frames)
    target = _out_path(out)
    target.write_text(pio.to_html(fig, include_plotlyjs=True, full_html=True), encoding="utf-8")
    return target
