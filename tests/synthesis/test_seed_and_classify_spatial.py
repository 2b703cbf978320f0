"""Spatial (3-D) ``seed_procedure`` and ``classify``, against independent oracles.

Oracles: the planar procedure and the planar closed forms (the Dubins car written as a
3-D body is the planar problem exactly, references §6.5 item 1), moments of the airplane
worked by hand from its axes and centres, and a linear programme (scipy) for the raising
``Δk`` test. The spatial searches cost about 0.1 s each here (8 probes + 1 per classify).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq, linprog

from ksynth import Control, System, classify, dubins, se3, seed_procedure, systems
from ksynth.errors import (
    DimensionMismatchError,
    DomainError,
    KsynthError,
    NonFiniteError,
    NonPositiveError,
    ShapeError,
    UnknownControlError,
)
from ksynth.synthesis.seed import _raising_3d

car = systems.dubins()
car3d = System(
    [Control(u.name, (u.twist[0], u.twist[1], 0, 0, 0, u.twist[2])) for u in car.controls],
    name="dubins in 3-D",
)
plane = systems.airplane()
T = frozenset({"LSL", "RSR"})


def _embed(v):
    return np.r_[np.asarray(v, float), 0.0]


# ---------------------------------------------------------------- seed_procedure


@pytest.mark.parametrize("controls", [("L", "R", "R"), ("L", "S", "R"), ("R", "L", "L")])
def test_seed_3d_embeds_the_planar_procedure(controls):
    rng = np.random.default_rng(3)
    poses = [(0.5, 0.4, 0.0), (1.0, 1.0, 0.0), *rng.uniform(-3, 3, size=(12, 3))]
    for q in poses:
        a = seed_procedure(car, q, controls=controls)
        b = seed_procedure(car3d, se3.from_se2(q), controls=controls)
        assert b.moments.shape == (3, 3) and b.matrix.shape == (3, 6)
        np.testing.assert_allclose(b.moments[:, :2], a.moments, atol=1e-12)
        np.testing.assert_allclose(b.moments[:, 2], 0.0, atol=0)
        np.testing.assert_allclose(b.omegas, np.c_[np.zeros((3, 2)), a.omegas], atol=1e-15)
        assert b.feasible == a.feasible and b.verdict == a.verdict
        if not a.feasible:
            continue
        assert b.rank == 3 and b.null_space.shape == (3, 6)
        # the planar system is determined: the least-norm 3-D solution is the planar one
        np.testing.assert_allclose(b.k, _embed(a.k), atol=1e-9 * (1 + np.abs(a.k).max()))
        np.testing.assert_allclose(b.c, [0.0, 0.0, a.c], atol=1e-9 * (1 + abs(a.c)))
        # every member of the family solves step 2
        z = rng.normal(size=3)
        np.testing.assert_allclose(b.matrix @ (np.r_[b.k, b.c] + z @ b.null_space), 1.0)
        if a.raising_dk is None:
            assert b.raising_dk is None
        else:
            np.testing.assert_allclose(b.raising_dk, _embed(a.raising_dk), atol=1e-9)
        assert (a.beta_over_alpha is None) == (b.beta_over_alpha is None)
        if a.beta_over_alpha is not None:
            assert b.beta_over_alpha == pytest.approx(a.beta_over_alpha, rel=1e-12, abs=1e-12)
            np.testing.assert_allclose(b.joint_deltas[0], _embed(a.joint_deltas[0]), atol=1e-9)
            assert b.joint_deltas[1] == pytest.approx(a.joint_deltas[1], abs=1e-9)
        if a.delta_direction is not None:
            # the planar line's direction lies in the 3-D plane of directions
            d = _embed(a.delta_direction)
            B = b.delta_direction
            assert B.shape == (2, 3)
            np.testing.assert_allclose(B.T @ (B @ d), d, atol=1e-9)


def test_seed_3d_paper_arithmetic_embedded():
    r = seed_procedure(car3d, se3.from_se2((0.5, 0.4, 0.0)))
    np.testing.assert_allclose(r.k, [1.0, 0.8, 0.0], atol=1e-14)
    np.testing.assert_allclose(r.moments[:2], [[1.4, -0.5, 0], [0.6, 0.5, 0]], atol=1e-14)
    assert r.beta_over_alpha == pytest.approx(-7 / 3, rel=1e-13)
    assert r.verdict == "inside a region"  # as in 2-D: the test does not discriminate
    # the goal's R circle (0, -1) is the centre of the start's R at (0, 1, 0): rows dependent
    r = seed_procedure(car3d, se3.from_se2((0.0, 1.0, 0.0)))
    assert not r.feasible and r.rank == 2 and r.k is None


def test_seed_3d_airplane_by_hand():
    # yaw π/2: body e_x -> world e_y, body e_y -> world -e_x
    q = se3.pose(1.0, 2.0, 0.5, yaw=np.pi / 2)
    r = seed_procedure(plane, q, controls=("L", "U", "R"))
    # L: centre p + R(0, 1, 0) = (0, 2, 0.5), ω = e_z: e_z × (0 - r) = (2, 0, 0)
    # U: centre p + R(0, 0, 1) = (1, 2, 1.5), ω = R(0, -1, 0) = e_x: e_x × (-1, -2, -1.5)
    # R at the goal: centre (0, -1, 0), ω = -e_z: -e_z × (0, 1, 0) = (1, 0, 0)
    np.testing.assert_allclose(r.moments, [[2, 0, 0], [0, 1.5, -2], [1, 0, 0]], atol=1e-14)
    np.testing.assert_allclose(r.omegas, [[0, 0, 1], [1, 0, 0], [0, 0, -1]], atol=1e-15)
    assert r.rank == 3 and r.feasible
    # least norm: (k, c) = Aᵀ (A Aᵀ)⁻¹ 1 with A Aᵀ = [[5, 0, 1], [0, 29/4, 0], [1, 0, 2]]
    np.testing.assert_allclose(r.k, [2 / 3, 6 / 29, -8 / 29], atol=1e-14)
    np.testing.assert_allclose(r.c, [4 / 29, 0, -1 / 3], atol=1e-14)
    # the moments are coplanar (L ∥ R); (1, 1, 0)-like directions raise all three
    assert r.raising_dk is not None and np.all(r.moments @ r.raising_dk > 0)
    assert r.verdict == "inside a region"
    # β/α = -(m_L·m_R)/(m_U·m_R) = -2 / 0 (to rounding): no step 8
    assert r.beta_over_alpha is None
    # the same pose as an (R, p) pair
    r2 = seed_procedure(plane, (q[:3, :3], q[:3, 3]), controls=("L", "U", "R"))
    np.testing.assert_array_equal(r2.moments, r.moments)


def test_seed_3d_zero_moment_has_no_raising_direction():
    # the start's R centre (body (0, -1, 0)) on the goal point: its moment is zero
    r = seed_procedure(plane, se3.pose(0.0, 1.0, 0.0), controls=("L", "R", "U"))
    np.testing.assert_allclose(r.moments[1], 0.0, atol=1e-15)
    assert r.raising_dk is None and r.verdict == "potentially on a switching curve"


def _lp_raises(ms):
    """max t s.t. ms d >= t, -1 <= d <= 1: some d raises every row iff t* > 0."""
    res = linprog([0, 0, 0, -1], A_ub=np.c_[-ms, np.ones(3)], b_ub=np.zeros(3),
                  bounds=[(-1, 1)] * 3 + [(None, 1)])  # fmt: skip
    return -res.fun > 1e-9


def test_raising_test_agrees_with_a_linear_programme():
    rng = np.random.default_rng(7)
    for trial in range(300):
        kind = trial % 3
        if kind == 0:  # generic: independent
            ms = rng.normal(size=(3, 3))
        elif kind == 1:  # coplanar, sometimes spanning more than a half-plane
            B = np.linalg.qr(rng.normal(size=(3, 2)))[0].T
            ms = rng.normal(size=(3, 2)) @ B
        else:  # parallel, with random signs
            ms = np.outer(rng.choice([-1.0, 1.0], 3) * rng.uniform(0.5, 2, 3), rng.normal(size=3))
        d = _raising_3d(ms)
        assert (d is not None) == _lp_raises(ms), ms
        if d is not None:
            assert np.all(ms @ d > 0) and np.linalg.norm(d) == pytest.approx(1.0)


# ---------------------------------------------------------------------- classify


def _both(q, **kw):
    return classify(car, q, **kw), classify(car3d, se3.from_se2(q), plane="xy", **kw)


def _gamma_point(x=3.0):
    """The cut curve Γ (LSR | LSL=RSR) at ``x``, from the planar closed forms."""
    f = lambda y: float(np.subtract(*dubins.all_words((x, y, 0.0), (0, 0, 0))[[2, 0]]))  # noqa: E731
    return (x, brentq(f, -2.3, -2.0, xtol=1e-13), 0.0)


@pytest.mark.parametrize("q", [(1.0, 1.0, 0.0), (-3.0, -1.5, 0.0), (2.5, 1.0, 0.7)])
def test_classify_3d_regions_agree_with_the_planar_closed_forms(q):
    a, b = _both(q)
    assert a.where == b.where == "region"
    assert b.label == a.label
    assert b.sides[0].word == a.sides[0].word
    assert b.sides[0].length == pytest.approx(dubins.distance(q, (0, 0, 0)), abs=1e-8)
    np.testing.assert_allclose(b.sides[0].k[:2], a.sides[0].k, atol=1e-7)
    assert b.sides[0].c[2] == pytest.approx(a.sides[0].c, abs=1e-7)
    assert np.isnan(b.sides[0].k[2])  # k_z is free for a planar set (references §6.2)
    assert b.sides[0].value_gradient.shape == (6,) and b.start.shape == (4, 4)


def test_classify_3d_value_gradient_matches_finite_differences():
    p = np.array([-3.0, -1.5, 0.0])
    b = classify(car3d, se3.from_se2(p), plane="xy")
    h = 1e-6
    g = [(dubins.distance(p + h * e, 0 * p) - dubins.distance(p - h * e, 0 * p)) / (2 * h)
         for e in np.eye(3)[:2]]  # fmt: skip
    np.testing.assert_allclose(b.sides[0].value_gradient[:2], g, atol=1e-6)


def test_classify_3d_on_the_cut_curve_gamma():
    q = _gamma_point()
    a, b = _both(q, radius=1e-3)
    assert a.where == b.where == "curve" and a.kind == b.kind == "cut"
    assert b.label == a.label == T | {"LSR"}  # both sides tie at the point itself
    assert {s.label for s in b.sides} == {s.label for s in a.sides} == {T, frozenset({"LSR"})}
    assert b.tangent.shape == (3,) and b.tangent[2] == 0.0
    assert abs(b.tangent[:2] @ a.tangent) == pytest.approx(1.0, abs=1e-5)
    for s in b.sides:
        (p,) = [t for t in a.sides if t.label == s.label]
        np.testing.assert_allclose(s.k[:2], p.k, atol=1e-2)  # probes 1e-3 apart
    # a point just off Γ, given to four digits: still the cut, both sides found
    b = classify(car3d, se3.from_se2((3.0, -2.0738, 0.0)), plane="xy", radius=1e-3)
    assert b.where == "curve" and b.kind == "cut"


def test_classify_3d_on_the_jump_arc_and_the_degenerate_ray():
    # the jump arc of the circle centred (0, -2): x = -1.5 crosses at y = -2 + sqrt(4 - 2.25)
    a, b = _both((-1.5, -2 + np.sqrt(4 - 2.25), 0.0))
    assert a.kind == b.kind == "jump" and b.where == "curve"
    assert {s.label for s in b.sides} == {s.label for s in a.sides}
    la, lb = sorted(s.length for s in b.sides)
    assert lb - la == pytest.approx(6.233, abs=2e-3)
    # the S ray y = 0, x < 0: LSR below, RSL above, one path (S) on it
    a, b = _both((-2.0, 0.0, 0.0))
    assert a.kind == b.kind == "degenerate"
    assert {s.label for s in b.sides} == {s.label for s in a.sides}
    assert b.label == {"S"}


def test_classify_3d_goal_off_the_identity_by_left_invariance():
    g = se3.pose(2.0, -1.0, 0.5, roll=0.3, pitch=-0.2, yaw=0.7)
    q = se3.from_se2((2.5, 1.0, 0.7))
    b = classify(car3d, g @ q, goal=g, plane="xy")
    assert b.where == "region" and b.label == {"LSL"}
    np.testing.assert_allclose(b.start, q, atol=1e-12)


def test_classify_3d_free_orientation_gradient_matches_finite_differences():
    import ksynth

    q = se3.from_se2((2.0, 3.0, 0.5))
    r = classify(car3d, q, plane="xy", free_orientation=True)
    assert r.where == "region" and r.label == {"RS"}
    side = r.sides[0]
    np.testing.assert_array_equal(side.c, 0.0)  # transversality: J = g × k = 0
    h = 1e-5

    def T(p):
        return ksynth.shortest_path(car3d, p, np.eye(4), free_orientation=True).length

    for i in range(2):
        a, b = q.copy(), q.copy()
        a[i, 3] += h
        b[i, 3] -= h
        assert side.value_gradient[i] == pytest.approx((T(a) - T(b)) / (2 * h), abs=1e-6)


def test_cli_classifies_a_spatial_start(tmp_path, capsys):
    import json

    from ksynth.cli import main

    f = tmp_path / "car3d.json"
    f.write_text(json.dumps(car3d.to_dict()))
    assert main(["classify", str(f), "--start", "1", "1", "0", "0", "0", "0", "--plane", "xy",
                 "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert out["where"] == "region" and out["label"] == ["LSL", "RSR"]
    assert len(out["sides"][0]["c"]) == 3 and len(out["sides"][0]["value_gradient"]) == 6
    assert main(["classify", str(f), "--start", "1", "1", "0", "0", "0", "0", "--plane", "xy"]) == 0
    assert "inside the region of LSL = RSR" in capsys.readouterr().out
    assert main(["classify", str(f), "1", "1", "0"]) != 0  # a planar start for a 3-D system
    assert "--start" in capsys.readouterr().err


# -------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: seed_procedure(plane, (1.0, 2.0, 0.0)), DimensionMismatchError, "pose"),
        (lambda: seed_procedure(plane, np.eye(3)), ShapeError, "pose"),
        (lambda: seed_procedure(plane, np.full((4, 4), np.nan)), NonFiniteError, "pose"),
        (lambda: seed_procedure(plane, np.eye(4), goal=np.ones((4, 4))), DomainError, "goal"),
        (
            lambda: seed_procedure(plane, np.eye(4), controls=("L", "X", "R")),
            UnknownControlError,
            "controls",
        ),
        (lambda: seed_procedure(plane, np.eye(4), controls=("L", "R")), DomainError, "controls"),
        (lambda: classify(plane, (1.0, 2.0, 0.0)), DimensionMismatchError, "pose"),
        (lambda: classify(plane, np.eye(4)[:3]), ShapeError, "pose"),
        (lambda: classify(plane, np.where(np.eye(4) > 0, np.nan, 0.0)), NonFiniteError, "pose"),
        (lambda: classify(plane, np.eye(4), goal=np.zeros(3)), DimensionMismatchError, "goal"),
        (lambda: classify(plane, np.eye(4), plane="ab"), DomainError, "plane"),
        (lambda: classify(plane, np.eye(4), samples=2), DomainError, "samples"),
        (lambda: classify(plane, np.eye(4), radius=-1.0), NonPositiveError, "radius"),
        (lambda: classify(plane, np.eye(4), stars=3), DomainError, "stars"),
        (
            lambda: classify(car, (1.0, 1.0, 0.0), free_orientation=True),
            DomainError,
            "free_orientation",
        ),
    ],
)
def test_bad_input_raises_a_ksynth_value_error_naming_the_argument(call, error, match):
    with pytest.raises(error, match=match) as info:
        call()
    assert isinstance(info.value, KsynthError) and isinstance(info.value, ValueError)
