"""Tests of :mod:`ksynth.solve`: the generic PMP search and the closed-form dispatch.

Oracles are independent of the search: the closed-form modules (Dubins, Reeds–Shepp), OMPL
2.0.1, the Balkcom–Mason closed form in ``tests/oracles/diff_drive.py``, exact special
cases, invariances, and (in ``test_solve_bruteforce.py``) a brute force over words.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import Control, System, errors, se2, systems
from ksynth.solve import closed_form_of, shortest_path, shortest_paths
from oracles import diff_drive as dd

RTOL = 1e-8


def _goals(n: int, seed: int, radius: float = 10.0) -> np.ndarray:
    """Random goals within ``radius`` (start at the origin), half of them within 3."""
    rng = np.random.default_rng(seed)
    r = np.where(np.arange(n) % 2 == 0, radius, 3.0)
    return np.stack(
        [rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-np.pi, np.pi, n)], axis=-1
    )


def _assert_reaches(path, goal, tol=1e-9):
    end = path.end()
    assert np.abs(end[:2] - np.asarray(goal)[:2]).max() <= tol * (1 + np.abs(goal[:2]).max())
    assert abs(float(se2.wrap(end[2] - goal[2]))) <= tol


# ---------------------------------------------------------------------------------------
# Dubins and Reeds–Shepp through the generic search
# ---------------------------------------------------------------------------------------
def _tied_words(mod, start, goal, radius, L):
    """Names of the words whose closed-form length is within RTOL of the optimum."""
    lens = np.asarray(mod.all_words(start, goal, radius))
    return {mod.WORDS[w] for w in range(len(mod.WORDS)) if lens[w] <= L * (1 + RTOL) + RTOL}


@pytest.mark.parametrize(("name", "n"), [("dubins", 500), ("reeds_shepp", 500)])
def test_pmp_matches_closed_form(name, n):
    import importlib

    mod = importlib.import_module(f"ksynth.{name}")
    car = systems.dubins(1.0) if name == "dubins" else systems.reeds_shepp(1.0)
    goals = _goals(n, 11 if name == "dubins" else 12)
    ref = mod.shortest(np.zeros(3), goals, 1.0)
    bad = []
    for i, g in enumerate(goals):
        p = shortest_path(car, (0, 0, 0), g, method="pmp")
        L = float(ref.length[i])
        assert p.meta["method"] == "pmp"
        if abs(p.length - L) > RTOL * L:
            bad.append((g.tolist(), p.length, L))
            continue
        words = set(ref.tie_names(i)) | _tied_words(mod, np.zeros(3), g, 1.0, L)
        assert p.word in words, (g.tolist(), p.word, words)
        _assert_reaches(p, g)
        assert p.certificate().ok
    assert not bad, bad[:5]


@pytest.mark.parametrize("kind", ["dubins", "reeds_shepp"])
def test_pmp_matches_ompl(kind):
    ob = pytest.importorskip("ompl.base")
    rho = 1.7
    space = ob.DubinsStateSpace(rho) if kind == "dubins" else ob.ReedsSheppStateSpace(rho)
    car = systems.dubins(rho) if kind == "dubins" else systems.reeds_shepp(rho)
    a, b = space.allocState(), space.allocState()
    rng = np.random.default_rng(3)
    for _ in range(60):
        s = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-np.pi, np.pi)])
        g = np.array([rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-np.pi, np.pi)])
        a.setX(s[0]), a.setY(s[1]), a.setYaw(s[2])
        b.setX(g[0]), b.setY(g[1]), b.setYaw(g[2])
        want = space.distance(a, b)
        p = shortest_path(car, s, g, method="pmp")
        assert p.length == pytest.approx(want, rel=RTOL)
        _assert_reaches(p, g)


def test_dubins_worked_examples():
    """References §4.6 (goal at the origin, ρ = 1)."""
    car = systems.dubins()
    for start, length, words in [
        ((-3, -1.5, 0), 3.3962369721, {"LSR"}),
        ((-1.74, -1, 0), 2.0987365899, {"LSR"}),
        ((-1.72, -1, 0), 8.2727581257, {"LSL", "RSR"}),
        ((0, -3.5, 0), 8.3046273483, {"LRL", "RLR"}),
        ((0, 0, math.pi / 2), 6.4085131383, {"RLR"}),
        ((-2, 3, -2.0), 3.9230764276, {"LSL"}),
        ((4, -1, 2.5), 7.4049090222, {"LSR"}),
    ]:
        p = shortest_path(car, start, (0, 0, 0), method="pmp")
        assert p.length == pytest.approx(length, abs=1e-9)
        assert p.word in words


# ---------------------------------------------------------------------------------------
# differential drive
# ---------------------------------------------------------------------------------------
def test_diff_drive_closed_form_oracle():
    for W in (1.0, 2.0):
        dd_sys = systems.differential_drive(W)
        goals = _goals(300 if W == 1.0 else 60, 21 + int(W))
        for g in goals:
            want = dd.time(np.zeros(3), g, W)
            p = shortest_path(dd_sys, (0, 0, 0), g, method="pmp")
            assert p.length == pytest.approx(want, rel=RTOL), g.tolist()
            assert p.length >= math.hypot(g[0], g[1]) + abs(float(se2.wrap(g[2]))) / W - 1e-12
            _assert_reaches(p, g)


def test_diff_drive_worked_values():
    """References §4.6: T for W = 1 and W = 2, start → goal at the origin."""
    table = [
        ((0, 0, math.pi), 3.1415926536, 1.5707963268),
        ((2, 0, 1), 3.0, 2.5),
        ((0, 1, 0), 3.8264459100, 2.5707963268),
        ((1, 1, 0), 2.9850098892, 2.1996117258),
        ((1, 0, math.pi), 4.1415926536, 2.5707963268),
        ((0.5, 0.4, 0), 1.9870022176, 1.3150533660),
        ((3, -1, 2), 5.6420926159, 4.4840282146),
        ((0.2, -0.7, -2.9), 3.6280109889, 2.1780109889),
    ]
    for W, col in ((1.0, 1), (2.0, 2)):
        sy = systems.differential_drive(W)
        for row in table:
            p = shortest_path(sy, row[0], (0, 0, 0), method="pmp")
            assert p.length == pytest.approx(row[col], abs=2e-10), (W, row)


def test_diff_drive_exact_special_cases():
    rng = np.random.default_rng(5)
    sy = systems.differential_drive(1.5)
    for _ in range(20):
        th = rng.uniform(-np.pi, np.pi)
        x = rng.uniform(-6, 6)
        p = shortest_path(sy, (0, 0, 0), (0, 0, th), method="pmp")  # pure rotation
        assert p.length == pytest.approx(abs(th) / 1.5, rel=1e-12)
        p = shortest_path(sy, (0, 0, 0), (x, 0, th), method="pmp")  # on the axis
        assert p.length == pytest.approx(abs(x) + abs(th) / 1.5, rel=1e-10)


# ---------------------------------------------------------------------------------------
# omnidirectional: bounds and invariances
# ---------------------------------------------------------------------------------------
def _mirror(q):
    return np.array([q[0], -q[1], -q[2]])


def _is_mirror_symmetric(system):
    tw = {tuple(np.round(c.twist, 12)) for c in system}
    return all((t[0], -t[1] + 0.0, -t[2] + 0.0) in tw for t in tw)


def test_omni_bounds_and_invariances():
    omni = systems.omnidirectional()
    vmax = max(c.speed for c in omni)
    wmax = max(c.rate for c in omni)
    assert omni.is_reversible and _is_mirror_symmetric(omni)
    rng = np.random.default_rng(8)
    for _ in range(30):
        s = np.array([rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-np.pi, np.pi)])
        g = np.array([rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-np.pi, np.pi)])
        p = shortest_path(omni, s, g)
        T = p.length
        _assert_reaches(p, g)
        assert p.certificate().ok
        assert T >= math.hypot(*(g[:2] - s[:2])) / vmax - 1e-12
        assert T >= abs(float(se2.wrap(g[2] - s[2]))) / wmax - 1e-12
        # left-invariance: move both ends by a random rigid motion
        h = np.array([rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-np.pi, np.pi)])
        assert shortest_path(omni, se2.compose(h, s), se2.compose(h, g)).length == pytest.approx(
            T, rel=RTOL
        )
        # reversibility (U = -U) and mirror symmetry
        assert shortest_path(omni, g, s).length == pytest.approx(T, rel=RTOL)
        assert shortest_path(omni, _mirror(s), _mirror(g)).length == pytest.approx(T, rel=RTOL)


def test_omni_restriction_monotone():
    omni = systems.omnidirectional()
    rng = np.random.default_rng(9)
    for k in range(15):
        drop = omni.names[k % len(omni)]
        sub = System(tuple(c for c in omni if c.name != drop), name=f"omni-{drop}")
        g = np.array([rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-np.pi, np.pi)])
        full = shortest_path(omni, (0, 0, 0), g).length
        try:
            less = shortest_path(sub, (0, 0, 0), g).length
        except errors.NoMinimizerError as exc:
            # without a translation the set chatters; its infimum still obeys the bound
            assert drop.startswith("T")
            less = exc.infimum  # type: ignore[attr-defined]
        assert less >= full * (1 - RTOL) - 1e-12, (drop, g.tolist(), full, less)


def test_omni_pure_spin_exact():
    omni = systems.omnidirectional()
    for th in (0.3, -1.2, 3.0, -3.1):
        assert shortest_path(omni, (1, 2, 0.5), (1, 2, 0.5 + th)).length == pytest.approx(
            abs(th), rel=1e-12
        )


# ---------------------------------------------------------------------------------------
# closed-form detection and dispatch
# ---------------------------------------------------------------------------------------
def _hand_dubins(radius=2.5, speed=2.0, w_right=None):
    w = speed / radius
    return System(
        (
            Control("fwd", (speed, 0.0, 0.0)),
            Control("ccw", (speed, 0.0, w)),
            Control("cw", (speed, 0.0, -(w if w_right is None else w_right))),
        ),
        name="hand-made car",
    )


def test_auto_detects_hand_made_dubins():
    from ksynth import dubins

    car = _hand_dubins()
    cf = closed_form_of(car)
    assert cf is not None and cf.kind == "dubins"
    assert cf.radius == pytest.approx(2.5) and cf.speed == pytest.approx(2.0)
    for g in _goals(20, 31, 20.0):
        p = shortest_path(car, (1.0, -2.0, 0.3), g)
        assert p.meta["method"] == "analytic"
        assert set(p.names) <= {"fwd", "ccw", "cw"}
        want = float(dubins.distance((1.0, -2.0, 0.3), g, 2.5)) / 2.0
        assert p.length == pytest.approx(want, rel=1e-12)
        _assert_reaches(p, g)
        assert p.certificate().ok
        q = shortest_path(car, (1.0, -2.0, 0.3), g, method="pmp")
        assert q.length == pytest.approx(want, rel=RTOL)


def test_auto_detects_moved_frame_and_reeds_shepp():
    # a Reeds–Shepp car whose reference point is not the body origin and whose body x axis
    # points sideways: still a closed form
    rs = systems.reeds_shepp(1.3)
    h = np.array([0.4, -0.7, 0.9])  # body frame → reference frame

    def conj(c: Control) -> Control:
        vx, vy, w = c.twist  # twist in the reference frame; express it in the body frame
        ca, sa = math.cos(h[2]), math.sin(h[2])
        v = np.array([ca * vx - sa * vy, sa * vx + ca * vy])
        v = v - w * np.array([-h[1], h[0]])
        return Control("g" + c.name, (float(v[0]), float(v[1]), w))

    car = System(tuple(conj(c) for c in rs), name="sideways RS")
    cf = closed_form_of(car)
    assert cf is not None and cf.kind == "reeds_shepp" and cf.radius == pytest.approx(1.3)
    for g in _goals(10, 32):
        a = shortest_path(car, (0, 0, 0), g)
        b = shortest_path(car, (0, 0, 0), g, method="pmp")
        assert a.meta["method"] == "analytic" and b.meta["method"] == "pmp"
        assert a.length == pytest.approx(b.length, rel=RTOL)
        _assert_reaches(a, g)


def test_perturbed_car_goes_to_pmp():
    car = _hand_dubins(w_right=0.8 * (1 + 1e-6))
    assert closed_form_of(car) is None
    p = shortest_path(car, (0, 0, 0), (3.0, 2.0, 1.0))
    assert p.meta["method"] == "pmp"
    assert p.certificate().ok
    with pytest.raises(errors.ControlSetError, match="analytic"):
        shortest_path(car, (0, 0, 0), (3.0, 2.0, 1.0), method="analytic")
    with pytest.raises(errors.ControlSetError):
        shortest_path(systems.omnidirectional(), (0, 0, 0), (1, 1, 1), method="analytic")


def test_batch_matches_single():
    goals = _goals(12, 40)
    for sy in (systems.dubins(), systems.differential_drive()):
        many = shortest_paths(sy, (0.5, 0.5, 0.2), goals)
        for g, p in zip(goals, many, strict=True):
            assert p.length == pytest.approx(shortest_path(sy, (0.5, 0.5, 0.2), g).length)
    with pytest.raises(errors.ShapeError, match="goals"):
        shortest_paths(systems.dubins(), (0, 0, 0), np.zeros(3))


# ---------------------------------------------------------------------------------------
# meta, certificate, CLI helper
# ---------------------------------------------------------------------------------------
def test_meta_records_search_bounds():
    p = shortest_path(systems.differential_drive(), (0, 0, 0), (1, 2, 0.5))
    m = p.meta
    assert m["method"] == "pmp"
    for key in ("time_bound", "dpsi", "max_segments", "max_events", "extremals", "seconds"):
        assert key in m
    assert m["certificate"]["ok"] and p.certificate().ok
    assert p.length <= m["time_bound"]
    p.to_json()  # meta is JSON-ready


def test_translations_only_lp():
    sy = System(
        (Control("a", (1.0, 0, 0)), Control("b", (0, 2.0, 0)), Control("c", (-1.0, -1.0, 0))),
        name="sliders",
    )
    p = shortest_path(sy, (0, 0, 0.4), se2.compose((0, 0, 0.4), (3.0, 4.0, 0.0)))
    assert p.meta["method"] == "lp"
    assert p.length == pytest.approx(3.0 + 2.0)
    p = shortest_path(sy, (0, 0, 0), (-2.0, -1.0, 0))
    assert p.length == pytest.approx(2.0 + 0.5)  # c for 2 → (-2, -2), then b for 0.5
    with pytest.raises(errors.UnreachableGoalError, match="heading"):
        shortest_path(sy, (0, 0, 0), (1, 1, 0.1))
    fwd = System((Control("f", (1.0, 0, 0)),), name="rail")
    with pytest.raises(errors.UnreachableGoalError, match="cone"):
        shortest_path(fwd, (0, 0, 0), (-1, 0, 0))


def test_single_rotation():
    one = System((Control.rotation((0, 1), 0.5, "L"),), name="carousel")
    goal = se2.flow((0, 0, 0), one["L"].twist, 3.0)
    p = shortest_path(one, (0, 0, 0), goal)
    assert p.length == pytest.approx(3.0) and p.meta["method"] == "rotation"
    with pytest.raises(errors.UnreachableGoalError, match="circle"):
        shortest_path(one, (0, 0, 0), (2.0, 0, 0))


def test_chattering_raises_no_minimizer():
    lr = System(
        (Control.rotation((0, 1), 1.0, "L"), Control.rotation((0, -1), -1.0, "R")), name="LR"
    )
    with pytest.raises(errors.NoMinimizerError, match="chattering"):
        shortest_path(lr, (0, 0, 0), (5.0, 0.0, 0.0))
    # where the Dubins optimum is CCC, the L/R car attains it
    p = shortest_path(lr, (0, 0, 0), (0, 0, math.pi))
    assert p.length == pytest.approx(7.3303828584, abs=1e-9)


def test_bad_inputs_name_the_argument():
    car = systems.dubins()
    with pytest.raises(errors.NonFiniteError, match="start"):
        shortest_path(car, (np.nan, 0, 0), (1, 1, 1))
    with pytest.raises(errors.NonFiniteError, match="goal"):
        shortest_path(car, (0, 0, 0), (1, np.inf, 1))
    with pytest.raises(errors.ShapeError, match="goal"):
        shortest_path(car, (0, 0, 0), (1, 1))
    with pytest.raises(errors.ShapeError, match="start"):
        shortest_path(car, np.zeros((2, 3)), (1, 1, 1))
    with pytest.raises(errors.UnknownControlError, match="system"):
        shortest_path("dubins", (0, 0, 0), (1, 1, 1))  # type: ignore[arg-type]
    with pytest.raises(errors.DimensionMismatchError):
        shortest_path(systems.airplane(), (0, 0, 0), (1, 1, 1))
    with pytest.raises(errors.DomainError, match="method"):
        shortest_path(car, (0, 0, 0), (1, 1, 1), method="magic")
    with pytest.raises(errors.DomainError, match="option"):
        shortest_path(car, (0, 0, 0), (1, 1, 1), method="pmp", resolution=3)
    with pytest.raises(errors.NonPositiveError, match="max_length"):
        shortest_path(car, (0, 0, 0), (1, 1, 1), method="pmp", max_length=-1.0)
    with pytest.raises(errors.NonPositiveError, match="dpsi"):
        shortest_path(car, (0, 0, 0), (1, 1, 1), method="pmp", dpsi=0.0)


def test_max_length_bound():
    car = systems.dubins()
    p = shortest_path(car, (0, 0, 0), (4.0, 3.0, 1.0), method="pmp")
    with pytest.raises(errors.UnreachableGoalError, match="max_length"):
        shortest_path(car, (0, 0, 0), (4.0, 3.0, 1.0), method="pmp", max_length=0.5 * p.length)
    q = shortest_path(car, (0, 0, 0), (4.0, 3.0, 1.0), method="pmp", max_length=1.01 * p.length)
    assert q.length == pytest.approx(p.length)


def test_start_equals_goal():
    for sy in (systems.omnidirectional(), systems.differential_drive()):
        p = shortest_path(sy, (1, 2, 3), (1, 2, 3))
        assert p.length == 0.0 and len(p) == 0


def _degenerate_goals():
    """Integer goals with headings 0, ±π/2, π (exact ties, zero-length segments, goals on
    turning circles and on singular lines) and a few near-degenerate ones."""
    out = [
        np.array([x, y, th], float)
        for x in (-2, -1, 0, 1, 2, 4)
        for y in (-2, -1, 0, 1, 2)
        for th in (0.0, np.pi / 2, np.pi, -np.pi / 2)
    ]
    out += [
        np.array([math.sin(1), 1 - math.cos(1), 1.0]),  # on the left turning circle
        np.array([1e-6, 0, 0]),
        np.array([0, 1e-6, 0]),
        np.array([0.025, 1.3e-16, 0]),
    ]
    return out


@pytest.mark.parametrize("name", ["dubins", "reeds_shepp", "diff_drive"])
def test_degenerate_queries(name):
    import importlib

    if name == "diff_drive":
        sy = systems.differential_drive()

        def want(g):
            return dd.time(np.zeros(3), g, 1.0)
    else:
        mod = importlib.import_module(f"ksynth.{name}")
        sy = systems.dubins() if name == "dubins" else systems.reeds_shepp()

        def want(g):
            return float(mod.distance(np.zeros(3), g, 1.0))

    for g in _degenerate_goals():
        p = shortest_path(sy, (0, 0, 0), g, method="pmp")
        ref = want(g)
        assert p.length == pytest.approx(ref, rel=RTOL, abs=1e-12), (g.tolist(), p.word, ref)
        assert p.certificate().ok
