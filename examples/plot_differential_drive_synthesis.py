"""
A differential drive on the slice θ = 0
=======================================

A differential drive with unit wheel speed (spin rate W = 1) has four extremal controls:
forward ``F``, backward ``B`` and the spins in place ``L`` and ``R`` (Balkcom & Mason
2002). ksynth has no closed-form synthesis for it: the map is computed by continuation —
certified searches seed a few nodes, Newton on each word's Lagrange system carries the
paths to the neighbouring nodes, and the words are compared at every node. The resolution
is kept small here (61 × 61 nodes) because continuation costs milliseconds per node.
"""

import matplotlib.pyplot as plt

import ksynth
from ksynth import systems

dd = systems.differential_drive()
m = ksynth.synthesis(dd, 0.0, extent=(-2.5, 2.5, -2.5, 2.5), resolution=61)

fig, ax = plt.subplots(figsize=(7.5, 7))
m.plot(ax)
ax.set_title("Differential drive, θ = 0 (Balkcom & Mason 2002)")
ax.set_xlabel("start x (units of the wheel distance b = 1/W)")
ax.set_ylabel("start y")
fig.tight_layout()

# %%
# Every node's outcome (a continued path is certified before it is kept):

print(m.status_counts())

# %%
# One optimal path, from ``(0, 1, 0)``: spin right, drive forward, spin left, back up
# (RFLB; the reverse segment is dashed).

from ksynth.plot import plot_path  # noqa: E402

q = ksynth.shortest_path(dd, (0.0, 1.0, 0.0), (0.0, 0.0, 0.0))
ax = plot_path(q, pose_size=0.12)
ax.set_title(f"{q.word}: length {q.length:.6f}")
