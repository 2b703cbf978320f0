"""One spatial path in 3-D as a plotly figure or page: a colour per control, body frames."""

from __future__ import annotations

import os
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from .errors import DomainError
from .style import control_colours
from .view_data import _out_path

__all__ = ["path_figure", "path_to_html"]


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
