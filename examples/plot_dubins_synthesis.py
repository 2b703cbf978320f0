"""
The Dubins car on the slice θ = 0
=================================

The exact control synthesis of the Dubins car (forward only, turning radius ρ = 1) on the
slice θ = 0: the goal is the origin with heading 0, the start heading is 0 and the start
position ``(x, y)`` varies. Each colour is the region of one optimal word (or of a class of
tied words, such as LSL = RSR); the lines are the switching curves between regions — cut
curves where two different optimal paths have the same length, jump curves where the
optimal length is discontinuous, degenerate curves where a segment shrinks to zero. This is
the picture of Bui, Souères, Boissonnat & Laumond (1994).

The map is computed from the closed forms at every node and the curves are located by root
finding between nodes (:func:`ksynth.synthesis`).
"""

import matplotlib.pyplot as plt

import ksynth
from ksynth import systems

m = ksynth.synthesis(systems.dubins(1.0), 0.0, extent=(-4, 4, -4, 4), resolution=301)

fig, ax = plt.subplots(figsize=(7.5, 7))
m.plot(ax)
ax.set_title("Dubins car, θ = 0 (Bui, Souères, Boissonnat & Laumond 1994)")
ax.set_xlabel("start x (turning radii)")
ax.set_ylabel("start y (turning radii)")
fig.tight_layout()

# %%
# The regions by optimal word, with their areas (in squared turning radii) inside the frame:

for region in sorted(m.regions, key=lambda r: -r.area)[:8]:
    print(f"{region.name:<12} area {region.area:6.2f}")

# %%
# A start and its optimal path: the classifier reports the region and the evidence.

c = ksynth.classify(systems.dubins(1.0), (1.0, 1.0, 0.0))
print(c)
