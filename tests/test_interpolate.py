"""Steering for planners: ``dubins.interpolate``, ``reeds_shepp.interpolate``,
``ShortestPaths.pose_at`` and ``PathBatch.pose_at``.

Oracles: the ends (start and goal), ``Path.pose_at`` (the per-path implementation, by
searchsorted over segment boundaries), the unit-speed bound between poses, and OMPL's own
``interpolate`` where both libraries take the same, untied word.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import PathBatch, dubins, se2, systems
from ksynth import reeds_shepp as rs
from ksynth.errors import DomainError, NonFiniteError, ShapeError

MODULES = (dubins, rs)
IDS = ("dubins", "reeds_shepp")


def _queries(rng, n):
    start = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    goal = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    radius = rng.choice([0.25, 1.0, 3.0], n)
    return start, goal, radius


def _pose_error(a, b, scale):
    pos = np.abs(a[..., :2] - b[..., :2]).max(axis=-1) / scale
    ang = np.abs(se2.wrap(a[..., 2] - b[..., 2]))
    return np.maximum(pos, ang)


@pytest.mark.parametrize("mod", MODULES, ids=IDS)
def test_ends_are_start_and_goal(mod):
    rng = np.random.default_rng(1)
    start, goal, radius = _queries(rng, 2000)
    ends = mod.interpolate(start[:, None], goal[:, None], [0.0, 1.0], radius[:, None])
    assert ends.shape == (2000, 2, 3)
    np.testing.assert_array_equal(ends[:, 0], start)
    scale = np.maximum(radius, np.abs(goal[:, :2]).max(-1))
    assert _pose_error(ends[:, 1], goal, scale).max() <= 1e-12


@pytest.mark.parametrize("mod", MODULES, ids=IDS)
def test_poses_lie_on_the_path(mod):
    rng = np.random.default_rng(2)
    start, goal, radius = _queries(rng, 200)
    t = np.linspace(0.0, 1.0, 17)
    poses = mod.interpolate(start[:, None], goal[:, None], t, radius[:, None])
    sp = mod.shortest(start, goal, radius)
    for i in range(len(start)):
        path = sp.path(i)
        ref = path.pose_at(t * path.length)
        assert _pose_error(poses[i], ref, radius[i]).max() <= 1e-12, (i, path.word)
    # unit speed: consecutive poses are at most the arc length between them apart
    gap = np.hypot(*np.diff(poses[..., :2], axis=1).transpose(2, 0, 1))
    assert np.all(gap <= np.diff(t) * sp.length[:, None] * (1 + 1e-12) + 1e-12)


@pytest.mark.parametrize("mod", MODULES, ids=IDS)
def test_pose_at_clips_and_broadcasts(mod):
    sp = mod.shortest((0, 0, 0), [(3, 1, 0.5), (-2, 2, 3)], 1.0)
    out = sp.pose_at([[-1.0], [1e9]])
    assert out.shape == (2, 2, 3)
    np.testing.assert_array_equal(out[0], np.zeros((2, 3)))
    for i in range(2):
        assert _pose_error(out[1, i], sp.path(i).end(), 1.0) <= 1e-14


def _ompl_interpolate(space_cls, s, g, r, t):
    space = space_cls(r)
    a, b, c = space.allocState(), space.allocState(), space.allocState()
    a.setX(s[0]), a.setY(s[1]), a.setYaw(s[2])
    b.setX(g[0]), b.setY(g[1]), b.setYaw(g[2])
    out = []
    for ti in t:
        space.interpolate(a, b, float(ti), c)
        out.append((c.getX(), c.getY(), c.getYaw()))
    return np.array(out), space.distance(a, b)


@pytest.mark.parametrize("mod", MODULES, ids=IDS)
def test_agrees_with_ompl_where_the_word_is_unique(mod):
    ob = pytest.importorskip("ompl.base")
    space_cls = ob.DubinsStateSpace if mod is dubins else ob.ReedsSheppStateSpace
    rng = np.random.default_rng(3)
    start, goal, radius = _queries(rng, 300)
    sp = mod.shortest(start, goal, radius)
    t = np.linspace(0.0, 1.0, 9)
    compared = 0
    for i in range(len(start)):
        if sp.ties[i].sum() != 1:
            continue  # tied words: both answers are optimal but may differ in between
        # the runner-up must be clearly longer, so that OMPL cannot take another word
        lens = mod.all_words(start[i], goal[i], radius[i])
        second = np.partition(lens, 1)[1]
        if second - sp.length[i] <= 1e-6 * sp.length[i]:
            continue
        ref, d = _ompl_interpolate(space_cls, start[i], goal[i], radius[i], t)
        if abs(d - sp.length[i]) > 1e-9 * max(1.0, d):
            continue  # OMPL's own failures (near-coincident poses) are tested elsewhere
        got = mod.interpolate(start[i], goal[i], t, radius[i])
        assert _pose_error(got, ref, radius[i]).max() <= 1e-9, (i, sp.word_names[sp.word[i]])
        compared += 1
    assert compared >= 200


def test_path_batch_pose_at_matches_paths():
    rng = np.random.default_rng(4)
    for system in (systems.dubins(0.7), systems.reeds_shepp(1.3), systems.omnidirectional()):
        m, k, n = len(system), 4, 50
        idx = rng.integers(-1, m, (n, k))
        dur = np.where(idx >= 0, rng.uniform(0, 2, (n, k)), 0.0)
        start = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-3, 3, n)])
        batch = PathBatch(system, start, idx, dur)
        s = rng.uniform(-0.5, 1.2, (n, 5)) * batch.length[:, None]
        got = batch.pose_at(s.T).transpose(1, 0, 2)  # broadcast (5, n) against (n,)
        for i in range(n):
            ref = batch.path(i).pose_at(np.clip(s[i], 0, None))
            assert _pose_error(got[i], ref, 1.0).max() <= 1e-12
        assert _pose_error(batch.pose_at(batch.length), batch.end(), 1.0).max() <= 1e-12


@pytest.mark.parametrize("mod", MODULES, ids=IDS)
def test_bad_fractions_are_named(mod):
    with pytest.raises(DomainError, match="t must lie in"):
        mod.interpolate((0, 0, 0), (1, 0, 0), 1.5)
    with pytest.raises(DomainError, match="t must lie in"):
        mod.interpolate((0, 0, 0), (1, 0, 0), [0.5, -1e-9])
    with pytest.raises(NonFiniteError, match="t"):
        mod.interpolate((0, 0, 0), (1, 0, 0), math.nan)
    with pytest.raises(ShapeError, match="broadcast"):
        mod.interpolate([(0, 0, 0)] * 3, (1, 0, 0), [0.1, 0.2])
    with pytest.raises(NonFiniteError, match="s"):
        mod.shortest((0, 0, 0), (1, 0, 0)).pose_at(math.inf)
