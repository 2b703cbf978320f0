"""Drawing a synthesis map (matplotlib, imported on use)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..style import CURVE_STYLE, palette

if TYPE_CHECKING:
    from .map import SynthesisMap

_DASH = {"solid": "-", "dash": "--", "dot": ":"}  # plotly dash names -> matplotlib


def _curve_style(kind: str) -> dict[str, Any]:
    colour, dash, width = CURVE_STYLE[kind]
    return {"color": colour, "ls": _DASH[dash], "lw": 0.8 * width}


def _fill(ax: Any, shape: Any, colour: Any) -> None:
    """Fill a shapely (Multi)Polygon, holes included, as vector paths."""
    import numpy as np
    import shapely
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    for part in shapely.get_parts(shape):
        if part.geom_type != "Polygon" or part.is_empty:
            continue
        rings = [np.asarray(part.exterior.coords)] + [np.asarray(r.coords) for r in part.interiors]
        path = MplPath.make_compound_path(*(MplPath(r, closed=True) for r in rings))
        ax.add_patch(PathPatch(path, facecolor=colour, edgecolor=colour, lw=0.3))


def plot_map(
    m: SynthesisMap, ax: Any = None, *, legend: bool = True, curves: bool = True,
    vector: bool | None = None,
) -> Any:  # fmt: skip
    """Regions coloured by label (legend with word names), curves by kind, the goal marked.

    The convention (goal at the origin with heading 0, start heading θ fixed) is stated by
    the caller once per figure (:data:`ksynth.synthesis.CONVENTION`); axes are in the
    units of the system's lengths (turning radii for the cars of radius 1).

    ``vector`` (default: when shapely is installed) fills the regions as polygons bounded
    by the switching curves (:func:`ksynth.synthesis.vector.vector_regions`), for figures
    that scale (the raster instead where a face failed to close, detected by
    :func:`ksynth.synthesis.vector.agrees_with_grid`); ``False`` draws the grid's labels as
    a raster.
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if ax is None:  # a figure of its own: state the convention once, above it
        from .map import CONVENTION

        fig, ax = plt.subplots(figsize=(7, 6.5))
        fig.suptitle(CONVENTION, fontsize=9)
    order = sorted(range(len(m.tie_classes)), key=lambda j: -m.regions[j].area)
    colours = palette(len(order))  # never cycles: one colour per label
    colour = {j: colours[n] for n, j in enumerate(order)}
    cmap = ListedColormap([colour[j] for j in range(len(m.tie_classes))])
    dx, dy = m.x[1] - m.x[0], m.y[1] - m.y[0]
    ext = (m.x[0] - dx / 2, m.x[-1] + dx / 2, m.y[0] - dy / 2, m.y[-1] + dy / 2)
    if vector is None:
        import importlib.util

        vector = importlib.util.find_spec("shapely") is not None
    shapes = None
    if vector:
        from .vector import agrees_with_grid, vector_regions

        shapes = vector_regions(m)
        if not agrees_with_grid(m, shapes):
            shapes = None  # a face did not close: the grid's labels are the honest picture
    if shapes is not None:
        index = {lab: j for j, lab in enumerate(m.tie_classes)}
        for lab, shape in shapes.items():
            _fill(ax, shape, colour[index[lab]])
    else:
        ax.imshow(m.tie, origin="lower", extent=ext, cmap=cmap, interpolation="nearest",
                  vmin=-0.5, vmax=len(m.tie_classes) - 0.5)  # fmt: skip
    handles: list[Any] = []
    for j in order:
        r = m.regions[j]
        if r.area < 0.002 * (ext[1] - ext[0]) * (ext[3] - ext[2]):
            continue  # measure-zero labels (rays sampled exactly) are drawn as curves
        handles.append(Patch(color=colour[j], label=r.name))
    if curves:
        for kind in CURVE_STYLE:
            style = _curve_style(kind)
            drawn = False
            for c in m.curves:
                if c.kind == kind and len(c.points) > 1:
                    ax.plot(c.points[:, 0], c.points[:, 1], **style)
                    drawn = True
                elif c.kind == kind:
                    ax.plot(c.points[:, 0], c.points[:, 1], ".", color=style["color"], ms=2)
                    drawn = True
            if drawn:
                handles.append(Line2D([], [], label=f"{kind} curve", **style))
    ax.plot([0], [0], marker=(3, 0, -90), color="k", ms=11, ls="none")
    handles.append(Line2D([], [], marker=(3, 0, -90), color="k", ls="none", label="goal (0, 0, 0)"))
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    ax.set_aspect("equal")
    ax.set_xlabel("start x")
    ax.set_ylabel("start y")
    ax.set_title(f"{m.system.name}: start heading θ = {m.theta:.4g} rad", fontsize=10)
    if legend:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                  frameon=False)  # fmt: skip
    return ax


def plot_spatial_slice(s: Any, ax: Any = None) -> Any:
    """Draw a :class:`~ksynth.synthesis.spatial.SpatialSlice`: cells coloured by word, cells
    without a minimizer hatched, the goal as a star; returns the Axes."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    if ax is None:
        ax = plt.figure(figsize=(6.4, 5.6)).add_subplot()
    used = [k for k in range(len(s.words)) if (s.word == k).any()]
    cols = palette(max(len(used), 1))
    lut = np.full(s.word.shape, np.nan)
    for n, k in enumerate(used):
        lut[s.word == k] = n
    dx = (s.x[-1] - s.x[0]) / max(len(s.x) - 1, 1)
    dy = (s.y[-1] - s.y[0]) / max(len(s.y) - 1, 1)
    ext = (s.x[0] - dx / 2, s.x[-1] + dx / 2, s.y[0] - dy / 2, s.y[-1] + dy / 2)
    ax.imshow(lut, origin="lower", extent=ext, cmap=ListedColormap(cols), vmin=-0.5,
              vmax=len(cols) - 0.5, interpolation="nearest")  # fmt: skip
    nm = s.status == 2  # STATUS.index("no_minimizer")
    if nm.any():
        ax.contourf(s.x, s.y, nm.astype(float), levels=[0.5, 1.5], colors="none",
                    hatches=["//"])  # fmt: skip
    ax.plot([0], [0], "k*", ms=10)
    ax.set_xlabel(f"start {s.plane[0]}")
    ax.set_ylabel(f"start {s.plane[1]}")
    handles = [Patch(color=cols[n], label=s.words[k]) for n, k in enumerate(used)]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{s.system.name}: starts on the {s.plane} plane")
    return ax
