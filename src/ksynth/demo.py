"""The README's main job (``ksynth demo``): compute and draw the Dubins θ = 0 synthesis.

Left: the exact synthesis of the Dubins car on the slice θ = 0 (goal at the origin with
heading 0), with its typed switching curves and one optimal path per region. Right: the
Reeds–Shepp car on the same slice, whose distance is continuous (no jump curves).
"""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np

from . import systems
from .synthesis import SynthesisMap, synthesis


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


def draw_demo(out: str | FsPath = "ksynth-demo.png", resolution: int = 401) -> FsPath:
    """Compute the two syntheses and draw them into ``out`` (PNG); returns the file path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plot import plot_path

    fig, axes = plt.subplots(1, 2, figsize=(16, 7))
    for ax, system, paths in (
        (axes[0], systems.dubins(1.0), True),
        (axes[1], systems.reeds_shepp(1.0), False),
    ):
        m = synthesis(system, 0.0, extent=(-4, 4, -4, 4), resolution=resolution)
        m.plot(ax)
        if paths:
            for j, region in enumerate(m.regions):
                if region.area < 0.5:
                    continue
                node = _interior_node(m, j)
                if node is None:
                    continue
                path = m.path(*node)
                plot_path(path, ax, linewidth=1.4, pose_size=0.35)
                ax.annotate(path.word, path.start[:2], textcoords="offset points",
                            xytext=(4, 6), fontsize=8)  # fmt: skip
        ax.set_xlim(-4.02, 4.02)
        ax.set_ylim(-4.02, 4.02)
    fig.suptitle(
        "ksynth: exact control synthesis on the slice θ = 0 (goal at the origin with "
        "heading 0; the start (x, y) varies; lengths in turning radii)"
    )
    fig.tight_layout()
    out = FsPath(out)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
