"""Reeds–Shepp shortest paths: every path simulated to its goal, OMPL agreement, worked
examples (references §4.6), exact degenerate answers, metric symmetries, fuzzing, errors.

Expected values come from geometry (a straight line, one arc, a spin in place, lower
bounds), from references §4.6, or from OMPL 2.0.1; never from this module itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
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
    return np.maximum(pos, _angle_error(end[..., 2], goal[..., 2]))


def _angle_error(a, b):
    """|a - b| modulo 2π, without the rounding of ``_wrap`` (which is ~4e-16 near 0)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.abs(d - 2 * np.pi * np.round(d / (2 * np.pi)))


def _scale(start, goal, radius):
    """Size of the query in radii, max(|Δp|/ρ, |Δθ|): a lower bound on every length/ρ."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    dp = np.hypot(goal[..., 0] - start[..., 0], goal[..., 1] - start[..., 1])
    return np.maximum(dp / radius, _angle_error(goal[..., 2], start[..., 2]))


def _relative_end_error(end, start, goal, radius, length=0.0):
    """End error in radii (position / ρ, heading in rad) over the allowed error
    ``1e-9 scale + 1e-15 (1 + L/ρ)``, plus the rounding of the input coordinates; <= 1
    passes. The ``L`` term (the rounding of a long path's own arcs) is for candidates and
    Dubins loops; a returned Reeds–Shepp path of a small query is much shorter than ρ."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    pos = np.abs(end[..., :2] - goal[..., :2]).max(axis=-1) / radius
    err = np.maximum(pos, _angle_error(end[..., 2], goal[..., 2]))
    coords = np.abs(start[..., :2]).sum(-1) + np.abs(goal[..., :2]).sum(-1)
    headings = np.abs(start[..., 2]) + np.abs(goal[..., 2])
    tol = (
        1e-9 * _scale(start, goal, radius)
        + 1e-15 * (1 + np.asarray(length) / radius)
        + 2e-15 * coords / radius
        + 2.5e-16 * headings
    )
    return err / tol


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
    # the kernel simulates clamped candidates with its own curvature table: the same words
    from ksynth._kernels import reeds_shepp as kern

    for k, letters in enumerate(rs.LETTERS):
        kappa = [{"L": 1.0, "S": 0.0, "R": -1.0}[c] for c in letters]
        assert kern.KAPPA[k].tolist() == kappa + [0.0] * (5 - len(letters)), rs.WORDS[k]


# --- every path reaches its goal ------------------------------------------------------


def test_shortest_paths_reach_goal():
    rng = np.random.default_rng(1)
    start, goal, radius = _random_queries(rng, 3000)
    sp = rs.shortest(start, goal, radius)
    letters = [rs.LETTERS[w] for w in sp.word]
    end = _simulate(start, letters, sp.segments, radius)
    assert np.all(_end_error(end, goal) <= 1e-9 * (1 + sp.length))
    # relative to the size of the query (the absolute form above hides tiny misses)
    assert np.all(_relative_end_error(end, start, goal, radius) <= 1)
    # the representative's segments sum to the optimum, within the tie tolerance
    seg_sum = np.abs(sp.segments).sum(-1)
    assert np.all(np.abs(seg_sum - sp.length) <= rs.TIE_RTOL * sp.length)
    # Path objects: the exact flow of Path.end()
    for i in range(0, 3000, 150):
        p = sp.path(i)
        assert _relative_end_error(p.end(), start[i], goal[i], radius[i]) <= 1
        q = rs.shortest_path(start[i], goal[i], radius[i])
        assert _relative_end_error(q.end(), start[i], goal[i], radius[i]) <= 1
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
    rel = _relative_end_error(end, start[qi], goal[qi], radius[qi], lens[qi, wi])
    assert np.all(rel <= 1), rel.max()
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
    # the tie mask is exactly the words within the documented (relative) tolerance
    tol = rs.TIE_RTOL * d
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
    s, v = math.sin(a), 2 * math.sin(a / 2) ** 2  # v = 1 - cos a, without cancellation
    goals = np.array(
        [
            [r * s, r * v, a],  # L+ a (a < 0: L- |a|)
            [r * s, -r * v, -a],  # R+
            [-r * s, r * v, -a],  # L- (a > 0)
            [-r * s, -r * v, a],  # R-
        ]
    )
    d = rs.distance(np.zeros(3), goals, r)
    np.testing.assert_allclose(d, abs(a) * r, rtol=1e-12, atol=1e-14 * r)
    # the same arc from an arbitrary start pose (left-invariance), where the rounding of
    # the coordinates (~1e-13 ρ) leaves the goal on the circle to 1e-9 of the query
    g = np.array([1e3 * r, -2e3 * r, 2.0])
    if abs(a) >= 1e-3:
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
            d = rs.distance((0, 0, 0), goal)
            if abs(eps) <= 1e-12 * x:  # on the line to the query's precision
                assert d == pytest.approx(x, rel=1e-12)
            else:  # a different goal: a sideways offset costs about its square root
                assert d >= x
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


# --- tiny queries: tolerances relative to the query -------------------------------------
# The feasibility margins are absolute (radians, radii) while a query can be far smaller;
# a clamped candidate must then be checked against the goal. Sizes below are in radii.

TINY_RADII = [1e-3, 1.0, 50.0, 1e3]
TINY_SCALES = [1e-14, 1e-12, 1e-10, 1e-8, 1e-6]


def _agree(start, goal, radius):
    """distance, shortest, all_words and shortest_path on one query; returns (d, path),
    or None when the query is out of range (then every form raises)."""
    try:
        d = rs.distance(start, goal, radius)
    except rs.OutOfRangeError:
        for f in (rs.shortest, rs.all_words, rs.shortest_path):
            with pytest.raises(rs.OutOfRangeError):
                f(start, goal, radius)
        return None
    sp = rs.shortest(start, goal, radius)
    assert d == float(sp.length) == rs.all_words(start, goal, radius).min()
    p = rs.shortest_path(start, goal, radius)
    assert p.meta["word"] == rs.WORDS[int(sp.word)]
    assert p.length == pytest.approx(d, rel=rs.TIE_RTOL + 1e-14, abs=1e-300)
    assert _relative_end_error(p.end(), start, goal, radius) <= 1
    return d, p


def test_tiny_query_examples():
    # the goal 1e-10 straight ahead at radius 50 (was 4.999e-11: a clamped L+R+|L-R- that
    # missed the heading by 1e-12 rad, below the absolute endpoint tolerance)
    d, p = _agree((0, 0, 0), (1e-10, 0, 0), 50.0)
    assert d == 1e-10 and p.names == ("S+",) and p.length == 1e-10
    # a turn in place by 1e-10 at radius 1 (shortest_path was 1.5e-10: every word within
    # an absolute 1e-10 tied): |dθ/ds| <= 1/ρ bounds every path below by ρ|Δθ|, and the
    # C|C|C path whose three arcs all turn counter-clockwise reaches it
    d, p = _agree((0, 0, 0), (0, 0, 1e-10), 1.0)
    assert d == pytest.approx(1e-10, rel=1e-14)
    assert p.meta["word"] == "L+ | R- | L+" and p.length == pytest.approx(1e-10, rel=1e-14)


@pytest.mark.parametrize("radius", TINY_RADII)
@pytest.mark.parametrize("scale", TINY_SCALES)
def test_tiny_straight_line_is_exact(scale, radius):
    x = scale * radius
    for goal, name in (((x, 0.0, 0.0), "S+"), ((-x, 0.0, 0.0), "S-")):
        d, p = _agree((0, 0, 0), goal, radius)
        assert d == pytest.approx(x, rel=1e-14)
        assert p.names == (name,) and p.length == pytest.approx(x, rel=1e-14)
    # in a rotated and translated frame: exact up to the rounding of the coordinates,
    # where that rounding (~1e-15 ρ) is small against the query; otherwise the rounded
    # goal is off the line, a different goal, and only the rule holds
    g = np.array([3.0 * radius, -2.0 * radius, 0.7])
    for sign in (1.0, -1.0):
        goal = g + sign * x * np.array([math.cos(0.7), math.sin(0.7), 0.0])
        got = _agree(g, goal, radius)
        if scale >= 1e-5:
            assert got[0] == pytest.approx(x, rel=1e-9, abs=1e-14 * radius)


@pytest.mark.parametrize("radius", TINY_RADII)
@pytest.mark.parametrize("scale", TINY_SCALES)
def test_tiny_single_arc_is_exact(scale, radius):
    # the goal on a turning circle, 1 - cos a computed accurately (2 sin²(a/2)): one arc;
    # naively (0 for a < 1e-8) the goal is off the circle by up to ~1e-16 ρ, a different
    # goal unless that is small against the query: then only the rule holds
    r, a = radius, scale
    s = math.sin(a)
    for vers in (2 * math.sin(a / 2) ** 2, 1 - math.cos(a)):
        for goal in ([r * s, r * vers, a], [r * s, -r * vers, -a], [-r * s, r * vers, -a],
                     [-r * s, -r * vers, a]):  # fmt: skip
            got = _agree((0, 0, 0), tuple(goal), r)
            if abs(vers - 2 * math.sin(a / 2) ** 2) > 1e-12 * a:
                continue
            d, p = got
            assert d == pytest.approx(a * r, rel=1e-12)
            assert len(p) == 1 and p.length == pytest.approx(a * r, rel=1e-12)


@pytest.mark.parametrize("radius", TINY_RADII)
@pytest.mark.parametrize("scale", TINY_SCALES)
def test_tiny_turn_in_place(scale, radius):
    # ρ|Δθ| is a lower bound; L+ | R- | L+ with t = v = φ/2 - asin(sin(φ/2)/2) and
    # u = -2 asin(sin(φ/2)/2) closes the position and turns counter-clockwise throughout,
    # so it attains the bound (its mirror R- | L+ | R- too)
    for phi in (scale, -scale):
        d, p = _agree((0, 0, 0), (0.0, 0.0, phi), radius)
        assert d == pytest.approx(scale * radius, rel=1e-12)
        h = math.asin(math.sin(abs(phi) / 2) / 2)
        t = radius * (abs(phi) / 2 - h)
        assert len(p) == 3
        np.testing.assert_allclose(p.durations, [t, 2 * radius * h, t], rtol=1e-9)


def test_tiny_queries_batch():
    # random tiny queries at every radius and scale, some exactly on an axis: all entry
    # points agree, the optimum and every candidate reach the goal relative to the query,
    # the lower bounds hold, and the metric is symmetric
    rng = np.random.default_rng(21)
    for radius in TINY_RADII:
        for e in range(-14, 1):
            n = 400
            off = rng.uniform(-1, 1, (n, 3)) * 10.0 ** rng.uniform(e - 1, e, (n, 3))
            off[:50, 1:] = 0  # straight ahead/behind
            off[50:100, :2] = 0  # turn in place
            off[100:150, [0, 2]] = 0  # sideways
            start = np.zeros((n, 3))
            start[n // 2 :] = rng.uniform(-2, 2, (n - n // 2, 3)) * [radius, radius, 1]
            goal = start + off * [radius, radius, 1.0]
            lens, segs = rs._all_words_segments(start, goal, radius)
            d = rs.distance(start, goal, radius)
            sp = rs.shortest(start, goal, radius)
            assert np.array_equal(d, lens.min(-1)) and np.array_equal(d, sp.length)
            assert np.array_equal(sp.ties, lens <= (d * (1 + rs.TIE_RTOL))[:, None])
            assert np.all(np.abs(np.abs(sp.segments).sum(-1) - d) <= rs.TIE_RTOL * d)
            rad = np.full(n, radius)
            end = _simulate(start, [rs.LETTERS[w] for w in sp.word], sp.segments, rad)
            assert np.all(_relative_end_error(end, start, goal, radius) <= 1)
            qi, wi = np.nonzero(np.isfinite(lens))
            end = _simulate(start[qi], [rs.LETTERS[w] for w in wi], segs[qi, wi], rad[qi])
            rel = _relative_end_error(end, start[qi], goal[qi], radius, lens[qi, wi])
            assert np.all(rel <= 1), (radius, e, rel.max())
            coords = np.abs(start[:, :2]).sum(-1) + np.abs(goal[:, :2]).sum(-1)
            slack = 1e-15 * radius + 2e-15 * coords
            euclid = np.hypot(*(goal[:, :2] - start[:, :2]).T)
            assert np.all(d >= euclid * (1 - 1e-12) - slack)
            turn = _angle_error(goal[:, 2], start[:, 2])
            assert np.all(d >= radius * turn * (1 - 1e-12) - slack - 1e-15 * radius)
            back = rs.distance(goal, start, radius)
            np.testing.assert_allclose(back, d, rtol=1e-9, atol=1e-15 * radius + slack.max())


def test_tiny_scaling_converges():
    # near the start the car looks like its nilpotent approximation: d(λx, λ²y, λφ)/λ
    # converges as λ -> 0 (here by O(λ²)). Lengths of small queries are thus accurate
    # relative to themselves, not only to ρ (with 1 - cos φ rounded near 1 this broke
    # down by 8 % at λ = 1e-6)
    rng = np.random.default_rng(22)
    q = rng.uniform(-1, 1, (3000, 3))
    q[:, 1] = np.where(np.abs(q[:, 1]) < 1e-3, 1e-3, q[:, 1])
    prev = None
    for lam in (1e-4, 1e-5, 1e-6):
        f = rs.distance(np.zeros(3), q * [lam, lam * lam, lam]) / lam
        if prev is not None:
            np.testing.assert_allclose(f, prev, rtol=1e-6)
        prev = f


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


def _check_query(start, goal, radius):
    """Every documented property of one query, with tolerances relative to its size."""
    try:
        d = rs.distance(start, goal, radius)
    except rs.OutOfRangeError:
        with pytest.raises(rs.OutOfRangeError):
            rs.shortest_path(start, goal, radius)
        return
    assert math.isfinite(d) and d >= 0.0
    sp = rs.shortest(start, goal, radius)
    lens = rs.all_words(start, goal, radius)
    assert d == float(sp.length) == lens.min()  # bit for bit
    # never shorter than the two lower bounds, up to rounding of the input and the floor
    coords = sum(map(abs, start[:2] + goal[:2]))
    slack = 1e-15 * radius + 2e-15 * coords
    euclid = math.hypot(goal[0] - start[0], goal[1] - start[1])
    assert d >= euclid * (1 - 1e-12) - slack
    turn = float(_angle_error(goal[2], start[2]))
    assert d >= radius * turn * (1 - 1e-12) - slack - 2.5e-16 * radius * (
        abs(start[2]) + abs(goal[2])
    )
    # shortest_path is the representative word of shortest(), and ends at the goal
    p = rs.shortest_path(start, goal, radius)
    assert p.meta["word"] == rs.WORDS[int(sp.word)]
    assert p.length == pytest.approx(d, rel=rs.TIE_RTOL + 1e-14, abs=1e-300)
    assert _relative_end_error(p.end(), start, goal, radius) <= 1
    assert _relative_end_error(sp.path().end(), start, goal, radius) <= 1


@given(pose, pose, radii)
def test_fuzz(start, goal, radius):
    _check_query(start, goal, radius)


# tiny queries: offsets m * 10^e, e in [-14, 0], in radii; the start at the origin, at
# small coordinates or with a large heading
_mantissa = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
_offset = st.builds(lambda m, e: m * 10.0**e, _mantissa, st.integers(-14, 0)) | st.just(0.0)
_start = st.just((0.0, 0.0, 0.0)) | st.tuples(small, small, small)


@settings(max_examples=3000)
@given(_start, st.tuples(_offset, _offset, _offset), radii)
def test_fuzz_tiny_queries(start, offset, radius):
    goal = (
        start[0] + offset[0] * radius,
        start[1] + offset[1] * radius,
        start[2] + offset[2],
    )
    _check_query(start, goal, radius)


@given(st.lists(pose, min_size=1, max_size=8), radii)
def test_fuzz_batched(goals, radius):
    goal = np.array(goals)
    try:
        sp = rs.shortest(np.zeros(3), goal, radius)
    except rs.OutOfRangeError as exc:  # names the first query out of range
        i = int(str(exc).split("index (")[1].split(",")[0])
        with pytest.raises(rs.OutOfRangeError):
            rs.distance(np.zeros(3), goal[i], radius)
        return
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
