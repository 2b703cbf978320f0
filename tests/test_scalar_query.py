"""The single-query fast path of the closed forms returns what the batch returns, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import dubins
from ksynth import reeds_shepp as rs
from ksynth.errors import NonFiniteError, NonPositiveError, ShapeError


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
