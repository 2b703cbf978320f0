"""Closed-form slices of cars given in another body frame, at another speed, with other names.

The per-cell reductions of a closed-form slice (representative word, tie set, segments,
multipliers) run in one compiled pass that also computes each cell's word lengths
(``ksynth._kernels.synthesis.dubins_cells``, ``reeds_shepp_cells``). They are checked here
bit for bit against the route through the all-word arrays (``closed_form_cells``), and
against independent routes: the generic PMP search for the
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
from ksynth.synthesis.map import _closed_form_cells, _closed_form_cells_batched
from ksynth.synthesis.oracle import ClosedForm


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


def _bits(a):
    a = np.ascontiguousarray(a)
    return a.view(np.uint64) if a.dtype == np.float64 else a


@pytest.mark.parametrize(
    "car",
    [
        systems.dubins(),
        _moved(systems.dubins(1.3), (0.4, -0.7, 0.9), 2.0),
        systems.reeds_shepp(),
        _moved(systems.reeds_shepp(0.8), (-0.3, 0.5, -2.0), 0.5),
    ],
    ids=["dubins", "moved-dubins", "reeds-shepp", "moved-reeds-shepp"],
)
@pytest.mark.parametrize("theta", [0.0, -2.3, math.pi, 1e7])
def test_fused_cells_equal_the_all_word_route_bit_for_bit(car, theta):
    closed = ClosedForm.for_system(car)
    x = np.linspace(-4, 4, 67)  # includes x = 0 and the nodes of the degenerate cases
    y = np.linspace(-3, 4, 57)
    new = _closed_form_cells(closed, theta, x, y)
    old = _closed_form_cells_batched(closed, theta, x, y)
    for a, b in zip(new, old, strict=True):
        assert a.shape == b.shape and a.dtype == b.dtype
        assert np.array_equal(_bits(a), _bits(b))
    # written into caller-owned arrays: the same bits
    ny, nx, k = len(y), len(x), closed.slot_table.shape[1]
    out = (np.empty((ny, nx), np.int16), np.empty((ny, nx)), np.empty((ny, nx, k)),
           np.empty((ny, nx, len(closed.words)), bool), *np.empty((3, ny, nx)))  # fmt: skip
    _closed_form_cells(closed, theta, x, y, out=out)
    want = (*old[:4], old[4][..., 0], old[4][..., 1], old[4][..., 2])
    for a, b in zip(out, want, strict=True):
        assert np.array_equal(_bits(a), _bits(b))
