"""ksynth.nearby and ksynth.boundary_along against independent oracles.

Oracles: OMPL's Dubins / Reeds–Shepp distances (where installed) and the closed forms'
all-word tables for the lengths and ties; the Balkcom–Mason closed form for the
differential drive (``tests/oracles/diff_drive.py``); the full certified search
(``ksynth.shortest_path``) for the words of systems without a closed form; the geometry of
references §5.3 (circles of radius 2 centred (0, ±2), the S ray) and the switching curves
that ``ksynth.synthesis`` traces on the Dubins θ = 0 slice.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import ksynth
from ksynth import Control, Path, System, dubins, reeds_shepp, systems
from ksynth.errors import (
    DimensionMismatchError,
    DomainError,
    KsynthError,
    NonFiniteError,
    NonPositiveError,
    ShapeError,
    UnknownControlError,
)
from oracles.diff_drive import time as bm_time

GOAL = (0.0, 0.0, 0.0)


def _tie_words(mod, start, goal, radius=1.0):
    """The closed form's optimal words (formatted as Path.word) tied at a query."""
    res = mod.shortest(np.asarray(start, float), np.asarray(goal, float), radius)
    return {p.word for p in res.tied_paths(())}, float(res.length)


def _ompl_length(mod, s, g):
    ob = pytest.importorskip("ompl.base")
    space = ob.DubinsStateSpace(1.0) if mod is dubins else ob.ReedsSheppStateSpace(1.0)
    a, b = space.allocState(), space.allocState()
    a.setX(s[0]), a.setY(s[1]), a.setYaw(s[2])
    b.setX(g[0]), b.setY(g[1]), b.setYaw(g[2])
    return space.distance(a, b)


def _pairs(rng, n, spread=3.5):
    """Random (start, new start, goal or None): steps of three scales, some new goals."""
    out = []
    for i in range(n):
        p0 = np.r_[rng.uniform(-spread, spread, 2), rng.uniform(-math.pi, math.pi)]
        step = rng.normal(size=3) * [1e-3, 1e-2, 1e-1][i % 3]
        goal = None
        if i % 5 == 4:
            goal = np.r_[rng.normal(size=2) * 0.05, rng.normal() * 0.05]
        out.append((p0, p0 + step, goal))
    return out


# ---------------------------------------------------------------------------------------
# nearby: closed forms (every crossing is decided by all words)
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mod", [dubins, reeds_shepp], ids=["dubins", "reeds_shepp"])
def test_nearby_equals_the_closed_form_optimum(mod):
    car = systems.dubins() if mod is dubins else systems.reeds_shepp()
    rng = np.random.default_rng(15 if mod is dubins else 16)
    crossed = agree = 0
    ompl = True
    for p0, p1, goal in _pairs(rng, 360):
        old = ksynth.shortest_path(car, p0, GOAL)
        gl = GOAL if goal is None else tuple(goal)
        q = ksynth.nearby(old, p1, goal=goal)
        words, best = _tie_words(mod, p1, gl)
        if ompl:
            try:
                best_ref = _ompl_length(mod, p1, gl)
            except pytest.skip.Exception:
                ompl, best_ref = False, best
        else:
            best_ref = best
        assert q.length == pytest.approx(best_ref, rel=1e-9, abs=1e-9)
        assert abs(q.length - best) <= 1e-10 * (1 + best)
        assert np.allclose(q.end(), gl, atol=1e-9) or (
            abs(math.remainder(q.end()[2] - gl[2], 2 * math.pi)) < 1e-9
            and np.allclose(q.end()[:2], gl[:2], atol=1e-9)
        )
        assert q.word in words or q.length == pytest.approx(best, abs=1e-12)
        stayed = old.word in words
        assert q.meta["same_region"] == stayed, (p0, p1, old.word, words, q.meta)
        if not stayed:
            crossed += 1
            assert q.meta["crossed"]["kind"] in ("cut", "jump", "degenerate")
            assert q.meta["crossed"]["sides"][0] == old.word
        else:
            agree += 1
            assert q.meta["crossed"] is None
    assert crossed >= 5 and agree >= 300  # both branches exercised


# ---------------------------------------------------------------------------------------
# nearby: systems without a closed form
# ---------------------------------------------------------------------------------------
def _random_body(rng):
    cs = [
        Control.rotation(
            center=tuple(rng.uniform(-1.5, 1.5, 2)),
            omega=float(rng.choice([-1, 1]) * rng.uniform(0.5, 1.5)),
            name=f"r{i}",
        )
        for i in range(3)
    ]
    cs.append(Control("t0", (1.0, 0.0, 0.0)))
    return System(cs, name="random body")


def _generic_cases():
    rng = np.random.default_rng(7)
    cases = [("differential drive", systems.differential_drive(), 160, 1e-2),
             ("omnidirectional", systems.omnidirectional(), 40, 1e-2)]  # fmt: skip
    for i in range(3):
        cases.append((f"random body {i}", _random_body(rng), 40, 3e-3))
    return cases


@pytest.mark.parametrize("name,system,n,scale", _generic_cases(), ids=lambda v: str(v)[:20])
def test_nearby_equals_the_search_on_generic_systems(name, system, n, scale):
    rng = np.random.default_rng(sum(map(ord, name)))
    done = 0
    missed: list[tuple[np.ndarray, np.ndarray]] = []
    for _ in range(n):
        p0 = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        p1 = p0 + rng.normal(size=3) * scale
        try:
            old = ksynth.shortest_path(system, p0, GOAL)
            ref = ksynth.shortest_path(system, p1, GOAL)
        except KsynthError:  # no shortest path there (a random body may chatter)
            continue
        q = ksynth.nearby(old, p1)
        assert q.length >= ref.length - 1e-10 * (1 + ref.length)  # never below the optimum
        assert q.certificate().ok
        if abs(q.length - ref.length) > 1e-10 * (1 + ref.length):
            # the one documented miss (docs/nearby.md): a cut curve into a word that this
            # chain never met, where the old word continues certified; only on bodies
            # without the symmetries whose images nearby checks
            assert name.startswith("random body")
            assert q.meta["same_region"] and q.word == old.word and ref.word != old.word
            missed.append((p0, p1))
            continue
        if system.name.startswith("differential"):
            assert q.length == pytest.approx(bm_time(p1, np.zeros(3)), abs=1e-9)
        assert q.meta["same_region"] == (old.word == ref.word) or q.length == pytest.approx(
            ref.length, abs=1e-12
        )
        assert np.allclose(q.end()[:2], 0.0, atol=1e-9)
        done += 1
    assert done + len(missed) >= 0.8 * n
    assert len(missed) <= 0.05 * n, missed


def test_nearby_crosses_detected_curves_on_the_diff_drive():
    """Steps across the curves that boundary_along finds (a segment vanishing, the maximum
    condition failing): nearby sees the change and returns the search's optimum."""
    dd = systems.differential_drive()
    rng = np.random.default_rng(3)
    seen = 0
    for _ in range(12):
        st = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        d = rng.normal(size=2)
        b = ksynth.boundary_along(dd, st, d)
        if not b.found or b.kind != "degenerate":
            continue
        dv = np.r_[d, 0.0]
        before, after = b.point - 1e-4 * dv, b.point + 1e-4 * dv
        old = ksynth.shortest_path(dd, before, GOAL)
        q = ksynth.nearby(old, after)
        ref = ksynth.shortest_path(dd, after, GOAL)
        assert abs(q.length - ref.length) <= 1e-10 * (1 + ref.length)
        assert q.length == pytest.approx(bm_time(after, np.zeros(3)), abs=1e-9)
        assert q.meta["same_region"] is (old.word == ref.word)
        if old.word != ref.word:
            assert q.meta["crossed"]["sides"] == (old.word, ref.word)
        seen += 1
    assert seen >= 3


def test_nearby_chain_keeps_the_word_and_remembers_the_multiplier():
    dd = systems.differential_drive()
    p = ksynth.shortest_path(dd, (1.0, 2.0, 0.3), GOAL)
    q = p
    for i in range(1, 6):
        q = ksynth.nearby(q, (1.0 + 1e-3 * i, 2.0, 0.3))
        assert q.meta["same_region"] and q.word == p.word
    ref = ksynth.shortest_path(dd, (1.005, 2.0, 0.3), GOAL)
    assert q.length == pytest.approx(ref.length, abs=1e-10)
    cert = q.certificate()
    assert cert.ok
    # the multiplier in the start's frame: A(t) mu = 1 for every segment (references §2.3)
    mu = np.array(q.meta["mu"])
    c, s = math.cos(0.3), math.sin(0.3)
    k_world = np.array([c * mu[0] - s * mu[1], s * mu[0] + c * mu[1]])
    k_cert = np.asarray(cert.k) / np.linalg.norm(cert.k) * np.linalg.norm(k_world)
    np.testing.assert_allclose(k_world, k_cert, atol=1e-7)


# ---------------------------------------------------------------------------------------
# boundary_along: the Dubins θ = 0 slice against synthesis and references §5.3
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def dubins_slice():
    return ksynth.synthesis(systems.dubins(), 0.0, extent=(-4, 4, -4, 4), resolution=81)


T = frozenset({"LSL", "RSR"})
C = frozenset({"LRL", "RLR"})
LSR, RSL = frozenset({"LSR"}), frozenset({"RSL"})


def _curve_points(m, kind, sides):
    pts = [c.points for c in m.curves if c.kind == kind and set(c.sides) == set(sides)]
    assert pts, (kind, sides)
    return np.concatenate(pts)


@pytest.mark.parametrize(
    "kind,sides,pick",
    [
        ("cut", (LSR, T), lambda p: p[:, 0] > 2.5),  # Γ
        ("cut", (T, C), lambda p: np.abs(p[:, 0]) < 1.5),  # T | C inside D-
        ("jump", (T, LSR), lambda p: (p[:, 0] < -0.3) & (p[:, 1] > -2)),  # upper-left arc
        ("jump", (C, LSR), lambda p: (p[:, 0] < -0.3) & (p[:, 1] < -2)),  # lower-left arc
        ("degenerate", (LSR, RSL), lambda p: p[:, 0] < -0.5),  # the S ray
    ],
    ids=["gamma", "T-C", "jump-T", "jump-C", "S-ray"],
)
def test_boundary_along_lands_on_the_traced_curves(dubins_slice, kind, sides, pick):
    """Rays through points that synthesis located land on them, with the same kind and
    sides, and satisfy the curve's own equation (references §5.3) to 1e-8."""
    car = systems.dubins()
    pts = _curve_points(dubins_slice, kind, sides)
    pts = pts[pick(pts)]
    rng = np.random.default_rng(5)
    for P in pts[rng.choice(len(pts), size=min(4, len(pts)), replace=False)]:
        # the ray: vertical (it crosses every one of these curves transversally)
        for sgn in (1.0, -1.0):
            st = (P[0], P[1] - sgn * 0.02, 0.0)
            b = ksynth.boundary_along(car, st, (0.0, sgn), max_distance=0.04)
            assert b.found, (P, sgn)
            assert b.kind == kind
            assert set(b.sides) == set(sides)
            assert np.hypot(*(b.point[:2] - P)) <= 1e-8, (b.point, P)
            assert b.point[2] == 0.0
            x, y = b.point[:2]
            if kind == "jump":  # the circle of radius 2 centred (0, -2)
                assert abs(math.hypot(x, y + 2.0) - 2.0) <= 1e-8
            elif kind == "degenerate":
                assert abs(y) <= 1e-8
            else:  # equal cost: both sides' words have the same length there
                lens = dict(zip(dubins.WORDS, dubins.all_words((x, y, 0.0), GOAL), strict=True))
                a = min(lens[w] for w in sides[0])
                c = min(lens[w] for w in sides[1])
                assert abs(a - c) <= 1e-8
                assert b.lengths[0] == pytest.approx(b.lengths[1], abs=1e-8)
            assert b.tangent is not None and abs(np.linalg.norm(b.tangent) - 1) < 1e-12


def test_boundary_along_cut_tangent_and_multipliers():
    """At (3, -2.0738, 0) Γ has slope 0.05005 (references §2.9); the sides' multipliers
    are those of the optimal paths (k = -p/|p| in the T region, references §4.6)."""
    b = ksynth.boundary_along(systems.dubins(), (3.0, -3.0, 0.0), (0.0, 1.0))
    assert b.found and b.kind == "cut" and set(b.sides) == {LSR, T}
    assert b.point[1] == pytest.approx(-2.0738, abs=1e-4)
    assert b.tangent[1] / b.tangent[0] == pytest.approx(0.05005, abs=2e-5)
    k_t = b.multipliers[1][:2]
    np.testing.assert_allclose(k_t, -b.point[:2] / np.hypot(*b.point[:2]), atol=1e-9)
    # the gradient of the optimal time is -k on each side (references §2.9)
    for side, sign in ((0, -1.0), (1, 1.0)):
        h = 1e-7
        q = b.point + sign * 1e-6 * np.array([0.0, 1.0, 0.0])
        dx = (dubins.distance(q + [h, 0, 0], GOAL) - dubins.distance(q - [h, 0, 0], GOAL)) / (2 * h)
        assert dx == pytest.approx(-b.multipliers[side][0], abs=1e-5)


def test_boundary_along_jump_value_change_of_references():
    """Going up at x = -1.5 the value changes by +3.39 into C at y = -3.323 (references
    §5.3)."""
    b = ksynth.boundary_along(systems.dubins(), (-1.5, -4.0, 0.0), (0.0, 1.0))
    assert b.kind == "jump" and b.sides == (LSR, C)
    assert b.point[1] == pytest.approx(-2.0 - math.sqrt(4.0 - 1.5**2), abs=1e-10)
    assert b.lengths[1] - b.lengths[0] == pytest.approx(3.39, abs=0.01)


def test_boundary_along_rays_meeting_nothing_say_so():
    car = systems.dubins()
    b = ksynth.boundary_along(car, (1.0, 1.0, 0.0), (1.0, 0.0), max_distance=1.0)
    assert not b.found and math.isnan(b.s) and b.point is None and b.kind is None
    assert b.max_distance == 1.0
    # inside the T region of RS? (the RS slice: CSC far out) — a short ray stays in a region
    rs = systems.reeds_shepp()
    b = ksynth.boundary_along(rs, (3.5, -3.0, 0.0), (0.0, 1.0), max_distance=0.1)
    assert not b.found
    dd = systems.differential_drive()
    b = ksynth.boundary_along(dd, (2.0, 1.0, 0.3), (1.0, 0.0), max_distance=1e-3)
    assert not b.found
    assert (
        ksynth.shortest_path(dd, (2.001, 1.0, 0.3), GOAL).word
        == ksynth.shortest_path(dd, (2.0, 1.0, 0.3), GOAL).word
    )


def test_boundary_along_goal_and_frames_are_consistent():
    """Left-invariance: the same ray seen from a moved goal gives the same point."""
    car = systems.dubins()
    b0 = ksynth.boundary_along(car, (-1.5, -4.0, 0.0), (0.0, 1.0))
    g = np.array([1.0, -2.0, 0.7])
    c, s = math.cos(g[2]), math.sin(g[2])
    R = np.array([[c, -s], [s, c]])
    st = np.r_[g[:2] + R @ [-1.5, -4.0], 0.7]
    b1 = ksynth.boundary_along(car, st, R @ [0.0, 1.0], goal=g)
    assert b1.kind == b0.kind and b1.sides == b0.sides
    assert b1.s == pytest.approx(b0.s, abs=1e-10)
    np.testing.assert_allclose(b1.tangent, R @ b0.tangent, atol=1e-7)


def test_boundary_along_heading_direction_reeds_shepp():
    """A ray that turns the heading too: the point is where the closed form's optimal tie
    class changes (checked on both sides with the all-word table)."""
    rs = systems.reeds_shepp()
    b = ksynth.boundary_along(rs, (1.0, 1.0, 0.5), (0.3, 0.1, 0.5))
    assert b.found
    from ksynth.synthesis.curves import tied

    words = np.array(reeds_shepp.WORDS)
    dv = np.array([0.3, 0.1, 0.5])
    lab = [frozenset(words[tied(reeds_shepp.all_words(b.point + e * dv, GOAL)[None])[0]])
           for e in (-1e-6, 1e-6)]  # fmt: skip
    assert lab[0] & b.sides[0] and lab[1] & b.sides[1] and lab[0] != lab[1]
    start_lab = frozenset(words[tied(reeds_shepp.all_words((1.0, 1.0, 0.5), GOAL)[None])[0]])
    assert start_lab == b.sides[0]


# ---------------------------------------------------------------------------------------
# boundary_along: the differential drive against Balkcom–Mason and the search
# ---------------------------------------------------------------------------------------
def test_boundary_along_diff_drive_agrees_with_balkcom_mason():
    dd = systems.differential_drive()
    rng = np.random.default_rng(11)
    found = 0
    for _ in range(6):
        st = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        d = rng.normal(size=2)
        b = ksynth.boundary_along(dd, st, d)
        if not b.found:
            continue
        found += 1
        dv = np.r_[d, 0.0]
        P = b.point
        # both sides' lengths are the closed form's optimum at the point
        T = bm_time(P, np.zeros(3))
        assert b.lengths[0] == pytest.approx(T, abs=1e-8)
        assert b.lengths[1] == pytest.approx(T, abs=1e-6)
        # the closed form's word changes there: the optimal time has a kink at the point
        # (its one-sided slopes differ), and before it the word of the start holds
        h = 1e-5 * np.linalg.norm(dv)
        f = [
            bm_time(P + e * dv / np.linalg.norm(dv), np.zeros(3)) for e in (-2 * h, -h, 0, h, 2 * h)
        ]
        left, right = (f[2] - f[0]) / (2 * h), (f[4] - f[2]) / (2 * h)
        assert abs(left - right) > 1e-3, (st, d, b)
        wa = ksynth.shortest_path(dd, P - 1e-5 * dv, GOAL).word
        wb = ksynth.shortest_path(dd, P + 1e-5 * dv, GOAL).word
        assert (wa, wb) == b.words or {wa, wb} == set(b.words), (wa, wb, b.words)
        for frac in (0.3, 0.7):
            w = ksynth.shortest_path(dd, st + frac * b.s * dv, GOAL).word
            assert w == b.words[0]
    assert found >= 3


# ---------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------
def test_bad_input_is_a_clear_error():
    car = systems.dubins()
    p = ksynth.shortest_path(car, (1.0, 2.0, 0.0), GOAL)
    with pytest.raises(NonFiniteError, match="start"):
        ksynth.nearby(p, (np.nan, 0.0, 0.0))
    with pytest.raises(NonFiniteError, match="goal"):
        ksynth.nearby(p, (0.0, 0.0, 0.0), goal=(0.0, np.inf, 0.0))
    with pytest.raises(ShapeError, match="start"):
        ksynth.nearby(p, (1.0, 2.0))
    with pytest.raises(ShapeError, match="start"):
        ksynth.nearby(p, np.zeros((3, 1)))
    with pytest.raises(ShapeError, match="start"):
        ksynth.nearby(p, "abc")
    with pytest.raises(UnknownControlError, match="path"):
        ksynth.nearby("LSL", (0.0, 0.0, 0.0))
    plane = systems.airplane()
    spatial = Path(plane, np.eye(4), [(plane.controls[0], 1.0)])
    with pytest.raises(DimensionMismatchError, match="planar"):
        ksynth.nearby(spatial, (0.0, 0.0, 0.0))
    with pytest.raises(DomainError, match="direction"):
        ksynth.boundary_along(car, (1.0, 2.0, 0.0), (0.0, 0.0))
    with pytest.raises(ShapeError, match="direction"):
        ksynth.boundary_along(car, (1.0, 2.0, 0.0), (0.0, 1.0, 0.0, 0.0))
    with pytest.raises(NonFiniteError, match="direction"):
        ksynth.boundary_along(car, (1.0, 2.0, 0.0), (np.nan, 1.0))
    with pytest.raises(NonFiniteError, match="start"):
        ksynth.boundary_along(car, (1.0, np.inf, 0.0), (0.0, 1.0))
    with pytest.raises(NonPositiveError, match="max_distance"):
        ksynth.boundary_along(car, (1.0, 2.0, 0.0), (0.0, 1.0), max_distance=-1.0)
    with pytest.raises(DimensionMismatchError):
        ksynth.boundary_along(plane, np.zeros(3), (0.0, 1.0))
    with pytest.raises(UnknownControlError, match="system"):
        ksynth.boundary_along("dubins", (1.0, 2.0, 0.0), (0.0, 1.0))


def test_cli_walk():
    run = [sys.executable, "-m", "ksynth", "walk"]
    out = subprocess.run(run + ["dubins", "-1.5", "-4", "0", "--direction", "0", "1"],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "jump curve" in out.stdout and "-3.322875656" in out.stdout
    assert "LSR | LRL = RLR" in out.stdout
    out = subprocess.run(run + ["dubins", "1", "1", "0", "--direction", "1", "0",
                                "--max-distance", "1"], capture_output=True, text=True,
                         timeout=120)  # fmt: skip
    assert out.returncode == 0 and "no change" in out.stdout
    for bad in (["--direction", "0", "0"], ["--direction", "1", "0", "0", "0"],
                ["--direction", "1", "0", "--max-distance", "-1"]):  # fmt: skip
        out = subprocess.run(run + ["dubins", "1", "1", "0", *bad], capture_output=True,
                             text=True, timeout=120)  # fmt: skip
        assert out.returncode == 2 and out.stderr.startswith("ksynth: error:"), out.stderr


@pytest.mark.parametrize(
    "mod,radius", [(dubins, 0.7), (reeds_shepp, 1.3)], ids=["dubins", "reeds_shepp"]
)
def test_boundary_along_skips_no_change_of_word(mod, radius):
    """Random rays (half of them turning the heading too), other radii: the first point of
    a dense sampling of the ray (30,001 points, the all-word table) where a word outside
    the start's tie class is strictly shorter than every word of it is the point
    boundary_along returns, within the sampling step (1e-4 more on degenerate curves,
    where that difference is flat and its sign is rounding about 1e-5 away)."""
    car = systems.dubins(radius) if mod is dubins else systems.reeds_shepp(radius)
    from ksynth.synthesis.curves import tied

    rng = np.random.default_rng(21)
    ss = np.linspace(0.0, 3.0, 30001)
    found = 0
    for i in range(30):
        st = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        d = rng.normal(size=3)
        d[2] *= i % 2
        b = ksynth.boundary_along(car, st, d if i % 2 else d[:2], max_distance=3.0)
        lens = mod.all_words(st[None, :] + ss[:, None] * d[None, :], GOAL, radius)
        inside = tied(lens[:1])[0]
        a = np.where(inside, lens, np.inf).min(axis=1)
        o = np.where(inside, np.inf, lens).min(axis=1)
        change = np.flatnonzero(o < a)
        if not len(change):
            assert not b.found, (st, d, b)
            continue
        found += 1
        assert b.found, (st, d)
        tol = 2 * (ss[1] - ss[0]) + (1e-4 if b.kind == "degenerate" else 0.0)
        assert abs(ss[change[0]] - b.s) <= tol, (st, d, b, ss[change[0]])
    assert found >= 15
