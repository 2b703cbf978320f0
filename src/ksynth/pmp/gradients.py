"""Gradients: the seed paper's ``∇_k h`` and ``∇_q h``, and the gradient of the optimal time.

:func:`grad_k` and :func:`grad_q` are the gradients of a segment's Lagrange condition
``h = k·(ω × (g - r)) + ω·c - 1`` in the multiplier and in the position (seed paper Eqs.
grad_k, grad_q; references §6.3); :func:`value_gradient` is ``-λ(0)`` of a certified path,
the gradient of the optimal time in the start pose (references §2.9).

Imports: numpy, :mod:`ksynth._validate`, :mod:`ksynth.controls`, :mod:`ksynth.errors`,
:mod:`ksynth.path`, and :mod:`ksynth.pmp.twists`, :mod:`ksynth.pmp.certificate`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import Control
from ..errors import DomainError
from ..path import Path
from .certificate import certify
from .twists import _check_control, _cross, _poses, moment

__all__ = ["grad_k", "grad_q", "value_gradient"]

Array = NDArray[np.float64]


def grad_k(control: Control, pose: ArrayLike, goal: ArrayLike) -> Array:
    """Seed paper Eq. grad_k: ``∇_k h = ω × r g`` (references §6.3).

    ``h(q) = k·(ω × (g - r(q))) + ω·c - 1`` is linear in ``k``, so its gradient is the
    control moment (:func:`moment`); for a translation it is the world velocity.

    Parameters
    ----------
    control : Control
    pose : array_like, shape (..., 3) or (..., 4, 4)
    goal : array_like, a pose or a point (see :func:`moment`)

    Returns
    -------
    ndarray, shape (..., 2) or (..., 3)
    """
    return moment(control, pose, goal)


def grad_q(control: Control, pose: ArrayLike, k: ArrayLike) -> Array:
    """Seed paper Eq. grad_q: ``∇_p h = ω × k`` with the orientation held fixed (references §6.3).

    In 2-D ``ω ẑ × k = ω (-k2, k1)``; in 3-D ``ω_w × k`` with ``ω_w = R ω_b`` the world
    angular velocity at ``pose``. A translation's constraint ``k·v = 1`` does not depend on
    the position: the gradient is 0 (seed paper §5).

    Parameters
    ----------
    control : Control
    pose : array_like, shape (..., 3) or (..., 4, 4)
    k : array_like, shape (..., 2) or (..., 3)

    Returns
    -------
    ndarray, shape (..., 2) or (..., 3)
        The gradient of ``h`` with respect to the body position ``p`` (which moves the
        rotation centre ``r = p + R r_b`` by the same amount).
    """
    control = _check_control(control)
    q = _poses(pose, control.dim)
    if control.dim == 2:
        kk = _validate.finite(k, "k", (2,))
        w = control.twist[2]
        out = np.stack([-w * kk[..., 1], w * kk[..., 0]], axis=-1)
        return out + 0.0 * q[..., :2]
    kk = _validate.finite(k, "k", (3,))
    ww = np.einsum("...ij,j->...i", q[..., :3, :3], np.array(control.twist[3:]))
    return np.asarray(_cross(ww, kk))


def value_gradient(path: Path, tol: float = 1e-9) -> Array:
    """``-λ(0)``: the gradient of the optimal time with respect to the start pose.

    Where the value function ``T*`` is differentiable and ``path`` is optimal, HJB gives
    ``λ(t) = -∇T*(q(t))`` (references §0.2 item 3, §2.9), so

    * 2-D: ``∇_p T = -k`` and ``∂_θ T = -(k × p_s + c)``, returned as shape (3,)
      ``(∂T/∂x, ∂T/∂y, ∂T/∂θ)`` of the start ``(x, y, θ)``, goal fixed;
    * 3-D: ``-μ = -(k, J)``, shape (6,), the derivative of ``T`` along a *spatial* (world
      frame) twist perturbation ``ξ`` of the start: ``dT = -⟨μ, ξ⟩ dε``.

    Parameters
    ----------
    path : Path
        An optimal path (the multiplier must be unique and the certificate pass).
    tol : float
        Passed to :func:`certify`.

    Raises
    ------
    DomainError
        If the certificate fails, or the path is abnormal or its multiplier not unique
        (then ``T*`` has no gradient from this path alone).

    Notes
    -----
    This is the gradient of the time *of this extremal's word*; it equals ``∇T*`` only
    away from switching and jump curves (references §2.9).
    """
    cert = path.certificate(tol) if isinstance(path, Path) else certify(path, tol)
    if not cert.ok:
        raise DomainError(f"value_gradient needs a certified path: {cert.reason}")
    if not cert.normal or not cert.unique:
        raise DomainError(
            "value_gradient needs a normal extremal with a unique multiplier; this path "
            f"has {'an abnormal' if not cert.normal else 'a non-unique'} multiplier "
            f"(family of dimension {cert.family.dim})"
        )
    if path.dim == 2:
        k = cert.k
        ps = path.start
        lam3 = float(k[0] * ps[1] - k[1] * ps[0]) + float(cert.c)
        return -np.array([k[0], k[1], lam3])
    return -cert.mu
