"""The README's main job: compute and draw a figure (``ksynth demo``)."""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np

from . import systems
from .path import Path


def draw_demo(out: str | FsPath = "ksynth-demo.png") -> FsPath:
    """Draw paths of each built-in planar system from given words into ``out`` (PNG).

    Returns the path of the written file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    examples = [
        (systems.dubins(1.0), [("L", 2.0), ("S", 1.5), ("R", 1.2)], "Dubins: L S R"),
        (
            systems.reeds_shepp(1.0),
            [("L+", 1.0), ("R-", 1.4), ("L-", 0.8), ("S+", 1.0)],
            "Reeds–Shepp: L+ | R- L- | S+",
        ),
        (
            systems.differential_drive(),
            [("F", 1.5), ("L", np.pi / 2), ("F", 1.0), ("R", 1.0), ("B", 0.7)],
            "differential drive: F L F R B",
        ),
        (
            systems.omnidirectional(),
            [("P1", 2.0), ("T60", 1.0), ("N2", 1.5)],
            "omnidirectional: arc, axle translation, arc",
        ),
    ]
    from .plot import plot_path

    fig, axes = plt.subplots(2, 2, figsize=(10, 10))
    for ax, (system, segs, title) in zip(axes.ravel(), examples, strict=True):
        path = Path(system, (0.0, 0.0, 0.0), segs)
        plot_path(path, ax, circles=True)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("ksynth: exact paths of the built-in planar systems (start green, end red)")
    fig.tight_layout()
    out = FsPath(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
