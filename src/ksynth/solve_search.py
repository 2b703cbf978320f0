"""The compiled generic search run per time bound; its candidates polished and certified."""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._kernels import load
from .controls import System
from .path import Path
from .solve_compile import _body, _compile_rest, _start_parallel_compile
from .solve_finish import _cert_summary
from .solve_norm import _Norm, _normalise_system

Array = NDArray[np.float64]


def _path_from(
    system: System, st: Array, word: Sequence[int], durs: Sequence[float], meta: dict[str, Any]
) -> Path:
    segs = [(system.controls[int(u)], float(d)) for u, d in zip(word, durs, strict=True) if d > 0]
    return Path(system, st, segs, meta=meta)


_STORES = threading.local()


def _fresh_store(K: Any) -> Any:
    """The candidate store for one search run, reused per thread with its counters zeroed.

    A store is about 0.6 MB (``MAXC`` slots of ``MAXN`` segments); allocating it on every
    run costs a fresh mapping and its page faults. Reuse is exact: the kernels write every
    slot they use (word, durations, length, multiplier, family) before any read, and every
    reader stops at the number of candidates of the current run. One per thread, because
    searches may run in threads.
    """
    store = getattr(_STORES, "store", None)
    if store is None or getattr(_STORES, "kernels", None) is not K:
        store = K.new_store()
        _STORES.store, _STORES.kernels = store, K
    else:
        store.counters[:] = 0
    return store


def _search(
    system: System, st: Array, g: Array, bound: float | None, opts: dict[str, Any]
) -> tuple[float, Path] | None:
    """Run the compiled search; return the shortest certified candidate (user units)."""
    K = load("search.driver")

    nm = _normalise_system(system)
    gx, gy = g[0] / nm.lscale, g[1] / nm.lscale
    gth = float(g[2])
    lb = max(math.hypot(gx, gy), abs(gth))
    if bound is not None:
        Tub = bound / nm.tscale
        tries = 1
    else:
        Tub = 2.0 * lb + 4.0 * math.pi + 2.0
        tries = 8
    tol = float(opts["certify_tol"])
    body = _body(K, nm)
    child = _start_parallel_compile(K)  # a cold cache: compile on both cores
    wait = None if child is None else (lambda: _compile_rest(K, body, child))
    for _attempt in range(tries):
        store = _fresh_store(K)
        counters = store.counters
        ncand, _Tfin = K.search(
            body, gx, gy, gth, Tub, float(opts["dpsi"]), int(opts["maxdepth"]),
            int(opts["max_events"]), int(opts["max_revolutions"]), int(opts["max_segments"]),
            store, wait,
        )  # fmt: skip
        wait = None
        if ncand:
            got = _pick(system, nm, st, g, body, store, int(ncand), tol, K)
            if got is not None:
                path = got
                info = path._meta
                info.update(
                    {
                        "time_bound": float(Tub * nm.tscale),
                        "dpsi": float(opts["dpsi"]),
                        "maxdepth": int(opts["maxdepth"]),
                        "max_segments": int(min(opts["max_segments"], K.MAXSEG)),
                        "max_events": int(opts["max_events"]),
                        "max_revolutions": int(opts["max_revolutions"]),
                        "arcs": int(counters[4]),
                        "extremals": int(counters[0]),
                        "bisection_steps": int(counters[1]),
                        "candidates": int(counters[2]),
                        "singular_runs": int(counters[3]),
                    }
                )
                return path.length, path
        if bound is not None:
            break
        Tub *= 2.0
    return None


_FAMILY = ("regular", "singular", "whirl")


def _pick(
    system: System, nm: _Norm, st: Array, g: Array, body: Any, store: Any, ncand: int,
    tol: float, K: Any,
) -> Path | None:  # fmt: skip
    """Polish, check and certify candidates in order of length; the first that passes."""
    cw, cd, cn, cT, cfam = store.cw, store.cd, store.cn, store.cT, store.cfam
    gx, gy, gth = g[0] / nm.lscale, g[1] / nm.lscale, float(g[2])
    # the Lagrange rows of a segment far from the start carry ω (k × p) with |p| large:
    # their rounding, amplified by the least-squares fit of the multiplier, grows with
    # the query's extent (1e-8 at 1e6 units), so the tolerances scale beyond 1e4 units
    reach = math.hypot(gx, gy) + float(np.min(cT[:ncand]))
    grow = max(1.0, 1e-4 * reach)
    tol = tol * grow
    ok = np.zeros(ncand, np.bool_)
    res = np.full(ncand, np.inf)
    marg = np.full(ncand, np.inf)
    done = np.zeros(ncand, np.bool_)
    rel = 1e-6
    while True:
        K.finish(body, gx, gy, gth, store, ncand, rel, ok, res, marg)
        order = np.argsort(cT[:ncand])
        tried_any = False
        for q in order:
            if done[q]:
                continue
            if not ok[q] and not np.isfinite(res[q]):
                continue
            done[q] = True
            tried_any = True
            if not ok[q] or marg[q] > 1e-7 * grow:
                continue
            n = int(cn[q])
            word = cw[q, :n].tolist()
            ts = nm.tscale
            durs = [d * ts for d in cd[q, :n].tolist()]
            meta = {"method": "pmp", "family": _FAMILY[int(cfam[q])], "n_candidates": ncand}
            ctrls = [system.controls[u] for u in word]
            if all(0.0 <= d < math.inf for d in durs):
                # the kernel's controls and finite durations >= 0, the checked start
                path = Path._trusted(system, st, ctrls, durs, meta)
            else:  # never seen; Path's own checks name the bad duration
                path = Path(system, st, list(zip(ctrls, durs, strict=True)), meta=meta)
            cert = path.certificate(tol)
            if not cert.ok:
                continue
            path._meta["certificate"] = _cert_summary(cert)
            path._meta["certify_tol"] = tol
            return path
        if not tried_any:
            # widen: polish the next band of candidates
            if rel >= 1e3:
                return None
            rel *= 100.0
            continue
        if rel >= 1e3:
            return None
        rel *= 100.0
