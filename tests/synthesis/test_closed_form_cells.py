"""Closed-form slices of cars given in another body frame, at another speed, with other names.

The per-cell reductions of a closed-form slice (representative word, tie set, segments,
multipliers) run in one compiled pass (``ksynth._kernels.synthesis.closed_form_cells``).
They are checked here against independent routes: the generic PMP search for the
length, finite differences of the optimal time for ``k`` (``∇_p T = -k``, references
§2.9) and the maximum condition ``max_u H_u = 1`` at the start for ``c``.
"""

import math

import numpy as np
import pytest

import ksynth
from ksynth import pmp, systems
from ksynth.controls import Control, System
from ksynth.synthesis import synthesis


def _moved(system: System, h, speed: float) -> System:
    """``system`` seen from a body frame ``h = (x, y, φ)`` away, every twist times ``speed``."""
    ca, sa = math.cos(h[2]), math.sin(h[2])
    out = []
    for c in system.controls:
        vx, vy, w = (speed * v for v in c.twist)
        v = np.array([ca * vx - sa * vy, sa * vx + ca * vy]) - w * np.array([-h[1], h[0]])
        out.append(Control("u" + c.name, (float(v[0]), float(v[1]), w)))
    return System(tuple(out), name=f"moved {system.name}")


@pytest.mark.parametrize(
    "base, h, speed, theta",
    [
        (systems.dubins(1.3), (0.4, -0.7, 0.9), 2.0, 0.6),
        (systems.reeds_shepp(0.8), (-0.3, 0.5, -2.0), 0.5, -1.9),
    ],
)
def test_cells_against_search_gradient_and_maximum_condition(base, h, speed, theta):
    car = _moved(base, h, speed)
    m = synthesis(car, theta, extent=(-3, 3, -3, 3), resolution=41)
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(80):
        j, i = (int(v) for v in rng.integers(2, 39, size=2))
        if np.ptp(m.tie[j - 1 : j + 2, i - 1 : i + 2]) or not np.all(np.isfinite(m.k[j, i])):
            continue  # near a switching curve the gradient is one-sided
        start = np.array([m.x[i], m.y[j], theta])
        want = ksynth.shortest_path(car, start, (0, 0, 0), method="pmp").length
        assert m.length[j, i] == pytest.approx(want, rel=1e-8)
        eps = 1e-6

        def time(p):
            return ksynth.shortest_path(car, p, (0, 0, 0)).length

        grad = [
            (time(start + d) - time(start - d)) / (2 * eps)
            for d in (np.array([eps, 0, 0]), np.array([0, eps, 0]))
        ]
        np.testing.assert_allclose(grad, -m.k[j, i], atol=1e-5)
        mu = np.array([m.k[j, i][0], m.k[j, i][1], m.c[j, i]])
        hs = np.asarray(pmp.hamiltonian(car, mu, start)).ravel()
        assert hs.max() == pytest.approx(1.0, abs=1e-9)
        checked += 1
        if checked >= 25:
            break
    assert checked >= 15
