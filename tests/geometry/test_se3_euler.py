"""``se3.pose`` / ``se3.as_xyzrpy``: roll, pitch, yaw in the intrinsic z-y'-x'' convention.

Oracle: scipy's ``Rotation.from_euler("ZYX", [yaw, pitch, roll])`` (an independent
implementation of the same convention), round trips, and the gimbal-lock identity.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ksynth import errors, se3


def test_pose_matches_scipy_zyx():
    rng = np.random.default_rng(5)
    rpy = rng.uniform(-np.pi, np.pi, (500, 3))
    rpy[:, 1] /= 2  # pitch in [-π/2, π/2]
    xyz = rng.uniform(-1e3, 1e3, (500, 3))
    T = se3.pose(*xyz.T, *rpy.T)
    R = Rotation.from_euler("ZYX", rpy[:, ::-1]).as_matrix()
    assert T.shape == (500, 4, 4)
    assert np.allclose(T[:, :3, :3], R, atol=1e-14)
    assert np.array_equal(T[:, :3, 3], xyz)
    assert np.all(T[:, 3] == [0, 0, 0, 1])


def test_round_trip_and_range():
    rng = np.random.default_rng(6)
    rpy = np.stack([rng.uniform(-np.pi, np.pi, 300), rng.uniform(-np.pi / 2, np.pi / 2, 300),
                    rng.uniform(-np.pi, np.pi, 300)], -1)  # fmt: skip
    back = se3.as_xyzrpy(se3.pose(1.0, -2.0, 0.5, *rpy.T))
    assert np.allclose(back[:, :3], [1.0, -2.0, 0.5])
    assert np.allclose(back[:, 3:], rpy, atol=1e-9)
    # any angles: the rotation comes back (the angles may be another triple)
    wild = rng.uniform(-10, 10, (300, 3))
    T = se3.pose(0, 0, 0, *wild.T)
    again = se3.pose(0, 0, 0, *se3.as_xyzrpy(T)[:, 3:].T)
    assert np.allclose(T, again, atol=1e-12)
    out = se3.as_xyzrpy(T)
    assert np.all(np.abs(out[:, 4]) <= np.pi / 2 + 1e-15)


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_gimbal_lock(pitch):
    T = se3.pose(0, 0, 0, 0.3, pitch, -0.4)
    r, p, y = se3.as_xyzrpy(T)[3:]
    assert r == 0.0 and p == pytest.approx(pitch, abs=1e-15)
    assert np.allclose(se3.pose(0, 0, 0, r, p, y), T, atol=1e-12)


def test_bad_input():
    with pytest.raises(errors.NonFiniteError, match="yaw"):
        se3.pose(0, 0, 0, 0, 0, np.nan)
    with pytest.raises(errors.ShapeError):
        se3.pose([0, 1], [0, 1, 2])
    with pytest.raises(errors.ShapeError, match="pose"):
        se3.as_xyzrpy(np.eye(3))
