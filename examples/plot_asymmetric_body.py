"""
An asymmetric body through the generic search
=============================================

Any planar body whose controls are rotations about body-fixed centres and translations
has shortest paths made of those motions (Pontryagin's maximum principle with a finite
control set). This body is a lopsided car: it drives forward, turns left tightly and
right widely, and its reference point (the body origin, where the arrows are drawn) sits
ahead of the axle that carries both turning centres. No closed form is known; :func:`ksynth.shortest_path` runs the certified PMP
search and returns a path whose certificate holds.
"""

import matplotlib.pyplot as plt

import ksynth
from ksynth import Control, System
from ksynth.plot import plot_path

body = System(
    (
        Control.translation((1.0, 0.0), name="F"),
        Control.rotation(center=(-0.4, 0.6), omega=1.5, name="A"),  # left, tight
        Control.rotation(center=(-0.4, -1.5), omega=-0.6, name="C"),  # right, wide
    ),
    name="lopsided body",
)

starts = [(2.0, 1.5, 0.0), (-2.0, 1.0, 1.0), (0.5, -2.5, -2.0), (-1.5, -1.0, 3.0)]
fig, axes = plt.subplots(2, 2, figsize=(9, 9))
for ax, start in zip(axes.ravel(), starts, strict=True):
    path = ksynth.shortest_path(body, start, (0.0, 0.0, 0.0))
    plot_path(path, ax, circles=True, pose_size=0.35)
    ok = path.certificate().ok
    ax.set_title(f"from {start}: {path.word}\nlength {path.length:.4f}, certified: {ok}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7, loc="best")
fig.suptitle("Shortest paths of a lopsided body to the origin (dashed: turning circles)")
fig.tight_layout()
