"""The README's main job (``ksynth demo``): the classic syntheses on the slice θ = 0.

Three panels, each a control synthesis with the goal at the origin with heading 0, the start
heading 0 and the start position ``(x, y)`` varying, with its typed switching curves:

* the Dubins car (Bui, Souères, Boissonnat & Laumond 1994), exact from the closed form, with
  one optimal path per large region;
* the Reeds–Shepp car (Souères & Laumond 1996), exact from the closed form; its distance is
  continuous, so it has no jump curves;
* a differential drive with spin rate 1 (Balkcom & Mason 2002), by continuation from
  certified searches (no closed-form synthesis is used), on a coarser grid and a smaller
  window, with one optimal path per large region.

The cars have turning radius 1, so lengths are in turning radii; the differential drive's
unit is its wheel distance ``b = 1/W``.
"""

from __future__ import annotations

from pathlib import Path as FsPath
from typing import Any

import numpy as np

from . import systems
from .synthesis import SynthesisMap, synthesis

#: Grid of the differential drive's panel: continuation costs milliseconds per node, so it
#: is coarser than the closed forms' grid (61² nodes: about 25 s on a 2-core machine).
DD_RESOLUTION = 61
DD_EXTENT = (-2.5, 2.5, -2.5, 2.5)


def _interior_node(m: SynthesisMap, j: int) -> tuple[int, int] | None:
    """A node of region ``j`` far from its border (largest square of equal labels)."""
    mask = m.tie == j
    depth = mask.astype(int)
    # erode until empty; the last non-empty layer is the deepest part
    last = None
    while depth.any():
        last = depth
        d = depth.astype(bool)
        d[1:-1, 1:-1] &= d[:-2, 1:-1] & d[2:, 1:-1] & d[1:-1, :-2] & d[1:-1, 2:]
        d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = False
        depth = d.astype(int)
    if last is None:
        return None
    jj, ii = np.nonzero(last)
    k = len(jj) // 2
    return int(jj[k]), int(ii[k])


def _draw_paths(ax: Any, m: SynthesisMap, min_area: float, pose_size: float) -> None:
    """One optimal path per region of at least ``min_area``, labelled with its word."""
    from .plot import plot_path

    for j, region in enumerate(m.regions):
        if region.area < min_area:
            continue
        node = _interior_node(m, j)
        if node is None:
            continue
        path = m.path(*node)
        plot_path(path, ax, linewidth=1.4, pose_size=pose_size)
        ax.annotate(path.word, path.start[:2], textcoords="offset points",
                    xytext=(4, 6), fontsize=8)  # fmt: skip


def draw_demo(
    out: str | FsPath = "ksynth-demo.png",
    resolution: int = 401,
    dd_resolution: int = DD_RESOLUTION,
) -> FsPath:
    """Compute the three syntheses and draw them into ``out`` (PNG); returns the file path.

    Parameters
    ----------
    out : str or path
        The PNG file to write.
    resolution : int
        Nodes per side of the Dubins and Reeds–Shepp grids (closed forms, on [-4, 4]²).
    dd_resolution : int
        Nodes per side of the differential drive's grid (continuation, on [-2.5, 2.5]²).

    Returns
    -------
    pathlib.Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(24, 7.6))
    panels = (
        (systems.dubins(1.0), (-4, 4, -4, 4), resolution,
         "Dubins car (Bui, Souères, Boissonnat & Laumond 1994)", "turning radii"),
        (systems.reeds_shepp(1.0), (-4, 4, -4, 4), resolution,
         "Reeds–Shepp car (Souères & Laumond 1996)", "turning radii"),
        (systems.differential_drive(), DD_EXTENT, dd_resolution,
         "differential drive, W = 1 (Balkcom & Mason 2002)", "wheel distances b = 1/W"),
    )  # fmt: skip
    for ax, (system, extent, res, title, unit) in zip(axes, panels, strict=True):
        m = synthesis(system, 0.0, extent=extent, resolution=res)
        m.plot(ax)
        if system.name.startswith("dubins"):
            _draw_paths(ax, m, min_area=0.5, pose_size=0.35)
        elif system.name.startswith("differential"):
            _draw_paths(ax, m, min_area=1.0, pose_size=0.22)
        pad = 0.0025 * (extent[1] - extent[0])
        ax.set_xlim(extent[0] - pad, extent[1] + pad)
        ax.set_ylim(extent[2] - pad, extent[3] + pad)
        ax.set_title(f"{title}\n{len(m.x)}² nodes, start heading θ = 0", fontsize=11)
        ax.set_xlabel(f"start x ({unit})")
        ax.set_ylabel(f"start y ({unit})")
    fig.suptitle(
        "ksynth: control synthesis on the slice θ = 0 (goal at the origin with heading 0; "
        "the start (x, y) varies): which optimal word applies where, and the switching "
        "curves between the regions"
    )
    fig.tight_layout()
    out = FsPath(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
