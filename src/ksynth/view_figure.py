"""The plotly figure of one or more synthesis slices: regions, typed curves, goal, θ slider."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .style import CURVE_STYLE
from .synthesis.map import SynthesisMap
from .view_data import _hover_text, _label, _Labels, _maps, _theta_text, _title

__all__ = ["figure"]


_GOAL_COLOUR = "#000000"
_PATH_COLOUR = "#3B0F70"


_LEGEND_AREA = 0.002  # labels covering less of the window (rays sampled exactly) get no entry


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


def _plotly() -> Any:
    try:
        import plotly.graph_objects as go
    except ImportError as exc:  # pragma: no cover - exercised without the extra
        raise ImportError(
            "ksynth.view needs plotly: pip install 'ksynth[view]' (or plotly>=5.18)"
        ) from exc
    return go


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
