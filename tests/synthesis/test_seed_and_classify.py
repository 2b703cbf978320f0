"""The seed paper's proof of concept (references §5.5): its arithmetic, and the correct answer."""

import numpy as np
import pytest

from ksynth import classify, dubins, seed_procedure, systems

car = systems.dubins(1.0)
T = frozenset({"LSL", "RSR"})


def test_seed_arithmetic_at_05_04():
    r = seed_procedure(car, (0.5, 0.4, 0.0))
    np.testing.assert_allclose(r.k, [1.0, 0.8], atol=1e-14)
    assert r.c == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_allclose(r.moments[0], [1.4, -0.5], atol=1e-14)  # ∇_k of the L
    np.testing.assert_allclose(r.moments[1], [0.6, 0.5], atol=1e-14)  # ∇_k of the R
    assert r.beta_over_alpha == pytest.approx(-7 / 3, rel=1e-13)
    # the determinant of references §5.5 is -2x
    assert r.det == pytest.approx(-1.0)


def test_seed_arithmetic_at_1_1_and_the_erratum():
    r = seed_procedure(car, (1.0, 1.0, 0.0))
    np.testing.assert_allclose(r.k, [1.0, 1.0], atol=1e-14)
    # the paper says no Δk raises all moments here; Δk = (1, 0.1) does (references §5.5)
    dk = np.array([1.0, 0.1])
    assert np.all(r.moments @ dk > 0)
    assert r.raising_dk is not None and np.all(r.moments @ r.raising_dk > 0)
    assert r.verdict == "inside a region"
    # and k = (1, 1) violates the S segment's condition k·v = 1 of the optimal path
    p = dubins.shortest_path((1.0, 1.0, 0.0), (0, 0, 0))
    poses = p.poses()
    s_dir = [
        np.array([np.cos(q[2]), np.sin(q[2])])
        for q, (c, _) in zip(poses, p.segments, strict=False)
        if c.name == "S"
    ]
    assert s_dir and abs(r.k @ s_dir[0] - 1) > 1


def test_seed_step_2_fails_only_on_the_y_axis():
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(-3, 3, size=(50, 2)):
        r = seed_procedure(car, (x, y, 0.0))
        assert r.feasible and r.det == pytest.approx(-2 * x)
        np.testing.assert_allclose(r.k, [1.0, y / x], rtol=1e-9)
    assert not seed_procedure(car, (0.0, 1.0, 0.0)).feasible


@pytest.mark.parametrize(
    ("start", "length"),
    [((1, 1, 0), 7.6973988696), ((0, 1, 0), 7.2831853072), ((0.5, 0.4, 0), 6.9234977309)],
)
def test_classify_puts_the_paper_points_inside_the_tie_region(start, length):
    r = classify(car, start)
    assert r.where == "region" and r.label == T
    assert r.sides[0].length == pytest.approx(length, abs=1e-9)
    assert r.sides[0].length == pytest.approx(2 * np.pi + np.hypot(start[0], start[1]), rel=1e-12)
    if start == (1, 1, 0):
        assert r.lengths["LSR"] == pytest.approx(12.6002050008, abs=1e-9)


def test_classify_on_gamma_and_jump():
    r = classify(car, (3.0, -2.0738, 0.0), radius=1e-3)
    assert r.where == "curve" and r.kind == "cut"
    assert {s.label for s in r.sides} == {T, frozenset({"LSR"})}
    assert r.tangent[1] / r.tangent[0] == pytest.approx(0.05005, abs=2e-3)
    # the jump arc of the circle centred (0, -2): x = -1.5 crosses at y = -2 + sqrt(4 - 2.25)
    y = -2 + np.sqrt(4 - 2.25)
    r = classify(car, (-1.5, y, 0.0))
    assert r.where == "curve" and r.kind == "jump"
    assert abs(r.sides[0].length - r.sides[1].length) == pytest.approx(6.233, abs=2e-3)


def test_classify_value_gradient_matches_finite_differences():
    p = np.array([-3.0, -1.5, 0.0])
    r = classify(car, p)
    assert r.where == "region" and r.label == {"LSR"}
    h = 1e-6
    g = [(dubins.distance(p + h * e, 0 * p) - dubins.distance(p - h * e, 0 * p)) / (2 * h)
         for e in np.eye(3)]  # fmt: skip
    np.testing.assert_allclose(r.sides[0].value_gradient, g, atol=1e-6)


def test_classify_goal_off_origin_by_left_invariance():
    g = np.array([2.0, -1.0, 0.7])
    from ksynth import se2

    start = se2.compose(g, [3.0, -2.0738, 0.0])
    r = classify(car, start, goal=g, radius=1e-3)
    assert r.where == "curve" and r.kind == "cut"
