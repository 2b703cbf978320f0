"""The viewer's HTML page: plotly.js, the slices as base64 JSON, and a click-to-path script.

See :mod:`ksynth.view` for what the page shows and how its data are stored.
"""

from __future__ import annotations

import base64
import json
import os
from collections.abc import Sequence
from pathlib import Path as FsPath
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import DomainError
from .synthesis.map import SynthesisMap
from .view_data import _maps, _out_path, path_slots
from .view_figure import _build

__all__ = ["to_html"]


_BODY_POSES = 6  # body outlines drawn along a clicked path, start and end included


def _b64(a: NDArray[Any], dtype: str) -> dict[str, Any]:
    arr = np.ascontiguousarray(a, dtype=np.dtype(dtype).newbyteorder("<"))
    return {
        "dtype": dtype.lstrip("<"),
        "shape": list(arr.shape),
        "b64": base64.b64encode(arr.tobytes()).decode("ascii"),
    }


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
