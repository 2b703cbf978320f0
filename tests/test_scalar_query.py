"""The single-query fast path of the closed forms returns what the batch returns, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import dubins
from ksynth import reeds_shepp as rs
from ksynth.errors import NonFiniteError, NonPositiveError, OutOfRangeError, ShapeError


@pytest.mark.parametrize("mod", [dubins, rs], ids=["dubins", "reeds_shepp"])
def test_scalar_equals_batch_bit_for_bit(mod):
    rng = np.random.default_rng(7)
    n = 100_000 if mod is dubins else 30_000
    start = np.column_stack([rng.uniform(-6, 6, (n, 2)), rng.uniform(-4, 4, n)])
    goal = np.column_stack([rng.uniform(-6, 6, (n, 2)), rng.uniform(-4, 4, n)])
    # degenerate rows: start = goal, straight ahead, a turn in place, on a turning circle
    start[:4] = 0.0
    goal[:4] = [(0, 0, 0), (2, 0, 0), (0, 0, 1), (math.sin(1), 1 - math.cos(1), 1)]
    radius = rng.choice([0.3, 1.0, 2.0], n)
    d = mod.distance(start, goal, radius)
    sp = mod.shortest(start, goal, radius)
    s_l, g_l, r_l = start.tolist(), goal.tolist(), radius.tolist()
    got = [mod.distance(a, b, r) for a, b, r in zip(s_l, g_l, r_l, strict=True)]
    assert got == d.tolist()
    # (3,) arrays and numpy scalars, as a planner holding arrays passes them
    assert all(mod.distance(start[i], goal[i], radius[i]) == d[i] for i in range(0, n, 7))
    for i in range(0, n, 97):
        p = mod.shortest_path(s_l[i], g_l[i], r_l[i])
        ref = sp.path(i)
        assert p.names == ref.names and np.array_equal(p.durations, ref.durations)
        assert p.meta["word"] == sp.word_names[sp.word[i]]
        assert np.array_equal(p.start, start[i])


def test_fast_path_arrays_are_read_only():
    p = dubins.shortest_path((0, 0, 0), (3, 1, 0.5))
    with pytest.raises(ValueError):
        p.start[0] = 1.0
    with pytest.raises(ValueError):
        p.durations[0] = 1.0
    assert p.length == float(p.durations.sum())


@pytest.mark.parametrize("mod", [dubins, rs], ids=["dubins", "reeds_shepp"])
def test_scalar_inputs_that_take_the_slow_path(mod):
    # NaN, inf, overflowing sums, arrays of the wrong shape and strings all get the
    # batch path's clear errors (or its answer)
    with pytest.raises(NonFiniteError, match="start"):
        mod.distance((math.nan, 0, 0), (1, 0, 0))
    with pytest.raises(NonFiniteError, match="goal"):
        mod.distance((0, 0, 0), (math.inf, 0, 0))
    with pytest.raises(NonPositiveError, match="radius"):
        mod.distance((0, 0, 0), (1, 0, 0), -1.0)
    with pytest.raises(ShapeError):
        mod.distance("abc", (1, 0, 0))
    with pytest.raises(ShapeError):
        mod.shortest_path(np.zeros((3, 1)), (1, 0, 0))
    big = 1.7e308  # finite, but the fast path's sum overflows
    d = mod.distance((big, 0, 0), (big, 0, 0), 1e300)
    assert d == 0.0
    assert mod.distance(np.array([0.0, 0, 0]), [1, 0, 0], np.float64(1)) == 1.0


@pytest.mark.parametrize("mod", [dubins, rs], ids=["dubins", "reeds_shepp"])
def test_first_tier_arguments_and_errors(mod):
    # the first tier of distance (tuples and lists, checks in the kernel) answers what the
    # batch path answers for every kind of number, and leaves every error to it
    from ksynth._closed_form import _MAX_ANGLE
    from ksynth._kernels import load

    k = load(mod.__name__.rsplit(".", 1)[1])
    assert k.MAX_ANGLE == _MAX_ANGLE
    ref = mod.distance(np.array([[0.0, 1, 0]]), np.array([[2.0, 1, 0.5]]), np.array([1.0]))[0]
    for s, g, r in [
        ((0, 1, 0), (2, 1, 0.5), 1),
        ([0, True, 0], [2, 1, 0.5], True),
        ((np.int64(0), np.float32(1), 0), (np.float64(2), 1, 0.5), np.float64(1)),
        ((0.0, 1.0, 0.0), (2.0, 1.0, 0.5), np.array(1.0)),
        (np.array([0.0, 1, 0]), np.array([2, 1, 0.5]), 1.0),
        (np.array([0, 1, 0]), [2, 1, 0.5], np.int64(1)),
    ]:
        d = mod.distance(s, g, r)
        assert type(d) is float and d == ref
    # one float64 version, never a compile for ints or numpy scalars
    assert len(k.distance_query.signatures) == 1
    # huge headings, reduced exactly as the batch path reduces them
    for t0, t1 in [(3e6, -2e7), (1e6 + 1, 0.5), (-1e15, 1e300)]:
        want = mod.distance(np.array([[0.0, 0, t0]]), np.array([[1.0, 2, t1]]))[0]
        assert mod.distance((0.0, 0, t0), (1.0, 2, t1)) == want
    with pytest.raises(NonFiniteError, match="radius"):
        mod.distance((0, 0, 0), (1, 0, 0), math.inf)
    with pytest.raises(NonFiniteError, match="radius"):
        mod.distance((0, 0, 0), (1, 0, 0), math.nan)
    with pytest.raises(NonFiniteError, match="goal"):
        mod.distance([0, 0, 0], [1, 0, -math.inf])
    with pytest.raises(NonPositiveError, match="radius"):
        mod.distance((0, 0, 0), (1, 0, 0), 0)
    with pytest.raises(OutOfRangeError):
        mod.distance((0, 0, 0), (1e300, 0, 0), 1e-300)
    with pytest.raises(ShapeError):
        mod.distance((0, 0), (1, 0, 0))
    with pytest.raises(ShapeError):
        mod.distance((0, 0, 0), ([1], 0, 0))
    with pytest.raises(ShapeError):
        mod.distance("123", (1, 0, 0))
    with pytest.raises(ShapeError):
        mod.distance((0, 0, 0), np.zeros((3, 1)))
    with pytest.raises(NonFiniteError, match="start"):
        mod.distance(np.array([0, math.nan, 0]), (1, 0, 0))
    # an array radius is a batch, even of one query
    d1 = mod.distance((0, 0, 0), (1, 0, 0), np.array([1.0]))
    assert isinstance(d1, np.ndarray) and d1.shape == (1,)
    assert mod.distance((0, 0, 0), (1, 0, 0), [1.0, 2.0]).shape == (2,)
