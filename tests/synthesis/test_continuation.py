"""Synthesis by continuation: a differential-drive slice against the Balkcom–Mason closed form."""

import numpy as np
import pytest

from ksynth import se2, synthesis, systems
from oracles.diff_drive import time as bm_time

dd = systems.differential_drive(spin_rate=1.0)


@pytest.fixture(scope="module", params=[0.0, 1.0])
def dd_map(request):
    return synthesis(dd, request.param, extent=(-3, 3, -3, 3), resolution=33)


def test_every_length_equals_the_closed_form(dd_map):
    m = dd_map
    ref = np.array([[bm_time(np.array([x, y, m.theta]), np.zeros(3)) for x in m.x] for y in m.y])
    np.testing.assert_allclose(m.length, ref, rtol=1e-8, atol=1e-12)


def test_paths_reach_the_goal_and_certify(dd_map):
    m = dd_map
    rng = np.random.default_rng(0)
    for j, i in rng.integers(0, len(m.x), size=(25, 2)):
        p = m.path(j, i)
        assert p.length == pytest.approx(m.length[j, i], rel=1e-12, abs=1e-12)
        end = p.end()
        assert np.abs(end[:2]).max() < 1e-9 and abs(se2.wrap(end[2])) < 1e-9
        if len(p) >= 3:
            assert p.certificate(tol=1e-8).ok


def test_no_jumps_and_cut_tangents(dd_map):
    m = dd_map
    assert not [c for c in m.curves if c.kind == "jump"]  # the diff-drive time is continuous
    checked = 0
    for c in m.curves:
        if c.kind != "cut" or len(c.points) < 5:
            continue
        # the tangent from the multipliers (perpendicular to k_a - k_b, references §2.9)
        # follows the located points
        d = np.gradient(c.points, axis=0)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        cross = np.abs(c.tangents[:, 0] * d[:, 1] - c.tangents[:, 1] * d[:, 0])
        assert np.median(cross[1:-1]) < 0.05
        checked += 1
    assert checked


def test_cut_points_have_equal_side_lengths(dd_map):
    # A cut point is where the two sides' optimal lengths agree. Along the normal through a
    # located point the Balkcom–Mason time is smooth on each side of the kink; extrapolating
    # each side linearly (from 1e-5 and 2e-5 away, error ~1e-10) to the point gives the two
    # sides' lengths there, which must agree to 1e-8 (a point 1e-7 off the curve would not).
    m = dd_map
    h = 1e-5

    def t_star(p):
        return bm_time(np.array([p[0], p[1], m.theta]), np.zeros(3))

    checked = 0
    for c in m.curves:
        if c.kind != "cut":
            continue
        for p, t, known in zip(c.points, c.tangents, c.tangent_known, strict=True):
            if not known or np.abs(p).max() > 2.9:  # the probes stay inside the slice
                continue
            n = np.array([-t[1], t[0]])
            f = {s: t_star(p + s * h * n) for s in (-2, -1, 1, 2)}
            side_a, side_b = 2 * f[-1] - f[-2], 2 * f[1] - f[2]
            assert abs(side_a - side_b) <= 1e-8 * (1 + t_star(p)), (c, p)
            checked += 1
    assert checked >= 20


def test_symmetries_of_the_slice():
    # θ = 0: mirror y -> -y swaps L and R, so the lengths are symmetric in y
    m = synthesis(dd, 0.0, extent=(-2, 2, -2, 2), resolution=21)
    np.testing.assert_allclose(m.length, m.length[::-1, :], rtol=1e-9, atol=1e-12)
    # reversibility: T(q -> 0) = T(0 -> q) = T(q^-1 -> 0)
    xx, yy = np.meshgrid(m.x, m.y)
    inv = se2.inverse(np.stack([xx, yy, 0 * xx], -1))
    np.testing.assert_allclose(m.length, m.length[::-1, ::-1], rtol=1e-9, atol=1e-12)
    assert np.allclose(inv[..., :2], -np.stack([xx, yy], -1))


def test_classify_without_a_closed_form():
    from ksynth import classify

    r = classify(dd, (2.0, 1.0, 0.0))
    assert r.where == "region"
    assert r.sides[0].length == pytest.approx(
        bm_time(np.array([2.0, 1.0, 0.0]), np.zeros(3)), rel=1e-9
    )
    # on the x axis the optimum is one straight segment; either side turns first
    r = classify(dd, (1.5, 0.0, 0.0))
    assert r.where == "curve" and r.kind == "degenerate"
    assert abs(r.tangent[1]) < 1e-6
    # left-invariance: the same start and goal moved together
    g = np.array([1.0, -2.0, 0.4])
    r2 = classify(dd, se2.compose(g, [2.0, 1.0, 0.0]), goal=g)
    assert r2.where == "region" and r2.label == classify(dd, (2.0, 1.0, 0.0)).label


def _mirror_names(system, label):
    from ksynth.synthesis.continuation import mirror_permutation

    perm = mirror_permutation(system)
    assert perm is not None
    names = system.names
    swap = {names[u]: names[int(perm[u])] for u in range(len(names))}
    swap["∅"] = "∅"  # the empty word of the node at the goal
    return frozenset("".join(swap[ch] for ch in w) for w in label)


@pytest.mark.parametrize("theta", [0.0, np.pi])
def test_tie_sets_are_mirror_symmetric(theta):
    # y -> -y (with θ -> -θ, the same slice at 0 and π) swaps L and R: the map's tie set at
    # (x, y) is the mirror image of the one at (x, -y), at every node (issue: continuation
    # recorded only the ties it happened to try, 58 of 3 721 nodes broke the symmetry)
    m = synthesis(dd, theta, extent=(-2.5, 2.5, -2.5, 2.5), resolution=41)
    ny, nx = m.length.shape
    bad = [
        (j, i)
        for j in range(ny)
        for i in range(nx)
        if set(m.label(j, i)) != _mirror_names(dd, m.label(ny - 1 - j, i))
    ]
    assert not bad, f"{len(bad)} nodes, e.g. {bad[:3]}"
    # every tied word is a real optimum there: its length equals the oracle's
    xx, yy = np.meshgrid(m.x, m.y)
    for j, i in [(j, i) for j in range(0, ny, 4) for i in range(0, nx, 4)]:
        assert m.length[j, i] == pytest.approx(
            bm_time(np.array([xx[j, i], yy[j, i], theta]), np.zeros(3)), rel=1e-9, abs=1e-12
        )


@pytest.mark.parametrize("theta", [0.7, -2.2])
def test_slices_at_plus_and_minus_theta_are_mirror_images(theta):
    # the body mirror y -> -y maps the slice θ to the slice -θ (L <-> R): node (x, y) of
    # one is node (x, -y) of the other, with mirrored tie sets and equal lengths. Each
    # slice is continued on its own, so this checks the continuation (and its tie
    # completion, which only pairs a slice with itself at θ = 0, π) across two runs
    ext = (-2.0, 2.0, -2.0, 2.0)
    a = synthesis(dd, theta, extent=ext, resolution=31)
    b = synthesis(dd, -theta, extent=ext, resolution=31)
    ny, nx = a.length.shape
    np.testing.assert_allclose(a.length, b.length[::-1, :], rtol=1e-9, atol=1e-12)
    bad = [
        (j, i)
        for j in range(ny)
        for i in range(nx)
        if set(a.label(j, i)) != _mirror_names(dd, b.label(ny - 1 - j, i))
    ]
    assert not bad, (
        f"{len(bad)} of {ny * nx} nodes, e.g. {[(j, i, sorted(a.label(j, i)), sorted(b.label(ny - 1 - j, i))) for j, i in bad[:3]]}"
    )
