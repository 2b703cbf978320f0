"""Controls and systems: constructors, rotation centres, validation."""

import json

import numpy as np
import pytest

from ksynth import Control, System
from ksynth.errors import (
    ControlError,
    DimensionMismatchError,
    DuplicateControlError,
    EmptyControlSetError,
    NonFiniteError,
    ShapeError,
    UnknownControlError,
)


def test_rotation_2d_velocity_is_omega_cross_minus_r():
    rng = np.random.default_rng(0)
    for _ in range(20):
        r = rng.normal(size=2)
        w = rng.normal()
        c = Control.rotation(center=r, omega=w, name="c")
        # v = ω ẑ × (0 - r) = ω (r_y, -r_x)   (references §1.2)
        np.testing.assert_allclose(c.velocity, [w * r[1], -w * r[0]], atol=1e-15)
        np.testing.assert_allclose(c.center, r, rtol=1e-12, atol=1e-14)
        assert c.is_rotation and c.dim == 2


def test_rotation_3d_axis_and_center():
    rng = np.random.default_rng(1)
    for _ in range(20):
        r = rng.normal(size=3)
        w = rng.normal(size=3)
        c = Control.rotation(center=r, omega=w, name="c")
        v = np.array(c.twist[:3])
        np.testing.assert_allclose(v, np.cross(w, -r), atol=1e-14)
        assert abs(v @ w) < 1e-12 * np.linalg.norm(v) * np.linalg.norm(w) + 1e-15
        # the reported centre lies on the axis through r
        d = c.center - r
        np.testing.assert_allclose(np.cross(d, w), 0, atol=1e-12)
        np.testing.assert_allclose(c.axis, w / np.linalg.norm(w))


def test_translation():
    c = Control.translation(velocity=(0.5, -1.0), name="T")
    assert c.twist == (0.5, -1.0, 0.0) and c.is_translation and c.center is None
    c3 = Control.translation(velocity=(0, 0, 2))
    assert c3.dim == 3 and c3.twist == (0.0, 0.0, 2.0, 0.0, 0.0, 0.0)


def test_control_errors():
    with pytest.raises(ControlError, match="screw"):
        Control("s", (1, 0, 0, 1, 0, 0))
    with pytest.raises(ControlError, match="zero"):
        Control("z", (0, 0, 0))
    with pytest.raises(ShapeError, match="3 \\(2-D\\) or 6"):
        Control("bad", (1, 0))
    with pytest.raises(NonFiniteError, match="twist"):
        Control("n", (np.nan, 0, 1))
    with pytest.raises(ControlError, match="name"):
        Control("has space", (1, 0, 0))
    with pytest.raises(ControlError, match="name"):
        Control("", (1, 0, 0))
    with pytest.raises(ControlError, match="omega"):
        Control.rotation(center=(0, 1), omega=0)
    with pytest.raises(ShapeError, match="center"):
        Control.rotation(center=(0, 1, 2), omega=1.0)
    with pytest.raises(ControlError, match="velocity"):
        Control.translation(velocity=(0, 0))


def test_system_validation():
    a = Control("a", (1, 0, 0))
    b = Control("b", (1, 0, 1))
    with pytest.raises(EmptyControlSetError):
        System(())
    with pytest.raises(DuplicateControlError, match="named 'a'"):
        System((a, Control("a", (0, 1, 0))))
    with pytest.raises(DuplicateControlError, match="same twist"):
        System((a, Control("a2", (1, 0, 0))))
    with pytest.raises(DimensionMismatchError, match="2-D but the system is 3-D"):
        System((a, Control("c", (1, 0, 0, 0, 0, 0))))
    with pytest.raises(DimensionMismatchError):
        System((a,), dim=3)
    s = System([a, b], name="ab")
    assert s.names == ("a", "b") and s.dim == 2 and len(s) == 2
    assert s["b"] is b and s[0] is a and s.index("b") == 1
    with pytest.raises(UnknownControlError, match="'z' is not in system 'ab'"):
        s["z"]
    assert s.twists.shape == (2, 3)


def test_system_dict_and_file_round_trip(tmp_path):
    s = System(
        (Control.rotation((0, 0.7), 1 / 0.7, name="L"), Control.translation((1, 0), name="S")),
        name="one-sided",
    )
    d = json.loads(json.dumps(s.to_dict()))
    assert System.from_dict(d) == s
    p = tmp_path / "s.json"
    p.write_text(json.dumps(d))
    assert System.from_file(p) == s
    toml = tmp_path / "s.toml"
    toml.write_text(
        'name = "toml car"\n[[controls]]\nname = "L"\ncenter = [0.0, 1.0]\nomega = 1.0\n'
        '[[controls]]\nname = "S"\nvelocity = [1.0, 0.0]\n'
    )
    t = System.from_file(toml)
    assert t.names == ("L", "S") and t["L"].twist == (1.0, 0.0, 1.0)
    with pytest.raises(ControlError, match="needs 'twist'"):
        System.from_dict({"controls": [{"name": "x"}]})


def test_reversible():
    from ksynth import systems

    assert systems.reeds_shepp().is_reversible
    assert systems.differential_drive().is_reversible
    assert systems.omnidirectional().is_reversible
    assert not systems.dubins().is_reversible


def test_chattering_translations():
    """Averages of two opposite rotations that the set lacks (references §2.6): the Dubins
    ``L``/``R`` pair without ``S`` relaxes to ``S``; with ``S``, or for spins in place, none."""
    from ksynth import systems

    lr = System([Control("L", (2.0, 0.0, 1.0)), Control("R", (2.0, 0.0, -1.0))])
    assert np.allclose(lr.chattering_translations(), [[2.0, 0.0]])
    assert systems.dubins().chattering_translations().shape == (0, 2)
    assert systems.differential_drive().chattering_translations().shape == (0, 2)
    # unequal rates: the average that cancels the rotation, λ ω_a + (1 - λ) ω_b = 0
    ab = System([Control("A", (1.0, 0.0, 2.0)), Control("B", (0.0, 1.0, -1.0))])
    assert np.allclose(ab.chattering_translations(), [[1 / 3, 2 / 3]])


def test_system_hamiltonian_and_optimal_control_against_hand_formulas() -> None:
    # H_u = k · R(θ) v_u + ω_u (k × p + c) in 2-D (k × p the scalar k1 p_y - k2 p_x), written
    # out here per control; 3-D: H_u = k · R v + (R ω) · (k × p + J)
    import numpy as np

    from ksynth import systems

    rng = np.random.default_rng(2)
    car = System(
        (
            Control.rotation(center=(0.3, 1.2), omega=0.8, name="a"),
            Control.rotation(center=(-1.0, -0.5), omega=-1.4, name="b"),
            Control("s", (0.6, -0.2, 0.0)),
        )
    )
    mu = rng.normal(size=(5, 4, 3))
    pose = rng.normal(size=(4, 3))
    H = car.hamiltonian(mu, pose)
    assert H.shape == (5, 4, 3)
    for u, c in enumerate(car.controls):
        vx, vy, w = c.twist
        th = pose[:, 2]
        kx, ky, cc = mu[..., 0], mu[..., 1], mu[..., 2]
        lin = kx * (np.cos(th) * vx - np.sin(th) * vy) + ky * (np.sin(th) * vx + np.cos(th) * vy)
        ref = lin + w * (kx * pose[:, 1] - ky * pose[:, 0] + cc)
        np.testing.assert_allclose(H[..., u], ref, rtol=1e-12, atol=1e-12)
    best = car.optimal_control(mu, pose)
    assert best.shape == (5, 4)
    np.testing.assert_array_equal(best, np.argmax(H, axis=-1))
    plane = systems.airplane()
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    R *= np.sign(np.linalg.det(R))
    q = np.eye(4)
    q[:3, :3], q[:3, 3] = R, rng.normal(size=3)
    m6 = rng.normal(size=6)
    H3 = plane.hamiltonian(m6, q)
    for u, c in enumerate(plane.controls):
        v, w = np.array(c.twist[:3]), np.array(c.twist[3:])
        ref = m6[:3] @ (R @ v) + (R @ w) @ (np.cross(m6[:3], q[:3, 3]) + m6[3:])
        assert abs(H3[u] - ref) < 1e-12
    with pytest.raises(ShapeError):
        car.hamiltonian(np.zeros(6), (0, 0, 0))
    with pytest.raises(NonFiniteError):
        car.hamiltonian((np.nan, 0, 0), (0, 0, 0))
