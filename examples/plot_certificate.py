"""
A Pontryagin certificate
========================

Along a time-optimal path the maximum principle asks for constant multipliers
``μ = (k1, k2, c)`` such that the Hamiltonian of the control in use is 1 and no control
does better: ``H_u(q(t)) = k · R(θ) v_u + ω_u (k × p + c) <= 1`` for every control ``u`` at
every instant, with equality on the control applied. :func:`ksynth.pmp.certify` finds the
multipliers of a given path from its segments (the Lagrange conditions) and checks the
maximum condition exactly from the closed-form switching functions.

Below: the Dubins path from ``(1, 1, 0)`` to the origin, and the three Hamiltonians along
it. The active control's curve runs along ``H = 1`` and every other curve stays below it.
On the straight segment all three Hamiltonians equal 1: ``S`` is a singular arc, on which
the maximum condition alone does not pick the control (``L`` and ``R`` tie with it).
"""

import matplotlib.pyplot as plt
import numpy as np

from ksynth import dubins, pmp, systems

car = systems.dubins(1.0)
path = dubins.shortest_path((1.0, 1.0, 0.0), (0.0, 0.0, 0.0))
cert = pmp.certify(path)
print(cert)

n = 400
times = np.linspace(0.0, path.length, n)
poses = path.sample(n=n)
H = pmp.hamiltonian(car, cert.mu, poses)  # (n, 3): one column per control

fig, ax = plt.subplots(figsize=(8, 4.5))
for j, name in enumerate(car.names):
    ax.plot(times, H[:, j], label=f"H_{name}", lw=2.5 if j == 0 else 1.5)
for t in np.cumsum(path.durations)[:-1]:
    ax.axvline(t, color="0.6", lw=0.8, ls=":")
ax.axhline(1.0, color="0.3", lw=0.8, ls="--", zorder=0)
ax.set_xlabel("time along the path (turning radii)")
ax.set_ylabel("Hamiltonian")
ax.set_title(f"{path.word} from (1, 1, 0): μ = {np.round(cert.mu, 4)}, margin {cert.margin:.1e}")
ax.legend()
fig.tight_layout()
