"""Spatial twists of constant body twists at poses, in 2-D and 3-D.

The spatial twist ``ξ_u(q)`` of a control with body twist ``ξ_u`` at pose ``q`` is the
velocity of the material point at the world origin, then the world angular velocity:
``Ad_q ξ_u`` (Murray, Li & Sastry 1994, ch. 2). The Hamiltonian of the maximum principle
is its pairing with the constant multiplier, ``H_u = μ · ξ_u(q)`` (``docs/references.md``
§2.2, §6.2), which :meth:`ksynth.System.hamiltonian` and :mod:`ksynth.pmp` compute.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["spatial_twists"]


def _cross(a: Array, b: Array) -> Array:
    """``a × b`` over the last axis (length 3), broadcasting; faster than ``np.cross``."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack(
        np.broadcast_arrays(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1
    )


def _spatial_2d(tw: Array, pose: Array) -> Array:
    """Spatial twists ``(..., m, 3)`` of body twists ``tw (m, 3)`` at poses ``(..., 3)``.

    ``ξ = (R(θ) v + ω (p_y, -p_x), ω)`` (references §2.2).
    """
    c = np.cos(pose[..., 2])[..., None]
    s = np.sin(pose[..., 2])[..., None]
    px = pose[..., 0][..., None]
    py = pose[..., 1][..., None]
    vx, vy, w = tw[:, 0], tw[:, 1], tw[:, 2]
    lx = c * vx - s * vy + w * py
    ly = s * vx + c * vy - w * px
    return np.stack(np.broadcast_arrays(lx, ly, w + 0.0 * lx), axis=-1)


def _spatial_3d(tw: Array, pose: Array) -> Array:
    """Spatial twists ``(..., m, 6)`` of body twists ``tw (m, 6)`` at poses ``(..., 4, 4)``.

    ``ξ = (R v + p × R ω, R ω)``: the velocity of the material point at the world origin,
    then the world angular velocity (references §6.2).
    """
    rot = pose[..., None, :3, :3]
    p = pose[..., None, :3, 3]
    vw = np.einsum("...ij,...j->...i", rot, tw[:, :3])
    ww = np.einsum("...ij,...j->...i", rot, tw[:, 3:])
    return np.concatenate([vw + _cross(p, ww), ww], axis=-1)


def spatial_twists(tw: Array, pose: Array) -> Array:
    """Spatial twists of body twists ``tw`` at checked poses.

    Parameters
    ----------
    tw : ndarray, shape (m, 3) or (m, 6)
        Body twists ``(vx, vy, ω)`` or ``(vx, vy, vz, ωx, ωy, ωz)``.
    pose : ndarray, shape (..., 3) or (..., 4, 4)
        Finite poses of the same dimension.

    Returns
    -------
    ndarray, shape (..., m, 3) or (..., m, 6)
    """
    return _spatial_2d(tw, pose) if tw.shape[1] == 3 else _spatial_3d(tw, pose)
