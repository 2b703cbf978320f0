"""The generic search at large scale and on near-degenerate queries, against closed forms.

Far goals put the roots of the multiplier scan within ``1/d²`` of a singular multiplier
(a long straight run), near-straight goals within about the first turn's angle of an arc's
end (a tiny first or last turn). Both were missed or answered with a longer path before
the search sampled towards these points, judged ties relative to the distance from the
start and polished near-miss roots (e.g. diff drive ``(0,0,0) → (100, 1e-5, 0)`` came back
with an extra full spin; 37 of 100 diff-drive goals at distance 2e4 were wrong).
References: the Balkcom–Mason closed form (``tests/oracles/diff_drive.py``) and the Dubins
and Reeds–Shepp closed forms, none of which share code with the search.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import dubins, reeds_shepp, systems
from ksynth.solve import shortest_path
from oracles import diff_drive as dd_oracle

RTOL = 1e-8


def _far_goals(dist, n, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi, n)
    return np.stack([dist * np.cos(a), dist * np.sin(a), rng.uniform(-np.pi, np.pi, n)], -1)


def _near_straight():
    out = []
    for ratio in (1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3):
        for fwd in (1e-3, 1.0, 100.0, 1e4, 1e6):
            for sgn in (1.0, -1.0):
                for th in (0.0, sgn * 1e-9, -1e-7):
                    out.append((fwd, sgn * ratio * fwd, th))
    return np.array(out)


def _check(system, goals, ref, method):
    bad = []
    for g, r in zip(goals, ref, strict=True):
        p = shortest_path(system, (0, 0, 0), g, method=method)
        assert p.meta["certificate"]["ok"]
        assert np.allclose(p.end(), g, rtol=0, atol=1e-9 * (1 + np.abs(g[:2]).max()))
        if abs(p.length - r) > RTOL * r:
            bad.append((g.tolist(), p.word, p.length, r))
    assert not bad, bad


@pytest.mark.parametrize("dist", [1e1, 1e2, 1e3, 1e4, 2e4, 1e5, 1e6])
def test_diff_drive_far(dist):
    goals = _far_goals(dist, 12, int(math.log10(dist) * 10))
    ref = [dd_oracle.time(np.zeros(3), g, 1.0) for g in goals]
    _check(systems.differential_drive(), goals, ref, "auto")


def test_diff_drive_reported_far_goal():
    g = (9000.09292339338, -4358.707075531045, 0.14916349721398792)
    p = shortest_path(systems.differential_drive(), (0, 0, 0), g)
    assert p.length == pytest.approx(dd_oracle.time(np.zeros(3), np.array(g)), rel=RTOL)
    assert p.length < 10001.06


def test_diff_drive_near_straight():
    goals = _near_straight()
    ref = [dd_oracle.time(np.zeros(3), g, 1.0) for g in goals]
    _check(systems.differential_drive(), goals, ref, "auto")


@pytest.mark.parametrize(
    ("goal", "length"), [((100, 1e-5, 0), 100.0000002), ((1, 1e-8, 0), 1.00000002)]
)
def test_diff_drive_reported_near_straight(goal, length):
    p = shortest_path(systems.differential_drive(), (0, 0, 0), goal)
    assert p.length == pytest.approx(length, rel=1e-9)


@pytest.mark.parametrize(
    ("mod", "factory"), [(dubins, systems.dubins), (reeds_shepp, systems.reeds_shepp)]
)
def test_pmp_far_and_near_straight_vs_closed_form(mod, factory):
    goals = np.concatenate([_far_goals(d, 4, 7) for d in (1e1, 1e3, 1e5, 1e6)])
    goals = np.concatenate([goals, _near_straight()[::3]])
    goals = np.concatenate([goals, [(10617.963759497732, -999943.6278338905, -1.4925924925837089)]])
    ref = [float(mod.distance(np.zeros(3), g, 1.0)) for g in goals]
    _check(factory(), goals, ref, "pmp")
