"""SE(3) geometry: exact flow against an ODE integrator, group laws, point form, planar embedding."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ksynth import se2, se3
from ksynth.errors import DomainError, ShapeError


def random_pose(rng):
    a = rng.normal(size=3)
    return se3.flow(np.eye(4), np.concatenate([rng.normal(size=3), a]), 1.0)


def _ode_flow(m0, u, t):
    v, w = u[:3], u[3:]

    def rhs(_, y):
        r = y[:9].reshape(3, 3)
        return np.concatenate([(r @ se3.hat(w)).ravel(), r @ v])

    y0 = np.concatenate([m0[:3, :3].ravel(), m0[:3, 3]])
    sol = solve_ivp(rhs, (0, t), y0, rtol=1e-12, atol=1e-12, method="DOP853")
    y = sol.y[:, -1]
    return se3.from_rp(y[:9].reshape(3, 3), y[9:])


def test_flow_matches_ode():
    rng = np.random.default_rng(2)
    for _ in range(25):
        m0 = random_pose(rng)
        u = rng.uniform(-1.5, 1.5, 6)
        if rng.random() < 0.3:
            u[3:] = 0.0
        t = rng.uniform(0, 3)
        np.testing.assert_allclose(se3.flow(m0, u, t), _ode_flow(m0, u, t), atol=1e-9)


def test_flow_small_rotation_is_stable():
    m0 = np.eye(4)
    for s in [1e-2, 1e-4, 1e-7, 1e-12, 0.0]:
        u = np.array([1.0, 0.5, -0.2, s, -2 * s, 0.5 * s])
        np.testing.assert_allclose(se3.flow(m0, u, 1.7), _ode_flow(m0, u, 1.7), atol=1e-10)


def test_group_laws():
    rng = np.random.default_rng(3)
    a, b, c = (random_pose(rng) for _ in range(3))
    np.testing.assert_allclose(
        se3.compose(se3.compose(a, b), c), se3.compose(a, se3.compose(b, c)), atol=1e-12
    )
    np.testing.assert_allclose(se3.compose(a, se3.inverse(a)), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(se3.relative(a, b), se3.inverse(a) @ b, atol=1e-12)
    r, p = se3.as_rp(a)
    np.testing.assert_array_equal(se3.from_rp(r, p), a)


def test_left_invariance():
    rng = np.random.default_rng(4)
    g, q = random_pose(rng), random_pose(rng)
    u = rng.normal(size=6)
    np.testing.assert_allclose(se3.flow(g @ q, u, 0.8), g @ se3.flow(q, u, 0.8), atol=1e-12)


def test_planar_twists_equal_se2_flows():
    rng = np.random.default_rng(5)
    for _ in range(50):
        q = rng.uniform(-3, 3, 3)
        u = rng.uniform(-2, 2, 3)
        t = rng.uniform(0, 4)
        u3 = np.array([u[0], u[1], 0, 0, 0, u[2]])
        m = se3.flow(se3.from_se2(q, 0.5), u3, t)
        np.testing.assert_allclose(m, se3.from_se2(se2.flow(q, u, t), 0.5), atol=1e-12)


def test_point_form_round_trip():
    rng = np.random.default_rng(6)
    poses = np.stack([random_pose(rng) for _ in range(10)])
    pts = se3.to_points(poses)
    assert pts.shape == (10, 3, 3)
    np.testing.assert_allclose(pts[:, 1] - pts[:, 0], poses[:, :3, 0], atol=1e-15)
    np.testing.assert_allclose(se3.from_points(pts), poses, atol=1e-12)
    bad = pts.copy()
    bad[0, 1] += 0.1
    with pytest.raises(DomainError, match="rigid"):
        se3.from_points(bad)


def test_rotation_angle():
    m = se3.flow(np.eye(4), [0, 0, 0, 0, 0, 1], 2.0)
    assert se3.rotation_angle(m) == pytest.approx(2.0)


def test_bad_input():
    with pytest.raises(ShapeError, match="twist"):
        se3.flow(np.eye(4), [1, 0, 0], 1.0)
    with pytest.raises(ShapeError, match="pose"):
        se3.flow(np.eye(3), np.zeros(6), 1.0)
