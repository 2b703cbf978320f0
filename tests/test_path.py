"""Path and PathBatch: exact ends, sampling, words, JSON round trip, left-invariance."""

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ksynth import Control, Path, PathBatch, System, se2, se3, systems
from ksynth.errors import (
    DimensionMismatchError,
    NegativeDurationError,
    NonFiniteError,
    ShapeError,
    UnknownControlError,
)

car = systems.dubins(1.0)


def test_quarter_turn_then_straight():
    p = Path(car, (0, 0, 0), [("L", np.pi / 2), ("S", 1.0)])
    np.testing.assert_allclose(p.end(), [1, 2, np.pi / 2], atol=1e-15)
    assert p.word == "LS" and p.length == pytest.approx(np.pi / 2 + 1)
    assert p.names == ("L", "S") and len(p) == 2


def test_words():
    rs = systems.reeds_shepp()
    p = Path(rs, (0, 0, 0), [("L+", 1), ("R-", 1), ("L-", 0.5), ("S+", 1)])
    assert p.word == "L+ | R- L- | S+"
    dd = systems.differential_drive()
    assert Path(dd, (0, 0, 0), [("F", 1), ("L", 1), ("B", 1)]).word == "FLB"
    assert Path(dd, (0, 0, 0), [("F", 1), ("B", 1)]).word == "F|B"
    q = Path.from_word(rs, (0, 0, 0), "L+ | R- L-", [1, 2, 3])
    assert q.names == ("L+", "R-", "L-")
    assert Path.from_word(car, (0, 0, 0), "LSR", [1, 2, 3]).names == ("L", "S", "R")


def test_sample_includes_ends_and_boundaries():
    p = Path(car, (1, 2, 0.3), [("R", 1.0), ("S", 2.0), ("L", 0.5)])
    s = p.sample(n=7)
    assert s.shape == (7, 3)
    np.testing.assert_allclose(s[0], p.start)
    np.testing.assert_allclose(s[-1], p.end(), atol=1e-14)
    s2 = p.sample(step=0.1)
    # boundaries are in the step sample
    for b in p.poses():
        assert np.min(np.linalg.norm(s2[:, :2] - b[:2], axis=1)) < 1e-12
    # consecutive samples are at most `step` apart along the path (unit speed)
    assert np.max(np.linalg.norm(np.diff(s2[:, :2], axis=0), axis=1)) <= 0.1 + 1e-12
    assert p.sample().shape[0] >= 201


def test_pose_at_matches_truncated_path():
    p = Path(car, (0, 0, 0), [("L", 1.0), ("S", 2.0), ("R", 3.0)])
    for t in [0.0, 0.5, 1.0, 2.2, 5.9, 6.0]:
        # truncate the segments at t and compute the end exactly
        segs, left = [], t
        for c, d in p.segments:
            segs.append((c, min(d, left)))
            left -= min(d, left)
        np.testing.assert_allclose(p.pose_at(t), Path(car, p.start, segs).end(), atol=1e-14)


@given(
    st.lists(st.tuples(st.sampled_from(["L", "S", "R"]), st.floats(0, 5)), max_size=6),
    st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4)),
    st.tuples(st.floats(-10, 10), st.floats(-10, 10), st.floats(-4, 4)),
)
def test_left_invariance(segs, start, g):
    p = Path(car, start, segs)
    moved = p.moved(g)
    a, b = moved.end(), se2.compose(g, p.end())
    np.testing.assert_allclose(a[:2], b[:2], atol=1e-9)
    assert abs(se2.wrap(a[2] - b[2])) < 1e-9


def test_json_round_trip_exact():
    rng = np.random.default_rng(0)
    rs = systems.reeds_shepp(0.7)
    p = Path(rs, rng.normal(size=3), [(n, float(rng.random())) for n in ["L+", "S-", "R+"]])
    q = Path.from_json(json.dumps(p.to_dict()))
    assert q == p
    assert np.array_equal(q.durations, p.durations) and np.array_equal(q.end(), p.end())
    assert "word='L+ | S- | R+'" in repr(p)


def test_path_errors():
    with pytest.raises(NegativeDurationError, match="segments\\[1\\]"):
        Path(car, (0, 0, 0), [("L", 1), ("S", -1)])
    with pytest.raises(UnknownControlError, match="'X'"):
        Path(car, (0, 0, 0), [("X", 1)])
    with pytest.raises(NonFiniteError, match="start"):
        Path(car, (0, np.nan, 0), [])
    with pytest.raises(ShapeError, match="start"):
        Path(car, (0, 0), [])
    with pytest.raises(NonFiniteError):
        Path(car, (0, 0, 0), [("L", np.inf)])
    plane = systems.airplane()
    with pytest.raises(DimensionMismatchError, match="2-D"):
        Path(plane, np.eye(4), [(car["L"], 1.0)])
    with pytest.raises(ShapeError, match="pair"):
        Path(car, (0, 0, 0), ["L"])


def test_spatial_path_matches_planar_embedding():
    controls = [Control(c.name, (c.twist[0], c.twist[1], 0, 0, 0, c.twist[2])) for c in car]
    car3 = System(tuple(controls), name="dubins-3d")
    segs = [("L", 0.7), ("S", 1.3), ("R", 2.1)]
    p2 = Path(car, (0.3, -0.2, 0.4), segs)
    p3 = Path(car3, se3.from_se2(p2.start), segs)
    np.testing.assert_allclose(p3.end(), se3.from_se2(p2.end()), atol=1e-12)
    assert p3.sample(n=5).shape == (5, 4, 4)
    q = Path.from_dict(json.loads(p3.to_json()))
    assert q == p3


def test_batch_end_matches_paths():
    rng = np.random.default_rng(1)
    n, k = 500, 4
    idx = rng.integers(-1, 3, size=(n, k))
    dur = np.where(idx >= 0, rng.uniform(0, 3, size=(n, k)), 0.0)
    start = rng.uniform(-5, 5, size=(n, 3))
    b = PathBatch(car, start, idx, dur)
    ends = b.end()
    assert ends.shape == (n, 3)
    for i in range(0, n, 37):
        e = b.path(i).end()
        np.testing.assert_allclose(ends[i, :2], e[:2], atol=1e-12)
        assert abs(se2.wrap(ends[i, 2] - e[2])) < 1e-12
    np.testing.assert_allclose(b.length, dur.sum(axis=1))
    paths = [b.path(i) for i in range(5)]
    np.testing.assert_allclose(PathBatch.from_paths(paths).end(), ends[:5], atol=1e-13)


def test_batch_errors():
    with pytest.raises(UnknownControlError):
        PathBatch(car, np.zeros(3), [[3]], [[1.0]])
    with pytest.raises(ShapeError, match="same shape"):
        PathBatch(car, np.zeros(3), [[0, 1]], [[1.0]])
    with pytest.raises(NegativeDurationError):
        PathBatch(car, np.zeros(3), [[0]], [[-1.0]])
    with pytest.raises(ShapeError, match="integer"):
        PathBatch(car, np.zeros(3), [[0.5]], [[1.0]])
