"""Reeds–Shepp shortest paths: every path simulated to its goal, OMPL agreement, worked
examples (references §4.6), exact degenerate answers, metric symmetries, fuzzing, errors.

Expected values come from geometry (a straight line, one arc, a spin in place, lower
bounds), from references §4.6, or from OMPL 2.0.1; never from this module itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ksynth import PathBatch, reeds_shepp, se2, systems
from ksynth.errors import NonFiniteError, NonPositiveError, ShapeError
from ksynth.path import parse_word

rs = reeds_shepp
CAR = systems.reeds_shepp(1.0)
NAMES = CAR.names  # ("L+", "S+", "R+", "L-", "S-", "R-")


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _random_queries(rng, n, box=5.0, radii=(0.3, 1.0, 2.5)):
    start = np.column_stack([rng.uniform(-box, box, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    goal = np.column_stack([rng.uniform(-box, box, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    radius = rng.choice(np.asarray(radii), n)
    return start, goal, radius


def _end_error(end, goal):
    """Largest of the position error and the wrapped heading error."""
    pos = np.abs(end[..., :2] - goal[..., :2]).max(axis=-1)
    return np.maximum(pos, np.abs(_wrap(end[..., 2] - goal[..., 2])))


def _simulate(start, letters_per_query, segments, radius):
    """Exact end poses of signed-segment paths (letters + sign -> control), batched."""
    n = segments.shape[0]
    ctrl = -np.ones((n, 5), dtype=np.intp)
    for i in range(n):
        for j, letter in enumerate(letters_per_query[i]):
            s = segments[i, j]
            if s != 0.0:
                ctrl[i, j] = NAMES.index(letter + ("+" if s > 0 else "-"))
    dur = np.where(ctrl >= 0, np.abs(segments), 0.0)
    ends = np.empty((n, 3))
    for r in np.unique(radius):
        m = radius == r
        ends[m] = PathBatch(systems.reeds_shepp(float(r)), start[m], ctrl[m], dur[m]).end()
    return ends


# --- the word table -------------------------------------------------------------------


def test_word_table():
    assert len(rs.WORDS) == 48 and len(set(rs.WORDS)) == 48
    assert len(rs.LETTERS) == len(rs.SIGNS) == len(rs.FAMILIES) == 48
    for name, letters, signs in zip(rs.WORDS, rs.LETTERS, rs.SIGNS, strict=True):
        names = parse_word(CAR, name)
        assert "".join(n[0] for n in names) == letters
        assert "".join(n[1] for n in names) == signs
    # Reeds & Shepp's family counts: CSC 8, CCC 12, CCCC 8, CCSC 16, CCSCC 4
    lengths = np.bincount([len(w) for w in rs.LETTERS])
    assert lengths[3] == 8 + 12 and lengths[4] == 8 + 16 and lengths[5] == 4
    assert sum("S" not in w for w in rs.LETTERS) == 12 + 8
    cusps = [w.count("|") for w in rs.WORDS]
    assert cusps[:8] == [0] * 8  # CSC has no cusp; C|C|C has two
    assert all(c == 2 for c in cusps[8:12])


# --- every path reaches its goal ------------------------------------------------------


def test_shortest_paths_reach_goal():
    rng = np.random.default_rng(1)
    start, goal, radius = _random_queries(rng, 3000)
    sp = rs.shortest(start, goal, radius)
    letters = [rs.LETTERS[w] for w in sp.word]
    end = _simulate(start, letters, sp.segments, radius)
    assert np.all(_end_error(end, goal) <= 1e-9 * (1 + sp.length))
    # the representative's segments sum to the optimum, within the tie tolerance
    assert np.all(np.abs(np.abs(sp.segments).sum(-1) - sp.length) <= 1e-9 * (1 + sp.length))
    # Path objects: the exact flow of Path.end()
    for i in range(0, 3000, 150):
        p = sp.path(i)
        assert np.all(_end_error(p.end(), goal[i]) <= 1e-9 * (1 + p.length))
        q = rs.shortest_path(start[i], goal[i], radius[i])
        assert np.all(_end_error(q.end(), goal[i]) <= 1e-9 * (1 + q.length))
        assert q.length == pytest.approx(sp.length[i], rel=1e-12, abs=1e-12)
        assert q.meta["word"] == rs.WORDS[sp.word[i]]


def test_every_candidate_reaches_goal():
    rng = np.random.default_rng(2)
    start, goal, radius = _random_queries(rng, 1500, box=4.0)
    lens, segs = rs._all_words_segments(start, goal, radius)
    assert lens.shape == (1500, 48) and segs.shape == (1500, 48, 5)
    feasible = np.isfinite(lens)
    assert feasible.any(axis=0).all()  # every formula produced candidates
    qi, wi = np.nonzero(feasible)
    s = segs[qi, wi]
    # each nonzero segment has the gear of its word; unused slots are 0
    for k in range(5):
        gear = np.array([sg[k] if k < len(sg) else "0" for sg in rs.SIGNS])[wi]
        assert np.all((s[:, k] == 0) | ((s[:, k] > 0) == (gear == "+")))
        assert np.all(s[gear == "0", k] == 0)
    np.testing.assert_allclose(np.abs(s).sum(-1), lens[qi, wi], rtol=1e-13, atol=1e-13)
    end = _simulate(start[qi], [rs.LETTERS[w] for w in wi], s, radius[qi])
    err = _end_error(end, goal[qi])
    assert np.all(err <= 1e-9 * (1 + lens[qi, wi])), err.max()
    assert np.all(segs[~feasible] == 0)


# --- distance = min(all_words) = shortest().length ------------------------------------


def test_distance_is_min_of_words():
    rng = np.random.default_rng(3)
    start, goal, radius = _random_queries(rng, 4000)
    d = rs.distance(start, goal, radius)
    lens = rs.all_words(start, goal, radius)
    sp = rs.shortest(start, goal, radius)
    assert np.array_equal(d, lens.min(-1))
    assert np.array_equal(d, sp.length)
    # the tie mask is exactly the words within the documented tolerance
    tol = rs.TIE_RTOL * (radius + d)
    assert np.array_equal(sp.ties, lens <= (d + tol)[:, None])
    # the representative is the first tied word
    assert np.array_equal(sp.word, sp.ties.argmax(-1))
    # single queries take the scalar path: the same numbers
    for i in range(0, 4000, 400):
        assert rs.distance(start[i], goal[i], radius[i]) == d[i]
        assert rs.distance(list(start[i]), tuple(goal[i]), float(radius[i])) == d[i]


# --- OMPL -----------------------------------------------------------------------------


def test_agrees_with_ompl():
    ob = pytest.importorskip("ompl.base")
    rng = np.random.default_rng(4)
    n = 12000
    start, goal, radius = _random_queries(rng, n, box=6.0, radii=(0.25, 1.0, 3.0))
    d = rs.distance(start, goal, radius)
    ref = np.empty(n)
    for r in np.unique(radius):
        space = ob.ReedsSheppStateSpace(float(r))
        a, b = space.allocState(), space.allocState()
        for i in np.flatnonzero(radius == r):
            a.setX(start[i, 0])
            a.setY(start[i, 1])
            a.setYaw(start[i, 2])
            b.setX(goal[i, 0])
            b.setY(goal[i, 1])
            b.setYaw(goal[i, 2])
            ref[i] = space.distance(a, b)
    # OMPL is wrong on near-coincident poses (references §4.7); random pairs avoid them,
    # and the exact answers there are asserted in the degenerate tests below.
    near = np.hypot(*(goal[:, :2] - start[:, :2]).T) < 1e-6 * radius
    assert not near.any()
    np.testing.assert_allclose(d, ref, rtol=1e-9, atol=0)


def test_ompl_failure_case_is_exact():
    # references §4.7: OMPL 2.0.1 returns 0.0604 here; the straight segment of 0.025 ends
    # within 1.3e-16 of the goal and meets the lower bound |Δp|, so 0.025 is exact
    start, goal = (0.0, 0.0, 0.0), (0.025, 1.3e-16, 0.0)
    assert rs.distance(start, goal) == pytest.approx(0.025, rel=1e-14)
    p = rs.shortest_path(start, goal)
    assert p.names == ("S+",) and p.length == pytest.approx(0.025, rel=1e-14)
    assert _end_error(p.end(), np.array(goal)) <= 1e-14


def test_all_48_words_occur():
    # references §4.2: every signed word is optimal somewhere; count tied words too, since
    # C|C|C optima always come in pairs (L+R-L+ and R-L+R- both turn one way throughout,
    # so both have length = the heading change)
    rng = np.random.default_rng(5)
    seen = np.zeros(48, dtype=bool)
    for box in (5.0, 2.0):
        n = 25000
        goal = np.column_stack([rng.uniform(-box, box, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
        seen |= rs.shortest(np.zeros(3), goal).ties.any(axis=0)
    missing = [rs.WORDS[w] for w in np.flatnonzero(~seen)]
    assert not missing


# --- worked examples (references §4.6: start q, goal 0, ρ = 1) -------------------------

EXAMPLES = [
    ((1, 1, 0), 2.1805311155, "L+ R- L- R+", [0.19460, -0.89566, -0.89566, 0.19460]),
    ((0, 1, 0), 2.6362321433, "L+ R- L- R+", [0.50536, -0.81276, -0.81276, 0.50536]),
    ((0.5, 0.4, 0), 1.4165521341, "L+ R- L- R+", [0.20163, -0.50665, -0.50665, 0.20163]),
    ((0, 0, np.pi), 3.1415926536, "R+ L- R+", [1.04720, -1.04720, 1.04720]),
    ((2, 0, 0), 2.0, "S-", [-2.0]),
    ((0, 2, 0), 3.6469531639, "L+ R- L- R+", [0.50536, -1.31812, -1.31812, 0.50536]),
    ((-3, -1.5, 0.7), 3.3738616389, "R+ S+ R+", [0.20726, 2.67386, 0.49274]),
    ((2, 2, -2.0), 3.9194809495, "R+ S+ L+ R-", [0.47148, 0.97652, 1.57080, -0.90068]),
    ((4, -3, 1.0), 5.8039197046, "R+ L- S- R-", [0.28691, -1.57080, -3.08851, -0.85770]),
]


@pytest.mark.parametrize(("q", "length", "word", "segments"), EXAMPLES)
def test_worked_examples(q, length, word, segments):
    sp = rs.shortest(q, (0.0, 0.0, 0.0))
    assert float(sp.length) == pytest.approx(length, abs=6e-11)
    names = word.split()
    _, segs = rs._all_words_segments(q, (0.0, 0.0, 0.0))
    # the optimal word of the reference is among the tied optima (zero segments aside)
    matches = []
    for w in np.flatnonzero(sp.ties):
        nz = [(rs.LETTERS[w][j], s) for j, s in enumerate(segs[w]) if s != 0.0]
        if [ltr + ("+" if s > 0 else "-") for ltr, s in nz] == names:
            matches.append([s for _, s in nz])
    assert matches, sp.tie_names()
    np.testing.assert_allclose(matches[0], segments, atol=6e-6)
    p = sp.path()
    assert _end_error(p.end(), np.zeros(3)) <= 1e-12


def test_spin_in_place_ties():
    sp = rs.shortest((0, 0, 0), (0, 0, np.pi))
    assert set(sp.tie_names()) == {
        "L+ | R- | L+",
        "L- | R+ | L-",
        "R+ | L- | R+",
        "R- | L+ | R-",
    }
    assert sp.tie_names()[0] == rs.WORDS[int(sp.word)] == "L+ | R- | L+"  # first in WORDS


# --- exact answers on degenerate inputs -----------------------------------------------


@pytest.mark.parametrize("radius", [1e-3, 0.5, 1.0, 7.0, 1e3])
def test_start_equals_goal(radius):
    q = np.array([[0, 0, 0], [3.5, -2.0, 1.0], [1e6, -1e6, -3.0], [0, 0, np.pi], [1, 2, 50.0]])
    assert np.all(rs.distance(q, q, radius) == 0.0)
    sp = rs.shortest(q, q, radius)
    assert np.all(sp.segments == 0.0) and np.all(sp.length == 0.0)
    assert rs.shortest_path(q[1], q[1], radius).length == 0.0
    # a heading given modulo 2π is the same pose
    assert rs.distance(q, q + [0, 0, 2 * np.pi], radius).max() <= 1e-14 * radius


@pytest.mark.parametrize("radius", [1e-3, 1.0, 2.5, 1e3])
@pytest.mark.parametrize(
    "a", [1e-11, 1e-8, 1e-3, 0.3, 1.0, 2.0, np.pi / 2, 3.0, np.pi, -0.4, -2.5, -np.pi]
)
def test_single_arc_is_exact(a, radius):
    # the goal on a turning circle, reached by one arc of angle a: L+, R+, L-, R-
    r = radius
    s, c = math.sin(a), math.cos(a)
    goals = np.array(
        [
            [r * s, r * (1 - c), a],  # L+ a (a < 0: L- |a|)
            [r * s, -r * (1 - c), -a],  # R+
            [-r * s, r * (1 - c), -a],  # L- (a > 0)
            [-r * s, -r * (1 - c), a],  # R-
        ]
    )
    d = rs.distance(np.zeros(3), goals, r)
    np.testing.assert_allclose(d, abs(a) * r, rtol=1e-12, atol=1e-14 * r)
    # the same arc from an arbitrary start pose (left-invariance)
    g = np.array([1e3 * r, -2e3 * r, 2.0])
    moved = rs.distance(g, se2.compose(g, goals), r)
    np.testing.assert_allclose(moved, abs(a) * r, rtol=1e-9, atol=1e-12 * r)
    for goal in goals:
        p = rs.shortest_path(np.zeros(3), goal, r)
        assert len(p) == 1 and p.length == pytest.approx(abs(a) * r, rel=1e-12)
        assert _end_error(p.end(), goal) <= 1e-12 * (r + p.length)


@pytest.mark.parametrize("x", [1e-12, 1e-9, 0.025, 1.0, 40.0])
def test_straight_line(x):
    for sign in (1.0, -1.0):
        for eps in (0.0, 1e-17, -3e-16):
            goal = (sign * x, eps, 0.0)
            assert rs.distance((0, 0, 0), goal) == pytest.approx(x, rel=1e-12)
        p = rs.shortest_path((0, 0, 0), (sign * x, 0, 0))
        assert p.names == (("S+",) if sign > 0 else ("S-",))


@pytest.mark.parametrize("phi", [1e-11, 1e-9, 1e-4, 0.5, 2.0, 3.0, np.pi])
@pytest.mark.parametrize("radius", [0.2, 1.0, 30.0])
def test_spin_in_place(phi, radius):
    # |dθ/ds| <= 1/ρ gives L >= ρ|Δθ|; C|C|C whose three arcs all turn one way (L+ R- L+)
    # attains it: a turn in place by φ costs exactly ρ|φ|
    for sgn in (1.0, -1.0):
        d = rs.distance((1.0, -2.0, 0.5), (1.0, -2.0, 0.5 + sgn * phi), radius)
        assert d == pytest.approx(phi * radius, rel=1e-9)


def test_near_coincident_lower_bounds_and_ompl():
    ob = pytest.importorskip("ompl.base")
    space = ob.ReedsSheppStateSpace(1.0)
    a, b = space.allocState(), space.allocState()
    a.setX(0.0)
    a.setY(0.0)
    a.setYaw(0.0)
    # where OMPL is still right (the goal a few 1e-3 to 1e-5 away) the two agree
    for goal in [(0, 1e-3, 0), (0, 1e-5, 0), (1e-4, -1e-4, 1e-3), (-1e-3, 2e-4, -0.01)]:
        b.setX(goal[0])
        b.setY(goal[1])
        b.setYaw(goal[2])
        assert rs.distance((0, 0, 0), goal) == pytest.approx(space.distance(a, b), rel=1e-8)
    # closer still: the exact path reaches the goal and respects both lower bounds
    for goal in [(0, 1e-9, 0), (1e-9, 1e-9, 1e-9), (-1e-7, 0, 1e-7), (1e-10, -1e-12, 0)]:
        p = rs.shortest_path((0, 0, 0), goal)
        assert _end_error(p.end(), np.array(goal)) <= 1e-14
        assert p.length >= max(math.hypot(goal[0], goal[1]), abs(goal[2])) * (1 - 1e-12)
        assert p.length < 1e-3


def test_heading_wraparound():
    rng = np.random.default_rng(6)
    start, goal, radius = _random_queries(rng, 500)
    d = rs.distance(start, goal, radius)
    k = rng.integers(-5, 6, size=(500, 2)) * 2 * np.pi
    s2, g2 = start.copy(), goal.copy()
    s2[:, 2] += k[:, 0]
    g2[:, 2] += k[:, 1]
    np.testing.assert_allclose(rs.distance(s2, g2, radius), d, rtol=1e-12, atol=1e-12)
    assert rs.distance((0, 0, np.pi), (0, 0, -np.pi)) == 0.0


def test_large_coordinates():
    # computed in the start frame: 1e6 offsets cost only the rounding of goal - start
    rng = np.random.default_rng(7)
    _, q, _ = _random_queries(rng, 400, box=4.0)
    base = rs.distance(np.zeros(3), q)
    g = np.array([1e6, -1e6, 0.7])
    far = rs.distance(g, se2.compose(g, q))
    np.testing.assert_allclose(far, base, rtol=0, atol=1e-8)
    sp = rs.shortest(g, se2.compose(g, q))
    for i in range(0, 400, 40):
        p = sp.path(i)
        assert _end_error(p.end(), sp.goal[i]) <= 1e-8


# --- metric properties -----------------------------------------------------------------


def test_reversibility_symmetry():
    rng = np.random.default_rng(8)
    start, goal, radius = _random_queries(rng, 3000)
    np.testing.assert_allclose(
        rs.distance(start, goal, radius), rs.distance(goal, start, radius), rtol=1e-12, atol=1e-13
    )


def test_triangle_inequality():
    rng = np.random.default_rng(9)
    a, b, radius = _random_queries(rng, 4000, box=3.0)
    c, _, _ = _random_queries(rng, 4000, box=3.0)
    # also triples where b is close to a
    b[:1000] = a[:1000] + rng.normal(scale=1e-3, size=(1000, 3))
    dac = rs.distance(a, c, radius)
    dab = rs.distance(a, b, radius)
    dbc = rs.distance(b, c, radius)
    assert np.all(dac <= dab + dbc + 1e-12 * (1 + dac))


def test_radius_scaling():
    rng = np.random.default_rng(10)
    start, goal, _ = _random_queries(rng, 2000)
    d1 = rs.distance(start, goal, 1.0)
    for r in (1e-3, 0.37, 12.0, 1e3):
        scale = np.array([r, r, 1.0])
        np.testing.assert_allclose(
            rs.distance(start * scale, goal * scale, r), r * d1, rtol=1e-11, atol=1e-13 * r
        )


def test_mirror_symmetry():
    rng = np.random.default_rng(11)
    start, goal, radius = _random_queries(rng, 2000)
    m = np.array([1.0, -1.0, -1.0])
    sp = rs.shortest(start, goal, radius)
    mp = rs.shortest(start * m, goal * m, radius)
    np.testing.assert_allclose(mp.length, sp.length, rtol=1e-12, atol=1e-13)
    # where the optimum is unique the mirrored word is the same word with L and R swapped
    uniq = (sp.ties.sum(-1) == 1) & (mp.ties.sum(-1) == 1)
    swap = str.maketrans("LR", "RL")
    for i in np.flatnonzero(uniq)[:300]:
        assert rs.WORDS[mp.word[i]] == rs.WORDS[sp.word[i]].translate(swap)


def test_rigid_motion_invariance():
    rng = np.random.default_rng(12)
    start, goal, radius = _random_queries(rng, 2000)
    g = np.column_stack([rng.uniform(-50, 50, (2000, 2)), rng.uniform(-np.pi, np.pi, 2000)])
    np.testing.assert_allclose(
        rs.distance(se2.compose(g, start), se2.compose(g, goal), radius),
        rs.distance(start, goal, radius),
        rtol=1e-10,
        atol=1e-11,
    )


# --- fuzzing ----------------------------------------------------------------------------

coord = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
small = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
pose = st.tuples(coord, coord, coord) | st.tuples(small, small, small)
radii = st.floats(1e-3, 1e3, allow_nan=False, allow_infinity=False)


@given(pose, pose, radii)
def test_fuzz(start, goal, radius):
    d = rs.distance(start, goal, radius)
    assert math.isfinite(d) and d >= 0.0
    scale = 1.0 + max(map(abs, start + goal))
    euclid = math.hypot(goal[0] - start[0], goal[1] - start[1])
    assert d >= euclid * (1 - 1e-12) - 1e-12 * scale
    turn = abs(float(_wrap(goal[2] - start[2])))
    assert d >= radius * turn * (1 - 1e-9) - 1e-9 * radius
    p = rs.shortest_path(start, goal, radius)
    assert p.length == pytest.approx(d, rel=1e-9, abs=1e-12 * scale)
    err = _end_error(p.end(), np.array(goal))
    assert err <= 1e-9 * (radius + p.length) + 1e-14 * scale


@given(st.lists(pose, min_size=1, max_size=8), radii)
def test_fuzz_batched(goals, radius):
    goal = np.array(goals)
    sp = rs.shortest(np.zeros(3), goal, radius)
    assert np.all(np.isfinite(sp.length)) and np.all(np.isfinite(sp.segments))
    assert np.all(sp.ties[np.arange(len(goals)), sp.word])
    assert np.array_equal(sp.length, rs.distance(np.zeros(3), goal, radius))


# --- shapes, broadcasting, errors -------------------------------------------------------


def test_broadcasting_and_shapes():
    rng = np.random.default_rng(13)
    goal = rng.uniform(-3, 3, size=(4, 5, 3))
    radius = np.array([0.5, 1, 2, 3, 4.0])
    d = rs.distance(np.zeros(3), goal, radius)
    assert d.shape == (4, 5)
    flat = rs.distance(np.zeros((20, 3)), goal.reshape(20, 3), np.tile(radius, 4))
    assert np.array_equal(d.ravel(), flat)
    sp = rs.shortest(np.zeros(3), goal, radius)
    assert sp.word.shape == (4, 5) and sp.word.dtype == np.int8
    assert sp.segments.shape == (4, 5, 5) and sp.ties.shape == (4, 5, 48)
    assert sp.word_names == rs.WORDS and sp.start.shape == (4, 5, 3)
    p = sp.path((2, 3))
    assert _end_error(p.end(), goal[2, 3]) <= 1e-12
    assert rs.all_words(np.zeros(3), goal, radius).shape == (4, 5, 48)
    assert isinstance(rs.distance((0, 0, 0), (1, 2, 3)), float)
    assert rs.distance(np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)


def test_errors():
    with pytest.raises(NonFiniteError, match="start"):
        rs.distance((np.nan, 0, 0), (1, 0, 0))
    with pytest.raises(NonFiniteError, match="goal"):
        rs.shortest((0, 0, 0), [(1, 0, 0), (np.inf, 0, 0)])
    with pytest.raises(NonFiniteError, match="radius"):
        rs.distance((0, 0, 0), (1, 0, 0), np.nan)
    with pytest.raises(NonPositiveError, match="radius"):
        rs.distance((0, 0, 0), (1, 0, 0), 0.0)
    with pytest.raises(NonPositiveError, match="radius"):
        rs.all_words((0, 0, 0), (1, 0, 0), [1.0, -2.0])
    with pytest.raises(ShapeError, match="goal"):
        rs.distance((0, 0, 0), (1, 0))
    with pytest.raises(ShapeError, match="start"):
        rs.shortest("abc", (1, 0, 0))
    with pytest.raises(ShapeError, match="broadcast"):
        rs.distance(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ShapeError, match="broadcast"):
        rs.distance(np.zeros((2, 3)), np.zeros((2, 3)), np.ones(3))
    with pytest.raises(ShapeError, match="one query"):
        rs.shortest_path(np.zeros((2, 3)), np.zeros(3))
    with pytest.raises(NonPositiveError):
        rs.shortest_path((0, 0, 0), (1, 0, 0), -1.0)
