"""The spatial search's exact families: translations only (a linear programme), one control."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
from numpy.typing import NDArray

from .controls import System
from .errors import (
    UnreachableGoalError,
)
from .path import Path

Array = NDArray[np.float64]


def _finish(path: Path, tol: float) -> Path:
    cert = path.certificate(tol)
    path._meta["certificate"] = {
        "ok": bool(cert.ok),
        "normal": bool(cert.normal),
        "unique": bool(cert.unique),
        "mu": [float(v) for v in np.asarray(cert.mu)],
        "H": float(cert.H),
        "margin": float(cert.margin),
        "reason": str(cert.reason),
    }
    return path


def _translations_only(
    system: System, start: Array, rel: Array, free: bool, t0: float, tol: float
) -> Path:
    """The LP ``min Σ t`` s.t. ``Σ t_i v_i = Δp`` (start frame), by its basic solutions."""
    if not free and np.abs(rel[:3, :3] - np.eye(3)).max() > 1e-12:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations, so the orientation cannot "
            "change; start and goal orientations differ"
        )
    v = system.twists[:, :3]
    d = rel[:3, 3]
    scale = 1.0 + float(np.abs(d).max())
    best: tuple[float, list[tuple[int, float]]] | None = None
    if np.abs(d).max() == 0.0:
        best = (0.0, [])
    for size in (1, 2, 3):
        for idx in itertools.combinations(range(len(v)), size):
            M = v[list(idx)].T  # (3, size)
            x, *_ = np.linalg.lstsq(M, d, rcond=None)
            if np.abs(M @ x - d).max() > 1e-12 * scale or (x < -1e-14 * scale).any():
                continue
            x = np.maximum(x, 0.0)
            T = float(x.sum())
            if best is None or T < best[0] - 1e-15 * scale:
                best = (T, [(i, float(t)) for i, t in zip(idx, x, strict=True)])
    if best is None:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations and the displacement "
            f"{d.tolist()} (start frame) is outside the cone of their velocities"
        )
    segs = [(system.controls[i], t) for i, t in best[1] if t > 0]
    path = Path(system, start, segs, meta={"method": "lp", "family": "translations"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)


def _single_control(
    system: System, start: Array, rel: Array, free: bool, t0: float, tol: float
) -> Path:
    """One control: the goal must lie on its orbit; the time is angle / rate (or
    distance / speed)."""
    u = system.controls[0]
    v, w = np.asarray(u.twist[:3], float), np.asarray(u.twist[3:], float)
    rate = float(np.linalg.norm(w))
    d = rel[:3, 3]
    scale = 1.0 + float(np.abs(d).max())
    if rate == 0.0:
        T = float(d @ v) / float(v @ v)
        ok = T >= 0 and np.abs(T * v - d).max() <= 1e-12 * scale
        ok = ok and (free or np.abs(rel[:3, :3] - np.eye(3)).max() <= 1e-12)
        candidates = [T] if ok else []
    else:
        axis = w / rate
        centre = np.cross(w, v) / rate**2
        # the body point on the axis stays put; angles from the goal's rotation (or, with a
        # free orientation, from where the body origin lands on its circle)
        R = rel[:3, :3]
        if free:
            a = -centre - axis * (axis @ -centre)
            b = (d - centre) - axis * (axis @ (d - centre))
            ang = math.atan2(float(axis @ np.cross(a, b)), float(a @ b))
        else:
            ang = math.atan2(
                float(axis @ np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
                / 2.0,
                (float(np.trace(R)) - 1.0) / 2.0,
            )
        ang %= 2 * math.pi
        T = ang / rate
        q = Path(system, np.eye(4), [(u, T)] if T > 0 else []).end()
        err = np.abs(q[:3, 3] - d).max() / scale
        if not free:
            err = max(err, float(np.abs(q[:3, :3] - R).max()))
        candidates = [T] if err <= 1e-10 else []
    if not candidates:
        raise UnreachableGoalError(
            f"system {system.name!r} has the single control {u.name!r}; the goal is not on "
            "its orbit from the start"
        )
    T = candidates[0]
    segs = [(u, T)] if T > 0 else []
    path = Path(system, start, segs, meta={"method": "rotation" if rate else "lp",
                                           "family": "single-control"})  # fmt: skip
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)
