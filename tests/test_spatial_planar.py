"""Spatial sets that move in parallel planes are solved by the planar search.

Oracles: the planar closed forms and the Balkcom–Mason diff-drive time of
``tests/oracles/diff_drive.py`` on planar queries built here with scipy; the body frame of
each car is moved by a random rigid transform ``X`` (twists ``Ad_{X⁻¹} ξ``, poses
``g X``), which leaves every time unchanged and tilts the plane of motion in the body.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import ksynth
from ksynth import Control, System, systems
from ksynth.errors import DomainError, NoMinimizerError, UnreachableGoalError
from ksynth.spatial_planar import planar_reduction
from oracles import diff_drive as dd_oracle


def _pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = R
    m[:3, 3] = p
    return m


def _hat(a: np.ndarray) -> np.ndarray:
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _planar_pose(q: np.ndarray) -> np.ndarray:
    return _pose(Rotation.from_euler("z", q[2]).as_matrix(), np.array([q[0], q[1], 0.0]))


def _moved(U2: System, X: np.ndarray) -> System:
    """The planar car in 3-D with its body frame moved by ``X``: twists ``Ad_{X⁻¹} ξ``."""
    Xi = np.linalg.inv(X)
    R, p = Xi[:3, :3], Xi[:3, 3]
    out = []
    for c in U2.controls:
        v = np.array([c.twist[0], c.twist[1], 0.0])
        w = np.array([0.0, 0.0, c.twist[2]])
        out.append(Control(c.name, (*(R @ v + _hat(p) @ R @ w), *(R @ w))))
    return System(tuple(out), name=f"{U2.name} moved")


def _odd() -> System:
    """An asymmetric planar body: parallel axes of both senses, other centres and rates."""
    return System(
        (Control.rotation(center=(0, 1), omega=1.3, name="a"),
         Control.rotation(center=(0.5, -2), omega=-0.4, name="b"),
         Control("s", (0.7, 0.2, 0.0))),
        name="odd",
    )  # fmt: skip


def _random_frame(rng: np.random.Generator) -> np.ndarray:
    return _pose(Rotation.random(random_state=rng).as_matrix(), rng.normal(size=3))


def _reference(name: str, q: np.ndarray) -> float:
    if name == "dubins":
        return float(ksynth.dubins.distance(q, (0, 0, 0)))
    if name == "reeds_shepp":
        return float(ksynth.reeds_shepp.distance(q, (0, 0, 0)))
    return float(dd_oracle.time(q, np.zeros(3)))


@pytest.mark.parametrize("name", ["dubins", "reeds_shepp", "differential_drive"])
def test_tilted_cars_equal_the_planar_optimum(name: str) -> None:
    rng = np.random.default_rng({"dubins": 11, "reeds_shepp": 12, "differential_drive": 13}[name])
    U2 = getattr(systems, name)()
    for k in range(60):
        X = _random_frame(rng)
        U3 = _moved(U2, X)
        red = planar_reduction(U3)
        assert red is not None
        n_true = X[:3, :3].T @ np.array([0.0, 0.0, 1.0])  # body z of the car, new body frame
        assert abs(abs(float(red.normal @ n_true)) - 1.0) < 1e-12
        box = (3.0, 30.0, 3e3, 1e-3)[k % 4]
        q = np.r_[rng.uniform(-box, box, 2), rng.uniform(-np.pi, np.pi)]
        W = _random_frame(rng)  # a rigid motion of both ends
        st, gl = W @ _planar_pose(q) @ X, W @ X
        p = ksynth.shortest_path(U3, st, gl)
        ref = _reference(name, q)
        assert p.length == pytest.approx(ref, rel=1e-9, abs=1e-12), (name, k, q, p.word)
        assert np.abs(p.end() - gl).max() < 1e-9 * (1 + np.abs(gl).max() + box)
        assert p.meta["method"] == "planar"
        assert p.meta["certificate"]["ok"], p.meta["certificate"]["reason"]


def test_sets_that_leave_the_plane_are_not_reduced() -> None:
    rng = np.random.default_rng(3)
    U2 = systems.dubins()
    base = _moved(U2, np.eye(4))
    assert planar_reduction(base) is not None
    # one axis tilted by 1e-6 rad: a 6-dimensional orbit
    tilt = Rotation.from_rotvec([1e-6, 0, 0]).as_matrix()
    tw = [np.array(c.twist, float) for c in base.controls]
    tilted = System(
        (base.controls[0], base.controls[1], Control("R", (*(tilt @ tw[2][:3]), *(tilt @ tw[2][3:])))),
    )  # fmt: skip
    assert planar_reduction(tilted) is None
    # a translation along the axes
    lifted = System(tuple(base.controls) + (Control("Z", (0, 0, 0.3, 0, 0, 0)),))
    assert planar_reduction(lifted) is None
    assert planar_reduction(systems.airplane()) is None
    # translations only (no rotation): the spatial LP, not a planar reduction
    trans = System((Control("A", (1, 0, 0, 0, 0, 0)), Control("B", (0, 1, 0, 0, 0, 0))))
    assert planar_reduction(trans) is None
    # parallel axes of both senses and different centres and rates: reduced
    X = _random_frame(rng)
    assert planar_reduction(_moved(_odd(), X)) is not None


def test_random_planar_body_equals_the_planar_search() -> None:
    # an asymmetric planar body (no closed form), written in 3-D in a random frame: the
    # answer is the planar search's on the same planar query
    rng = np.random.default_rng(5)
    odd = _odd()
    solved = chattered = 0
    for _ in range(10):
        X = _random_frame(rng)
        U3 = _moved(odd, X)
        q = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)]
        try:
            p2 = ksynth.shortest_path(odd, q, (0, 0, 0))
        except NoMinimizerError as e2:  # it chatters: the same infimum, a spatial relaxed path
            with pytest.raises(NoMinimizerError) as e3:
                ksynth.shortest_path(U3, _planar_pose(q) @ X, X)
            assert e3.value.infimum == pytest.approx(e2.infimum, rel=1e-12)  # type: ignore[attr-defined]
            assert np.abs(e3.value.relaxed_path.end() - X).max() < 1e-9  # type: ignore[attr-defined]
            chattered += 1
            continue
        p3 = ksynth.shortest_path(U3, _planar_pose(q) @ X, X)
        assert p3.length == pytest.approx(p2.length, rel=1e-12)
        assert p3.names == p2.names
        assert p3.meta["certificate"]["ok"]
        solved += 1
    assert solved >= 2 and chattered >= 1


def test_goals_off_the_plane_are_unreachable() -> None:
    U3 = _moved(systems.dubins(), np.eye(4))
    with pytest.raises(UnreachableGoalError, match="off the start's plane"):
        ksynth.shortest_path(U3, np.eye(4), _pose(np.eye(3), np.array([1.0, 0.0, 1e-6])))
    tilted = _pose(Rotation.from_rotvec([0, 1e-6, 0]).as_matrix(), np.array([1.0, 2.0, 0.0]))
    with pytest.raises(UnreachableGoalError, match="tilted"):
        ksynth.shortest_path(U3, np.eye(4), tilted)
    # rounding-level offsets are in the plane
    g = _planar_pose(np.array([2.0, -1.0, 0.5]))
    g[2, 3] = 1e-15
    p = ksynth.shortest_path(U3, np.eye(4), g)
    assert p.length == pytest.approx(ksynth.dubins.distance((0, 0, 0), (2.0, -1.0, 0.5)), rel=1e-12)


def test_start_equal_goal_and_word_search_options() -> None:
    X = _random_frame(np.random.default_rng(1))
    U3 = _moved(systems.dubins(), X)
    g = _random_frame(np.random.default_rng(2))
    assert ksynth.shortest_path(U3, g, g).length == 0.0
    with pytest.raises(DomainError, match="method='words'"):
        ksynth.shortest_path(U3, np.eye(4), g, starts=16)
    # the word search still runs on request, and agrees
    q = np.array([1.5, -0.7, 2.0])
    a = ksynth.shortest_path(U3, _planar_pose(q) @ X, X)
    b = ksynth.shortest_path(U3, _planar_pose(q) @ X, X, method="words")
    assert b.meta["method"] == "pmp" and a.meta["method"] == "planar"
    assert a.length == pytest.approx(b.length, rel=1e-9)


def test_chattering_planar_set_raises_with_a_spatial_relaxed_path() -> None:
    # Dubins without S: the relaxed optimum runs the L/R average (a translation)
    LR = System(tuple(c for c in systems.dubins().controls if c.name != "S"), name="LR")
    X = _random_frame(np.random.default_rng(4))
    U3 = _moved(LR, X)
    q = np.array([-4.0, 0.3, 0.2])
    st, gl = _planar_pose(q) @ X, X
    with pytest.raises(NoMinimizerError) as info:
        ksynth.shortest_path(U3, st, gl)
    err = info.value
    rp = err.relaxed_path  # type: ignore[attr-defined]
    assert rp.system.dim == 3
    assert np.abs(rp.end() - gl).max() < 1e-9
    assert err.infimum == pytest.approx(ksynth.dubins.distance(q, (0, 0, 0)), rel=1e-9)  # type: ignore[attr-defined]
