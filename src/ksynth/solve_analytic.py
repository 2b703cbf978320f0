"""Closed-form answers: a Dubins or Reeds–Shepp query mapped to the user's controls."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .controls import Control, System
from .geometry import se2
from .path import Path
from .solve_detect import ClosedForm
from .solve_finish import _finish
from .solve_options import DEFAULTS

Array = NDArray[np.float64]


def _cf_module(kind: str) -> Any:
    import importlib

    try:
        return importlib.import_module(f"ksynth.{kind}")
    except ImportError:  # pragma: no cover - a closed form not installed: use the search
        return None


def _map_closed_form(
    system: System, cf: ClosedForm, start: Array, canon: Path, meta: dict[str, Any]
) -> Path:
    segs: list[tuple[Control, float]] = []
    for c, t in canon.segments:
        segs.append((system.controls[cf.index[c.name]], float(t) / cf.speed))
    return Path(system, start, segs, meta=meta)


def _analytic_path(
    system: System, cf: ClosedForm, res: Any, i: int | tuple[int, ...], start: Array
) -> Path:
    """Query ``i`` of a closed-form batch ``res`` as a path of ``system``.

    An untied word is the closed form's optimum (Dubins 1957, Reeds & Shepp 1990): its
    certificate is computed on demand (:meth:`Path.certificate`), which keeps a single
    query near the closed form's own latency. Where words tie, the shortest one whose
    certificate holds is returned (at extreme ratios of query to radius a tied word can
    be the same length to rounding without being an extremal).
    """
    meta = {
        "method": "analytic",
        "closed_form": cf.kind,
        "radius": cf.radius,
        "speed": cf.speed,
        "word": res.word_names[int(res.word[i])],
    }
    path = _map_closed_form(system, cf, start, res.path(i), meta)
    if int(res.ties[i].sum()) <= 1:
        return path
    tol = DEFAULTS["certify_tol"]
    if _finish(path, tol).certificate(tol).ok:
        return path
    for canon in res.tied_paths(i)[1:]:
        alt = _map_closed_form(system, cf, start, canon, {**meta, "word": canon.meta["word"]})
        if _finish(alt, tol).certificate(tol).ok:
            return alt
    return path  # none certifies (beyond what double precision resolves): the shortest


def _analytic(system: System, cf: ClosedForm, st: Array, gl: Array, t0: float) -> Path | None:
    mod = _cf_module(cf.kind)
    if mod is None:
        return None
    a, b = _to_frame(st, cf.frame), _to_frame(gl, cf.frame)
    canon = mod.shortest_path(a, b, cf.radius)  # the single-query fast path
    if canon.meta["tied"] > 1:  # ties: the shortest tied word that certifies
        path = _analytic_path(system, cf, mod.shortest(a, b, cf.radius), (), st)
    else:
        meta = {
            "method": "analytic",
            "closed_form": cf.kind,
            "radius": cf.radius,
            "speed": cf.speed,
            "word": canon.meta["word"],
        }
        controls = [system.controls[cf.index[c.name]] for c in canon.controls]
        durations = [t / cf.speed for t in canon.durations.tolist()]
        path = Path._trusted(system, st, controls, durations, meta)
    path._meta["seconds"] = time.perf_counter() - t0
    return path


def _to_frame(q: Array, h: Array) -> tuple[float, float, float]:
    """``q ∘ h`` for one pose (the closed form's reference frame), in plain floats."""
    x, y, th = q.tolist()
    hx, hy, hb = h.tolist()
    c, s = math.cos(th), math.sin(th)
    return (x + c * hx - s * hy, y + s * hx + c * hy, th + hb)


def _analytic_batch(system: System, cf: ClosedForm, st: Array, gl: Array) -> list[Path] | None:
    mod = _cf_module(cf.kind)
    if mod is None:
        return None
    h = cf.frame
    res = mod.shortest(se2.compose(st, h), se2.compose(gl, h), cf.radius)
    return [_analytic_path(system, cf, res, i, st[i]) for i in range(len(gl))]
