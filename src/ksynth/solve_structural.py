"""The exact structural cases: translations only, and rotations about a single centre."""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from .controls import System
from .errors import UnreachableGoalError
from .geometry import se2
from .path import Path
from .solve_finish import _finish

Array = NDArray[np.float64]


_TWO_PI = 2.0 * math.pi


def _translations_only(
    system: System, st: Array, gl: Array, g: Array, t0: float, tol: float
) -> Path:
    """Translations only: heading fixed; the LP ``min Σ t`` s.t. ``Σ t_i v_i = Δp`` (§4.5)."""
    if abs(float(se2.wrap(g[2]))) > 1e-12:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations, so the heading cannot change; "
            f"start heading {st[2]:g} and goal heading {gl[2]:g} differ"
        )
    v = system.twists[:, :2]
    d = g[:2]
    best: tuple[float, list[tuple[int, float]]] | None = None
    scale = 1.0 + float(np.abs(d).max())
    for i in range(len(v)):
        cr = v[i, 0] * d[1] - v[i, 1] * d[0]
        dot = float(v[i] @ d)
        if abs(cr) <= 1e-12 * scale * np.hypot(*v[i]) and dot > 0:
            t = dot / float(v[i] @ v[i])
            if best is None or t < best[0]:
                best = (t, [(i, t)])
        for j in range(i + 1, len(v)):
            M = np.array([[v[i, 0], v[j, 0]], [v[i, 1], v[j, 1]]])
            det = float(np.linalg.det(M))
            if abs(det) <= 1e-14:
                continue
            ti, tj = np.linalg.solve(M, d)
            if ti >= -1e-14 and tj >= -1e-14:
                T = max(ti, 0.0) + max(tj, 0.0)
                if best is None or T < best[0]:
                    best = (T, [(i, max(ti, 0.0)), (j, max(tj, 0.0))])
    if best is None:
        raise UnreachableGoalError(
            f"system {system.name!r} has only translations and the displacement "
            f"{d.tolist()} (start frame) is outside the cone of their velocities"
        )
    segs = [(system.controls[i], t) for i, t in best[1] if t > 0]
    path = Path(system, st, segs, meta={"method": "lp", "family": "translations"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)


def _single_centre(
    system: System, st: Array, gl: Array, g: Array, centre: Array, t0: float, tol: float
) -> Path:
    """Rotations about one body point: that point never moves; the goal must share it."""
    c, s = math.cos(g[2]), math.sin(g[2])
    moved = g[:2] + np.array([c * centre[0] - s * centre[1], s * centre[0] + c * centre[1]])
    if np.abs(moved - centre).max() > 1e-10 * (1.0 + float(np.abs(centre).max())):
        raise UnreachableGoalError(
            f"every control of {system.name!r} rotates about the body point "
            f"{centre.tolist()}, which therefore never moves; the goal {gl.tolist()} puts "
            "it elsewhere (the goal is off the rotation circle)"
        )
    best: tuple[float, int] | None = None
    for i, u in enumerate(system.controls):
        w = u.twist[2]
        ang = (math.copysign(1.0, w) * float(g[2])) % _TWO_PI
        if ang > _TWO_PI - 1e-13:
            ang = 0.0
        T = ang / abs(w)
        if best is None or T < best[0]:
            best = (T, i)
    assert best is not None
    segs = [(system.controls[best[1]], best[0])] if best[0] > 0 else []
    path = Path(system, st, segs, meta={"method": "rotation", "family": "single-centre"})
    path._meta["seconds"] = time.perf_counter() - t0
    return _finish(path, tol)
