"""Words polished at a slice's goals: batched Newton and certificate, goals, tidied words."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import System
from ..errors import KsynthError
from ..path import Path
from ..path_words import merge_segments
from ..tolerances import LAGRANGE_TOL, MARGIN_TOL, RESIDUAL_TOL, VANISHED

Array = NDArray[np.float64]


def _inverse_goals(x: Array, y: Array, theta: float) -> Array:
    """Goals ``q⁻¹`` for starts ``q = (x, y, θ)`` (start moved to the identity)."""
    c, s = math.cos(theta), math.sin(theta)
    gx = -(c * x + s * y)
    gy = -(-s * x + c * y)
    th = -theta
    th = math.pi - ((math.pi - th) % (2 * math.pi)) if not (-math.pi < th <= math.pi) else th
    return np.stack([gx, gy, np.full_like(gx, th)], axis=-1)


def _reduce(word: tuple[int, ...], dur: Array) -> tuple[tuple[int, ...], Array]:
    """Drop segments shorter than :data:`VANISHED` and merge equal neighbours
    (:func:`merge_segments`)."""
    ws, ds = merge_segments(word, dur.tolist(), VANISHED)
    return tuple(ws), np.array(ds)


#: Batches of fewer rows than this are polished on one thread (see :meth:`_Polisher.run_arrays`).
SERIAL_ROWS = 4096


#: Newton iterations per polish (the kernel also stops once the residual stagnates).
NEWTON_ITERATIONS = 40


class _Polisher:
    """Batched Newton + maximum-condition checks through the search kernels."""

    def __init__(self, system: System, kmax: int):
        tw = np.ascontiguousarray(system.twists)
        self.tw = tw
        self.rot = tw[:, 2] != 0
        ws = np.where(self.rot, tw[:, 2], 1.0)
        self.cb = np.stack(
            [np.where(self.rot, -tw[:, 1] / ws, 0.0), np.where(self.rot, tw[:, 0] / ws, 0.0)], -1
        )
        self.kmax = kmax
        self.system = system
        # verdicts of _certify_short by (word, durations' bytes)
        self._short: dict[tuple[tuple[int, ...], bytes], bool] = {}

    def run(
        self, words: list[tuple[int, ...]], dur: Array, mu: Array, goals: Array
    ) -> tuple[Array, Array, NDArray[np.bool_]]:
        """Polish each ``(word, dur, mu)`` towards its goal; return ``dur, mu, ok``."""
        p = len(words)
        wa = np.full((p, self.kmax), 0, dtype=np.int64)
        nseg = np.zeros(p, dtype=np.int64)
        for r, w in enumerate(words):
            wa[r, : len(w)] = w
            nseg[r] = len(w)
        return self.run_arrays(wa, nseg, dur, mu, goals)

    def run_arrays(
        self,
        wa: NDArray[np.int64],
        nseg: NDArray[np.int64],
        dur: Array,
        mu: Array,
        goals: Array,
        trust: NDArray[np.bool_] | None = None,
    ) -> tuple[Array, Array, NDArray[np.bool_]]:
        """:meth:`run` on words given as rows ``wa (p, kmax)`` of control indices (the first
        ``nseg (p,)`` of each row are the word's letters). Rows marked in ``trust (p,)``
        skip the exact certificate of one- and two-segment words (Newton's convergence
        and nonnegative durations still decide them)."""
        import numba  # loaded with the kernel (``import ksynth`` imports no numba)

        polish_batch = load("continuation").polish_batch

        p = len(nseg)
        d = np.ascontiguousarray(dur, dtype=np.float64).copy()
        m = np.ascontiguousarray(mu, dtype=np.float64).copy()
        g = np.ascontiguousarray(goals, dtype=np.float64)
        res = np.empty(p)
        margin = np.empty(p)
        lag = np.empty(p)
        # a small batch on one thread: waking the other threads of the parallel loop costs
        # more than its rows (about 16 ms a call when the cores are shared, measured);
        # every row is computed alike either way
        threads = numba.get_num_threads()
        if p < SERIAL_ROWS and threads > 1:
            numba.set_num_threads(1)
        try:
            polish_batch(self.tw, self.cb, self.rot, np.ascontiguousarray(wa, dtype=np.int64),
                         np.ascontiguousarray(nseg, dtype=np.int64), d, m, g, NEWTON_ITERATIONS, res,
                         margin, lag)  # fmt: skip
        finally:
            if numba.get_num_threads() != threads:
                numba.set_num_threads(threads)
        scale = 1.0 + np.abs(g[:, :2]).max(axis=1) if p else np.zeros(0)
        ok = (res <= RESIDUAL_TOL * scale) & np.all(d >= 0, axis=1)
        full = nseg >= 3
        ok &= ~full | ((margin <= MARGIN_TOL) & (lag <= LAGRANGE_TOL))
        # one or two segments: the multiplier is a family; certify exactly
        short = ok & ~full & (nseg > 0)
        if trust is not None:
            short &= ~trust
        for q in np.flatnonzero(short).tolist():
            k = int(nseg[q])
            ok[q] = self._certify_short(tuple(wa[q, :k].tolist()), d[q, :k], g[q])
        return d, m, ok

    def _certify_short(self, word: tuple[int, ...], dur: Array, goal: Array) -> bool:
        """The exact certificate of a one- or two-segment path (memoised: the same word and
        durations give the same path, so the same verdict)."""
        key = (word, dur.tobytes())
        got = self._short.get(key)
        if got is None:
            got = self._short[key] = self._certify_path(word, dur)
        return got

    def _certify_path(self, word: tuple[int, ...], dur: Array) -> bool:
        from ..pmp import certify

        path = Path(
            self.system,
            (0.0, 0.0, 0.0),
            [(self.system.controls[u], float(t)) for u, t in zip(word, dur, strict=True)],
        )
        try:
            return bool(certify(path, tol=MARGIN_TOL).ok)
        except KsynthError:  # pragma: no cover - defensive
            return False
