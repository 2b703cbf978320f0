"""Scale invariance of :func:`ksynth.pmp.certify`.

Oracle: the PMP conditions are invariant under scaling the problem. Scaling positions and
the turning radius by ``s`` scales durations by ``s``, leaves ``k`` (and ``H``) unchanged
and scales the PMP constant ``c`` by ``s`` (``H = k·R v + ω (k × p + c)`` with
``ω ~ 1/s``, ``p ~ s``). So an optimum certifies at every scale with the same ``k``, and
a path that violates the conditions is rejected at every scale. Further oracles: the
closed forms (Dubins 1957: a CCC with a middle arc shorter than π is never optimal),
``reeds_shepp.distance`` (checked against OMPL in its own tests) and the geometry of the
sideways Reeds–Shepp goal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import Path, dubins, pmp, se2, systems
from ksynth import reeds_shepp as rs

SCALES = (1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6)
TWO_PI = 2.0 * math.pi


def scaled(p: Path, system, s: float) -> Path:
    """``p`` with positions, durations (and the system's radius) scaled by ``s``."""
    st = np.array(p.start, dtype=float) * [s, s, 1.0]
    return Path(system, st, [(c.name, t * s) for c, t in zip(p.controls, p.durations, strict=True)])


def random_query(rng):
    st = np.concatenate([rng.uniform(-4, 4, 2), rng.uniform(-math.pi, math.pi, 1)])
    gl = np.concatenate([rng.uniform(-4, 4, 2), rng.uniform(-math.pi, math.pi, 1)])
    return st, gl


@pytest.mark.parametrize("mod", (dubins, rs), ids=("dubins", "reeds_shepp"))
def test_scaled_optima_certify_with_scaled_multiplier(mod):
    """Optima of random queries, scaled with the radius by 1e-9 … 1e6, all certify; a
    unique multiplier has the same k at every scale and c scaled by s."""
    rng = np.random.default_rng(7 if mod is dubins else 8)
    compared = 0
    for _ in range(40):
        st, gl = random_query(rng)
        ref = mod.shortest_path(st, gl, 1.0)
        c1 = pmp.certify(ref)
        assert c1.ok, c1.reason
        for s in SCALES:
            p = mod.shortest_path(st * [s, s, 1.0], gl * [s, s, 1.0], s)
            cert = pmp.certify(p)
            assert cert.ok, (s, st, gl, cert.reason)
            # the same path, scaled exactly (same word): same k, c scaled by s
            q = scaled(ref, p.system, s)
            cq = pmp.certify(q)
            assert cq.ok, (s, st, gl, cq.reason)
            assert cq.unique == c1.unique
            if c1.unique:
                compared += 1
                tol_k = 1e-7 * max(1.0, float(np.abs(c1.k).max()))
                np.testing.assert_allclose(cq.k, c1.k, rtol=0, atol=tol_k)
                assert cq.c == pytest.approx(s * c1.c, rel=1e-7, abs=1e-7 * s * max(1.0, abs(c1.c)))
    assert compared > 100


def test_reported_cases_certify():
    # an exact L+ R+ | L- R- of length 2√2·1e-7 (a path 1e7 times shorter than its radius)
    p = rs.shortest_path((0, 0, 0), (0, 1e-14, 0), 1.0)
    assert p.length == pytest.approx(2 * math.sqrt(2) * 1e-7, rel=1e-9)
    cert = pmp.certify(p)
    assert cert.ok, cert.reason
    # its multiplier: k_y ~ 1/(the path's size in radii), by the scaling law equal to the
    # multiplier of the same shape at radius 1e7
    big = pmp.certify(scaled(p, systems.reeds_shepp(1e7), 1e7))
    assert big.ok, big.reason
    np.testing.assert_allclose(cert.k, big.k, rtol=1e-6, atol=1e-6)
    # a Dubins full loop LSL at radius 1e6 (true optimum, 2π·1e6 + 1e-3)
    p = dubins.shortest_path((0, 0, 0), (0, 1e-3, 0), 1e6)
    assert p.length == pytest.approx(TWO_PI * 1e6 + 1e-3, rel=1e-12)
    assert pmp.certify(p).ok, pmp.certify(p).reason
    # Dubins ρ = 136
    p = dubins.shortest_path((0, 0, 1), (-0.001953125, 0, 1), 136.0)
    assert pmp.certify(p).ok, pmp.certify(p).reason
    # a Dubins optimum at 1e-9 ρ
    for s in (1e-9, 1e-12):
        p = dubins.shortest_path((0, 0, 0), (2 * s, 1.5 * s, 2.0), s)
        assert pmp.certify(p).ok, pmp.certify(p).reason


def _sideways_words(Y: float):
    """Every finite Reeds–Shepp candidate from the origin to ``(0, Y, 0)``, radius 1."""
    lens, segs = rs._all_words_segments(np.zeros((1, 3)), np.array([[0.0, Y, 0.0]]), 1.0)
    out = []
    for w in np.argsort(lens[0]):
        if not np.isfinite(lens[0, w]):
            continue
        names = rs.WORDS[w].replace("|", " ").split()
        d = np.abs(segs[0, w][: len(names)])
        out.append(
            (
                float(lens[0, w]),
                Path(systems.reeds_shepp(1.0), (0, 0, 0), list(zip(names, d, strict=True))),
            )
        )
    return out


def test_far_sideways_rs_goals():
    """Goals (0, Y, 0), Y = 1e2 … 1e5: the shortest candidate R+ | L- S- R- | L+ (two cusps
    of ~2/Y) certifies at radius 1 and at 1e-3 and 1e3 times the scale. The candidates that
    tie with it to ~1e-13 relative but are longer (L+ S+ R+ with the straight tilted by
    α ≈ 2/Y) are not extremals: their k is along the tilted straight, so at the start the
    reverse control R- has H = -k_x + c = 1 + 2 sin α ≈ 1 + 4/Y > 1; they are rejected."""
    for Y in np.geomspace(1e2, 1e5, 100):
        words = _sideways_words(float(Y))
        best_len, best = words[0]
        assert best_len == pytest.approx(rs.distance((0, 0, 0), (0, Y, 0)), rel=1e-14)
        assert len(best) == 5
        np.testing.assert_allclose(best.end(), (0, Y, 0), atol=1e-9 * Y)
        for s in (1e-3, 1.0, 1e3):
            cert = pmp.certify(scaled(best, systems.reeds_shepp(s), s))
            assert cert.ok, (Y, s, cert.reason)
        for length, p in words:
            if p.word.replace(" ", "") == "L+S+R+" and length > best_len:
                cert = pmp.certify(p)
                assert not cert.ok and cert.margin > 1.0 / Y, (Y, cert.reason)


def test_far_sideways_shortest_path_certifies():
    for Y in np.geomspace(1e2, 1e5, 100):
        assert pmp.certify(rs.shortest_path((0, 0, 0), (0, Y, 0), 1.0)).ok


def ccc_short_middle(start, first):
    """The CCC path (radius 1) to the origin whose middle arc is shorter than π, by
    tangent circles; never optimal (Dubins 1957)."""
    s = 1.0 if first == "L" else -1.0
    x, y, th = start
    c1 = np.array([x - s * math.sin(th), y + s * math.cos(th)])
    c3 = np.array([0.0, s])
    d = c3 - c1
    dist = float(np.linalg.norm(d))
    h = math.sqrt(4 - (dist / 2) ** 2)
    n = np.array([-d[1], d[0]]) / dist
    second = "R" if first == "L" else "L"
    for c2 in ((c1 + c3) / 2 + h * n, (c1 + c3) / 2 - h * n):
        t1, t2 = (c1 + c2) / 2, (c2 + c3) / 2
        h1 = math.atan2(*(t1 - c1)[::-1]) + s * math.pi / 2
        a1 = (s * (h1 - th)) % TWO_PI
        a2 = (s * (math.atan2(*(t1 - c2)[::-1]) - math.atan2(*(t2 - c2)[::-1]))) % TWO_PI
        a3 = (s * (0.0 - (h1 - s * a2))) % TWO_PI
        if a2 < math.pi:
            return Path(systems.dubins(), start, [(first, a1), (second, a2), (first, a3)])
    raise AssertionError("no short-middle CCC")


@pytest.mark.parametrize("start", [(0, -3.5, 0), (0, 0, np.pi), (0, 0, np.pi / 2), (1, 1, 0)])
@pytest.mark.parametrize("first", ["L", "R"])
def test_short_middle_ccc_rejected_at_every_scale(start, first):
    p = ccc_short_middle(start, first)
    np.testing.assert_allclose(se2.relative(p.end(), np.zeros(3)), 0, atol=1e-12)
    assert p.length > dubins.distance(start, (0, 0, 0)) + 1e-3
    for s in SCALES:
        cert = pmp.certify(scaled(p, systems.dubins(s), s))
        assert not cert.ok and cert.reason.startswith("maximum condition fails"), (s, cert.reason)
        assert cert.margin > 0.05


def test_longer_dubins_words_rejected_at_every_scale():
    """Feasible Dubins words strictly longer than the optimum that violate the maximum
    condition at radius 1 (at least 30 of them) violate it at every scale, and the
    shortest word certifies at every scale: the verdict does not depend on the scale."""
    rng = np.random.default_rng(23)
    car = systems.dubins()
    rejected = 0
    for _ in range(120):
        st, gl = random_query(rng)
        lens, segs = dubins._all_words_segments(st[None], gl[None], 1.0)
        best = np.nanmin(lens[0])
        for w, word in enumerate(dubins.WORDS):
            if not np.isfinite(lens[0, w]):
                continue
            p = Path.from_word(car, st, word, segs[0, w])
            np.testing.assert_allclose(se2.relative(p.end(), gl), 0, atol=1e-9)
            longer = lens[0, w] > best + 1e-6
            c1 = pmp.certify(p)
            if not longer:
                assert c1.ok, c1.reason
            if longer and not c1.ok:
                rejected += 1
            for s in (1e-9, 1e-4, 1e6):
                cs = pmp.certify(scaled(p, systems.dubins(s), s))
                assert cs.ok == c1.ok, (word, s, c1.reason, cs.reason)
    assert rejected > 30


def test_perturbed_rs_optima_rejected_at_every_scale():
    """Optima with >= 4 segments (overdetermined Lagrange rows), one duration perturbed by
    1e-3 of itself: the perturbed path is longer than the optimum to its own end
    (reeds_shepp.distance), and most are rejected at radius 1; the verdict is the same at
    every scale."""
    rng = np.random.default_rng(24)
    car = systems.reeds_shepp()
    tried = rejected = 0
    while tried < 60:
        st, gl = random_query(rng)
        p = rs.shortest_path(st, gl, 1.0)
        if len(p) < 4 or p.durations.min() < 0.05:
            continue
        d = p.durations.copy()
        i = rng.integers(len(d))
        d[i] *= 1.0 + 1e-3 * rng.choice((-1.0, 1.0))
        q = Path(car, st, list(zip(p.names, d, strict=True)))
        if q.length <= rs.distance(st, q.end()) + 1e-9:
            continue  # still optimal to its own end: no claim
        tried += 1
        c1 = pmp.certify(q)
        rejected += not c1.ok
        for s in SCALES:
            cs = pmp.certify(scaled(q, systems.reeds_shepp(s), s))
            assert cs.ok == c1.ok, (s, c1.reason, cs.reason)
    assert rejected >= 0.8 * tried, (rejected, tried)
