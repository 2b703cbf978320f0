"""The spatial search (``ksynth.shortest_path`` on 3-D systems) against independent oracles.

* planar control sets written as 3-D controls (references §6.5, item 1): the planar closed
  forms (Dubins, Reeds–Shepp) and the Balkcom–Mason diff-drive oracle;
* translations only: ``scipy.optimize.linprog`` on the LP of references §4.5 in R³;
* one rotation control: the angle on its orbit over the rate;
* lower bounds (distance over the fastest speed, rotation angle over the fastest rate) and
  feasible upper bounds (the end of a random path) on the airplane;
* invariances: a rigid motion of both ends; reversal (reversed controls, goal → start).
"""

from __future__ import annotations

import itertools
import math
import sys
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

import ksynth
from ksynth import Control, Path, System, se3, systems
from ksynth.errors import (
    ControlSetError,
    DomainError,
    KsynthError,
    NoMinimizerError,
    SearchFailedError,
    ShapeError,
    UnreachableGoalError,
)
from oracles import diff_drive as dd_oracle


def _embed(U2: System) -> System:
    """A planar control set as 3-D controls: axes along body z, velocities in body xy."""
    return System(
        tuple(Control(c.name, (c.twist[0], c.twist[1], 0, 0, 0, c.twist[2])) for c in U2.controls),
        name=f"{U2.name} in 3-D",
    )


def _planar_pose(q: np.ndarray) -> np.ndarray:
    """The 4×4 pose of ``(x, y, θ)`` built here (scipy), not by ksynth."""
    m = np.eye(4)
    m[:3, :3] = Rotation.from_euler("z", q[2]).as_matrix()
    m[:2, 3] = q[:2]
    return m


def _random_goals(rng: np.random.Generator, n: int, box: float = 3.0) -> np.ndarray:
    return np.column_stack([rng.uniform(-box, box, (n, 2)), rng.uniform(-np.pi, np.pi, n)])


@pytest.mark.parametrize(
    ("name", "count", "method"),
    [
        ("dubins", 200, "words"),
        ("differential_drive", 120, "words"),
        ("reeds_shepp", 12, "words"),
        ("dubins", 200, "auto"),
        ("differential_drive", 200, "auto"),
        ("reeds_shepp", 200, "auto"),
    ],
)
def test_planar_embedding_matches_the_planar_optimum(name: str, count: int, method: str) -> None:
    # "words": the spatial word search itself; "auto": the planar reduction
    # (ksynth.spatial_planar) that ksynth.shortest_path uses for these sets
    U2 = getattr(systems, name)()
    U3 = _embed(U2)
    rng = np.random.default_rng({"dubins": 1, "differential_drive": 2, "reeds_shepp": 3}[name])
    starts = _random_goals(rng, count)
    for q in starts:
        p = ksynth.shortest_path(U3, _planar_pose(q), np.eye(4), method=method)
        assert p.meta["method"] == ("pmp" if method == "words" else "planar")
        if name == "dubins":
            ref = ksynth.dubins.distance(q, (0, 0, 0))
        elif name == "reeds_shepp":
            ref = ksynth.reeds_shepp.distance(q, (0, 0, 0))
        else:
            ref = dd_oracle.time(q, np.zeros(3))
        assert p.length == pytest.approx(ref, rel=1e-8, abs=1e-10), (q, p.word)
        assert np.abs(p.end() - np.eye(4)).max() < 1e-9
        assert p.meta["certificate"]["ok"], p.meta["certificate"]["reason"]


def _random_translations(rng: np.random.Generator, m: int) -> System:
    return System(
        tuple(
            Control(f"T{i}", (*rng.normal(size=3) * rng.uniform(0.2, 3.0), 0, 0, 0))
            for i in range(m)
        )
    )


def test_translations_only_solve_the_linear_programme() -> None:
    rng = np.random.default_rng(4)
    solved = 0
    for _ in range(60):
        U = _random_translations(rng, int(rng.integers(3, 7)))
        R = Rotation.random(random_state=rng).as_matrix()
        start = np.eye(4)
        start[:3, :3] = R
        start[:3, 3] = rng.normal(size=3)
        d = rng.normal(size=3) * 10 ** rng.uniform(-3, 3)
        goal = start.copy()
        goal[:3, 3] += R @ d
        v = U.twists[:, :3]
        lp = linprog(np.ones(len(v)), A_eq=v.T, b_eq=d, bounds=(0, None), method="highs")
        if lp.status == 0:
            p = ksynth.shortest_path(U, start, goal)
            assert p.length == pytest.approx(lp.fun, rel=1e-9, abs=1e-12)
            assert np.abs(p.end() - goal).max() < 1e-9 * (1 + np.abs(d).max())
            solved += 1
        else:
            with pytest.raises(UnreachableGoalError):
                ksynth.shortest_path(U, start, goal)
    assert solved >= 20
    U = _random_translations(rng, 4)
    with pytest.raises(UnreachableGoalError, match="orientation"):
        ksynth.shortest_path(U, np.eye(4), se3.pose(1, 0, 0, 0, 0, 0.3))


def test_one_rotation_takes_the_angle_over_the_rate() -> None:
    rng = np.random.default_rng(5)
    for _ in range(40):
        axis = Rotation.random(random_state=rng).as_matrix()[:, 0]
        rate = rng.uniform(0.2, 5.0) * rng.choice([-1, 1])
        centre = rng.normal(size=3) * 3
        U = System((Control.rotation(center=centre, omega=axis * rate, name="C"),))
        tau = rng.uniform(0, 2 * math.pi) / abs(rate)
        start = se3.pose(*rng.normal(size=3), *rng.uniform(-1, 1, 3))
        goal = Path(U, start, [("C", tau)]).end()
        p = ksynth.shortest_path(U, start, goal)
        assert p.length == pytest.approx(tau, rel=1e-9, abs=1e-12)
        off = goal.copy()
        off[:3, 3] += 0.1 * np.cross(axis, rng.normal(size=3)) + 0.1 * axis
        with pytest.raises(UnreachableGoalError):
            ksynth.shortest_path(U, start, off)


def _random_path(U: System, rng: np.random.Generator, start: np.ndarray) -> Path:
    n = int(rng.integers(5, 9))
    segs: list[tuple[str, float]] = []
    while len(segs) < n:
        c = U.names[int(rng.integers(len(U.names)))]
        if not segs or segs[-1][0] != c:
            segs.append((c, float(rng.uniform(0.1, 1.2))))
    return Path(U, start, segs)


def _chattered(relaxed_path: Path, U: System, N: int) -> Path:
    """The relaxed path with each relaxed segment ``a+b`` of time ``τ`` replaced by ``N``
    alternations of ``a`` for ``λτ/N`` and ``b`` for ``(1-λ)τ/N`` (``λ`` fitted here from
    the twists): real paths of ``U`` that approach the relaxed one as ``N`` grows."""
    segs: list[tuple[str, float]] = []
    for c, tau in relaxed_path.segments:
        if c.name in U.names:
            segs.append((c.name, tau))
            continue
        a, b = c.name.split("+")
        A = np.stack([U[a].twist, U[b].twist], axis=1)
        lam, mu_ = np.linalg.lstsq(A, np.asarray(c.twist), rcond=None)[0]
        assert np.abs(A @ (lam, mu_) - c.twist).max() < 1e-12 and abs(lam + mu_ - 1) < 1e-12
        for _ in range(N):
            segs += [(a, lam * tau / N), (b, mu_ * tau / N)]
    return Path(U, relaxed_path.start, segs)


def test_airplane_bounds_reach_and_chattering() -> None:
    U = systems.airplane()
    rng = np.random.default_rng(6)
    raised = 0
    for _ in range(4):
        start = se3.pose(*rng.normal(size=3), *rng.uniform(-1, 1, 3))
        flown = _random_path(U, rng, start)
        goal = flown.end()
        dist = np.linalg.norm(goal[:3, 3] - start[:3, 3])
        angle = Rotation.from_matrix(start[:3, :3].T @ goal[:3, :3]).magnitude()
        try:
            p = ksynth.shortest_path(U, start, goal)
        except NoMinimizerError as e:
            raised += 1
            rel = e.relaxed_path
            assert np.abs(rel.end() - goal).max() < 1e-9
            assert e.infimum == pytest.approx(rel.length, rel=1e-12)
            assert e.infimum < e.best_path_length <= flown.length * (1 + 1e-6)
            assert e.infimum >= max(dist, angle) * (1 - 1e-12)
            # real paths approach it: chattering N times misses the goal by O(1/N)
            errs = [np.abs(_chattered(rel, U, N).end() - goal).max() for N in (8, 64)]
            assert errs[1] < errs[0] / 4 and errs[1] < 0.05
            continue
        assert np.abs(p.end() - goal).max() < 1e-9
        assert p.length <= flown.length * (1 + 1e-6)  # a feasible path bounds the optimum
        assert p.length >= dist * (1 - 1e-12)  # every control moves the origin at speed 1
        assert p.length >= angle * (1 - 1e-12)  # rates are 1
    assert raised >= 1  # the airplane's optima chatter for most such goals


def test_relaxed_rotation_of_the_airplane() -> None:
    from ksynth.spatial_search import relaxed_system

    R = relaxed_system(systems.airplane())
    c = R["L+U"]
    # half L (ω = e_z about (0, 1, 0)) and half U (ω = -e_y about (0, 0, 1)): ω = (0, -½, ½)
    # about the point (0, 1, 1) where the axes meet; the origin still moves at e_x
    assert np.allclose(c.omega, (0, -0.5, 0.5), atol=1e-15)
    assert np.allclose(c.velocity, np.cross(c.omega, -np.array([0.0, 1.0, 1.0])), atol=1e-15)
    assert np.allclose(c.velocity, (1, 0, 0), atol=1e-15)


def test_shortest_paths_batch_is_the_single_query() -> None:
    U = _embed(systems.dubins())
    rng = np.random.default_rng(9)
    goals = np.stack([_planar_pose(q) for q in _random_goals(rng, 4)])
    batch = ksynth.shortest_paths(U, np.eye(4), goals)
    for g, p in zip(goals, batch, strict=True):
        assert p.length == ksynth.shortest_path(U, np.eye(4), g).length
    with pytest.raises(ShapeError):
        ksynth.shortest_paths(U, np.eye(4), goals[:, :3])


@pytest.mark.parametrize("method", ["words", "auto"])
def test_rigid_motion_of_both_ends_and_reversal(method: str) -> None:
    # "words": the spatial word search; "auto": the planar reduction of these planar sets
    kw: dict[str, Any] = {"method": method}
    if method == "words":
        kw["max_segments"] = 4
    U = _embed(systems.reeds_shepp())
    rng = np.random.default_rng(7)
    q = _random_goals(rng, 1)[0]
    a = ksynth.shortest_path(U, _planar_pose(q), np.eye(4), **kw)
    M = se3.pose(*rng.normal(size=3), *rng.uniform(-2, 2, 3))
    b = ksynth.shortest_path(U, M @ _planar_pose(q), M, **kw)
    assert b.length == pytest.approx(a.length, rel=1e-9)
    # reversal: the reversed controls from goal to start
    Ur = System(tuple(c.reversed(c.name + "~") for c in U.controls))
    r = ksynth.shortest_path(Ur, np.eye(4), _planar_pose(q), **kw)
    assert r.length == pytest.approx(a.length, rel=1e-9)
    D = _embed(systems.dubins())
    q2 = _random_goals(rng, 1)[0]
    f = ksynth.shortest_path(D, _planar_pose(q2), np.eye(4), method=method)
    Dr = System(tuple(c.reversed(c.name + "~") for c in D.controls))
    g = ksynth.shortest_path(Dr, np.eye(4), _planar_pose(q2), method=method)
    assert g.length == pytest.approx(f.length, rel=1e-9)


def test_free_orientation_reaches_the_position_and_is_no_longer() -> None:
    U = _embed(systems.dubins())
    rng = np.random.default_rng(8)
    for q in _random_goals(rng, 10):
        full = ksynth.shortest_path(U, _planar_pose(q), np.eye(4))
        free = ksynth.shortest_path(U, _planar_pose(q), np.eye(4), free_orientation=True)
        assert np.abs(free.end()[:3, 3]).max() < 1e-9
        assert free.length <= full.length * (1 + 1e-12)
        assert free.length >= np.hypot(*q[:2]) * (1 - 1e-12)
        # a turn then a straight line to the point is feasible where the point is off
        # the first turn's circle: an upper bound computed here (dense grid, refined)
        ub = _turn_then_straight(q)
        assert free.length <= ub * (1 + 1e-9) + 1e-12


def _turn_then_straight(q: np.ndarray) -> float:
    """Shortest unit-radius forward "turn, then straight" path from pose ``q`` to the
    point (0, 0): minimised over the turn's sense and angle (grid, then bounded search)."""
    from scipy.optimize import minimize_scalar

    x, y, th = q
    best = math.inf
    for s in (1.0, -1.0):
        cx, cy = x - s * math.sin(th), y + s * math.cos(th)
        if math.hypot(cx, cy) < 1.0:
            continue

        def cost(a: float, s: float = s, cx: float = cx, cy: float = cy) -> float:
            hx = th + s * a
            px, py = cx + s * math.sin(hx), cy - s * math.cos(hx)
            along = -(px * math.cos(hx) + py * math.sin(hx))
            perp = abs(-px * math.sin(hx) + py * math.cos(hx))
            return a + abs(along) + 1e3 * perp + (1e3 if along < 0 else 0.0)

        grid = np.linspace(0, 2 * math.pi, 1441)
        a0 = float(grid[int(np.argmin([cost(a) for a in grid]))])
        r = minimize_scalar(cost, bounds=(max(0.0, a0 - 0.01), a0 + 0.01), method="bounded",
                            options={"xatol": 1e-12})  # fmt: skip
        best = min(best, float(r.fun))
    return best


@pytest.mark.parametrize(
    ("start", "goal", "err"),
    [
        (np.eye(3), np.eye(4), ShapeError),
        (np.full((4, 4), np.nan), np.eye(4), KsynthError),
        (2 * np.eye(4), np.eye(4), DomainError),
        ((np.eye(3), np.zeros(2)), np.eye(4), ShapeError),
    ],
)
def test_bad_poses_raise(start: object, goal: object, err: type) -> None:
    with pytest.raises(err):
        ksynth.shortest_path(systems.airplane(), start, goal)


def test_bad_options_raise() -> None:
    U = systems.airplane()
    with pytest.raises(DomainError, match="unknown option"):
        ksynth.shortest_path(U, np.eye(4), np.eye(4), dpsi=0.1)
    with pytest.raises(DomainError, match="method"):
        ksynth.shortest_path(U, np.eye(4), np.eye(4), method="closed")
    with pytest.raises(ControlSetError, match="method='analytic'"):  # not planar: no closed form
        ksynth.shortest_path(U, np.eye(4), np.eye(4), method="analytic")
    with pytest.raises(DomainError, match="max_segments"):
        ksynth.shortest_path(U, np.eye(4), np.eye(4), max_segments=0)
    with pytest.raises(DomainError, match="free_orientation"):
        ksynth.shortest_path(systems.dubins(), (1, 0, 0), (0, 0, 0), free_orientation=True)


def test_spatial_query_is_the_front_end_of_the_search_and_of_classify() -> None:
    from ksynth.spatial_search import spatial_query

    U = systems.airplane()
    st, gl = se3.pose(1.0, 2.0, 3.0, 0.1, 0.2, 0.3), se3.pose(-1.0, 0.0, 2.0, 0.0, 0.0, 1.0)
    q = spatial_query(U, st, gl, options={"starts": 4}, max_length=9.0)
    assert np.allclose(q.goal @ q.rel, st, atol=1e-12) and q.rel[3].tolist() == [0, 0, 0, 1]
    assert q.options["starts"] == 4 and q.options["seeds"] == 48 and q.max_length == 9.0
    assert q.family is None and q.free is False
    one = System((next(c for c in U.controls if c.is_rotation),), name="one")
    assert spatial_query(one, st, gl).family == "single-control"
    with pytest.raises(DomainError, match=r"^pose.s rotation block"):
        spatial_query(U, 2 * np.eye(4), gl, names=("pose", "goal"))
    with pytest.raises(DomainError, match="unknown option"):
        spatial_query(U, st, gl, options={"dpsi": 0.1})
    with pytest.raises(DomainError, match="free_orientation"):
        spatial_query(U, st, gl, free_orientation=1)  # type: ignore[arg-type]


def test_start_equal_goal_is_the_empty_path() -> None:
    U = _embed(systems.dubins())
    p = ksynth.shortest_path(
        U, _planar_pose(np.array([0.3, -0.2, 1.0])), _planar_pose(np.array([0.3, -0.2, 1.0]))
    )
    assert p.length == 0.0


def test_rotation_pose_pair_is_accepted() -> None:
    U = _embed(systems.dubins())
    q = np.array([1.0, 2.0, 0.5])
    m = _planar_pose(q)
    a = ksynth.shortest_path(U, (m[:3, :3], m[:3, 3]), (np.eye(3), np.zeros(3)))
    assert a.length == pytest.approx(ksynth.dubins.distance(q, (0, 0, 0)), rel=1e-8)


def test_relaxed_pairs_are_rotations_whose_axes_meet() -> None:
    from ksynth.spatial_search import relaxed_pairs

    U = systems.airplane()
    pairs = {frozenset(p) for p in relaxed_pairs(U)}
    # yaw axes (along z through (0, ±1, 0)) meet pitch axes (along y through (0, 0, ±1))
    # at (0, ±1, ±1); two yaws (or two pitches) are parallel; S is no rotation
    assert pairs == {frozenset(p) for p in (("L", "U"), ("L", "D"), ("R", "U"), ("R", "D"))}
    for pair in pairs:
        a, b = tuple(pair)
        ca, cb = U[a], U[b]
        meet = np.array([0.0, ca.center[1] + cb.center[1], ca.center[2] + cb.center[2]])
        for c in (ca, cb):
            off = meet - c.center
            assert np.linalg.norm(np.cross(off, c.omega)) < 1e-12
    assert relaxed_pairs(_embed(systems.reeds_shepp())) == []


def test_cli_checks_the_pose_length(capsys: pytest.CaptureFixture[str]) -> None:
    from ksynth.cli import main

    assert main(["path", "airplane", "--start", "0", "0", "0", "--goal", "1", "0", "0"]) == 2
    assert "6 numbers" in capsys.readouterr().err


def test_extremal_sampling_gives_valid_paths() -> None:
    # samples=N (off by default): seeds from N integrated extremals; with words of one
    # segment only, whatever it returns is a real path to the goal, never below the optimum
    U = _embed(systems.dubins())
    rng = np.random.default_rng(10)
    found = 0
    for q in _random_goals(rng, 8):
        try:
            p = ksynth.shortest_path(
                U, _planar_pose(q), np.eye(4), method="words", max_segments=1, samples=1500
            )
        except SearchFailedError:
            continue
        found += 1
        assert np.abs(p.end() - np.eye(4)).max() < 1e-9
        assert p.length >= ksynth.dubins.distance(q, (0, 0, 0)) * (1 - 1e-9)
        assert p.meta["extremals"] > 0
    assert found >= 4


def _serial_search(
    K: Any, args: tuple[Any, ...], nmax: int, starts: int, dof: int, tscale: float, seed: int
) -> tuple[tuple[Any, ...], int]:
    """The enumeration of ``K.search`` written out one seed at a time (no insertion): the
    reference its blocks must reproduce exactly."""
    from ksynth._kernels.spatial.words import _push, _uniform

    R0, p0, V, W, rate, ax, cen, opp, free = args
    m = V.shape[0]
    keep = (np.full(K.KEEP, np.inf), np.zeros(K.KEEP, np.int64),
            np.full((K.KEEP, K.MAXN), -1, np.int64), np.zeros((K.KEEP, K.MAXN)),
            np.zeros((K.KEEP, 6)))  # fmt: skip
    state = np.array([seed], np.uint64)
    solved = 0
    for n in range(1, nmax + 1):
        for idx in itertools.product(range(m), repeat=n):
            if any(idx[j] == idx[j - 1] or opp[idx[j]] == idx[j - 1] for j in range(1, n)):
                continue
            perm = np.zeros((n, starts), np.int64)
            for j in range(n):
                perm[j] = np.arange(starts)
                for s in range(starts - 1, 0, -1):
                    r = int(_uniform(state) * (s + 1))
                    perm[j, s], perm[j, r] = perm[j, r], perm[j, s]
            for s in range(starts if n <= dof else min(starts, 4)):
                word = np.zeros(K.MAXN, np.int64)
                t = np.zeros(K.MAXN)
                mu = np.zeros(6)
                for j in range(n):
                    word[j] = idx[j]
                    hi = tscale if rate[idx[j]] == 0 else min(tscale, 2 * math.pi / rate[idx[j]])
                    t[j] = hi * (perm[j, s] + 0.1 + 0.8 * _uniform(state)) / starts
                L = K.solve_word(word, n, t[:n], mu, R0, p0, V, W, rate, ax, cen, free)
                if L < np.inf:
                    solved += 1
                    nn = K.tidy(word, n, t, rate)
                    L2 = float(t[:nn].sum())
                    if nn != n or abs(L2 - L) > 1e-14:
                        L2 = K.solve_word(word, nn, t[:nn], mu, R0, p0, V, W, rate, ax, cen, free)
                    if L2 < np.inf:
                        _push(*keep, L2, word, nn, t, mu)
    return keep, solved


@pytest.mark.parametrize("which", ["dubins", "airplane"])
def test_word_blocks_equal_the_one_seed_at_a_time_enumeration(which: str) -> None:
    """``K.search`` draws the seeds of a block of words, solves them (in stripes, each on its
    own) and then keeps the results in the order drawn: its keep list (insertion included) is the one-seed-at-a-time
    enumeration's, bit for bit, and the same on every run."""
    from ksynth import _kernels
    from ksynth.spatial_search import kernel_arrays, length_unit, lie_dimension

    K = _kernels.load("spatial")
    system = _embed(systems.dubins()) if which == "dubins" else systems.airplane()
    goal = se3.from_se2((1.5, -0.7, 2.0)) if which == "dubins" else Path(
        system, np.eye(4), [(system["L"], 0.7), (system["U"], 0.9), (system["S"], 0.4)]
    ).end()  # fmt: skip
    nmax = 4 if which == "dubins" else 3
    ell = length_unit(system)
    V, W, rate, ax, cen, opp = kernel_arrays(system, ell)
    dof = lie_dimension(system)
    rel = np.linalg.inv(goal)
    R0 = np.ascontiguousarray(rel[:3, :3])
    p0 = np.ascontiguousarray(rel[:3, 3] / ell)
    args = (R0, p0, V, W, rate, ax, cen, opp, False)
    tscale = max(2 * math.pi, 2.0 * float(np.linalg.norm(p0)))
    runs = [K.search(*args, np.int64(nmax), np.int64(8), np.int64(dof), tscale, np.uint64(3),
                     np.int64(0), np.int64(0)) for _ in range(2)]  # fmt: skip
    for a, b in zip(runs[0], runs[1], strict=True):
        np.testing.assert_array_equal(a, b)
    keep, solved = _serial_search(K, args, nmax, 8, dof, tscale, 3)
    assert runs[0][5][1] == solved > 0
    # the enumeration's keep list, lengthened by insertion where that shortens a candidate:
    # insert into the serial list the same way and compare
    counts = np.zeros(4, np.int64)
    K.insert_stage(R0, p0, V, W, rate, ax, cen, False, *keep, counts)
    for a, b in zip(runs[0][:5], keep, strict=True):
        np.testing.assert_array_equal(a, b)
    assert runs[0][5][2] == counts[2]


def _embedded_dubins_length(x: float) -> float:
    car = _embed(systems.dubins())
    return float(ksynth.shortest_path(car, se3.from_se2((x, 2.0, 0.5)), np.eye(4)).length)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork start method")
def test_a_forked_process_searches_after_this_one_did() -> None:
    """The search runs on one thread: a process forked after a search can search again (a
    numba ``prange`` under GNU OpenMP would terminate the child)."""
    import multiprocessing

    here = _embedded_dubins_length(1.0)
    with multiprocessing.get_context("fork").Pool(1) as pool:
        there = pool.map_async(_embedded_dubins_length, [1.0, 1.5]).get(timeout=120)
    assert there[0] == here
    assert there[1] > 0
