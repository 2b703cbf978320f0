"""Every orientation slice θ = kπ/8 builds, with finite lengths that match independent oracles.

Regression: Reeds–Shepp θ = ±π and Dubins θ = ±π/2 raised ``NonFiniteError: start must be
finite`` from inside the cut-curve tracer (the multiplier ``k`` is not unique, or equal on
both sides, at some cut points, and a NaN tangent reached the predictor). The lengths are
checked against ``dubins.distance`` / ``reeds_shepp.distance`` (tested against OMPL) and the
differential drive against the Balkcom–Mason closed form.
"""

import math

import numpy as np
import pytest

from ksynth import dubins, reeds_shepp, synthesis, systems
from ksynth.synthesis import curves as _curves
from ksynth.synthesis.oracle import ClosedForm
from oracles.diff_drive import time as bm_time

THETAS = [k * math.pi / 8 for k in range(-8, 9)]


def _check_curves(m):
    for c in m.curves:
        assert np.all(np.isfinite(c.points))
        assert np.all(np.isfinite(c.tangents)), c
        n = np.linalg.norm(c.tangents, axis=1)
        np.testing.assert_allclose(n[c.tangent_known], 1.0, rtol=1e-9)
        assert np.all(n[~c.tangent_known] == 0.0)
        # a tangent is missing only where no neighbour gives one: a curve of one point
        assert c.tangent_known.all() or len(np.unique(c.points, axis=0)) == 1


@pytest.mark.parametrize(
    ("make", "module"), [(systems.dubins, dubins), (systems.reeds_shepp, reeds_shepp)]
)
@pytest.mark.parametrize(("radius", "resolution"), [(1.0, 30), (1.0, 41), (2.0, 41)])
def test_every_slice_builds_and_matches_the_closed_form(make, module, radius, resolution):
    for theta in THETAS:
        m = synthesis(make(radius), theta, resolution=resolution)
        xx, yy = np.meshgrid(m.x, m.y)
        ref = module.distance(np.stack([xx, yy, np.full_like(xx, theta)], -1), (0, 0, 0), radius)
        assert np.all(np.isfinite(m.length))
        np.testing.assert_allclose(m.length, ref, rtol=1e-10, atol=1e-12)
        _check_curves(m)


@pytest.mark.parametrize(
    ("make", "theta", "resolution"),
    [
        (systems.reeds_shepp, math.pi, 201),  # the reported cases
        (systems.reeds_shepp, -math.pi, 61),
        (systems.reeds_shepp, math.pi - 1e-9, 101),
        (systems.dubins, math.pi / 2, 201),
        (systems.dubins, -math.pi / 2, 201),
    ],
)
def test_reported_slices(make, theta, resolution):
    m = synthesis(make(1.0), theta, resolution=resolution)
    assert np.all(np.isfinite(m.length))
    _check_curves(m)


def test_dubins_radius_2_quarter_turn_all_resolutions():
    for resolution in (41, 101, 301):
        m = synthesis(systems.dubins(2.0), math.pi / 2, resolution=resolution)
        xx, yy = np.meshgrid(m.x, m.y)
        ref = dubins.distance(np.stack([xx, yy, np.full_like(xx, math.pi / 2)], -1), (0, 0, 0), 2.0)
        np.testing.assert_allclose(m.length, ref, rtol=1e-10, atol=1e-12)
        _check_curves(m)


def test_cut_normal_falls_back_where_the_multiplier_vanishes():
    # RS θ = π at (1.98997, -0.2): R-|L+|R- and R+|L-|R+ tie at length π with k = 0 for
    # both, so k_a - k_b gives no normal; the fallback never returns a non-finite predictor.
    o = ClosedForm.for_system(systems.reeds_shepp())
    from ksynth.synthesis.map import _slice_functions

    lengths, word_k = _slice_functions(o, math.pi)
    p = np.array([[1.98997, -0.2]])
    wa = np.array([o.words.index("R- | L+ | R-")], dtype=np.intp)
    wb = np.array([o.words.index("R+ | L- | R+")], dtype=np.intp)
    assert not np.linalg.norm(_curves.cut_normal(word_k, p, wa, wb)) >= _curves.MIN_NORMAL
    nrm = _curves.robust_cut_normal(lengths, word_k, p, wa, wb)
    t = _curves.unit_perp(nrm)
    assert np.all(np.isfinite(t)) or np.all(np.isnan(t))
    q, ok = _curves.newton_cut(lengths, word_k, np.array([[np.nan, 0.0], [1.98997, -0.2]]),
                               np.repeat(wa, 2), np.repeat(wb, 2))  # fmt: skip
    assert not ok[0] and np.all(np.isfinite(q[1]))
    dense, _ = _curves.densify_cut(lengths, word_k, np.array([[1.98997, -0.2], [2.0, 0.0]]),
                                   int(wa[0]), int(wb[0]))  # fmt: skip
    assert np.all(np.isfinite(dense))


# continuation is slow (θ = ±π the slowest): five slices, ±π included
@pytest.mark.parametrize("theta", [-math.pi, -math.pi / 2, math.pi / 4, 3 * math.pi / 4, math.pi])
def test_diff_drive_slices_match_balkcom_mason(theta):
    dd = systems.differential_drive(spin_rate=1.0)
    m = synthesis(dd, theta, extent=(-3, 3, -3, 3), resolution=21)
    ref = np.array([[bm_time(np.array([x, y, theta]), np.zeros(3)) for x in m.x] for y in m.y])
    assert np.all(np.isfinite(m.length))
    np.testing.assert_allclose(m.length, ref, rtol=1e-8, atol=1e-12)
    _check_curves(m)
