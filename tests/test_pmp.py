"""Tests of ksynth.pmp: the Pontryagin certificate, gradients and multipliers.

Oracles, each independent of the code under test:

* exact geometry of the worked examples (references §4.6) and their published
  multipliers (``k = -p/|p|``, ``c = ±(1 - k1)`` on the Dubins θ = 0 slice);
* the closed-form shortest paths of :mod:`ksynth.dubins` / :mod:`ksynth.reeds_shepp`
  (optimal, so they must pass) and their other words (longer, some must fail);
* dense sampling of the Hamiltonian along a path (the closed-form margin must bound it
  from above and agree with it to the grid's resolution);
* finite differences of the optimal distance (value gradient), of the end pose in each
  duration (the arm Jacobian: Lagrange multipliers), and of ``h`` (seed Eqs. grad_q,
  grad_k, delta_relation);
* forward-integrated extremals: 3-D paths generated from a chosen ``μ`` by following the
  maximising control (switches found by sampling + bisection), which must be certified
  with that ``μ``;
* the 9-D point-form adjoint of the seed paper §4, integrated with scipy's solve_ivp;
* the numpy reference of the compiled per-path model and extremes
  (``tests/oracles/pmp_model.py``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import Control, Path, PathBatch, System, dubins, pmp, se2, se3, systems
from ksynth.errors import (
    DimensionMismatchError,
    DomainError,
    KsynthError,
    NonFiniteError,
    NonPositiveError,
    ShapeError,
    UnknownControlError,
)
from ksynth.pmp import model as pmp_model
from oracles import pmp_model as oracle

TWO_PI = 2.0 * math.pi
TOL = 1e-9
car = systems.dubins(1.0)
rs_car = systems.reeds_shepp(1.0)
dd = systems.differential_drive(spin_rate=1.0)


def _rs():
    """The Reeds–Shepp closed form (another engineer's module)."""
    from ksynth import reeds_shepp

    return reeds_shepp


def random_poses(rng, n, scale=5.0):
    return np.column_stack(
        [
            rng.uniform(-scale, scale, n),
            rng.uniform(-scale, scale, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )


def theta0_csc(x, y, word):
    """Exact LSL / RSR from (x, y, 0) to the origin, ρ = 1 (references §4.6 geometry).

    Both turning circles have the same offset, so the straight segment is the start-goal
    displacement: length |p|, heading β = atan2(-y, -x).
    """
    beta = math.atan2(-y, -x)
    s = math.hypot(x, y)
    if word == "LSL":
        return [("L", beta % TWO_PI), ("S", s), ("L", (-beta) % TWO_PI)]
    return [("R", (-beta) % TWO_PI), ("S", s), ("R", beta % TWO_PI)]


def sampled_max_h(path, controls=None, n=4001):
    """Largest Hamiltonian along the path by dense sampling (independent of the closed form)."""
    cert = path.certificate()
    U = path.system if controls is None else controls
    poses = path.sample(step=path.length / n)  # includes the segment boundaries
    return pmp.hamiltonian(U, cert.mu, poses).max()


# ---------------------------------------------------------------------------------------
# Worked examples and published multipliers
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("start", "word", "k", "c"),
    [
        ((1, 1, 0), "LSL", (-0.7071, -0.7071), 1.7071),
        ((1, 1, 0), "RSR", (-0.7071, -0.7071), -1.7071),
        ((0.5, 0.4, 0), "LSL", (-0.7809, -0.6247), 1.7809),
        ((0.5, 0.4, 0), "RSR", (-0.7809, -0.6247), -1.7809),
        ((0, 1, 0), "LSL", (0.0, -1.0), 1.0),
        ((0, 1, 0), "RSR", (0.0, -1.0), -1.0),
    ],
)
def test_worked_example_multipliers(start, word, k, c):
    p = Path(car, start, theta0_csc(start[0], start[1], word))
    np.testing.assert_allclose(p.end(), 0, atol=1e-14)  # the constructed path is exact
    cert = pmp.certify(p)
    assert cert.ok and cert.normal and cert.unique, cert.reason
    np.testing.assert_allclose(cert.k, k, atol=5e-5)
    assert cert.c == pytest.approx(c, abs=5e-5)
    assert cert.margin <= TOL and cert.residual <= TOL
    # goal at the origin: Lagrange c = PMP c
    assert cert.c_lagrange == pytest.approx(cert.c, abs=1e-14)
    # the straight segment is a singular arc along the control line (references §2.6)
    (arc,) = cert.singular_arcs
    assert arc.segment == 1 and arc.kind == "translation-rotation" and set(arc.tied) == {"L", "R"}


def test_theta0_slice_multiplier_formula():
    """On θ = 0: k = -p/|p|, c_LSL = 1 - k1, c_RSR = k1 - 1 (references §4.6)."""
    rng = np.random.default_rng(7)
    for x, y in rng.uniform(-4, 4, size=(200, 2)):
        kk = -np.array([x, y]) / math.hypot(x, y)
        for word, cc in (("LSL", 1 - kk[0]), ("RSR", kk[0] - 1)):
            cert = pmp.certify(Path(car, (x, y, 0), theta0_csc(x, y, word)))
            assert cert.ok, cert.reason
            np.testing.assert_allclose(cert.k, kk, atol=1e-12)
            assert cert.c == pytest.approx(cc, abs=1e-12)


def test_worked_rs_cccc_whirl():
    """Reeds–Shepp (0, 0, π): R+ L- R+, three arcs of π/3; C|C|C optima have k = 0."""
    p = Path(rs_car, (0, 0, np.pi), [("R+", np.pi / 3), ("L-", np.pi / 3), ("R+", np.pi / 3)])
    np.testing.assert_allclose(se2.relative(p.end(), np.zeros(3)), 0, atol=1e-14)
    cert = pmp.certify(p)
    assert cert.ok and cert.unique, cert.reason
    assert np.linalg.norm(cert.k) < 1e-14
    assert [a.kind for a in cert.singular_arcs] == ["whirl"] * 3


@pytest.mark.parametrize(
    ("start", "length", "word"),
    [
        ((1, 1, 0), 2.1805311155, "L+ | R- L- | R+"),
        ((0, 1, 0), 2.6362321433, None),
        ((0.5, 0.4, 0), 1.4165521341, None),
        ((0, 0, np.pi), 3.1415926536, None),
        ((2, 0, 0), 2.0, "S-"),
        ((0, 2, 0), 3.6469531639, None),
        ((-3, -1.5, 0.7), 3.3738616389, "R+ S+ R+"),
        ((2, 2, -2.0), 3.9194809495, None),
        ((4, -3, 1.0), 5.8039197046, None),
    ],
)
def test_worked_rs_table_certifies(start, length, word):
    """The Reeds–Shepp rows of references §4.6 (goal at the origin): the optima certify."""
    p = _rs().shortest_path(start, (0, 0, 0), 1.0)
    assert p.length == pytest.approx(length, abs=1e-9)
    if word is not None:
        assert p.word == word
    if start == (1, 1, 0):  # the signed segments of the table
        np.testing.assert_allclose(p.durations, [0.19460, 0.89566, 0.89566, 0.19460], atol=6e-6)
    cert = p.certificate()
    assert cert.ok and cert.margin <= TOL and cert.residual <= TOL, cert.reason
    assert cert.c_lagrange == pytest.approx(cert.c, abs=1e-14)  # goal at the origin


def test_hamiltonian_along_certified_path():
    """H_{u_i} = 1 on every segment; the other controls stay <= 1 (sampled)."""
    p = dubins.shortest_path((-3, -1.5, 0), (0, 0, 0))
    assert p.word == "LSR"
    cert = p.certificate()
    cum = np.concatenate([[0], np.cumsum(p.durations)])
    for i, name in enumerate(p.names):
        t = np.linspace(cum[i], cum[i + 1], 50)
        h = pmp.hamiltonian(car, cert.mu, p.pose_at(t))
        np.testing.assert_allclose(h[:, car.index(name)], 1.0, atol=1e-12)
        assert h.max() <= 1 + 1e-12
    assert pmp.hamiltonian(car, np.zeros((4, 1, 3)), np.zeros((5, 3))).shape == (4, 5, 3)


# ---------------------------------------------------------------------------------------
# Closed-form optima certify
# ---------------------------------------------------------------------------------------
def test_random_dubins_optima_certify():
    rng = np.random.default_rng(11)
    n = 2500
    sp = dubins.shortest(random_poses(rng, n), random_poses(rng, n), rng.uniform(0.3, 3.0, n))
    worst_m = worst_r = -np.inf
    for i in range(n):
        cert = sp.path(i).certificate()
        assert cert.ok, (sp.path(i), cert.reason)
        worst_m = max(worst_m, cert.margin)
        worst_r = max(worst_r, cert.residual)
    assert worst_m <= TOL and worst_r <= TOL


def test_random_rs_optima_certify():
    rs = _rs()
    rng = np.random.default_rng(12)
    n = 2500
    sp = rs.shortest(random_poses(rng, n), random_poses(rng, n), rng.uniform(0.3, 3.0, n))
    for i in range(n):
        p = sp.path(i)
        cert = p.certificate()
        assert cert.ok, (p, cert.reason)
        assert cert.margin <= TOL and cert.residual <= TOL


def test_margin_is_exact_against_dense_sampling():
    """Closed-form margin >= the sampled max, and within the grid's resolution of it."""
    rng = np.random.default_rng(5)
    systems_ = [car, rs_car, dd, systems.omnidirectional()]
    for _ in range(60):
        U = systems_[rng.integers(len(systems_))]
        segs = [(U.names[rng.integers(len(U))], rng.uniform(0.1, 2.0)) for _ in range(3)]
        p = Path(U, rng.uniform(-3, 3, 3), segs)
        cert = p.certificate()
        smax = sampled_max_h(p) - cert.H
        assert smax <= cert.margin + 1e-12
        assert cert.margin - smax <= 1e-4 * max(1.0, abs(cert.margin))


def test_batch_certification_matches_scalar():
    rng = np.random.default_rng(3)
    n = 3000
    sp = dubins.shortest(random_poses(rng, n), random_poses(rng, n), 1.0)
    paths = [sp.path(i) for i in range(n)]
    batch = PathBatch.from_paths(paths)
    bc = pmp.certify_batch(batch)
    assert bc.ok.shape == (n,) and bc.ok.all()
    assert bc.margin.max() <= TOL and bc.residual.max() <= TOL
    for i in rng.choice(n, 200, replace=False):
        cert = paths[i].certificate()
        assert cert.ok == bc.ok[i]
        assert bc.margin[i] == pytest.approx(cert.margin, abs=1e-12)
        np.testing.assert_allclose(bc.k[i], cert.k, atol=1e-11)
        assert bc.c[i] == pytest.approx(cert.c, abs=1e-10)
    # random paths (no repeated consecutive controls, so rows are generically independent)
    for system, k in ((car, 4), (rs_car, 5), (dd, 4)):
        m = len(system)
        idx = np.zeros((300, k), dtype=np.intp)
        idx[:, 0] = rng.integers(0, m, 300)
        for j in range(1, k):
            idx[:, j] = (idx[:, j - 1] + rng.integers(1, m, 300)) % m
        dur = rng.uniform(0.05, 2.0, size=(300, k))
        dur[rng.random((300, k)) < 0.1] = 0.0  # some zero-duration slots
        bad = PathBatch(system, random_poses(rng, 300), idx, dur)
        bcb = pmp.certify_batch(bad)
        assert 0 < bcb.ok.sum() < 300
        for i in range(300):
            cert = bad.path(i).certificate()
            assert cert.ok == bcb.ok[i]
            if not bcb.fallback[i] or cert.unique:
                assert bcb.margin[i] == pytest.approx(cert.margin, abs=1e-9, rel=1e-9)
                assert bcb.residual[i] == pytest.approx(cert.residual, abs=1e-9, rel=1e-9)


# ---------------------------------------------------------------------------------------
# Non-optimal paths are rejected, with the right reason
# ---------------------------------------------------------------------------------------
def ccc_paths(start, goal, first="L"):
    """Both CCC (LRL or RLR) paths from ``start`` to ``goal`` for ρ = 1, by tangent circles.

    The middle circle touches both end circles: two choices, one with a middle arc > π
    (the Dubins candidate) and one with a middle arc < π, which is never optimal
    (Dubins 1957; the middle arc of an optimal CCC exceeds π).
    """
    s = 1.0 if first == "L" else -1.0
    x, y, th = start
    gx, gy, gt = goal
    c1 = np.array([x - s * math.sin(th), y + s * math.cos(th)])
    c3 = np.array([gx - s * math.sin(gt), gy + s * math.cos(gt)])
    d = c3 - c1
    dist = float(np.linalg.norm(d))
    assert dist < 4
    h = math.sqrt(4 - (dist / 2) ** 2)
    n = np.array([-d[1], d[0]]) / dist
    out = []
    for c2 in ((c1 + c3) / 2 + h * n, (c1 + c3) / 2 - h * n):
        t1, t2 = (c1 + c2) / 2, (c2 + c3) / 2
        h1 = math.atan2(*(t1 - c1)[::-1]) + s * math.pi / 2  # heading at the first switch
        a1 = (s * (h1 - th)) % TWO_PI
        a2 = (s * (math.atan2(*(t1 - c2)[::-1]) - math.atan2(*(t2 - c2)[::-1]))) % TWO_PI
        a3 = (s * (gt - (h1 - s * a2))) % TWO_PI
        second = "R" if first == "L" else "L"
        out.append(Path(car, start, [(first, a1), (second, a2), (first, a3)]))
    return out


@pytest.mark.parametrize("start", [(0, -3.5, 0), (0, 0, np.pi), (0, 0, np.pi / 2), (1, 1, 0)])
@pytest.mark.parametrize("first", ["L", "R"])
def test_ccc_with_short_middle_arc_rejected(start, first):
    """A longer word of the same query: CCC with the middle arc < π fails the maximum
    condition; the CCC with the middle arc > π passes (every such Dubins path is an
    extremal, references §2.3)."""
    best = dubins.distance(start, (0, 0, 0))
    for p in ccc_paths(start, (0, 0, 0), first):
        np.testing.assert_allclose(se2.relative(p.end(), np.zeros(3)), 0, atol=1e-12)
        assert p.length >= best - 1e-12
        cert = p.certificate()
        if p.durations[1] < np.pi:
            assert p.length > best + 1e-3
            assert not cert.ok and cert.unique
            assert cert.reason.startswith("maximum condition fails")
            assert cert.margin > 0.05 and cert.residual <= TOL
        else:
            assert cert.ok, cert.reason


def test_longer_words_of_random_queries():
    """Every word within 1e-9 of the optimum certifies; many longer words are rejected,
    each for a stated reason. (Passing is necessary, not sufficient: every Dubins CSC
    path passes, references §2.3.)"""
    rng = np.random.default_rng(21)
    st, gl = random_poses(rng, 300), random_poses(rng, 300)
    lens, segs = dubins._all_words_segments(st, gl, 1.0)
    rejected = 0
    for i in range(300):
        best = lens[i].min()
        for w, word in enumerate(dubins.WORDS):
            if not np.isfinite(lens[i, w]):
                continue
            cert = Path.from_word(car, st[i], word, segs[i, w]).certificate()
            if lens[i, w] <= best + 1e-9:
                assert cert.ok, cert.reason
            elif not cert.ok:
                rejected += 1
                assert cert.reason.startswith(("maximum condition fails", "Lagrange"))
    assert rejected > 30


def test_rs_longer_word_rejected():
    rs = _rs()
    rng = np.random.default_rng(22)
    st, gl = random_poses(rng, 100), random_poses(rng, 100)
    sp = rs.shortest(st, gl, 1.0)
    rejected = 0
    for i in range(100):
        lens, segs = rs._all_words_segments(st[i], gl[i], 1.0)
        order = np.argsort(lens)
        for w in order[1:6]:
            if not np.isfinite(lens[w]) or lens[w] <= sp.length[i] + 1e-6:
                continue
            p = _rs_path(rs, st[i], int(w), segs[w])
            np.testing.assert_allclose(se2.relative(p.end(), gl[i]), 0, atol=1e-8)
            if not p.certificate().ok:
                rejected += 1
    assert rejected > 200


def _rs_path(rs, start, w, seg):
    """The path of RS word ``w`` from its signed segment lengths (sign = gear)."""
    out = []
    for letter, s in zip(rs.LETTERS[w], seg, strict=False):
        if s != 0:
            out.append((letter + ("+" if s > 0 else "-"), abs(float(s))))
    return Path(rs_car, start, out)


def test_diff_drive_tst_counterexample():
    """(0, 1, 0) → 0 with W = 1: the optimum 3.826446 (TSTS, references §4.3) beats TST's 1 + π.

    TST turns to face the goal (spin R by π/2), drives 1, and turns back. Its multiplier
    (unique, 3 segments) gives the reverse control B a Hamiltonian 2 > 1 at the start.
    """
    tst = Path(dd, (0, 1, 0), [("R", np.pi / 2), ("F", 1.0), ("L", np.pi / 2)])
    np.testing.assert_allclose(tst.end(), 0, atol=1e-15)
    assert tst.length == pytest.approx(1 + np.pi)
    cert = tst.certificate()
    assert not cert.ok and cert.unique
    assert cert.reason.startswith("maximum condition fails: control B")
    assert cert.margin == pytest.approx(1.0, abs=1e-12)
    assert cert.margin_at[0] == 0 and cert.margin_at[2] == 0.0
    # the TSTS optimum of the Balkcom–Mason closed form certifies (4 rows: overdetermined)
    ts = math.sqrt(3.0)
    tsts = Path(dd, (0, 1, 0), [("L", np.pi / 3), ("B", 2 / ts), ("R", np.pi / 3), ("F", 1 / ts)])
    np.testing.assert_allclose(tsts.end(), 0, atol=1e-14)
    assert tsts.length == pytest.approx(3.8264459100, abs=1e-9)
    c2 = tsts.certificate()
    assert c2.ok and c2.unique and len(c2.segments) == 4, c2.reason


def test_adjacent_translations():
    """F then B: k·v = 1 and -k·v = 1 are contradictory (references §2.6)."""
    cert = Path(dd, (0, 0, 0), [("F", 1.0), ("B", 0.5)]).certificate()
    assert not cert.ok
    assert cert.reason.startswith("Lagrange condition fails")
    assert cert.residual == pytest.approx(1.0, abs=1e-12)
    cert = Path(rs_car, (1, 2, 0.3), [("S+", 1.0), ("S-", 0.5), ("L+", 1.0)]).certificate()
    assert not cert.ok and cert.reason.startswith("Lagrange condition fails")
    # two different translations that tie are a legal (non-unique) extremal: a singular arc
    U = System(
        [
            Control.translation((1.0, 0.0), name="T0"),
            Control.translation((0.5, math.sqrt(0.75)), name="T60"),
            Control.rotation((0.0, 0.0), 1.0, name="W"),
        ]
    )
    cert = Path(U, (0, 0, 0), [("T0", 1.0), ("T60", 1.0)]).certificate()
    assert cert.ok and not cert.unique, cert.reason
    assert [a.kind for a in cert.singular_arcs] == ["translation-translation"] * 2
    np.testing.assert_allclose(cert.k, [1.0, 1.0 / math.sqrt(3.0)], atol=1e-12)


def test_single_arc_family():
    p = Path(car, (0.3, -1, 0.2), [("L", 1.0)])
    cert = p.certificate()
    assert cert.ok and not cert.unique and cert.family.dim == 2
    assert cert.family.contains(cert.mu, 1e-9)
    # every member of the family satisfies the Lagrange condition
    for b in cert.family.basis:
        for mu in (cert.family.mu0, cert.family.mu0 + 3 * b):
            h = pmp.hamiltonian(car, mu, p.start)[0]
            assert h == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(DomainError, match="unique"):
        pmp.value_gradient(p)
    straight = Path(car, (-4, 0, 0), [("S", 4.0)]).certificate()
    assert straight.ok and straight.family.dim == 2
    np.testing.assert_allclose(straight.k, [1, 0], atol=1e-9)


def test_abnormal_extremal():
    """Two rotations about one centre with rates 1 and 2: A μ = 1 is inconsistent, but
    μ with the centre on the control line gives H ≡ 0 (abnormal, references §2.7)."""
    U = System([Control.rotation((0, 1), 1.0, name="L1"), Control.rotation((0, 1), 2.0, name="L2")])
    cert = Path(U, (0, 0, 0), [("L1", 0.5), ("L2", 0.5)]).certificate()
    assert cert.ok and not cert.normal and cert.H == 0.0, cert.reason
    assert np.linalg.norm(cert.mu) == pytest.approx(1.0)
    assert "abnormal" in cert.reason
    np.testing.assert_allclose(pmp.hamiltonian(U, cert.mu, (0, 0, 0)), 0, atol=1e-12)


# ---------------------------------------------------------------------------------------
# Chattering
# ---------------------------------------------------------------------------------------
def test_chattering_l_r_only():
    """Dubins with only L and R: a straight run is the average of tied L and R (chattering)."""
    lr = System([car["L"], car["R"]], name="L/R only")
    p = Path(car, (1, 1, 0), theta0_csc(1, 1, "LSL"))
    cert = pmp.certify(p, controls=lr)
    assert cert.chattering and not cert.ok
    assert cert.reason.startswith("chattering: segment 1 (S)")
    (arc,) = [a for a in cert.singular_arcs if a.chattering]
    assert arc.segment == 1 and set(arc.tied) == {"L", "R"} and not arc.in_set
    # with S in the set the same path is a plain (non-chattering) singular arc
    assert p.certificate().ok and not p.certificate().chattering
    # a foreign control that is not an average of tied controls is refused
    # (with R2 of radius 2, S = (L + 2 R2)/3 would again be a chattering average; a slow
    # R3 does not tie on the control line, so S is an average of nothing tied with it)
    slow = System([car["L"], Control("R3", (0.5, 0.0, -1.0))], name="L and slow R")
    bad = pmp.certify(p, controls=slow)
    assert not bad.ok and not bad.chattering
    assert "not in the control set" in bad.reason


# ---------------------------------------------------------------------------------------
# Value gradient, Lagrange c, seed-paper gradients
# ---------------------------------------------------------------------------------------
def _fd_gradient(dist, start, goal, h=1e-6):
    g = np.zeros(3)
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        g[j] = (dist(start + e, goal) - dist(start - e, goal)) / (2 * h)
    return g


def _stencil_words(shortest, start, goal, h):
    pts = [start]
    for j in range(3):
        for s in (-h, h):
            e = np.zeros(3)
            e[j] = s
            pts.append(start + e)
    sp = shortest(np.array(pts), goal, 1.0)
    return {sp.word_names[w] for w in sp.word}, sp


@pytest.mark.parametrize("which", ["dubins", "reeds_shepp"])
def test_value_gradient_matches_finite_differences(which):
    mod = dubins if which == "dubins" else _rs()
    rng = np.random.default_rng(31 if which == "dubins" else 32)
    h = 1e-6
    checked = skipped = 0
    for _ in range(150):
        start, goal = random_poses(rng, 1)[0], random_poses(rng, 1)[0]
        words, _ = _stencil_words(mod.shortest, start, goal, h)
        if len(words) != 1:  # a switching or jump curve inside the stencil
            skipped += 1
            continue
        p = mod.shortest_path(start, goal, 1.0)
        grad = pmp.value_gradient(p)
        fd = _fd_gradient(lambda a, b: mod.distance(a, b, 1.0), start, goal, h)
        np.testing.assert_allclose(grad, fd, atol=1e-6)
        checked += 1
    assert checked >= 140 and skipped <= 10


def test_lagrange_c_against_arm_jacobian():
    """c_L = c_PMP + k × g, with (k, c_L) solved from finite differences of the end pose
    in each duration t_i (the arm Jacobian, references §2.2, §7 item 1)."""
    rng = np.random.default_rng(41)
    mod = _rs()
    checked = 0
    h = 1e-6
    while checked < 100:
        start = random_poses(rng, 1)[0]
        goal = random_poses(rng, 1)[0] + np.array([3.0, -2.0, 0.0])
        p = mod.shortest_path(start, goal, 1.0)
        cert = p.certificate()
        if len(p) < 3 or not cert.unique or min(p.durations) < 1e-3:
            continue
        jac = []
        for i in range(len(p)):
            cols = []
            for s in (h, -h):
                segs = [(c, t + (s if j == i else 0.0)) for j, (c, t) in enumerate(p.segments)]
                cols.append(Path(p.system, start, segs).end())
            d = cols[0] - cols[1]
            d[2] = se2.wrap(d[2])
            jac.append(d / (2 * h))
        nu, *_ = np.linalg.lstsq(np.array(jac), np.ones(len(p)), rcond=None)
        np.testing.assert_allclose(nu[:2], cert.k, atol=1e-6)
        assert nu[2] == pytest.approx(float(pmp.lagrange_c(cert.mu, p.end())), abs=1e-6)
        assert float(pmp.pmp_c(nu, p.end())) == pytest.approx(cert.c, abs=1e-6)
        assert cert.c_lagrange == pytest.approx(nu[2], abs=1e-6)
        checked += 1


def _h2(control, p, theta, goal, k, c):
    """The seed's h(q) = k·(ω ẑ × (g - r)) + ω c - 1, written out independently."""
    w = control.twist[2]
    rb = control.center
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    r = p + rot @ rb
    d = goal - r
    return k @ (w * np.array([-d[1], d[0]])) + w * c - 1.0


def _h3(control, pose, goal, k, c):
    R, p = pose[:3, :3], pose[:3, 3]
    w = R @ control.omega
    r = p + R @ control.center
    return k @ np.cross(w, goal - r) + w @ c - 1.0


def test_grad_q_grad_k_delta_relation_2d():
    rng = np.random.default_rng(51)
    h = 1e-6
    for _ in range(50):
        ctrl = Control.rotation(rng.uniform(-2, 2, 2), rng.uniform(-2, 2) or 1.0)
        p, theta = rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)
        goal, k, c = rng.uniform(-3, 3, 2), rng.normal(size=2), rng.normal()
        pose = np.array([*p, theta])
        fd_p = [(_h2(ctrl, p + e, theta, goal, k, c) - _h2(ctrl, p - e, theta, goal, k, c)) / (2 * h)
                for e in np.eye(2) * h]  # fmt: skip
        fd_k = [(_h2(ctrl, p, theta, goal, k + e, c) - _h2(ctrl, p, theta, goal, k - e, c)) / (2 * h)
                for e in np.eye(2) * h]  # fmt: skip
        np.testing.assert_allclose(pmp.grad_q(ctrl, pose, k), fd_p, atol=1e-8)
        np.testing.assert_allclose(pmp.grad_k(ctrl, pose, goal), fd_k, atol=1e-8)
        # delta_relation: Δ·((k+Δk) × ω̂) = Δk·(ω̂ × rg) when h is unchanged (c fixed)
        delta, dk_dir = rng.normal(size=2) * 0.3, rng.normal(size=2)
        pose2 = pose + np.array([*delta, 0.0])
        m1, m2 = pmp.moment(ctrl, pose, goal), pmp.moment(ctrl, pose2, goal)
        alpha = (k @ m1 - k @ m2) / (dk_dir @ m2)  # keeps k·moment (hence h) fixed
        dk = alpha * dk_dir
        assert _h2(ctrl, p + delta, theta, goal, k + dk, c) == pytest.approx(
            _h2(ctrl, p, theta, goal, k, c), abs=1e-10
        )
        w = ctrl.twist[2]
        kk = k + dk
        lhs = delta @ (w * np.array([kk[1], -kk[0]]))  # Δ·((k+Δk) × ω ẑ)
        rhs = dk @ m1
        assert lhs == pytest.approx(rhs, abs=1e-10)


def test_grad_q_grad_k_delta_relation_3d():
    rng = np.random.default_rng(52)
    h = 1e-6
    for _ in range(50):
        ctrl = Control.rotation(rng.uniform(-2, 2, 3), rng.normal(size=3))
        pose = se3.exp(rng.normal(size=6), 1.0)
        goal, k, c = rng.uniform(-3, 3, 3), rng.normal(size=3), rng.normal(size=3)

        def shifted(d, pose=pose):
            q = pose.copy()
            q[:3, 3] += d
            return q

        fd_p = [(_h3(ctrl, shifted(e), goal, k, c) - _h3(ctrl, shifted(-e), goal, k, c)) / (2 * h)
                for e in np.eye(3) * h]  # fmt: skip
        fd_k = [(_h3(ctrl, pose, goal, k + e, c) - _h3(ctrl, pose, goal, k - e, c)) / (2 * h)
                for e in np.eye(3) * h]  # fmt: skip
        np.testing.assert_allclose(pmp.grad_q(ctrl, pose, k), fd_p, atol=1e-8)
        np.testing.assert_allclose(pmp.grad_k(ctrl, pose, goal), fd_k, atol=1e-8)
        w = pose[:3, :3] @ ctrl.omega
        delta, dk_dir = rng.normal(size=3) * 0.3, rng.normal(size=3)
        m1, m2 = pmp.moment(ctrl, pose, goal), pmp.moment(ctrl, shifted(delta), goal)
        dk = (k @ m1 - k @ m2) / (dk_dir @ m2) * dk_dir
        assert _h3(ctrl, shifted(delta), goal, k + dk, c) == pytest.approx(
            _h3(ctrl, pose, goal, k, c), abs=1e-10
        )
        assert delta @ np.cross(k + dk, w) == pytest.approx(dk @ m1, abs=1e-10)


def test_moment_is_the_lagrange_row():
    """k·moment + ω c_L = H_u (references §2.2): the seed's Lagrange form equals PMP."""
    rng = np.random.default_rng(53)
    for _ in range(30):
        mu, pose, goal = rng.normal(size=3), random_poses(rng, 1)[0], random_poses(rng, 1)[0]
        cl = float(pmp.lagrange_c(mu, goal))
        h = pmp.hamiltonian(rs_car, mu, pose)
        for j, u in enumerate(rs_car):
            lag = mu[:2] @ pmp.moment(u, pose, goal) + u.twist[2] * cl
            assert lag == pytest.approx(h[j], abs=1e-12)
        mu6 = rng.normal(size=6)
        pose3, goal3 = se3.exp(rng.normal(size=6), 1.0), se3.exp(rng.normal(size=6), 1.0)
        cl3 = pmp.lagrange_c(mu6, goal3)
        np.testing.assert_allclose(pmp.pmp_c(np.concatenate([mu6[:3], cl3]), goal3), mu6[3:])
        h3 = pmp.hamiltonian(systems.airplane(roll=True), mu6, pose3)
        for j, u in enumerate(systems.airplane(roll=True)):
            w = pose3[:3, :3] @ u.omega
            assert mu6[:3] @ pmp.moment(u, pose3, goal3) + w @ cl3 == pytest.approx(h3[j])


# ---------------------------------------------------------------------------------------
# 3-D
# ---------------------------------------------------------------------------------------
def _embed(system2d, name):
    return System(
        [Control(c.name, (c.twist[0], c.twist[1], 0.0, 0.0, 0.0, c.twist[2])) for c in system2d],
        name=name,
    )


def test_planar_path_embedded_in_3d():
    rng = np.random.default_rng(61)
    car3 = _embed(car, "dubins in 3-D")
    air = systems.airplane()
    sp = dubins.shortest(random_poses(rng, 40), random_poses(rng, 40), 1.0)
    for i in range(40):
        p2 = sp.path(i)
        c2 = p2.certificate()
        for U in (car3, air):
            p3 = Path(U, se3.from_se2(p2.start), [(c.name, t) for c, t in p2.segments])
            c3 = p3.certificate()
            assert c3.ok, c3.reason
            np.testing.assert_allclose(c3.mu[[0, 1, 5]], c2.mu, atol=1e-10)
            assert not c3.unique and c3.family.dim >= 3  # k3, J_x, J_y are free


def _h_all_3d(system, mu, poses):
    """Independent 3-D Hamiltonians: k·v_w + ω_w·(k × p) + ω_w·J, poses (T, 4, 4) -> (T, m)."""
    k, J = mu[:3], mu[3:]
    R, p = poses[:, :3, :3], poses[:, :3, 3]
    tw = system.twists
    vw = np.einsum("tij,mj->tmi", R, tw[:, :3])
    ww = np.einsum("tij,mj->tmi", R, tw[:, 3:])
    return vw @ k + np.einsum("tmi,ti->tm", ww, np.cross(k, p) + J)


def forward_extremal(system, mu, start, nseg, h=2e-3, tmax=8.0):
    """Follow the maximising control from ``start`` (switches by sampling + bisection)."""
    q = start
    hs = _h_all_3d(system, mu, q[None])[0]
    cur = int(np.argmax(hs))
    mu = mu / hs[cur]
    segs = []
    for _ in range(nseg):
        tw = system.controls[cur].vector
        taus = np.arange(h, tmax, h)
        other = np.delete(_h_all_3d(system, mu, se3.flow(q, tw, taus)), cur, axis=1).max(axis=1)
        j = int(np.flatnonzero(other > 1.0 + 1e-12)[0])
        lo, hi = (taus[j - 1] if j else 0.0), taus[j]

        def excess(t, q=q, tw=tw, cur=cur):
            return np.delete(_h_all_3d(system, mu, se3.flow(q, tw, t)[None])[0], cur).max() - 1

        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if excess(mid) > 0 else (mid, hi)
        t_sw = 0.5 * (lo + hi)
        segs.append((system.controls[cur].name, t_sw))
        q = se3.flow(q, tw, t_sw)
        now = _h_all_3d(system, mu, q[None])[0]
        soon = _h_all_3d(system, mu, se3.flow(q, tw, 1e-7)[None])[0]
        cands = [i for i in range(len(system)) if i != cur and now[i] > 1 - 1e-9]
        cur = max(cands, key=lambda i: soon[i])
    return Path(system, start, segs), mu


@pytest.mark.parametrize("seed", [3, 5])
def test_3d_forward_extremal_overdetermined(seed):
    """An 8-segment airplane extremal built from μ passes the overdetermined Lagrange check
    (8 rows, 6 unknowns) with that μ, unique."""
    rng = np.random.default_rng(seed)
    air = systems.airplane()
    p, mu = forward_extremal(air, rng.normal(size=6), np.eye(4), 8)
    cert = p.certificate()
    assert cert.ok and cert.unique and len(cert.segments) == 8, cert.reason
    np.testing.assert_allclose(cert.mu, mu, atol=1e-10)
    assert cert.residual <= 1e-12 and cert.margin <= 1e-11


def test_3d_random_seven_segment_path_rejected():
    rng = np.random.default_rng(71)
    air = systems.airplane()
    names = air.names
    done = 0
    while done < 5:
        word = [names[rng.integers(len(names))]]
        while len(word) < 7:
            nxt = names[rng.integers(len(names))]
            if nxt != word[-1]:
                word.append(nxt)
        p = Path(air, se3.exp(rng.normal(size=6), 1.0), [(w, rng.uniform(0.2, 2.0)) for w in word])
        cert = p.certificate()
        if not cert.unique:  # rows not spanning R^6: no overdetermined test here
            continue
        assert not cert.ok
        assert cert.reason.startswith("Lagrange condition fails")
        assert cert.residual > 1e-3
        done += 1


def test_3d_margin_against_dense_sampling():
    rng = np.random.default_rng(72)
    air = systems.airplane(roll=True)
    for _ in range(15):
        segs = [(air.names[rng.integers(len(air))], rng.uniform(0.2, 2.0)) for _ in range(6)]
        p = Path(air, se3.exp(rng.normal(size=6), 1.0), segs)
        cert = p.certificate()
        smax = _h_all_3d(air, cert.mu, p.sample(step=p.length / 6000)).max() - cert.H
        assert smax <= cert.margin + 1e-11
        assert cert.margin - smax <= 1e-4 * max(1.0, abs(cert.margin))


def test_3d_single_arc_family_search():
    air = systems.airplane()
    cert = Path(air, np.eye(4), [("U", 1.3)]).certificate()
    assert cert.ok and cert.family.dim == 5
    assert cert.family.contains(cert.mu)


def test_point_form_adjoint_conserves_j_not_lambda_x():
    """Seed paper §4: in the point form (p_o, d_x, d_y) ∈ R⁹ the adjoint λ_o is constant,
    but λ_x is not (the paper's "all λ̇ = 0" is wrong); J = p_o×λ_o + d_x×λ_x + d_y×λ_y is
    conserved, and (k, J) = (λ_o, J) reproduces every H_u (references §6.2)."""
    solve_ivp = pytest.importorskip("scipy.integrate").solve_ivp
    air = systems.airplane(roll=True)

    def f(q, u):
        dx, dy = q[3:6], q[6:9]
        R = np.column_stack([dx, dy, np.cross(dx, dy)])
        v, w = u[:3], u[3:]
        return np.concatenate([R @ v, R @ np.cross(w, [1.0, 0, 0]), R @ np.cross(w, [0, 1.0, 0])])

    def dH_dq(q, lam, u):  # complex step: exact for this polynomial Hamiltonian
        g = np.zeros(9)
        for i in range(9):
            qc = q.astype(complex)
            qc[i] += 1e-30j
            g[i] = (lam @ f(qc, u)).imag / 1e-30
        return g

    u = air["U"].vector
    rng = np.random.default_rng(81)
    pose0 = se3.exp(rng.normal(size=6), 1.0)
    q0 = se3.to_points(pose0)
    q0 = np.concatenate([q0[0], q0[1] - q0[0], q0[2] - q0[0]])
    lam0 = rng.normal(size=9)

    def rhs(_t, y):
        q, lam = y[:9], y[9:]
        return np.concatenate([f(q, u), -dH_dq(q, lam, u)])

    sol = solve_ivp(rhs, (0, 3.0), np.concatenate([q0, lam0]), rtol=1e-12, atol=1e-12)
    q, lam = sol.y[:9], sol.y[9:]
    J = (
        np.cross(q[0:3].T, lam[0:3].T)
        + np.cross(q[3:6].T, lam[3:6].T)
        + np.cross(q[6:9].T, lam[6:9].T)
    )
    assert np.abs(lam[0:3] - lam[0:3, :1]).max() < 1e-9  # λ_o constant
    assert np.abs(J - J[:1]).max() < 1e-8  # J conserved
    assert np.abs(lam[3:6] - lam[3:6, :1]).max() > 0.1  # λ_x is NOT constant
    for t_i in range(0, q.shape[1], max(1, q.shape[1] // 5)):
        qi, li = q[:, t_i], lam[:, t_i]
        dx, dy = qi[3:6], qi[6:9]
        pose = se3.from_rp(np.column_stack([dx, dy, np.cross(dx, dy)]), qi[:3])
        mu = np.concatenate([li[:3], J[t_i]])
        h_pmp = pmp.hamiltonian(air, mu, pose)
        h_9d = np.array([li @ f(qi, c.vector) for c in air])
        np.testing.assert_allclose(h_pmp, h_9d, atol=1e-8)


# ---------------------------------------------------------------------------------------
# API, caching, errors
# ---------------------------------------------------------------------------------------
def test_certificate_cache_and_fields():
    p = dubins.shortest_path((1, 2, 0.5), (-2, 0, 3.0))  # built by dubins' fast constructor
    a = p.certificate()
    assert p.certificate() is a
    b = p.certificate(1e-6)
    assert b is not a and b.tol == 1e-6
    assert isinstance(a, pmp.Certificate) and a.ok
    assert a.mu.shape == (3,) and a.residuals.shape == (len(a.segments),)
    assert "Certificate(ok=True)" in str(a)
    with pytest.raises(AttributeError):
        a.ok = False  # frozen


def test_zero_duration_segments_do_not_count():
    base = Path(car, (1, 1, 0), theta0_csc(1, 1, "LSL"))
    segs = list(base.segments)
    padded = Path(car, (1, 1, 0), [("R", 0.0), *segs[:2], ("R", 0.0), segs[2]])
    c1, c2 = base.certificate(), padded.certificate()
    assert c2.ok and c2.segments == (1, 2, 4)
    np.testing.assert_allclose(c1.mu, c2.mu, atol=1e-14)
    empty = Path(car, (1, 1, 0), [("L", 0.0)]).certificate()
    assert empty.ok and empty.segments == ()


def test_value_gradient_requires_certified_path():
    tst = Path(dd, (0, 1, 0), [("R", np.pi / 2), ("F", 1.0), ("L", np.pi / 2)])
    with pytest.raises(DomainError, match="maximum condition"):
        pmp.value_gradient(tst)


def test_bad_input_raises():
    p = dubins.shortest_path((0, 0, 0), (1, 1, 1))
    with pytest.raises(UnknownControlError, match="path"):
        pmp.certify("LSL")
    with pytest.raises(NonPositiveError, match="tol"):
        pmp.certify(p, tol=0)
    with pytest.raises(NonFiniteError, match="tol"):
        pmp.certify(p, tol=float("nan"))
    with pytest.raises(DimensionMismatchError, match="3-D"):
        pmp.certify(p, controls=systems.airplane())
    with pytest.raises(ShapeError, match="mu"):
        pmp.hamiltonian(car, [1, 2], (0, 0, 0))
    with pytest.raises(ShapeError, match="pose"):
        pmp.hamiltonian(car, [1, 2, 3], np.eye(4))
    with pytest.raises(NonFiniteError):
        pmp.hamiltonian(car, [1, np.inf, 3], (0, 0, 0))
    with pytest.raises(ShapeError, match="goal"):
        pmp.moment(car["L"], (0, 0, 0), (1, 2, 3, 4))
    with pytest.raises(ShapeError, match="mu"):
        pmp.lagrange_c([1, 2, 3, 4], (0, 0))
    with pytest.raises(UnknownControlError):
        pmp.moment("L", (0, 0, 0), (0, 0, 0))
    air_path = Path(systems.airplane(), np.eye(4), [("S", 1.0)])
    with pytest.raises(DimensionMismatchError, match="planar"):
        pmp.certify_batch(PathBatch.from_paths([air_path]))
    with pytest.raises(UnknownControlError):
        pmp.certify_batch([p])
    with pytest.raises(KsynthError):
        pmp.certify(p, min_duration=-1.0)


def test_pmp_imports_only_numpy_and_lower_modules():
    """Every module of the pmp package imports numpy and the modules below it (its kernels
    through the loader) or its own siblings, never a solver (or scipy)."""
    import ast
    import pathlib

    found = set()
    for f in sorted(pathlib.Path(pmp.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                found.add("." * node.level + (node.module or ""))
    allowed = {
        "__future__", "math", "dataclasses", "itertools", "typing", "numpy", "numpy.typing",
        "..", ".._kernels", ".._validate", "..controls", "..errors", "..path", "..geometry", "..geometry.twists",
        ".twists", ".model", ".family", ".certificate", ".gradients", ".batch",
    }  # fmt: skip
    assert found <= allowed, found - allowed


def test_compiled_kernels_match_numpy_reference():
    """The numba kernels compute exactly the documented numpy formulas."""
    rng = np.random.default_rng(91)
    for U in (car, rs_car, dd, systems.omnidirectional()):
        for _ in range(20):
            segs = [(U.names[rng.integers(len(U))], rng.uniform(0, 2.0)) for _ in range(5)]
            segs[rng.integers(5)] = (segs[0][0], 0.0)
            p = Path(U, rng.uniform(-3, 3, 3), segs)
            fast, ref = pmp_model.planar_model(p, U, 0.0), oracle.planar_model(p, U, 0.0)
            for name in ("rows", "a", "b", "e", "span", "rate", "t0", "goal"):
                np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), atol=1e-13)
            assert fast.seg == ref.seg and np.array_equal(fast.own, ref.own)
            mu = rng.normal(size=3)
            for x, y in zip(pmp_model.extremes(fast, mu), oracle.extremes(ref, mu), strict=True):
                np.testing.assert_allclose(x, y, atol=1e-12)


def test_near_degenerate_dubins_optima_certify():
    """Goals within 1e-14..1e-6 of a one- or two-segment flow: tiny or full-loop segments,
    nearly dependent Lagrange rows. Every optimal Dubins path still certifies."""
    rng = np.random.default_rng(101)
    twist = {"L": (1, 0, 1), "S": (1, 0, 0), "R": (1, 0, -1)}
    nonunique = 0
    for _ in range(1500):
        start = rng.uniform(-3, 3, 3)
        goal = start.copy()
        for _ in range(rng.integers(1, 3)):
            goal = se2.flow(goal, twist["LSR"[rng.integers(3)]], rng.uniform(0, 3))
        goal = goal + rng.normal(size=3) * 10.0 ** rng.uniform(-14, -6)
        p = dubins.shortest_path(start, goal, 1.0)
        cert = p.certificate()
        assert cert.ok, (p, cert.reason)
        nonunique += not cert.unique
    assert nonunique > 100  # the degenerate ones are reported as families, not forced


def test_compiled_3d_kernel_matches_numpy_reference():
    rng = np.random.default_rng(92)
    for U in (systems.airplane(roll=True), _embed(car, "dubins in 3-D")):
        for _ in range(20):
            segs = [(U.names[rng.integers(len(U))], rng.uniform(0, 2.0)) for _ in range(6)]
            p = Path(U, se3.exp(rng.normal(size=6), 1.0), segs)
            fast, ref = pmp_model.spatial_model(p, U, 0.1), oracle.spatial_model(p, U, 0.1)
            for name in ("rows", "a", "b", "e", "span", "rate", "t0", "goal", "shift"):
                np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), atol=1e-12)
            assert fast.seg == ref.seg and np.array_equal(fast.own, ref.own)
