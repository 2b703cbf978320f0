"""SE(2) geometry: group laws, exact flow against an ODE integrator, wrapping."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp

from ksynth import se2
from ksynth.errors import NonFiniteError, ShapeError

finite = st.floats(-50, 50, allow_nan=False)
pose = arrays(np.float64, 3, elements=finite)
angles = st.floats(-1e4, 1e4, allow_nan=False)


def angle_diff(a, b):
    d = np.mod(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi
    return np.abs(d)


def close_pose(a, b, tol=1e-9):
    a, b = np.asarray(a), np.asarray(b)
    assert np.allclose(a[..., :2], b[..., :2], atol=tol, rtol=0), (a, b)
    assert np.all(angle_diff(a[..., 2], b[..., 2]) <= tol), (a, b)


@given(angles)
def test_wrap_range_and_idempotent(a):
    w = se2.wrap(a)
    assert -np.pi < w <= np.pi
    assert se2.wrap(w) == w
    assert angle_diff(w, a) < 1e-9 * max(1.0, abs(a))


def test_wrap_boundaries():
    assert se2.wrap(np.pi) == np.pi
    assert se2.wrap(-np.pi) == np.pi
    assert se2.wrap(3 * np.pi) == pytest.approx(np.pi)
    assert se2.wrap(0.0) == 0.0
    np.testing.assert_allclose(se2.wrap([2 * np.pi, -2 * np.pi]), [0, 0], atol=1e-15)


@given(pose, pose, pose)
def test_associativity(a, b, c):
    close_pose(se2.compose(se2.compose(a, b), c), se2.compose(a, se2.compose(b, c)), 1e-9)


@given(pose)
def test_inverse_and_identity(a):
    e = se2.identity()
    close_pose(se2.compose(a, se2.inverse(a)), e, 1e-10)
    close_pose(se2.compose(se2.inverse(a), a), e, 1e-10)
    close_pose(se2.compose(a, e), a, 1e-12)
    close_pose(se2.compose(e, a), a, 1e-12)


@given(pose, pose)
def test_relative_is_inverse_compose(a, b):
    close_pose(se2.relative(a, b), se2.compose(se2.inverse(a), b), 1e-9)
    close_pose(se2.compose(a, se2.relative(a, b)), b, 1e-9)


def test_matrix_round_trip():
    q = np.array([[1.0, -2.0, 0.3], [0.0, 5.0, -3.0]])
    m = se2.to_matrix(q)
    close_pose(se2.from_matrix(m), q, 1e-14)
    close_pose(se2.from_matrix(m[0] @ m[1]), se2.compose(q[0], q[1]), 1e-12)


def _ode_flow(q0, u, t):
    def rhs(_, q):
        c, s = np.cos(q[2]), np.sin(q[2])
        return [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]

    sol = solve_ivp(rhs, (0, t), q0, rtol=1e-12, atol=1e-12, method="DOP853")
    return sol.y[:, -1]


def test_flow_matches_ode():
    rng = np.random.default_rng(1)
    for _ in range(40):
        q0 = rng.uniform(-3, 3, 3)
        u = rng.uniform(-2, 2, 3)
        if rng.random() < 0.25:
            u[2] = 0.0
        t = rng.uniform(0, 4)
        close_pose(se2.flow(q0, u, t), _ode_flow(q0, u, t), 1e-9)


def test_flow_small_omega_series():
    # ω → 0: no cancellation; compare with the limit and the first-order term.
    q0 = np.array([0.2, -0.1, 0.7])
    for w in [1e-3, 1e-8, 1e-12, 1e-300, 0.0]:
        a = se2.flow(q0, [1.5, 0.5, w], 2.0)
        close_pose(a, _ode_flow(q0, [1.5, 0.5, w], 2.0), 1e-9)
    assert np.all(np.isfinite(se2.flow(q0, [1.0, 0.0, 1e-320], 1.0)))


def test_flow_broadcasting():
    q = np.zeros((4, 1, 3))
    u = np.array([[1.0, 0, 0], [1.0, 0, 1], [0, 0, 1]])  # (3, 3)
    t = np.linspace(0, 1, 4)[:, None]  # (4, 1)
    out = se2.flow(q, u, t)
    assert out.shape == (4, 3, 3)
    close_pose(out[2, 1], se2.flow([0, 0, 0], u[1], t[2, 0]))


@given(pose, pose, arrays(np.float64, 3, elements=st.floats(-2, 2)), st.floats(0, 5))
def test_left_invariance_of_flow(g, q, u, t):
    close_pose(se2.flow(se2.compose(g, q), u, t), se2.compose(g, se2.flow(q, u, t)), 1e-8)


def test_flow_exact_circle():
    # A quarter of the unit circle CCW from the origin ends at (1, 1, π/2).
    close_pose(se2.flow([0, 0, 0], [1, 0, 1], np.pi / 2), [1, 1, np.pi / 2], 1e-15)


def test_rotation_center():
    r = se2.rotation_center([1.0, 2.0, np.pi / 2], [1.0, 0.0, 1.0])
    np.testing.assert_allclose(r, [0.0, 2.0], atol=1e-15)  # body (0, 1) → world (1-1, 2)
    assert np.all(np.isnan(se2.rotation_center([0, 0, 0], [1, 0, 0])))


def test_bad_input():
    with pytest.raises(NonFiniteError, match="pose"):
        se2.flow([0, np.nan, 0], [1, 0, 0], 1)
    with pytest.raises(NonFiniteError, match="duration"):
        se2.flow([0, 0, 0], [1, 0, 0], np.inf)
    with pytest.raises(ShapeError, match="twist"):
        se2.flow([0, 0, 0], [1, 0], 1)
    with pytest.raises(ShapeError, match="broadcast"):
        se2.compose(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(NonFiniteError, match="angle"):
        se2.wrap([0.0, np.inf])
