"""Chattering in the spatial search: a relaxed path shorter than every path found."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _kernels
from .controls import System
from .errors import (
    NoMinimizerError,
)
from .path import Path
from .spatial_system import kernel_arrays, relaxed_pairs, relaxed_system

Array = NDArray[np.float64]


def _relaxed_seeds(
    system: System,
    relaxed: System,
    lens: Array,
    ns: Array,
    words: Array,
    durs: Array,
    source: System | None = None,
) -> tuple[Any, Any, Any]:
    """Seed words of the relaxed system: each found word with every alternating run of a
    relaxed pair (two segments or more) replaced by that pair's relaxed rotation for the
    run's time; the same with runs of three or more only; and with those runs' first and
    last segments kept around the relaxed rotation. ``words`` index ``source`` (default
    ``system``; ``relaxed`` for words already partly relaxed)."""
    K = _kernels.load("spatial")
    src = system if source is None else source
    pairs = {frozenset(p): f"{p[0]}+{p[1]}" for p in relaxed_pairs(system)}
    out: list[tuple[list[int], list[float]]] = []
    for c in range(len(lens)):
        if not np.isfinite(lens[c]):
            break
        names = [src.names[int(words[c, j])] for j in range(int(ns[c]))]
        dur = [float(durs[c, j]) for j in range(int(ns[c]))]
        for least, ends in ((2, False), (3, False), (3, True)):
            w: list[int] = []
            t: list[float] = []
            i = 0
            while i < len(names):
                pair = frozenset(names[i : i + 2]) if i + 1 < len(names) else None
                if pair in pairs:
                    # extend while the word keeps alternating the pair
                    j = i + 2
                    while j < len(names) and names[j] == names[j - 2]:
                        j += 1
                    if j - i >= least:
                        if ends:  # keep the run's first and last segments
                            w += [relaxed.index(names[i]), relaxed.index(pairs[pair]),
                                  relaxed.index(names[j - 1])]  # fmt: skip
                            t += [dur[i], sum(dur[i + 1 : j - 1]), dur[j - 1]]
                        else:
                            w.append(relaxed.index(pairs[pair]))
                            t.append(sum(dur[i:j]))
                        i = j
                        continue
                w.append(relaxed.index(names[i]))
                t.append(dur[i])
                i += 1
            if len(w) <= K.MAXN:
                out.append((w, t))
    n = np.array([len(w) for w, _ in out], np.int64)
    W = np.zeros((len(out), K.MAXN), np.int64)
    T = np.zeros((len(out), K.MAXN))
    for k, (w, t) in enumerate(out):
        W[k, : len(w)] = w
        T[k, : len(t)] = t
    return n, W, T


def _chatters(names: list[str], pairs: list[tuple[str, str]]) -> bool:
    """Whether the word alternates one relaxed pair five segments in a row."""
    pairset = {frozenset(p) for p in pairs}
    run = 1
    for k in range(1, len(names)):
        if k >= 2 and names[k] == names[k - 2] and frozenset(names[k - 1 : k + 1]) in pairset:
            run += 1
            if run >= 4:
                return True
        elif frozenset(names[k - 1 : k + 1]) in pairset:
            run = 2
        else:
            run = 1
    return False


def _relaxed_check(
    system: System,
    st: Array,
    R0: Array,
    p0: Array,
    ell: float,
    free: bool,
    lens: Array,
    ns: Array,
    words: Array,
    durs: Array,
    best: float,
    opts: Mapping[str, Any],
    tol: float,
    dof: int,
) -> None:
    """Raise :class:`NoMinimizerError` where a path of the relaxed system (seeded by the
    found words with their chattering runs relaxed, and all its words of up to 3 segments)
    is shorter than every path found: the time is then an infimum approached only by
    chattering."""
    relaxed = relaxed_system(system)
    K = _kernels.load("spatial")
    V, W, rate, ax, cen, opp = kernel_arrays(relaxed, ell)
    runs = []
    src, found = system, (lens, ns, words, durs)
    for _round in range(3):  # relax the runs the last round left chattering
        sn, sw, stt = _relaxed_seeds(system, relaxed, *found, source=src)
        if not len(sn):
            break
        r = K.refine(R0, p0, V, W, rate, ax, cen, free, sn, sw, stt)
        runs.append(r)
        src, found = relaxed, r[:4]
    runs.append(
        K.search(R0, p0, V, W, rate, ax, cen, opp, free, np.int64(3), np.int64(opts["starts"]),
                 np.int64(dof), float(2 * math.pi / float(rate.max())), np.uint64(opts["seed"]),
                 np.int64(0), np.int64(0))
    )  # fmt: skip
    m = len(system.controls)
    cands = []
    for r_len, r_n, r_w, r_t, _mu, _counts in runs:
        for c in range(len(r_len)):
            if not np.isfinite(r_len[c]):
                break
            n = int(r_n[c])
            if any(int(r_w[c, j]) >= m and r_t[c, j] > 1e-9 for j in range(n)):
                cands.append((float(r_len[c]), [(relaxed.controls[int(r_w[c, j])], float(r_t[c, j])) for j in range(n)]))  # fmt: skip
    if not cands:
        return
    T_rel, segs = min(cands, key=lambda x: x[0])
    if T_rel >= best * (1 - 1e-9) - 1e-12:
        return
    path = Path(relaxed, st, segs, meta={"method": "pmp", "family": "relaxed"})
    cert = path.certificate(tol)
    names = ", ".join(c.name for c in relaxed.controls[m:])
    err = NoMinimizerError(
        f"no shortest path of {system.name!r} found to this goal: the relaxed path "
        f"{path.word} of time {T_rel:.12g} (certificate {'ok' if cert.ok else 'not ok'}) "
        f"is shorter than every path found ({best:.12g}), and paths of the system approach "
        f"it arbitrarily closely by chattering (it turns about points where two rotation "
        f"axes meet: {names}). The shortest time is at most {T_rel:.12g}, an infimum no "
        "path attains if the relaxed path is optimal (references §2.6)"
    )
    err.infimum = T_rel  # type: ignore[attr-defined]
    err.certified = bool(cert.ok)  # type: ignore[attr-defined]
    err.relaxed_path = path  # type: ignore[attr-defined]
    err.best_path_length = best  # type: ignore[attr-defined]
    raise err
