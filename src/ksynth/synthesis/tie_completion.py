"""Every node's tie set completed from the words around it and their mirror images."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..controls import System
from ..tolerances import MAP_TIE_TOL
from .polisher import _Polisher, _reduce
from .solved import ContinuationStats

Array = NDArray[np.float64]


#: Nodes on each side of a node whose words it compares when completing its tie set.
TIE_WINDOW = 2


def mirror_permutation(system: System) -> NDArray[np.intp] | None:
    """The controls' permutation under the body-frame mirror ``y -> -y``, if it is one.

    The mirror maps a twist ``(v_x, v_y, ω)`` to ``(v_x, -v_y, -ω)``; when every image is
    a control of the set (to 1e-12 of the largest twist) the system is mirror-symmetric
    and ``perm[u]`` is the image of control ``u``. ``None`` otherwise.
    """
    tw = system.twists
    if tw.shape[1] != 3:
        return None
    img = tw * np.array([1.0, -1.0, -1.0])
    tol = 1e-12 * max(1.0, float(np.abs(tw).max()))
    perm = np.empty(len(tw), dtype=np.intp)
    for u in range(len(tw)):
        hit = np.flatnonzero(np.abs(tw - img[u]).max(axis=1) <= tol)
        if not len(hit):
            return None
        perm[u] = hit[0]
    return perm


class _TieCompletion:
    """Complete every node's tie set from the words around it and their mirror images.

    Continuation records a tie only among the words a node happened to try, so a region
    where two words truly tie comes out striped, and a mirror-symmetric system's map
    breaks its own symmetry (issue found on the diff drive at θ = 0: 58 of 3 721 nodes).
    Each solved node therefore polishes every word held within :data:`TIE_WINDOW` nodes of
    it, from that node's durations and multiplier, and, where the slice is its own mirror
    image (a mirror-symmetric system, heading 0 or π, a grid symmetric in y), the mirror
    images of the words around its mirror node (durations kept, ``(k1, k2, c) -> (k1, -k2,
    -c)``, :func:`mirror_permutation`). A certified candidate of the node's length (map
    tie rule) joins its tie set; a strictly shorter one replaces the node's word.
    """

    def __init__(
        self, system: System, theta: float, x: Array, y: Array, goals: Array, polisher: _Polisher
    ):
        self.goals = goals
        self.polisher = polisher
        self.perm: NDArray[np.intp] | None = None
        perm = mirror_permutation(system)
        heading = abs(math.remainder(theta, math.pi))  # 0 for θ ∈ {0, π}
        span = 1.0 + float(np.abs(y).max())
        if (
            perm is not None
            and heading <= 1e-12
            and np.allclose(y, -y[::-1], rtol=0, atol=1e-12 * span)
        ):
            self.perm = perm
        self.dirty: NDArray[np.bool_] | None = None  # None: every node

    def run(
        self,
        words: list[tuple[int, ...]],
        word: NDArray[np.intp],
        dur: Array,
        mu: Array,
        length: Array,
        ties: list[list[set[int]]],
        tie_seed: dict[tuple[int, int, int], tuple[Array, Array]],
        word_id: Callable[[tuple[int, ...]], int],
        set_node: Callable[[int, int, tuple[int, ...], Array, Array, set[int]], None],
        stats: ContinuationStats,
    ) -> bool:
        """One pass over the slice; True when a tie was added or a node's word replaced.

        ``tie_seed[(j, i, w)]`` holds the durations and multiplier of tied word ``w`` at
        node ``(j, i)`` where it is not the representative (filled here as ties are found).
        The first pass visits every node, later ones only the nodes whose window (or whose
        mirror node's window) holds a node changed by the previous pass. Word sets are
        bitsets (Python ints) over the word indices.
        """
        ny, nx = word.shape
        r = TIE_WINDOW
        held = [[0] * nx for _ in range(ny)]
        for j, i in np.argwhere(word >= 0).tolist():
            bits = 1 << int(word[j, i])
            for w in ties[j][i]:
                bits |= 1 << w
            held[j][i] = bits
        rows = [[0] * nx for _ in range(ny)]  # window OR, separable: along x, then y
        for j in range(ny):
            hj, rj = held[j], rows[j]
            for i in range(nx):
                acc = 0
                for ii in range(max(0, i - r), min(nx, i + r + 1)):
                    acc |= hj[ii]
                rj[i] = acc
        win = [[0] * nx for _ in range(ny)]
        for j in range(ny):
            for i in range(nx):
                acc = 0
                for jj in range(max(0, j - r), min(ny, j + r + 1)):
                    acc |= rows[jj][i]
                win[j][i] = acc
        mirror: dict[int, tuple[int, ...]] = {}
        if self.perm is not None:
            perm = self.perm.tolist()
            mirror = {w: tuple(perm[u] for u in words[w]) for w in range(len(words))}
        ids = {w: k for k, w in enumerate(words)}
        flip = np.array([1.0, -1.0, -1.0])
        owner: list[tuple[int, int]] = []
        cw: list[tuple[int, ...]] = []
        cd: list[Array] = []
        cm: list[Array] = []

        def source(j: int, i: int, w: int) -> tuple[Array, Array] | None:
            """Durations and multiplier of word ``w`` at the nearest holder around (j, i)."""
            for jj in range(max(0, j - r), min(ny, j + r + 1)):
                for ii in range(max(0, i - r), min(nx, i + r + 1)):
                    if not (held[jj][ii] >> w) & 1:
                        continue
                    if int(word[jj, ii]) == w:
                        return dur[jj, ii], mu[jj, ii]
                    got = tie_seed.get((jj, ii, w))
                    if got is not None:
                        return got
            return None

        todo = np.argwhere((word >= 0) & self.dirty if self.dirty is not None else word >= 0)
        for j, i in todo.tolist():
            have = held[j][i]
            new = win[j][i] & ~have
            while new:
                w = (new & -new).bit_length() - 1
                new &= new - 1
                seed = source(j, i, w)
                if seed is not None:
                    owner.append((j, i))
                    cw.append(words[w])
                    cd.append(seed[0])
                    cm.append(seed[1])
            if mirror:
                jm = ny - 1 - j
                other = win[jm][i]
                tried = win[j][i] | have
                while other:
                    w = (other & -other).bit_length() - 1
                    other &= other - 1
                    image = mirror[w]
                    k = ids.get(image)
                    if k is not None and (tried >> k) & 1:
                        continue
                    seed = source(jm, i, w)
                    if seed is not None:
                        owner.append((j, i))
                        cw.append(image)
                        cd.append(seed[0])
                        cm.append(seed[1] * flip)
        stats.tie_candidates += len(owner)
        changed = np.zeros((ny, nx), dtype=bool)
        if owner:
            goals = self.goals[tuple(np.array(owner).T)]
            d, m, ok = self.polisher.run(cw, np.array(cd), np.array(cm), goals)
            stats.newton_solves += len(owner)
            for q in np.flatnonzero(ok).tolist():
                j, i = owner[q]
                wr, dr = _reduce(cw[q], d[q, : len(cw[q])])
                t = float(dr.sum())
                ref = float(length[j, i])
                if abs(t - ref) <= MAP_TIE_TOL * (1.0 + ref):
                    wid = word_id(wr)
                    if wid not in ties[j][i] and wid != int(word[j, i]):
                        ties[j][i].add(wid)
                        padded = np.zeros(dur.shape[2])
                        padded[: len(dr)] = dr
                        tie_seed[(j, i, wid)] = (padded, m[q].copy())
                        stats.ties_added += 1
                        changed[j, i] = True
                elif t < ref:
                    set_node(j, i, wr, dr, m[q], set())
                    changed[j, i] = True
        grow = changed.copy()  # the nodes whose window holds a changed node
        for _ in range(r):
            g = grow.copy()
            g[1:] |= grow[:-1]
            g[:-1] |= grow[1:]
            g[:, 1:] |= grow[:, :-1]
            g[:, :-1] |= grow[:, 1:]
            grow = g
        if mirror:
            grow |= grow[::-1]
        self.dirty = grow
        return bool(changed.any())
