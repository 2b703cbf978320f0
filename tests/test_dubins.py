"""Tests of ksynth.dubins against independent oracles.

Oracles: the exact SE(2) flow (the returned segments must reach the goal), the worked
table of references §4.6, OMPL 2.0.1 on random pairs, closed-form geometry on degenerate
inputs, and the symmetries of references §1.1 / §5.3.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ksynth import Path, dubins, se2, systems
from ksynth.errors import NonFiniteError, NonPositiveError, ShapeError

OutOfRange = dubins.OutOfRangeError

TWO_PI = 2.0 * math.pi
WORDS = dubins.WORDS
MIRROR = [1, 0, 3, 2, 5, 4]  # L <-> R: LSL<->RSR, LSR<->RSL, RLR<->LRL
REVERSE = [0, 1, 3, 2, 4, 5]  # letters reversed: LSR <-> RSL


def random_poses(rng, n, scale=5.0):
    return np.column_stack(
        [
            rng.uniform(-scale, scale, n),
            rng.uniform(-scale, scale, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )


def simulate(start, word_codes, segments, radius):
    """Forward-simulate words with the exact flow (ksynth.se2.flow), all vectorized."""
    start = np.asarray(start, dtype=float)
    word_codes = np.asarray(word_codes)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), word_codes.shape)
    letters = np.array([[{"L": 1.0, "S": 0.0, "R": -1.0}[c] for c in w] for w in WORDS])
    q = start
    for k in range(3):
        sign = letters[word_codes, k]
        twist = np.stack([np.ones_like(sign), np.zeros_like(sign), sign / radius], axis=-1)
        q = se2.flow(q, twist, segments[..., k])
    return q


def pose_error(a, b):
    """Position distance plus wrapped heading difference."""
    a, b = np.asarray(a), np.asarray(b)
    dpos = np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
    dth = np.abs(se2.wrap(a[..., 2] - b[..., 2]))
    return np.maximum(dpos, dth)


def angle_error(a, b):
    """|a - b| modulo 2π, without the ~4e-16 rounding of wrapping near 0."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return np.abs(d - TWO_PI * np.round(d / TWO_PI))


def relative_end_error(end, start, goal, radius, length):
    """End error in radii (position / ρ, heading in rad) over the allowed
    ``1e-9 scale + 1e-15 (1 + L/ρ)`` plus the rounding of the input (<= 1 passes), where
    ``scale = max(|Δp|/ρ, |Δθ|)`` is the size of the query; the ``L`` term is the
    rounding of the path's own arcs (a loop of 2πρ around a tiny query)."""
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    radius = np.asarray(radius, dtype=float)
    pos = np.abs(end[..., :2] - goal[..., :2]).max(axis=-1) / radius
    err = np.maximum(pos, angle_error(end[..., 2], goal[..., 2]))
    dp = np.hypot(goal[..., 0] - start[..., 0], goal[..., 1] - start[..., 1])
    scale = np.maximum(dp / radius, angle_error(goal[..., 2], start[..., 2]))
    coords = np.abs(start[..., :2]).sum(-1) + np.abs(goal[..., :2]).sum(-1)
    headings = np.abs(start[..., 2]) + np.abs(goal[..., 2])
    tol = 1e-9 * scale + 1e-15 * (1 + length / radius) + 2e-15 * coords / radius
    return err / (tol + 2.5e-16 * headings)


def ompl_distances(start, goal, radius):
    ob = pytest.importorskip("ompl.base")
    out = np.empty(len(start))
    spaces = {}
    for i in range(len(start)):
        r = float(radius[i])
        if r not in spaces:
            s = ob.DubinsStateSpace(r)
            spaces[r] = (s, s.allocState(), s.allocState())
        s, a, b = spaces[r]
        a.setX(start[i, 0])
        a.setY(start[i, 1])
        a.setYaw(start[i, 2])
        b.setX(goal[i, 0])
        b.setY(goal[i, 1])
        b.setYaw(goal[i, 2])
        out[i] = s.distance(a, b)
    return out


# -- references §4.6: all six word lengths, goal at the origin, radius 1 ---------------------
TABLE = [
    ((1, 1, 0), ["7.6973988696", "7.6973988696", "12.6002050008", None, "11.1209021187", "11.1209021187"], {"LSL", "RSR"}),
    ((0, 1, 0), ["7.2831853072", "7.2831853072", "13.1203012507", None, "11.5556495938", "11.5556495938"], {"LSL", "RSR"}),
    ((0.5, 0.4, 0), ["6.9234977309", "6.9234977309", "12.3400129816", None, "11.9232914993", "11.9232914993"], {"LSL", "RSR"}),
    ((-3, -1.5, 0), ["9.6372872734", "9.6372872734", "3.3962369721", "15.8928896735", "8.5880851879", "8.5880851879"], {"LSR"}),
    ((-1.74, -1, 0), ["8.2900734456", "8.2900734456", "2.0987365899", "14.5385838458", "10.4640171988", "10.4640171988"], {"LSR"}),
    ((-1.72, -1, 0), ["8.2727581257", "8.2727581257", None, "14.5204214390", "10.4840053582", "10.4840053582"], {"LSL", "RSR"}),
    ((0, -3.5, 0), ["9.7831853072", "9.7831853072", None, "15.2925904117", "8.3046273483", "8.3046273483"], {"RLR", "LRL"}),
    ((-4, 0, 0), ["4", "4", "4", "4", "6.2832", "6.2832"], {"LSL", "RSR", "LSR", "RSL"}),
    ((0, 0, math.pi), ["11.4247779608", "11.4247779608", None, None, "7.3303828584", "7.3303828584"], {"RLR", "LRL"}),
    ((0, 0, math.pi / 2), ["12.4097878499", "9.2681951963", None, None, "6.4085131383", "9.5501057919"], {"RLR"}),
    ((-2, 3, -2.0), ["3.9230764276", "15.8546940159", "10.0264166030", "9.9934381823", None, "12.5602440971"], {"LSL"}),
    ((4, -1, 2.5), ["14.4728201272", "13.4509232125", "7.4049090222", "8.1896706976", None, None], {"LSR"}),
]  # fmt: skip


@pytest.mark.parametrize(("start", "row", "optimal"), TABLE)
def test_worked_examples_table(start, row, optimal):
    lens = dubins.all_words(start, (0, 0, 0))
    for w, text in enumerate(row):
        if text is None:
            assert np.isinf(lens[w]), WORDS[w]
        else:
            decimals = len(text.split(".")[1]) if "." in text else 12
            assert abs(lens[w] - float(text)) <= 0.51 * 10.0**-decimals, WORDS[w]
    sp = dubins.shortest(start, (0, 0, 0))
    assert set(sp.tie_names()) == optimal
    assert dubins.distance(start, (0, 0, 0)) == sp.length == lens.min()
    assert sp.word_names[int(sp.word)] == next(w for w in WORDS if w in optimal)
    assert sp.length == pytest.approx(min(float(t) for t in row if t is not None), abs=1e-4)


# -- consistency of the three entry points and of the segments -------------------------------
def test_distance_equals_min_all_words_equals_shortest():
    rng = np.random.default_rng(1)
    s, g = random_poses(rng, 5000), random_poses(rng, 5000)
    r = rng.uniform(0.2, 3.0, 5000)
    d = dubins.distance(s, g, r)
    lens = dubins.all_words(s, g, r)
    sp = dubins.shortest(s, g, r)
    assert np.array_equal(d, lens.min(axis=-1))
    assert np.array_equal(d, sp.length)
    assert sp.ties[np.arange(5000), sp.word].all()
    # the representative is the first tied word, ties are within the documented tolerance
    assert np.array_equal(sp.word, np.argmax(sp.ties, axis=-1))
    tol = dubins.TIE_RTOL * d
    assert np.array_equal(sp.ties, lens <= (d + tol)[:, None])
    assert (np.abs(sp.segments.sum(-1) - d) <= tol).all()


@pytest.mark.parametrize("heading", [0.0, 0.5, np.pi / 2, np.pi, -2.0, None])
def test_distance_equals_full_minimum_near_the_start(heading):
    # CCC words win only close to the start: distance must still be min(all_words) there
    rng = np.random.default_rng(18)
    n = 100_000
    g = random_poses(rng, n, scale=3.0)
    if heading is not None:
        g[:, 2] = heading
    lens = dubins.all_words(np.zeros(3), g)
    assert (np.argmin(lens, -1) >= 4).mean() > 0.05
    assert np.array_equal(dubins.distance(np.zeros(3), g), lens.min(-1))


def test_every_returned_path_reaches_the_goal():
    rng = np.random.default_rng(2)
    n = 4000
    s, g = random_poses(rng, n), random_poses(rng, n)
    r = rng.choice([0.3, 1.0, 2.5], n)
    sp = dubins.shortest(s, g, r)
    assert (sp.segments >= 0).all()
    end = simulate(s, sp.word, sp.segments, r)
    assert (pose_error(end, g) <= 1e-9 * (1 + sp.length)).all()
    assert (relative_end_error(end, s, g, r, sp.length) <= 1).all()
    for i in range(0, n, 97):  # the Path objects themselves
        p = sp.path(i)
        assert p.length == pytest.approx(sp.length[i], abs=1e-9)
        assert pose_error(p.end(), g[i]) <= 1e-9 * (1 + p.length)
        assert relative_end_error(p.end(), s[i], g[i], r[i], p.length) <= 1
        q = dubins.shortest_path(s[i], g[i], r[i])
        assert q == p
        assert q.word == p.word and q.meta == p.meta


def test_every_word_candidate_reaches_the_goal():
    rng = np.random.default_rng(3)
    n = 3000
    s, g = random_poses(rng, n, scale=3.0), random_poses(rng, n, scale=3.0)
    r = rng.choice([0.5, 1.0, 2.0], n)
    lens, segs = dubins._all_words_segments(s, g, r)
    assert np.isfinite(lens[:, :2]).all()  # CSC outer tangents always exist
    assert (segs >= 0).all()
    for w in range(6):
        ok = np.isfinite(lens[:, w])
        assert ok.sum() > 100, WORDS[w]
        end = simulate(s[ok], np.full(ok.sum(), w), segs[ok, w], r[ok])
        assert (pose_error(end, g[ok]) <= 1e-9 * (1 + lens[ok, w])).all(), WORDS[w]
        rel = relative_end_error(end, s[ok], g[ok], r[ok], lens[ok, w])
        assert (rel <= 1).all(), WORDS[w]
        assert np.allclose(segs[ok, w].sum(-1), lens[ok, w], rtol=0, atol=1e-12)
    ccc = np.isfinite(lens[:, 4:])
    assert (segs[:, 4:, 1][ccc] >= np.pi * r[:, None].repeat(2, 1)[ccc] - 1e-12).all()


# -- OMPL 2.0.1 -------------------------------------------------------------------------------
def test_agrees_with_ompl_on_random_pairs():
    pytest.importorskip("ompl")
    rng = np.random.default_rng(4)
    n = 12000
    s = random_poses(rng, n, scale=6.0)
    g = random_poses(rng, n, scale=6.0)
    r = rng.choice([0.25, 1.0, 1.7, 4.0], n)
    # add near-coincident pairs (OMPL is known to be wrong there) and close pairs
    m = 400
    # far above the snapping tolerances, and within range (a loop of 2πρ at most 1e9 times
    # the query)
    eps = r[:m] * 10.0 ** rng.uniform(-8, -7, m)
    phi = rng.uniform(0.2, TWO_PI - 0.2, m)
    g[:m] = s[:m] + np.column_stack(
        [eps * np.cos(s[:m, 2] + phi), eps * np.sin(s[:m, 2] + phi), 0 * eps]
    )
    g[m : 2 * m, :2] = s[m : 2 * m, :2] + rng.uniform(-0.5, 0.5, (m, 2))
    ours = dubins.distance(s, g, r)
    ref = ompl_distances(s, g, r)
    near = np.hypot(*(g[:, :2] - s[:, :2]).T) < 1e-6 * r
    assert near.sum() == m
    assert np.all(np.abs(ours[~near] - ref[~near]) <= 1e-9 * np.maximum(ref[~near], r[~near]))
    # near-coincident, equal headings, sideways by eps: LSL (or RSR) with one full turn is optimal
    exact = TWO_PI * r[near] + eps
    assert np.allclose(ours[near], exact, rtol=1e-9, atol=0)


# -- degenerate inputs with exact answers -----------------------------------------------------
def test_start_equals_goal_is_zero():
    rng = np.random.default_rng(5)
    s = random_poses(rng, 200, scale=1e3)
    assert (dubins.distance(s, s, rng.uniform(0.1, 10, 200)) == 0).all()
    sp = dubins.shortest(s, s)
    assert (sp.length == 0).all() and (sp.segments == 0).all()
    assert len(sp.path(0)) == 0
    assert dubins.distance((1.0, 2.0, 3.0), (1.0, 2.0, 3.0 + TWO_PI)) == 0.0


def test_goal_on_turning_circle_unit_example():
    d = dubins.distance((0, 0, 0), (math.sin(1), 1 - math.cos(1), 1))
    assert abs(d - 1.0) <= 1e-12
    p = dubins.shortest_path((0, 0, 0), (math.sin(1), 1 - math.cos(1), 1))
    assert p.word == "L" and abs(p.length - 1.0) <= 1e-12


@pytest.mark.parametrize("letter", ["L", "R"])
def test_goal_on_turning_circle_family(letter):
    rng = np.random.default_rng(6 if letter == "L" else 7)
    n = 2000
    s = random_poses(rng, n, scale=10.0)
    a = rng.uniform(1e-6, TWO_PI - 1e-6, n)
    r = rng.uniform(0.1, 10.0, n)
    w = 1.0 / r if letter == "L" else -1.0 / r
    g = se2.flow(s, np.stack([np.ones(n), np.zeros(n), w], -1), a * r)
    d = dubins.distance(s, g, r)
    assert np.all(np.abs(d - a * r) <= 1e-12 * (r + a * r))
    sp = dubins.shortest(s, g, r)
    words = {sp.path(i).word for i in range(0, n, 50)}
    assert words == {letter}


def test_goal_straight_ahead_rotated_frame():
    rng = np.random.default_rng(8)
    n = 1000
    s = random_poses(rng, n)
    x = rng.uniform(1e-3, 50.0, n)
    g = s + np.column_stack([x * np.cos(s[:, 2]), x * np.sin(s[:, 2]), 0 * x])
    r = rng.uniform(0.1, 10.0, n)
    sp = dubins.shortest(s, g, r)
    assert np.all(np.abs(sp.length - x) <= 1e-12 * (1 + x))
    assert {sp.path(i).word for i in range(0, n, 25)} == {"S"}
    assert sp.ties[:, :4].all()  # LSL, RSR, LSR, RSL all degenerate to S


def test_goal_straight_behind():
    # references §5.3: on the θ = 0 slice the axis behind the goal costs 2πρ + |x| (LSL = RSR)
    rng = np.random.default_rng(9)
    n = 1000
    s = random_poses(rng, n)
    x = rng.uniform(1e-3, 50.0, n)
    r = rng.uniform(0.1, 10.0, n)
    g = s - np.column_stack([x * np.cos(s[:, 2]), x * np.sin(s[:, 2]), 0 * x])
    sp = dubins.shortest(s, g, r)
    assert np.allclose(sp.length, TWO_PI * r + x, rtol=1e-12, atol=0)
    assert sp.ties[:, 0].all() and sp.ties[:, 1].all()


def test_near_coincident_sideways():
    for r in (0.5, 1.0, 3.0):
        for side in (1e-8 * r, -1e-8 * r):
            d = dubins.distance((0, 0, 0), (0, side, 0), r)
            assert abs(d - (TWO_PI * r + abs(side))) <= 1e-12
            # both outer tangents have length 2πρ + |side| (one full turn plus the offset)
            assert dubins.shortest((0, 0, 0), (0, side, 0), r).tie_names() == ("LSL", "RSR")
            p = dubins.shortest_path((0, 0, 0), (0, side, 0), r)
            assert p.word == "LSL"
            assert pose_error(p.end(), (0, side, 0)) <= 1e-15 * (1 + p.length)
        # 1e-12 to the side: the same loop, exact to the rounding of its own length
        d = dubins.distance((0, 0, 0), (0, 1e-12 * r, 0), r)
        assert abs(d - (TWO_PI * r + 1e-12 * r)) <= 4e-16 * d


# -- tiny queries: tolerances relative to the query (sizes in radii) -------------------------
TINY_RADII = [1e-3, 1.0, 50.0, 1e3]
TINY_SCALES = [1e-14, 1e-12, 1e-10, 1e-8, 1e-6]


def agree(s, g, r):
    """distance, shortest, all_words and shortest_path on one query: (d, tie names, path),
    or None when the query is out of the representable range (then every form raises)."""
    try:
        d = dubins.distance(s, g, r)
    except OutOfRange:
        for f in (dubins.shortest, dubins.all_words, dubins.shortest_path):
            with pytest.raises(OutOfRange):
                f(s, g, r)
        return None
    sp = dubins.shortest(s, g, r)
    assert d == float(sp.length) == dubins.all_words(s, g, r).min()
    p = dubins.shortest_path(s, g, r)
    assert p.word == sp.path().word
    assert p.length == pytest.approx(d, rel=dubins.TIE_RTOL + 1e-14, abs=1e-300)
    assert relative_end_error(p.end(), s, g, r, p.length) <= 1
    return d, sp.tie_names(), p


def test_tiny_query_examples():
    # each was answered by a path that missed the goal (absolute 1e-12 snapping)
    r = 50.0
    d, _, p = agree((0, 0, 0), (1e-12, 0, 0), r)  # was 0
    assert d == 1e-12 and p.word == "S"
    for side in (1e-11, -1e-11):  # was 0; one full turn plus the offset
        d, ties, _ = agree((0, 0, 0), (0, side, 0), r)
        assert d == pytest.approx(TWO_PI * r + 1e-11, rel=1e-15) and ties == ("LSL", "RSR")
    for side in (1e-6, -1e-6):  # one full turn plus the offset
        d, ties, _ = agree((0, 0, 0), (0, side, 0), r)
        assert d == pytest.approx(TWO_PI * r + 1e-6, rel=1e-15) and ties == ("LSL", "RSR")
    # was 1e-10 ("LR", missing by 1e-12): 2e-14 radii to the side of 2e-12 radii ahead is
    # beyond every short path (a path of length L deviates sideways by at most ~L²/2)
    d, _, _ = agree((0, 0, 0), (1e-10, 1e-12, 0), r)  # a loop
    assert d > TWO_PI * r * (1 - 1e-15)
    d, _, _ = agree((0, 0, 0), (1e-6, 1e-8, 0), r)
    assert d > TWO_PI * r
    d, ties, _ = agree((0, 0, 0), (0, 0, 1e-13), r)  # was 0; a turn in place: 2πρ
    assert d == pytest.approx(TWO_PI * r, rel=1e-15) and "LRL" in ties
    d, ties, _ = agree((0, 0, 0), (0, 0, 1e-8), r)
    assert d == pytest.approx(TWO_PI * r, rel=1e-15) and "LRL" in ties


@pytest.mark.parametrize("radius", TINY_RADII)
@pytest.mark.parametrize("scale", TINY_SCALES)
def test_tiny_degenerate_queries_are_exact(scale, radius):
    r, x = radius, scale * radius
    # straight ahead: |x|; straight behind: one full turn plus |x| (LSL = RSR)
    d, _, p = agree((0, 0, 0), (x, 0, 0), r)
    assert d == pytest.approx(x, rel=1e-14) and p.word == "S"
    d, ties, _ = agree((0, 0, 0), (-x, 0, 0), r)
    assert d == pytest.approx(TWO_PI * r + x, rel=1e-14) and ties[:2] == ("LSL", "RSR")
    # sideways by x: LSL (or RSR) with a full turn, 2πρ + x
    for side in (x, -x):
        d, ties, p = agree((0, 0, 0), (0, side, 0), r)
        assert d == pytest.approx(TWO_PI * r + x, rel=1e-14) and ties == ("LSL", "RSR")
    # on a turning circle, 1 - cos a accurate: one arc a ρ at every scale; the naive
    # 1 - cos a (0 for a < 1e-8) puts the goal off the circle by up to 1e-16 ρ, which is
    # a different goal once that is not small against the query: then only the rule holds
    a = scale
    for vers in (2 * math.sin(a / 2) ** 2, 1 - math.cos(a)):
        for goal, word in (((r * math.sin(a), r * vers, a), "L"),
                           ((r * math.sin(a), -r * vers, -a), "R")):  # fmt: skip
            got = agree((0, 0, 0), goal, r)
            if abs(vers - 2 * math.sin(a / 2) ** 2) <= 1e-12 * a:
                d, _, p = got
                assert d == pytest.approx(a * r, rel=1e-12) and p.word == word
    # a turn in place by ±a: LRL (RLR) of arcs a/4, 2π - a/2, a/4 has length exactly 2π
    for phi, word in ((a, "LRL"), (-a, "RLR")):
        d, ties, _ = agree((0, 0, 0), (0, 0, phi), r)
        assert d == pytest.approx(TWO_PI * r, rel=1e-14) and word in ties


def test_tiny_queries_batch():
    rng = np.random.default_rng(23)
    for r in TINY_RADII:
        for e in range(-14, 1):
            n = 400
            off = rng.uniform(-1, 1, (n, 3)) * 10.0 ** rng.uniform(e - 1, e, (n, 3))
            off[:50, 1:] = 0
            off[50:100, :2] = 0
            off[100:150, [0, 2]] = 0
            s = np.zeros((n, 3))
            s[n // 2 :] = rng.uniform(-2, 2, (n - n // 2, 3)) * [r, r, 1]
            g = s + off * [r, r, 1.0]
            keep = [agree(a, b, r) is not None for a, b in zip(s, g, strict=True)]
            s, g = s[keep], g[keep]
            lens, segs = dubins._all_words_segments(s, g, r)
            d = dubins.distance(s, g, r)
            sp = dubins.shortest(s, g, r)
            assert np.array_equal(d, lens.min(-1)) and np.array_equal(d, sp.length)
            assert np.array_equal(sp.ties, lens <= (d * (1 + dubins.TIE_RTOL))[:, None])
            end = simulate(s, sp.word, sp.segments, r)
            assert (relative_end_error(end, s, g, r, d) <= 1).all()
            for w in range(6):
                ok = np.isfinite(lens[:, w])
                end = simulate(s[ok], np.full(ok.sum(), w), segs[ok, w], r)
                assert (relative_end_error(end, s[ok], g[ok], r, lens[ok, w]) <= 1).all()
            coords = np.abs(s[:, :2]).sum(-1) + np.abs(g[:, :2]).sum(-1)
            euclid = np.hypot(*(g[:, :2] - s[:, :2]).T)
            assert (d >= euclid * (1 - 1e-12) - 1e-15 * r - 2e-15 * coords).all()


def test_heading_wraparound():
    rng = np.random.default_rng(10)
    n = 2000
    s, g = random_poses(rng, n), random_poses(rng, n)
    k0, k1 = rng.integers(-3, 4, n), rng.integers(-3, 4, n)
    s2, g2 = s.copy(), g.copy()
    s2[:, 2] += TWO_PI * k0
    g2[:, 2] += TWO_PI * k1
    assert np.allclose(dubins.distance(s2, g2), dubins.distance(s, g), rtol=1e-9, atol=1e-12)


def test_large_coordinates_exact_translation():
    rng = np.random.default_rng(11)
    n = 2000
    # offsets on a 2^-16 grid: 1e6 + offset is exact in float64, so goal - start is exact
    off_s = np.round(rng.uniform(-8, 8, (n, 2)) * 2**16) / 2**16
    off_g = np.round(rng.uniform(-8, 8, (n, 2)) * 2**16) / 2**16
    th = rng.uniform(-np.pi, np.pi, (n, 2))
    base = np.array([1e6, -1e6])
    s = np.column_stack([off_s, th[:, 0]])
    g = np.column_stack([off_g, th[:, 1]])
    far_s = np.column_stack([off_s + base, th[:, 0]])
    far_g = np.column_stack([off_g + base, th[:, 1]])
    assert np.allclose(dubins.distance(far_s, far_g), dubins.distance(s, g), rtol=1e-13, atol=0)
    # and a generic far query stays accurate to the precision of goal - start
    a = np.array([1e6 + 0.1, 1e6 + 0.2, 0.3])
    b = np.array([1e6 + 3.1, 1e6 - 2.2, -1.3])
    ref = dubins.distance((0.1, 0.2, 0.3), (3.1, -2.2, -1.3))
    assert abs(dubins.distance(a, b) - ref) <= 1e-8


# -- symmetries ------------------------------------------------------------------------------
def test_radius_scaling_law():
    rng = np.random.default_rng(12)
    n = 3000
    q = random_poses(rng, n)
    r = 2.0 ** rng.integers(-6, 7, n)  # powers of 2: scaling is exact in floating point
    qr = q * np.column_stack([r, r, np.ones(n)])
    assert np.array_equal(dubins.distance(np.zeros(3), qr, r), r * dubins.distance(np.zeros(3), q))
    r = rng.uniform(0.01, 100.0, n)
    qr = q * np.column_stack([r, r, np.ones(n)])
    assert np.allclose(dubins.distance(0 * q, qr, r), r * dubins.distance(0 * q, q), rtol=1e-9)


def test_mirror_symmetry_swaps_left_and_right():
    rng = np.random.default_rng(13)
    n = 3000
    s, g = random_poses(rng, n), random_poses(rng, n)
    m = np.array([1.0, -1.0, -1.0])
    a = dubins.all_words(s, g)
    b = dubins.all_words(s * m, g * m)
    assert np.allclose(b[:, MIRROR], a, rtol=1e-9, atol=1e-12, equal_nan=False)
    assert np.array_equal(np.isinf(b[:, MIRROR]), np.isinf(a))


def test_forward_only_reversal_symmetry():
    # references §1.1: q -> 0 with word W has the length of 0 -> (-x, y, -θ) with W reversed
    rng = np.random.default_rng(14)
    q = random_poses(rng, 3000)
    a = dubins.all_words(q, np.zeros(3))
    b = dubins.all_words(np.zeros(3), q * np.array([-1.0, 1.0, -1.0]))
    assert np.array_equal(np.isinf(b[:, REVERSE]), np.isinf(a))
    assert np.allclose(b[:, REVERSE], a, rtol=1e-9, atol=1e-12)


def test_rigid_motion_invariance():
    rng = np.random.default_rng(15)
    n = 3000
    s, g = random_poses(rng, n), random_poses(rng, n)
    m = random_poses(rng, n, scale=100.0)
    d0 = dubins.distance(s, g, 1.3)
    d1 = dubins.distance(se2.compose(m, s), se2.compose(m, g), 1.3)
    assert np.allclose(d1, d0, rtol=1e-9, atol=1e-11)


def test_theta_zero_slice_identities():
    # references §5.3: goal (0, 0, 0), start (x, y, 0): LSL ≡ RSR ≡ 2π + |p| and LRL ≡ RLR
    rng = np.random.default_rng(16)
    xy = rng.uniform(-6, 6, (4000, 2))
    a = dubins.all_words(np.column_stack([xy, 0 * xy[:, 0]]), np.zeros(3))
    assert np.allclose(a[:, 0], a[:, 1], rtol=1e-12)
    assert np.allclose(a[:, 0], TWO_PI + np.hypot(*xy.T), rtol=1e-12)
    assert np.array_equal(np.isinf(a[:, 4]), np.isinf(a[:, 5]))
    fin = np.isfinite(a[:, 4])
    assert np.allclose(a[fin, 4], a[fin, 5], rtol=1e-12)


def test_theta_zero_slice_jumps():
    # references §5.3: going up x = -1.5 the value jumps by +3.39 at y = -3.323 and -6.233 at y = -0.677
    h = math.sqrt(4 - 1.5**2)
    for y, jump, tol in ((-2 - h, 3.39, 0.01), (-2 + h, -6.233, 0.001)):
        below = dubins.distance((-1.5, y - 1e-7, 0), (0, 0, 0))
        above = dubins.distance((-1.5, y + 1e-7, 0), (0, 0, 0))
        assert abs((above - below) - jump) <= tol


# -- fuzzing ---------------------------------------------------------------------------------
coord = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
small = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
angle = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
pose = st.tuples(st.one_of(coord, small), st.one_of(coord, small), angle)


def check_query(s, g, r):
    """The documented properties of one query, with tolerances relative to its size."""
    try:
        d = dubins.distance(s, g, r)
    except OutOfRange:
        with pytest.raises(OutOfRange):
            dubins.shortest_path(s, g, r)
        return
    lens = dubins.all_words(s, g, r)
    sp = dubins.shortest(s, g, r)
    assert math.isfinite(d) and d >= 0
    assert not np.isnan(lens).any() and d == lens.min() == sp.length
    euclid = math.hypot(g[0] - s[0], g[1] - s[1])
    coords = abs(s[0]) + abs(s[1]) + abs(g[0]) + abs(g[1])
    assert d >= euclid * (1 - 1e-12) - 1e-15 * r - 2e-15 * coords
    end = simulate(np.array(s), sp.word, sp.segments, r)
    assert relative_end_error(end, s, g, r, d) <= 1
    p = dubins.shortest_path(s, g, r)
    assert p.word == sp.path().word
    assert p.length == pytest.approx(d, rel=dubins.TIE_RTOL + 1e-14, abs=1e-300)
    assert relative_end_error(p.end(), s, g, r, p.length) <= 1


@given(pose, pose, st.floats(1e-3, 1e3))
def test_fuzz_finite_inputs(s, g, r):
    check_query(s, g, r)


# tiny queries: offsets m * 10^e, e in [-14, 0], in radii
_mantissa = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
_offset = st.builds(lambda m, e: m * 10.0**e, _mantissa, st.integers(-14, 0)) | st.just(0.0)
_small = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
_start = st.just((0.0, 0.0, 0.0)) | st.tuples(_small, _small, _small)


@settings(max_examples=3000)
@given(_start, st.tuples(_offset, _offset, _offset), st.floats(1e-3, 1e3))
def test_fuzz_tiny_queries(s, off, r):
    check_query(s, (s[0] + off[0] * r, s[1] + off[1] * r, s[2] + off[2]), r)


@given(st.lists(pose, min_size=1, max_size=20), st.floats(1e-3, 1e3))
def test_fuzz_batch_equals_scalar(poses, r):
    s = np.array(poses)
    g = np.roll(s, 1, axis=0)
    try:
        d = dubins.distance(s, g, r)
    except OutOfRange as exc:  # names the first query out of range
        i = int(str(exc).split("index (")[1].split(",")[0])
        with pytest.raises(OutOfRange):
            dubins.distance(s[i], g[i], r)
        return
    assert d.shape == (len(poses),)
    assert [dubins.distance(a, b, r) for a, b in zip(s, g, strict=True)] == d.tolist()


# -- shapes, return types ---------------------------------------------------------------------
def test_broadcasting_and_shapes():
    rng = np.random.default_rng(17)
    g = random_poses(rng, 20).reshape(4, 5, 3)
    r = np.array([0.5, 1, 1.5, 2, 2.5])
    d = dubins.distance((0.0, 0.0, 0.0), g, r)
    assert d.shape == (4, 5)
    assert dubins.all_words(np.zeros(3), g, r).shape == (4, 5, 6)
    sp = dubins.shortest(np.zeros(3), g, r)
    assert sp.shape == (4, 5) and sp.word.dtype == np.int8
    assert sp.segments.shape == (4, 5, 3) and sp.ties.shape == (4, 5, 6)
    assert sp.start.shape == (4, 5, 3) and sp.radius.shape == (4, 5)
    assert sp.word_names == WORDS
    for i, j in [(0, 0), (3, 4), (2, 1)]:
        assert d[i, j] == dubins.distance(np.zeros(3), g[i, j], r[j])
        p = sp.path((i, j))
        assert pose_error(p.end(), g[i, j]) <= 1e-9 * (1 + p.length)
    assert isinstance(dubins.distance((0, 0, 0), (1, 2, 3)), float)
    assert isinstance(dubins.distance(np.zeros(3), np.ones(3), np.float64(2.0)), float)
    assert dubins.all_words((0, 0, 0), (1, 2, 3)).shape == (6,)
    assert dubins.shortest((0, 0, 0), (1, 2, 3)).shape == ()
    assert dubins.distance(np.zeros((0, 3)), np.zeros(3)).shape == (0,)


def test_shortest_path_is_a_light_but_ordinary_path():
    p = dubins.shortest_path((1.0, -2.0, 0.3), (4.0, 1.0, -2.0), 0.7)
    segs = list(zip(p.names, p.durations.tolist(), strict=True))
    ref = Path(systems.dubins(0.7), (1.0, -2.0, 0.3), segs)
    assert p == ref and p.word == ref.word and p.system == systems.dubins(0.7)
    assert not p.start.flags.writeable and not p.durations.flags.writeable
    assert p.to_dict()["meta"]["method"] == "analytic"
    assert Path.from_json(p.to_json()) == p


# -- bad input --------------------------------------------------------------------------------
FUNCS = [dubins.distance, dubins.all_words, dubins.shortest, dubins.shortest_path]


@pytest.mark.parametrize("f", FUNCS)
def test_bad_input_raises(f):
    with pytest.raises(NonFiniteError, match="start"):
        f((0, math.nan, 0), (1, 2, 3))
    with pytest.raises(NonFiniteError, match="goal"):
        f((0, 0, 0), (1, math.inf, 3))
    with pytest.raises(NonFiniteError, match="radius"):
        f((0, 0, 0), (1, 2, 3), math.nan)
    for bad in (0.0, -1.0):
        with pytest.raises(NonPositiveError, match="radius"):
            f((0, 0, 0), (1, 2, 3), bad)
    with pytest.raises(ShapeError, match="start"):
        f((0, 0), (1, 2, 3))
    with pytest.raises(ShapeError, match="goal"):
        f((0, 0, 0), np.zeros((2, 4)))
    with pytest.raises(ShapeError, match="start"):
        f("abc", (1, 2, 3))
    with pytest.raises(ShapeError, match="goal"):
        f((0, 0, 0), "123")
    with pytest.raises(ShapeError, match="broadcast"):
        f(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(ShapeError):
        f(np.zeros((4, 3)), np.zeros(3), np.ones(3))


def test_shortest_path_rejects_batches():
    with pytest.raises(ShapeError, match="one query"):
        dubins.shortest_path(np.zeros((2, 3)), np.ones(3))
    with pytest.raises(NonPositiveError, match="radius"):
        dubins.shortest_path(np.zeros(3), np.ones(3), np.array([1.0, -1.0]))


def test_import_is_lazy():
    code = "import sys, ksynth, ksynth.dubins; assert 'ksynth._kernels.dubins' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_one_compiled_specialization_per_kernel():
    # read-only, broadcast, integer and list inputs all reach the same compiled kernels
    ro = np.ones((4, 3))
    ro.flags.writeable = False
    inputs = [
        (ro, np.zeros(3), 1.0),
        (np.zeros(3), np.arange(12).reshape(4, 3), np.arange(1, 5)),
        ([[0, 0, 0]], [[1, 2, 3]], [2]),
        (np.broadcast_to(np.zeros(3), (5, 3)), ro[0], np.float32(1.5)),
    ]
    for s, g, r in inputs:
        dubins.distance(s, g, r)
        dubins.all_words(s, g, r)
        dubins.shortest(s, g, r)
    dubins.shortest_path(ro[0], (1, 2, 3), 2)
    dubins.distance((0, 0, 0), (1, 2, 3), 1)
    k = dubins._k()
    assert len(k.batch_kernel.signatures) == 1
    assert len(k.shortest_scalar.signatures) == 1


def test_huge_headings_are_reduced():
    rng = np.random.default_rng(19)
    s, g = random_poses(rng, 200), random_poses(rng, 200)
    k = rng.integers(10**6, 10**7, (200, 2))
    s2, g2 = s.copy(), g.copy()
    s2[:, 2] += TWO_PI * k[:, 0]
    g2[:, 2] -= TWO_PI * k[:, 1]
    # headings of ~1e7 rad carry ~1e-9 rad of representation error themselves
    assert np.allclose(dubins.distance(s2, g2), dubins.distance(s, g), rtol=1e-6, atol=1e-6)
    assert dubins.distance(s2[0], g2[0]) == dubins.distance(s2[:1], g2[:1])[0]
    assert np.isfinite(dubins.distance((0, 0, 1e300), (1, 2, -1e300)))


def test_in_house_elementary_functions_are_accurate():
    # the kernels' branch-free sin/cos/atan2 (references: Taylor series, a Chebyshev fit)
    k = dubins._k()
    rng = np.random.default_rng(20)
    xs = np.concatenate(
        [
            rng.uniform(-7, 7, 3000),
            rng.uniform(-1e6, 1e6, 1000),
            np.arange(-8, 9) * np.pi / 4,
            [0.0, -0.0, 1e-300, 0.7853981633974483, 1e6, -1e6],
        ]
    )
    for x in xs:
        s, c = k._sincos(x)
        assert abs(s - math.sin(x)) <= 4.5e-16 and abs(c - math.cos(x)) <= 4.5e-16, x
    pts = np.concatenate(
        [
            rng.normal(size=(3000, 2)),
            rng.normal(size=(500, 2)) * 10.0 ** rng.uniform(-200, 200, (500, 1)),
            [[0, 1], [1, 0], [0, -1], [-1, 0], [1, 1], [-1, -1], [1, -1], [-1, 1], [1e-300, -1]],
            [[3, 1e-17], [-3, 1e-17], [-3, -1e-17], [0.41421356237309503, 1.0]],
        ]
    )
    for y, x in pts:
        assert abs(k._atan2(y, x) - math.atan2(y, x)) <= 4.5e-16, (y, x)
    assert k._atan2(0.0, 0.0) == 0.0
    for c in np.concatenate([rng.uniform(0, 1, 1000), [0.0, 1.0, 1 - 1e-16, 0.5]]):
        assert abs(k._acos01(c) - math.acos(c)) <= 1e-15 * (1 + 1 / math.sqrt(max(1 - c, 1e-32))), c
