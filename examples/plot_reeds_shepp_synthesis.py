"""
The Reeds–Shepp car on the slice θ = 0
======================================

The Reeds–Shepp car may drive forwards and backwards (turning radius ρ = 1, unit speed).
Its optimal length is continuous in the start, so its θ = 0 synthesis has cut and
degenerate curves but no jump curves; the picture is symmetric under ``y → −y`` and
``x → −x`` (reversing time and mirroring). Souères & Laumond (1996) drew this synthesis;
here it is computed from the 48-word closed form at every node.
"""

import matplotlib.pyplot as plt

import ksynth
from ksynth import systems

m = ksynth.synthesis(systems.reeds_shepp(1.0), 0.0, extent=(-4, 4, -4, 4), resolution=301)

fig, ax = plt.subplots(figsize=(7.5, 7))
m.plot(ax)
ax.set_title("Reeds–Shepp car, θ = 0 (Souères & Laumond 1996)")
ax.set_xlabel("start x (turning radii)")
ax.set_ylabel("start y (turning radii)")
fig.tight_layout()

# %%
# Curves by kind: a continuous value leaves no jump curves.

kinds: dict[str, int] = {}
for curve in m.curves:
    kinds[curve.kind] = kinds.get(curve.kind, 0) + 1
print(kinds)
