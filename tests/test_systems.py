"""Each factory's controls equal the values of references §1.3 and §6.4."""

import math

import numpy as np
import pytest

from ksynth import systems
from ksynth.errors import DomainError, NonFiniteError, NonPositiveError


@pytest.mark.parametrize("rho", [0.5, 1.0, 3.0])
def test_dubins(rho):
    s = systems.dubins(radius=rho)
    assert s.names == ("L", "S", "R")
    assert s["S"].twist == (1.0, 0.0, 0.0)
    assert s["L"].twist == (1.0, 0.0, 1 / rho)
    assert s["R"].twist == (1.0, 0.0, -1 / rho)
    np.testing.assert_allclose(s["L"].center, [0, rho])
    np.testing.assert_allclose(s["R"].center, [0, -rho])


def test_reeds_shepp():
    s = systems.reeds_shepp(2.0)
    expect = {
        "L+": (1, 0, 0.5),
        "S+": (1, 0, 0),
        "R+": (1, 0, -0.5),
        "L-": (-1, 0, -0.5),
        "S-": (-1, 0, 0),
        "R-": (-1, 0, 0.5),
    }
    assert {c.name: c.twist for c in s} == {k: tuple(map(float, v)) for k, v in expect.items()}
    # L- turns about the same centre as L+, in the opposite sense
    np.testing.assert_allclose(s["L-"].center, s["L+"].center)
    np.testing.assert_allclose(s["R-"].center, [0, -2.0])


def test_differential_drive():
    s = systems.differential_drive()
    assert {c.name: c.twist for c in s} == {
        "F": (1.0, 0.0, 0.0),
        "B": (-1.0, 0.0, 0.0),
        "L": (0.0, 0.0, 1.0),
        "R": (0.0, 0.0, -1.0),
    }
    assert systems.differential_drive(spin_rate=2)["L"].twist == (0.0, 0.0, 2.0)
    assert systems.differential_drive(wheel_distance=0.25)["R"].twist == (0.0, 0.0, -4.0)
    with pytest.raises(DomainError):
        systems.differential_drive(spin_rate=1, wheel_distance=1)
    # every control is a vertex of the wheel-speed square |v| + |ω|/W <= 1
    for c in s:
        assert c.speed + c.rate / 1.0 == pytest.approx(1.0)


def test_omnidirectional():
    s = systems.omnidirectional()
    assert len(s) == 14
    spins = [c for c in s if c.speed == 0]
    arcs = [c for c in s if c.speed > 0 and c.is_rotation]
    trans = [c for c in s if c.is_translation]
    assert sorted(c.twist[2] for c in spins) == [-1.0, 1.0]
    assert len(arcs) == 6 and len(trans) == 6
    for c in arcs:
        assert c.speed == pytest.approx(4 / 3, abs=1e-15)
        assert abs(c.twist[2]) == pytest.approx(1 / 3)
        assert np.linalg.norm(c.center) == pytest.approx(4.0)
    dirs = sorted(round(math.degrees(math.atan2(c.twist[1], c.twist[0]))) % 360 for c in trans)
    assert dirs == [0, 60, 120, 180, 240, 300]
    for c in trans:
        assert c.speed == pytest.approx(2 / math.sqrt(3), abs=1e-15)
    # wheel speeds s_i = d_i·v + ω stay within [-1, 1] and hit the cube's vertices/edges
    drive = np.array([[math.cos(a), math.sin(a)] for a in np.deg2rad([90, 210, 330])])
    for c in s:
        w = drive @ c.velocity + c.twist[2]
        assert np.all(np.abs(w) <= 1 + 1e-12)
        n_sat = np.sum(np.isclose(np.abs(w), 1.0))
        assert n_sat == (3 if c.is_rotation else 2)


@pytest.mark.parametrize("roll", [False, True])
def test_airplane(roll):
    rho = 2.0
    s = systems.airplane(radius=rho, roll=roll)
    assert s.dim == 3 and len(s) == (7 if roll else 5)
    assert s["S"].twist == (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for name, w, r in [
        ("L", (0, 0, 0.5), (0, rho, 0)),
        ("R", (0, 0, -0.5), (0, -rho, 0)),
        ("U", (0, -0.5, 0), (0, 0, rho)),
        ("D", (0, 0.5, 0), (0, 0, -rho)),
    ]:
        c = s[name]
        np.testing.assert_allclose(c.twist[3:], w)
        np.testing.assert_allclose(c.center, r)
        np.testing.assert_allclose(c.twist[:3], [1, 0, 0], atol=1e-15)  # v = ω × (0 - r) = e_x
    if roll:
        assert s["roll+"].twist == (0.0, 0.0, 0.0, 0.5, 0.0, 0.0)


def test_bad_radius():
    for f in (systems.dubins, systems.reeds_shepp, systems.airplane):
        with pytest.raises(NonPositiveError, match="radius"):
            f(0.0)
        with pytest.raises(NonPositiveError, match="radius"):
            f(-1.0)
        with pytest.raises(NonFiniteError, match="radius"):
            f(float("nan"))
