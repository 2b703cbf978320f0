"""Word lengths near a solved slice grid, polished from its nodes (``ContinuationOracle``)."""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ..controls import System
from ..path import Path
from .polisher import _inverse_goals, _Polisher
from .solved import Solved

Array = NDArray[np.float64]


class ContinuationOracle:
    """Word lengths near a solved slice grid, for locating its switching curves (internal).

    Implements the oracle interface of :class:`~ksynth.synthesis.oracle.ClosedForm`
    (``words``, ``lengths``, ``lengths_segments``, ``slots``, ``same_path``, ``path``) for a
    system without a closed form: at a start ``p`` the words solved at the grid nodes
    around ``p`` (3 × 3) are polished to ``p`` from those nodes' solutions and checked
    against the maximum condition; words that do not certify, or were not solved nearby,
    have length ``inf``.
    """

    def __init__(self, system: System, theta: float, x: Array, y: Array, solved: Solved):
        from ..path import format_word

        self.system = system
        self.theta = theta
        self.x, self.y = x, y
        self.solved = solved
        self.table = solved.words
        self.words = tuple(
            format_word(system, [system.names[u] for u in w]) or "∅" for w in self.table
        )
        self.kmax = solved.dur.shape[-1]
        self.polisher = _Polisher(system, self.kmax)
        self.dx = x[1] - x[0]
        self.dy = y[1] - y[0]

    def _near(self, starts: Array) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """The nearest node of each start; -1 for non-finite starts (nothing is solved)."""
        fin = np.all(np.isfinite(starts[:, :2]), axis=1)
        sx = np.where(fin, starts[:, 0], self.x[0])
        sy = np.where(fin, starts[:, 1], self.y[0])
        i = np.clip(np.rint((sx - self.x[0]) / self.dx), 0, len(self.x) - 1).astype(np.intp)
        j = np.clip(np.rint((sy - self.y[0]) / self.dy), 0, len(self.y) - 1).astype(np.intp)
        return np.where(fin, j, -10), i

    @cached_property
    def _window(self) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """The words solved around each node and the node each is continued from.

        ``wid[f, e]`` and ``src[f, e]`` (``(ny * nx, 9)``, -1 padded) for flat node ``f``:
        the distinct words of the 3 × 3 window of nodes around it, each with the first node
        of the window (order: centre row, below, above; in each, centre, left, right) that
        holds it.
        """
        word = self.solved.word
        ny, nx = word.shape
        wid = np.full((ny, nx, 9), -1, dtype=np.intp)
        src = np.full((ny, nx, 9), -1, dtype=np.intp)
        pad = np.pad(word, 1, constant_values=-1)
        flat = np.pad(np.arange(ny * nx).reshape(ny, nx), 1, constant_values=-1)
        e = 0
        for dj in (0, -1, 1):
            for di in (0, -1, 1):
                w = pad[1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx]
                f = flat[1 + dj : 1 + dj + ny, 1 + di : 1 + di + nx]
                new = w >= 0
                for k in range(e):  # keep the first holder of each word
                    new &= wid[:, :, k] != w
                wid[:, :, e] = np.where(new, w, -1)
                src[:, :, e] = np.where(new, f, -1)
                e += 1
        return wid.reshape(ny * nx, 9), src.reshape(ny * nx, 9)

    @cached_property
    def _letters(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Each word's control indices ``(W, kmax)`` (0 padded) and segment count ``(W,)``."""
        wa = np.zeros((max(1, len(self.table)), self.kmax), dtype=np.int64)
        nseg = np.zeros(max(1, len(self.table)), dtype=np.int64)
        for k, w in enumerate(self.table):
            wa[k, : len(w)] = w
            nseg[k] = len(w)
        return wa, nseg

    def lengths_segments(
        self,
        starts: Array,
        words: NDArray[np.bool_] | None = None,
        certified: NDArray[np.bool_] | None = None,
    ) -> tuple[Array, Array]:
        """Lengths ``(..., W)`` and segment durations ``(..., W, kmax)`` of the words at
        ``starts (..., 3)``.

        ``words (..., W)``, if given, restricts each start to the words it marks: the others
        are not polished and get ``inf``. A word's polished solution does not depend on which
        other words are polished with it, so the marked words' results are those of the
        full evaluation. ``certified (..., W)`` marks words the caller takes as meeting the
        maximum condition wherever Newton converges (known to certify on both sides of the
        start): their exact certificate (one or two segments) is skipped.
        """
        s = np.asarray(starts, dtype=float)
        lead = s.shape[:-1]
        s = s.reshape(-1, 3)
        n, w = len(s), len(self.table)
        lens = np.full((n, w), np.inf)
        segs = np.zeros((n, w, self.kmax))
        if n == 0 or w == 0:
            return lens.reshape((*lead, w)), segs.reshape((*lead, w, self.kmax))
        jn, inn = self._near(s)
        nx = self.solved.word.shape[1]
        wid, src = self._window
        live = jn >= 0
        node = np.where(live, jn * nx + inn, 0)
        cw = np.where(live[:, None], wid[node], -1)  # (n, 9)
        cs = src[node]
        if words is not None:
            want = np.asarray(words, dtype=bool).reshape(n, w)
            cw = np.where((cw >= 0) & want[np.arange(n)[:, None], np.maximum(cw, 0)], cw, -1)
        rows, e = np.nonzero(cw >= 0)
        trust = None
        if not len(rows):
            return lens.reshape((*lead, w)), segs.reshape((*lead, w, self.kmax))
        cwid = cw[rows, e]
        cnode = cs[rows, e]
        if certified is not None:
            trust = np.asarray(certified, dtype=bool).reshape(n, w)[rows, cwid]
        goals = _inverse_goals(s[rows, 0], s[rows, 1], self.theta)
        letters, nseg = self._letters
        sol = self.solved
        d, _, ok = self.polisher.run_arrays(
            letters[cwid], nseg[cwid], sol.dur.reshape(-1, self.kmax)[cnode],
            sol.mu.reshape(-1, 3)[cnode], goals, trust,
        )  # fmt: skip
        q = np.flatnonzero(ok)
        r, k = rows[q], cwid[q]
        used = np.arange(self.kmax)[None, :] < nseg[k][:, None]
        dq = np.where(used, d[q], 0.0)
        # by segment count, so each length is the sum of exactly its word's segments
        nk = nseg[k]
        for c in np.unique(nk).tolist():
            g = nk == c
            lens[r[g], k[g]] = dq[g, :c].sum(axis=1)
        segs[r, k] = dq
        return lens.reshape((*lead, w)), segs.reshape((*lead, w, self.kmax))

    def lengths(self, starts: Array) -> Array:
        return self.lengths_segments(starts)[0]

    def slots(self, word: NDArray[np.intp], segments: Array) -> tuple[NDArray[np.intp], Array]:
        k = segments.shape[-1]
        table = np.full((len(self.table), k), -1, dtype=np.intp)
        for wid, w in enumerate(self.table):
            table[wid, : len(w)] = w
        idx = table[word]
        idx = np.where(segments > 0, idx, -1)
        return idx, np.where(idx >= 0, segments, 0.0)

    def same_path(
        self, wa: NDArray[np.intp], sa: Array, wb: NDArray[np.intp], sb: Array
    ) -> NDArray[np.bool_]:
        from .oracle import same_paths

        return same_paths(self.slots, wa, sa, wb, sb)

    def slot_count(self, word: NDArray[np.intp]) -> NDArray[np.intp]:
        """Segments of each word ``word (n,)``."""
        return np.array([len(self.table[int(w)]) for w in word], dtype=np.intp)

    def segment_root(
        self, word: NDArray[np.intp], segments: Array, length: Array, slot: NDArray[np.intp]
    ) -> Array:
        """The duration of slot ``slot`` where the word is solved there, else -1."""
        s = segments[np.arange(len(word)), slot]
        return np.where(np.isfinite(length), s, -1.0)

    def path(self, start: Array, word: int, segments: Array) -> Path:
        w = self.table[word]
        return Path(
            self.system,
            start,
            [
                (self.system.controls[u], float(t))
                for u, t in zip(w, segments, strict=False)
                if t > 0
            ],
        )
