"""The closed forms (ksynth.dubins, ksynth.reeds_shepp) at extreme magnitudes.

Rule: every answer is at least the straight-line distance, and the exact end of its path
(``Path.end()``, an independent simulation) hits the goal to a tolerance relative to the
query; out of the representable range a clear ``OutOfRangeError`` (a ``DomainError``)
is raised instead, for the scalar and the batched forms alike. Oracles: the straight-line
bound, the exact flow, OMPL 2.0.1 (moderate range, any scale), scaling invariance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ksynth import dubins, pmp
from ksynth import reeds_shepp as rs
from ksynth.errors import DomainError

MODULES = (dubins, rs)
TWO_PI = 2.0 * math.pi


def _wrapped(a: float) -> float:
    return abs(math.remainder(a, TWO_PI))


def check_extreme(mod, s, g, r):
    """Either a clear error (scalar and batch agree) or the rule of the module docstring."""
    try:
        d = mod.distance(s, g, r)
    except mod.OutOfRangeError as exc:
        assert isinstance(exc, DomainError)
        assert "radius" in str(exc) and "goal" in str(exc)
        with pytest.raises(mod.OutOfRangeError, match=r"index \(1,\)"):
            mod.distance([s, s], [s, g], r)  # the batch names the offending query
        with pytest.raises(mod.OutOfRangeError):
            mod.shortest_path(s, g, r)
        return None
    p = mod.shortest_path(s, g, r)
    dx, dy = g[0] - s[0], g[1] - s[1]
    dp = math.hypot(dx, dy)
    scale = max(dp, r * _wrapped(g[2] - s[2]))
    coords = abs(s[0]) + abs(s[1]) + abs(g[0]) + abs(g[1])
    assert math.isfinite(d) and d >= 0.0
    # the straight-line bound to 2e-10 relative: the kernels' snapping floors are
    # min(absolute floor, 1e-10 * size), so a degenerate query a little below the
    # floors' own size may be shortened by up to ~1e-10 of itself (1e-12 is open); the
    # displacement itself is known only to the rounding of the coordinates' difference
    # (found: s_x = -1.192e-7, a displacement of 1.25e-14 differs by 4.5e-10 of itself)
    assert d >= dp * (1.0 - 2e-10) - 4e-16 * coords, (d, dp)
    assert p.length == pytest.approx(d, rel=1e-12, abs=0.0)
    # the path's exact end: within 1e-9 of the query, plus the rounding of the path's own
    # length (1e-15 L, at most 1e-6 of the query in range) and of the coordinates
    end = p.end()
    tol = 1e-9 * scale + 1e-15 * p.length + 4e-16 * coords
    assert abs(end[0] - g[0]) <= tol and abs(end[1] - g[1]) <= tol, (end, g, tol)
    # in radians: the same relative to the query in radii (ratios first: no underflow)
    head_tol = (
        1e-9 * max(dp / r, _wrapped(g[2] - s[2]))
        + 1e-15 * (p.length / r)
        + 4e-16 * (coords / r + abs(s[2]) + abs(g[2]))
    )
    assert _wrapped(end[2] - g[2]) <= head_tol, (end, g)
    assert mod.distance([s, s], [s, g], r)[1] == d  # batched: the same number
    return d, p


_mag = st.builds(
    lambda m, e, sg: sg * m * 10.0**e,
    st.floats(1.0, 9.999),
    st.integers(-300, 300),
    st.sampled_from((1.0, -1.0)),
)
_coord = _mag | st.just(0.0) | st.floats(-10, 10)
_heading = st.floats(-math.pi, math.pi) | st.sampled_from((0.0, 1e-12, -1e-300, math.pi / 2))
_pose = st.tuples(_coord, _coord, _heading)
_radius = st.builds(lambda m, e: m * 10.0**e, st.floats(1.0, 9.999), st.integers(-300, 300))


@pytest.mark.parametrize("mod", MODULES, ids=("dubins", "reeds_shepp"))
@settings(max_examples=1500, deadline=None)
@given(s=_pose, g=_pose, r=_radius | st.just(1.0))
def test_extreme_magnitudes(mod, s, g, r):
    check_extreme(mod, s, g, r)


# same size (goal relative to the start) at extreme scales, with the radius near them
_rel = st.builds(lambda m, e: m * 10.0**e, st.floats(-10, 10), st.integers(-16, 6))


@pytest.mark.parametrize("mod", MODULES, ids=("dubins", "reeds_shepp"))
@settings(max_examples=1500, deadline=None)
@given(
    s=st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4)),
    off=st.tuples(_rel, _rel, _rel | st.just(0.0)),
    e=st.integers(-290, 290),
)
def test_extreme_scale_moderate_shape(mod, s, off, e):
    lam = 10.0**e
    start = (s[0] * lam, s[1] * lam, s[2])
    goal = (start[0] + off[0] * lam, start[1] + off[1] * lam, s[2] + off[2])
    check_extreme(mod, start, goal, lam)


@pytest.mark.parametrize(
    ("mod", "s", "g", "r"),
    [
        (dubins, (1e155, 0, 0), (0, 0, 0), 1.0),  # was 9.42 (ended at (1e155, 2, 0))
        (dubins, (0, 0, 0), (0, 1.3407807929942597e154, 0), 1.0),  # was 0
        (rs, (1e155, 0, 0), (0, 0, 0), 1.0),
        (rs, (0, 0, 0), (0, 1.3407807929942597e154, 0), 1.0),
        (dubins, (-1e308, 0, 0), (1e308, 0, 0), 1e300),  # goal - start overflows
        (rs, (0, 0, 0), (1, 0, 0), 1e-300),
        (dubins, (0, 0, 0), (1e-200, 0, 0), 1.0),  # squares underflow
        (rs, (0, 0, 0), (0, 1e-200, 0), 1.0),
    ],
)
def test_out_of_range_examples_raise(mod, s, g, r):
    with pytest.raises(mod.OutOfRangeError, match="radius"):
        mod.distance(s, g, r)
    with pytest.raises(mod.OutOfRangeError):
        mod.shortest(s, g, r)
    with pytest.raises(mod.OutOfRangeError):
        mod.shortest_path(s, g, r)
    with pytest.raises(mod.OutOfRangeError, match=r"index \(0, 1\)"):
        mod.all_words([[[0, 0, 0], s]], [[[1, 0, 0], g]], [[1.0, r]])


def test_reported_examples_in_range():
    # RS radius 1e15: the goal 1 behind is a straight reverse of length 1 (was 0.5, an
    # arc that ended halfway); any shorter path cannot reach a goal 1 away
    d, p = check_extreme(rs, (1, 0, 0), (0, 0, 0), 1e15)
    assert d == 1.0 and p.word == "S-"
    # a loop of 2π 1e15 around a goal 1 behind: exact to the rounding of its own length
    d, _ = check_extreme(dubins, (1, 0, 0), (0, 0, 0), 1e15)
    assert d == pytest.approx(TWO_PI * 1e15 + 1, rel=1e-15)
    # loops around tiny queries are answered, not refused (a synthesis grid node at the
    # goal with a tiny heading, a goal 1e-12 ρ to the side)
    d, _ = check_extreme(dubins, (0, 0, 0), (0, 1e-12, 0), 1.0)
    assert d == pytest.approx(TWO_PI + 1e-12, rel=1e-15)
    d, _ = check_extreme(dubins, (0, 0, 3.3e-112), (0, 0, 0), 1.0)
    assert d == pytest.approx(TWO_PI, rel=1e-15)
    d, _ = check_extreme(rs, (0, 0, 0), (0, 1e-22, 0), 1.0)
    assert d == pytest.approx(math.sqrt(8e-22), rel=1e-9)  # L+ R+ | L- R-: 4 sqrt(y/2)
    d, p = check_extreme(dubins, (0, 0, 0), (1, 0, 0), 1e15)
    assert d == 1.0 and p.word == "S"
    # far and huge: the straight line dominates, the path still ends on the goal
    d, _ = check_extreme(dubins, (1e140, 0, 0), (0, 0, 0), 1.0)
    assert d == pytest.approx(1e140, rel=1e-15)
    d, _ = check_extreme(rs, (0, 0, 0), (0, 1e140, 0), 1.0)
    assert d == pytest.approx(1e140, rel=1e-15)


def _ompl(mod, s, g, r):
    ob = pytest.importorskip("ompl.base")
    space = ob.DubinsStateSpace(r) if mod is dubins else ob.ReedsSheppStateSpace(r)
    a, b = space.allocState(), space.allocState()
    a.setX(s[0]), a.setY(s[1]), a.setYaw(s[2])
    b.setX(g[0]), b.setY(g[1]), b.setYaw(g[2])
    return space.distance(a, b)


@pytest.mark.parametrize("mod", MODULES, ids=("dubins", "reeds_shepp"))
def test_ompl_at_scales_and_scaling_invariance(mod):
    pytest.importorskip("ompl")
    rng = np.random.default_rng(31)
    for e in (-9, -6, -3, 0, 3, 6):
        lam = 10.0**e
        for _ in range(40):
            q = np.concatenate([rng.uniform(-6, 6, 2), rng.uniform(-math.pi, math.pi, 1)])
            r = float(rng.choice([0.3, 1.0, 2.5]))
            d1 = mod.distance((0, 0, 0), q, r)
            if not d1 < 1e6:  # keep to queries the unit-scale closed form resolves
                continue
            s = (0.0, 0.0, 0.0)
            g = (q[0] * lam, q[1] * lam, q[2])
            d = check_extreme(mod, s, g, r * lam)[0]
            assert d == pytest.approx(lam * d1, rel=1e-12)  # scaling invariance
            ref = _ompl(mod, s, g, r * lam)
            assert abs(d - ref) <= 1e-9 * max(ref, r * lam)


def test_certificates_of_extreme_scale_optima():
    # the reported RS optimum of a 1e-14 sideways goal, and scaled optima, certify
    rng = np.random.default_rng(32)
    for mod in MODULES:
        for e in (-9, -6, -3, 0, 3, 6):
            lam = 10.0**e
            for _ in range(6):
                q = np.concatenate([rng.uniform(-4, 4, 2), rng.uniform(-math.pi, math.pi, 1)])
                p = mod.shortest_path((0, 0, 0), q * [lam, lam, 1.0], lam)
                assert pmp.certify(p).ok, (mod.__name__, e, q, pmp.certify(p).reason)
