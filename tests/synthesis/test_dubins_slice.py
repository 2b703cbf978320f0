"""Dubins synthesis slices against the geometry of references §5.3 and the closed forms."""

import numpy as np
import pytest

from ksynth import dubins, systems
from ksynth.synthesis import synthesis

T = frozenset({"LSL", "RSR"})
C = frozenset({"LRL", "RLR"})


@pytest.fixture(scope="module")
def slice0():
    return synthesis(systems.dubins(1.0), 0.0, extent=(-4, 4, -4, 4), resolution=161)


def curves_of(m, kind, a, b):
    want = {frozenset(a), frozenset(b)}
    return [c for c in m.curves if c.kind == kind and set(c.sides) == want]


def test_labels_are_the_four_of_references(slice0):
    # labels with interior nodes (all four neighbours alike) are 2-D regions; the rest lie
    # on curves sampled exactly (the S ray, nodes on the circles)
    t = slice0.tie
    inner = (t[1:-1, 1:-1] == t[:-2, 1:-1]) & (t[1:-1, 1:-1] == t[2:, 1:-1])
    inner &= (t[1:-1, 1:-1] == t[1:-1, :-2]) & (t[1:-1, 1:-1] == t[1:-1, 2:])
    big = {slice0.tie_classes[j] for j in np.unique(t[1:-1, 1:-1][inner])}
    assert big == {frozenset({"LSR"}), frozenset({"RSL"}), T, C}


def test_tie_region_length_is_two_pi_plus_distance(slice0):
    m = slice0
    mask = m.region(T).mask & (np.hypot(*np.meshgrid(m.x, m.y)) > 1e-9)
    xx, yy = np.meshgrid(m.x, m.y)
    np.testing.assert_allclose(m.length[mask], 2 * np.pi + np.hypot(xx, yy)[mask], rtol=1e-12)


def test_s_on_the_negative_x_axis(slice0):
    m = slice0
    j = int(np.flatnonzero(np.abs(m.y) < 1e-12)[0])
    for i in np.flatnonzero(m.x < -1e-9):
        assert {"LSL", "RSR", "LSR", "RSL"} <= m.label(j, i)
        assert m.length[j, i] == pytest.approx(-m.x[i], rel=1e-12)
        p = m.path(j, i)
        assert p.names == ("S",)


def test_jump_curves_are_left_halves_of_the_two_circles(slice0):
    m = slice0
    for sign, lsr in ((-1, "LSR"), (1, "RSL")):
        jumps = [c for c in m.curves if c.kind == "jump" and any(lsr in s for s in c.sides)]
        pts = np.concatenate([c.points for c in jumps if len(c.points) > 3])
        assert len(pts) > 100
        # on the circle of radius 2 centred (0, ±2), left half (x <= 0 up to the triple point)
        np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1] - 2 * sign), 2.0, atol=1e-9)
        assert np.all(pts[:, 0] <= 1e-9)
        # the value jumps across: compare both sides of each point
        for p in pts[::10]:
            r = p - [0, 2 * sign]  # outward normal of the circle
            r /= np.linalg.norm(r)
            inside = dubins.distance([*(p - 1e-6 * r), 0], (0, 0, 0))
            outside = dubins.distance([*(p + 1e-6 * r), 0], (0, 0, 0))
            assert abs(inside - outside) > 1e-3


def test_gamma_is_a_cut_tending_to_minus_two(slice0):
    m = slice0
    (gamma,) = curves_of(m, "cut", {"LSR"}, T)
    pts = gamma.points
    assert pts[:, 0].min() == pytest.approx(2.0, abs=0.06)
    assert np.all(pts[:, 1] < -2.0)
    far = pts[np.argmax(pts[:, 0])]
    assert far[0] == pytest.approx(4.0, abs=0.06)
    assert -2.1 < far[1] < -2.0
    # monotone towards y = -2 as x grows
    order = np.argsort(pts[:, 0])
    assert np.all(np.diff(pts[order, 1]) > -1e-9)
    # the defining equation, with the closed form: L_LSR = L_RSR
    L = dubins.all_words(np.c_[pts, np.zeros(len(pts))], (0, 0, 0))
    np.testing.assert_allclose(L[:, 2], L[:, 1], rtol=0, atol=1e-8)


def test_gamma_tangent_is_perpendicular_to_k_difference(slice0):
    # references §2.9: slope 0.05005 at (3, -2.0738)
    (gamma,) = curves_of(slice0, "cut", {"LSR"}, T)
    i = np.argmin(np.linalg.norm(gamma.points - [3.0, -2.0738], axis=1))
    assert np.linalg.norm(gamma.points[i] - [3.0, -2.0738]) < 0.05
    t = gamma.tangents[i]
    assert t[1] / t[0] == pytest.approx(0.05005, abs=2e-3)
    # and it agrees with the direction of the located points themselves
    d = gamma.points[i + 1] - gamma.points[i - 1]
    d /= np.linalg.norm(d)
    assert abs(t[0] * d[1] - t[1] * d[0]) < 1e-3


def test_equal_cost_curve_between_the_ties(slice0):
    m = slice0
    for sign in (-1, 1):
        (cut,) = [c for c in curves_of(m, "cut", T, C) if np.sign(c.points[0, 1]) == sign]
        pts = cut.points
        L = dubins.all_words(np.c_[pts, np.zeros(len(pts))], (0, 0, 0))
        np.testing.assert_allclose(L[:, 0], L[:, 5], rtol=0, atol=1e-8)  # LSL = LRL
        # symmetric in x, crosses x = 0 near y = ∓2.96, ends near (±2, ∓2.2)
        y0 = np.interp(0.0, *pts[np.argsort(pts[:, 0])].T)
        assert y0 == pytest.approx(sign * 2.96, abs=0.01)
        assert np.abs(pts[:, 0]).max() == pytest.approx(2.0, abs=0.1)


@pytest.mark.parametrize("theta", [0.7, -2.0, np.pi])
@pytest.mark.parametrize("radius", [1.0, 0.6])
def test_every_label_equals_shortest(theta, radius):
    m = synthesis(systems.dubins(radius), theta, extent=(-3, 3, -3, 3), resolution=61)
    xx, yy = np.meshgrid(m.x, m.y)
    sp = dubins.shortest(np.stack([xx, yy, np.full_like(xx, theta)], -1), (0, 0, 0), radius)
    np.testing.assert_allclose(m.length, sp.length, rtol=1e-12)
    tied = np.array([[m.label(j, i) for i in range(len(m.x))] for j in range(len(m.y))])
    for j in range(0, len(m.y), 5):
        for i in range(0, len(m.x), 5):
            assert set(sp.tie_names((j, i))) == set(tied[j, i])
    # every located curve point satisfies its defining property
    for c in m.curves:
        P = np.c_[c.points, np.full(len(c.points), theta)]
        L = dubins.all_words(P, (0, 0, 0), radius)
        if c.kind == "cut":
            a = [dubins.WORDS.index(w) for w in c.sides[0]]
            b = [dubins.WORDS.index(w) for w in c.sides[1]]
            la, lb = L[:, a].min(axis=1), L[:, b].min(axis=1)
            np.testing.assert_allclose(la, lb, rtol=0, atol=1e-8)
        if c.kind == "jump":
            # the optimal length is discontinuous: it varies by more than 1e-3 on a tiny circle
            ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
            ring = 1e-7 * radius * np.stack([np.cos(ang), np.sin(ang)], -1)
            for p in c.points:
                q = np.c_[p + ring, np.full(len(ring), theta)]
                d = dubins.distance(q, (0, 0, 0), radius)
                assert np.ptp(d) > 1e-3


def test_multipliers_give_the_value_gradient(slice0):
    # ∇_p T = -k away from curves (references §2.9): central differences of the closed form
    m = slice0
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        j, i = rng.integers(5, len(m.y) - 5), rng.integers(5, len(m.x) - 5)
        if np.ptp(m.tie[j - 1 : j + 2, i - 1 : i + 2]) or not np.all(np.isfinite(m.k[j, i])):
            continue
        h = 1e-6
        p = np.array([m.x[i], m.y[j], 0.0])
        gx = (dubins.distance(p + [h, 0, 0], 0 * p) - dubins.distance(p - [h, 0, 0], 0 * p)) / (
            2 * h
        )
        gy = (dubins.distance(p + [0, h, 0], 0 * p) - dubins.distance(p - [0, h, 0], 0 * p)) / (
            2 * h
        )
        np.testing.assert_allclose([gx, gy], -m.k[j, i], atol=1e-6)
        checked += 1
    assert checked > 100


def test_bad_input():
    from ksynth.errors import DimensionMismatchError, DomainError, NonFiniteError

    with pytest.raises(NonFiniteError, match="theta"):
        synthesis(systems.dubins(), np.nan)
    with pytest.raises(DomainError, match="extent"):
        synthesis(systems.dubins(), 0.0, extent=(1, -1, 0, 1))
    with pytest.raises(DomainError, match="resolution"):
        synthesis(systems.dubins(), 0.0, resolution=1)
    with pytest.raises(DimensionMismatchError, match="planar"):
        synthesis(systems.airplane(), 0.0, resolution=5)
