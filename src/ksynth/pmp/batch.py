"""Batched certification of planar paths: :func:`certify_batch` → :class:`BatchCertificate`.

Numpy over the path axis of a :class:`~ksynth.PathBatch`: the Lagrange rows slot by slot,
the normal equations solved by Cramer's rule, the closed-form margin over every (path,
slot, control). Paths whose twists do not determine a unique multiplier go through
:func:`ksynth.pmp.certify` one by one.

Imports: numpy, :mod:`ksynth._validate`, :mod:`ksynth.errors`, :mod:`ksynth.path`, and
:mod:`ksynth.pmp.certificate`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..errors import DimensionMismatchError, NonPositiveError, UnknownControlError
from ..path import PathBatch
from .certificate import certify

__all__ = ["BatchCertificate", "certify_batch"]

Array = NDArray[np.float64]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class BatchCertificate:
    """Certificates of many planar paths, as arrays of the batch's leading shape ``(...)``.

    Attributes
    ----------
    ok : ndarray of bool, shape (...)
    margin : ndarray, shape (...)
        Largest ``H_u - H`` along each path (closed form), as :attr:`Certificate.margin`.
    residual : ndarray, shape (...)
        Largest absolute Lagrange residual.
    k : ndarray, shape (..., 2)
    c : ndarray, shape (...)
        PMP ``c`` (world frame).
    H : ndarray, shape (...)
        1 (normal) or 0 (abnormal).
    unique : ndarray of bool, shape (...)
    fallback : ndarray of bool, shape (...)
        Paths that the vectorized solver did not handle (active twists not spanning R³:
        fewer than 3 independent segments, so the multiplier is a family or abnormal) and
        that were certified one by one with :func:`certify` instead.
    tol : float
    """

    ok: NDArray[np.bool_]
    margin: Array
    residual: Array
    k: Array
    c: Array
    H: Array
    unique: NDArray[np.bool_]
    fallback: NDArray[np.bool_]
    tol: float


def _det3(a: Array, b: Array, c: Array) -> Array:
    return (
        a[..., 0] * (b[..., 1] * c[..., 2] - b[..., 2] * c[..., 1])
        - a[..., 1] * (b[..., 0] * c[..., 2] - b[..., 2] * c[..., 0])
        + a[..., 2] * (b[..., 0] * c[..., 1] - b[..., 1] * c[..., 0])
    )


def _solve3(M: Array, r: Array) -> tuple[Array, Array]:
    """Solve stacked 3x3 systems ``M x = r`` by Cramer's rule; also return ``det``."""
    c0, c1, c2 = M[..., :, 0], M[..., :, 1], M[..., :, 2]
    det = _det3(c0, c1, c2)
    safe = np.where(det == 0, 1.0, det)
    x = np.stack(
        [_det3(r, c1, c2) / safe, _det3(c0, r, c2) / safe, _det3(c0, c1, r) / safe], axis=-1
    )
    return x, det


def certify_batch(
    batch: PathBatch, tol: float = 1e-9, *, min_duration: float | None = None
) -> BatchCertificate:
    """Certify many paths of one planar system at once (vectorized over paths).

    Parameters
    ----------
    batch : PathBatch
        Planar paths, leading shape ``(...)``, ``K`` slots.
    tol : float
        As :func:`certify`.
    min_duration : float
        As :func:`certify`.

    Returns
    -------
    BatchCertificate

    Raises
    ------
    DimensionMismatchError
        For a spatial batch.
    NonPositiveError
        If ``tol <= 0``.

    Notes
    -----
    Numpy over the path axis: segment-start poses slot by slot, the rows of ``A``, the
    normal equations ``AᵀA μ = Aᵀ1`` solved by Cramer's rule with one step of iterative
    refinement (the residual ``A μ - 1`` itself is then computed exactly from the rows),
    and the closed-form margin of references §2.5 over every (path, slot, control).
    Paths whose active twists do not span R³ (``det AᵀA <= 1e-12 (tr AᵀA)³``) are
    certified one by one with :func:`certify` (which searches families and abnormal
    multipliers) and marked in ``fallback``; for the others the multiplier is unique and
    the verdict is that of :func:`certify`. Singular arcs are not
    reported here; use :func:`certify` on a single path for them.
    """
    if not isinstance(batch, PathBatch):
        raise UnknownControlError(f"batch must be a ksynth.PathBatch, got {batch!r}")
    system = batch.system
    if system.dim != 2:
        raise DimensionMismatchError(
            f"certify_batch handles planar systems; {system.name!r} is {system.dim}-D "
            "(use certify on each path)"
        )
    tol_a = _validate.finite(tol, "tol")
    if tol_a.shape != () or not tol_a > 0:
        raise NonPositiveError(f"tol must be a scalar > 0, got {tol!r}")
    tol = float(tol_a)
    min_dur = (
        tol if min_duration is None else float(_validate.durations(min_duration, "min_duration"))
    )
    lead = batch.shape
    K = batch.controls.shape[-1]
    idx = np.ascontiguousarray(batch.controls).reshape(-1, K)
    dur = np.ascontiguousarray(batch.durations).reshape(-1, K)
    st = np.ascontiguousarray(batch.start).reshape(-1, 3)
    N = idx.shape[0]
    tw_all = np.vstack([system.twists, np.zeros((1, 3))])
    tw = tw_all[idx]  # (N, K, 3); unused slots (-1) get the zero twist
    active = (idx >= 0) & (dur > min_dur)
    # segment-start poses in the frame translated to each start
    X = np.zeros((N, K))
    Y = np.zeros((N, K))
    TH = np.zeros((N, K))
    x = np.zeros(N)
    y = np.zeros(N)
    th = st[:, 2].copy()
    for j in range(K):
        X[:, j], Y[:, j], TH[:, j] = x, y, th
        vx, vy, w = tw[:, j, 0], tw[:, j, 1], tw[:, j, 2]
        t = dur[:, j]
        c, s = np.cos(th), np.sin(th)
        rotj = w != 0
        ws = np.where(rotj, w, 1.0)
        rx = x + c * (-vy / ws) - s * (vx / ws)
        ry = y + s * (-vy / ws) + c * (vx / ws)
        phi = w * t
        cp, sp = np.cos(phi), np.sin(phi)
        dx, dy = x - rx, y - ry
        x = np.where(rotj, rx + cp * dx - sp * dy, x + t * (c * vx - s * vy))
        y = np.where(rotj, ry + sp * dx + cp * dy, y + t * (s * vx + c * vy))
        th = th + phi
    cth, sth = np.cos(TH), np.sin(TH)
    vx, vy, w = tw[..., 0], tw[..., 1], tw[..., 2]
    vwx = cth * vx - sth * vy
    vwy = sth * vx + cth * vy
    rows = np.stack([vwx + w * Y, vwy - w * X, w], axis=-1) * active[..., None]
    # normal equations + one refinement step
    M = np.einsum("nki,nkj->nij", rows, rows)
    act_f = active.astype(np.float64)
    rhs = np.einsum("nki,nk->ni", rows, act_f)
    mu, det = _solve3(M, rhs)
    r1 = act_f - np.einsum("nki,ni->nk", rows, mu)
    d_mu, _ = _solve3(M, np.einsum("nki,nk->ni", rows, r1))
    mu = mu + d_mu
    scale = np.einsum("nii->n", M)
    good = np.abs(det) > 1e-12 * np.maximum(scale, 1e-300) ** 3
    res = (np.einsum("nki,ni->nk", rows, mu) - 1.0) * act_f
    residual = np.abs(res).max(axis=1)
    # closed-form margin over every (path, slot, control)
    k1, k2, cc = mu[:, 0][:, None, None], mu[:, 1][:, None, None], mu[:, 2][:, None, None]
    Uw = system.twists
    vxU, vyU, wU = Uw[:, 0], Uw[:, 1], Uw[:, 2]
    C3, S3 = cth[..., None], sth[..., None]
    X3, Y3 = X[..., None], Y[..., None]
    lx = C3 * vxU - S3 * vyU + wU * Y3
    ly = S3 * vxU + C3 * vyU - wU * X3
    H0 = k1 * lx + k2 * ly + cc * wU  # H of every control at every slot start
    rot = (w != 0)[..., None]
    ws = np.where(w != 0, w, 1.0)
    rbx, rby = -vy / ws, vx / ws
    RX = (X + cth * rbx - sth * rby)[..., None]
    RY = (Y + sth * rbx + cth * rby)[..., None]
    sig = np.sign(w)[..., None]
    # rotation slot: C = ω'(k × r + c), A = k·w, B = -σ k × w with w = lin - ω' J(r)
    Crot = wU * (k1 * RY - k2 * RX + cc)
    wx = lx - wU * RY
    wy = ly + wU * RX
    Arot = k1 * wx + k2 * wy
    Brot = -sig * (k1 * wy - k2 * wx)
    # translation slot: C = H0, slope = ω' (k × V)
    Btr = wU * (k1 * vwy[..., None] - k2 * vwx[..., None])
    span = np.where(w != 0, np.abs(w) * dur, dur)[..., None] * np.ones_like(H0)
    Cm = np.where(rot, Crot, H0)
    Am = np.where(rot, Arot, 0.0)
    Bm = np.where(rot, Brot, Btr)
    Rm = rot & np.ones_like(H0, dtype=bool)
    cS, sS = np.cos(span), np.sin(span)
    v_end = np.where(Rm, Cm + Am * cS + Bm * sS, Cm + Bm * span)
    v_beg = Cm + Am
    ss = np.mod(np.arctan2(Bm, Am), _TWO_PI)
    v_in = np.where(Rm & ((ss <= span) | (span >= _TWO_PI)), Cm + np.hypot(Am, Bm), -np.inf)
    vmax = np.maximum(np.maximum(v_beg, v_end), v_in)
    vmax = np.where(active[..., None], vmax, -np.inf)
    margin = vmax.max(axis=(1, 2)) - 1.0
    ok = good & (residual <= tol) & (margin <= tol)
    kx = mu[:, 0]
    ky = mu[:, 1]
    c_w = mu[:, 2] - (kx * st[:, 1] - ky * st[:, 0])
    H = np.ones(N)
    unique = good.copy()
    # Paths whose twists span R³ have a unique multiplier: the scalar certificate would
    # reach the same verdict, so only the rank-deficient ones go through it.
    fallback = ~good
    margin = np.where(good, margin, np.nan)
    k_out = np.stack([kx, ky], axis=-1)
    for i in np.flatnonzero(fallback):
        cert = certify(batch.path(_unflat(int(i), lead)), tol, min_duration=min_dur)
        ok[i] = cert.ok
        margin[i] = cert.margin
        residual[i] = cert.residual
        k_out[i] = cert.k
        c_w[i] = float(cert.c)
        H[i] = cert.H
        unique[i] = cert.unique
    return BatchCertificate(
        ok=ok.reshape(lead),
        margin=margin.reshape(lead),
        residual=residual.reshape(lead),
        k=k_out.reshape((*lead, 2)),
        c=c_w.reshape(lead),
        H=H.reshape(lead),
        unique=unique.reshape(lead),
        fallback=fallback.reshape(lead),
        tol=tol,
    )


def _unflat(i: int, lead: tuple[int, ...]) -> Any:
    if not lead:
        return ()
    return tuple(int(v) for v in np.unravel_index(i, lead)) if len(lead) > 1 else i
