"""ksynth.boundary_along on the differential drive against the certified search.

``boundary_along`` checks a differential drive's walk against its closed-form optimal time
(``ksynth.synthesis.balkcom_mason``) and takes the word beyond a curve from Newton
continuations instead of full searches. The oracle here is independent of both: the full
certified search (``ksynth.shortest_path``) sampled densely along each ray, and the
Balkcom–Mason time of ``tests/oracles/diff_drive.py`` for the lengths.
"""

from __future__ import annotations

import math

import numpy as np

import ksynth
from ksynth import systems
from oracles.diff_drive import time as bm_time


def _rays(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for i in range(n):
        w = (1.0, 2.5, 0.6)[i % 3]
        st = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        d = rng.normal(size=3) if i % 2 else np.r_[rng.normal(size=2), 0.0]
        goal = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-math.pi, math.pi)]
        yield w, st, d, goal if i % 4 == 1 else np.zeros(3)


def _vanishing_zero(dd, P, D, goal, side, h):
    """Where the shortest segment of the search's path on one side of ``P`` (along the unit
    direction ``D``, at distances ``h`` and ``2h``) extrapolates linearly to zero: the signed
    distance from ``P``, and that segment's duration at ``h``."""
    p1 = ksynth.shortest_path(dd, P + side * h * D, goal)
    p2 = ksynth.shortest_path(dd, P + side * 2 * h * D, goal)
    if p1.word != p2.word:
        return math.inf, math.inf
    k = int(np.argmin(p1.durations))
    d1, d2 = float(p1.durations[k]), float(p2.durations[k])
    if d2 == d1:
        return math.inf, d1
    return side * (h - d1 * h / (d2 - d1)), d1


def test_boundary_along_diff_drive_equals_the_search_along_the_ray():
    """120 random rays (spin rates 1, 2.5 and 0.6; half of them turning the heading; a
    quarter to a random goal) against the search: its word is the start's side at 15
    points spread over ``(0, s)``; on a cut its words just before and beyond the point,
    at ``1e-8 (1 + |point|)`` length units, are the two sides; on a degenerate curve (the
    search drops segments shorter than about 1e-8, so its words flicker that close) they
    are at 1e-6, and the segment that vanishes (or is born) there, extrapolated linearly
    from the search's durations at 1e-6 and 2e-6, vanishes within ``1e-8 (1 + |point|)``
    of the point. Both sides' lengths are the Balkcom–Mason time at the point; the
    optimal time is continuous, so no curve is a jump. Rays that meet nothing: the
    search's word at 16 points up to ``max_distance`` is the start's."""
    found = 0
    for w, st, d, goal in _rays(120, 7):
        dd = systems.differential_drive(w)
        b = ksynth.boundary_along(dd, st, d if d[2] else d[:2], goal=goal)
        word0 = ksynth.shortest_path(dd, st, goal).word
        case = (w, st, d, goal, b)
        if not b.found:
            for f in np.linspace(0.0, 1.0, 17)[1:]:
                p = ksynth.shortest_path(dd, st + f * b.max_distance * d, goal)
                assert p.word == word0, (case, f, p.word)
            continue
        found += 1
        assert b.kind in ("cut", "degenerate"), case
        assert b.words[0] == word0 and b.words[0] != b.words[1], case
        for f in np.linspace(0.0, 1.0, 17)[1:-1]:
            p = ksynth.shortest_path(dd, st + f * b.s * d, goal)
            assert p.word == word0, (case, f, p.word)
        P = b.point
        D = d / float(np.linalg.norm(d))
        tol = 1e-8 * (1.0 + float(np.linalg.norm(P[:2])))
        h = tol if b.kind == "cut" else 1e-6
        before = ksynth.shortest_path(dd, P - h * D, goal)
        after = ksynth.shortest_path(dd, P + h * D, goal)
        assert (before.word, after.word) == b.words, (case, before.word, after.word)
        if b.kind == "degenerate":
            za, da = _vanishing_zero(dd, P, D, goal, -1.0, 1e-6)
            zb, db = _vanishing_zero(dd, P, D, goal, 1.0, 1e-6)
            z = za if da <= db else zb
            assert abs(z) <= tol, (case, za, zb)
        T = bm_time(P, goal, w)
        assert abs(b.lengths[0] - T) <= 1e-8 * (1.0 + T), (case, T)
        assert abs(b.lengths[1] - T) <= 1e-8 * (1.0 + T), (case, T)
    assert found >= 80


def test_boundary_along_diff_drive_distrusts_a_wrong_optimal_time(monkeypatch):
    """Where the closed-form time is wrong (here 1e-3 too short past x = -0.95 in the goal
    frame), the search does not confirm the cut it suggests: the walk is redone as on a
    system without a closed form and finds the same curve as with the right time."""
    from ksynth.synthesis import balkcom_mason

    dd = systems.differential_drive()
    st, d = np.array([-1.0, 0.6, 0.4]), np.array([1.0, 0.15])
    right = ksynth.boundary_along(dd, st, d)
    true_time = balkcom_mason.optimal_time

    def wrong(x, y, theta, speed, spin):
        return true_time(x, y, theta, speed, spin) - (1e-3 if x > -0.95 else 0.0)

    monkeypatch.setattr(balkcom_mason, "optimal_time", wrong)
    b = ksynth.boundary_along(dd, st, d)
    assert right.found and b.found
    assert (b.kind, b.sides) == (right.kind, right.sides)
    assert abs(b.s - right.s) <= 1e-10 * (1.0 + abs(right.s))
    assert b.searches > right.searches
