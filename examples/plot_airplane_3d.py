"""
3-D paths: the Dubins airplane
==============================

A Dubins-like airplane flies forward at unit speed and turns with radius 1 in yaw (``L``,
``R``) or pitch (``U`` nose up, ``D`` nose down). Its shortest paths are found by the
spatial word search (:mod:`ksynth.spatial_search`): Levenberg–Marquardt reaches the goal
for each word of controls, Newton solves the Lagrange conditions on the six multipliers
``(k, J)``, and a control is inserted where the maximum condition fails.

Left: a climb in the vertical plane, ``U S D``, whose certificate holds. Right: a goal
off both planes, where no shortest path exists. A yaw turn and a pitch turn whose axes meet
can be alternated ever faster (chattering); in the limit the airplane turns about the
meeting point, a *relaxed* control such as ``L+U`` that is not one of its own. ksynth
raises :class:`ksynth.errors.NoMinimizerError` and attaches the relaxed path, which is
drawn here: its time is the infimum that real paths approach but never attain.

Each query takes a few seconds (plus about 40 s of numba compilation on first use).
"""

import matplotlib.pyplot as plt
import numpy as np

import ksynth
from ksynth import se3, systems
from ksynth.errors import NoMinimizerError
from ksynth.plot import plot_path_3d

air = systems.airplane()
fig = plt.figure(figsize=(12, 5.6))

# a climb: x, y, z, roll, pitch, yaw (negative pitch is nose up)
climb = ksynth.shortest_path(air, np.eye(4), se3.pose(3.0, 0.0, 1.0, 0.0, -0.3, 0.0))
ok = climb.meta["certificate"]["ok"]
print("climb:", climb.word, round(climb.length, 6), "certificate ok:", ok)
ax = plot_path_3d(climb, fig.add_subplot(1, 2, 1, projection="3d"))
ax.set_title(f"climb to (3, 0, 1), pitch up 0.3: {climb.word}\nlength {climb.length:.4f}")
ax.view_init(elev=12, azim=-75)  # nearly side-on: the climb is in the x-z plane
ax.legend(fontsize=8)

# a goal off both planes: the infimum is only approached by chattering
try:
    ksynth.shortest_path(air, np.eye(4), se3.pose(3.0, 1.0, 1.0, 0.0, 0.0, 0.0))
except NoMinimizerError as err:
    relaxed = err.relaxed_path
    print("relaxed:", relaxed.word, round(err.infimum, 6), "certified:", err.certified)
    print("best path of the airplane's own controls:", round(err.best_path_length, 6))
    ax = plot_path_3d(relaxed, fig.add_subplot(1, 2, 2, projection="3d"))
    title = f"to (3, 1, 1), level: no minimizer\nrelaxed path {relaxed.word}"
    ax.set_title(f"{title}, infimum {err.infimum:.4f}")
    ax.legend(fontsize=8)
fig.tight_layout()
