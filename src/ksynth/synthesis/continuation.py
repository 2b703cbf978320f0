"""Synthesis by continuation, for systems without a closed form (references §2.9, §7 item 25).

The seed paper's claim that nearby configurations of one region have similar multipliers,
made precise: fix a word and solve the square Lagrange system ``end(t) = goal``,
``A(t) μ = 1`` (references §3.2) by Newton's method from a neighbour's ``(t, μ)``; by the
implicit function theorem the solution moves continuously inside a region. Continuation
alone cannot see a region's boundary (a continued path can satisfy the PMP certificate
beyond it while being longer), so every node compares the words of all its neighbours and
keeps the shortest certified one.

Procedure on a slice (goal at the origin with heading 0, start heading θ fixed):

1. **Seeds**: the generic certified search (:func:`ksynth.solve.shortest_path`) on a
   coarse lattice of nodes, every ``stride`` nodes.
2. **Waves**: every unsolved node next to solved ones tries the words of its solved
   neighbours, each polished from that neighbour's ``(t, μ)`` and checked against the
   exact maximum condition; the shortest certified candidate wins. A node where no
   candidate certifies is solved by the full search (the *fallback*).
3. **Relaxation**: until nothing changes, every node tries the words of all four
   neighbours again, and switches to a strictly shorter certified candidate.
4. **Audit**: the full search on a random sample of nodes (``audit`` of them); any node
   where it finds a shorter path becomes a seed and steps 2–3 run again.

Completeness: regions that contain a seed or an audited node, or touch a region that
does, are found; a region smaller than the seed lattice and never sampled can be missed.
The numbers of seeds, fallbacks and audits are reported in ``ContinuationStats``.

Nodes without a shortest path: a node that no candidate solves is searched in full, and
the reason that search gives is kept per node (``Solved.status``, the codes of
:data:`ksynth.synthesis.map.STATUS`): the goal is unreachable
(:class:`~ksynth.errors.UnreachableGoalError`, infimum ``inf``), the shortest time is an
infimum no path attains (:class:`~ksynth.errors.NoMinimizerError`, chattering; its
infimum is kept), or the search found nothing within its bounds
(:class:`~ksynth.solve.SearchFailedError`, infimum unknown).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import System
from ..errors import KsynthError, NoMinimizerError, UnreachableGoalError
from ..path import Path
from ..tolerances import LAGRANGE_TOL, MAP_TIE_TOL, MARGIN_TOL, RESIDUAL_TOL, VANISHED

Array = NDArray[np.float64]

__all__ = ["ContinuationStats", "Solved", "continuation_labels"]


#: Node status codes (the order of :data:`ksynth.synthesis.map.STATUS`).
OK, UNREACHABLE, NO_MINIMIZER, NOT_FOUND = 0, 1, 2, 3


@dataclass
class ContinuationStats:
    """What the continuation did (also the limits of what it can vouch for)."""

    nodes: int = 0
    seeds: int = 0
    fallbacks: int = 0
    audited: int = 0
    audit_corrections: int = 0
    relaxation_passes: int = 0
    tie_candidates: int = 0
    ties_added: int = 0
    newton_solves: int = 0
    unsolved: int = 0


@dataclass
class Solved:
    """Per-node solutions of a slice (internal).

    ``word[j, i]`` indexes ``words`` (tuples of control indices), ``dur[j, i, :n]`` and
    ``mu[j, i]`` are the polished durations and multiplier (start-at-identity frame),
    ``length`` the time, ``ties`` the set of word indices tied at the node. ``status``
    (int8) is :data:`OK` where a node is solved, else why not (:data:`UNREACHABLE`,
    :data:`NO_MINIMIZER`, :data:`NOT_FOUND`); ``infimum`` the shortest time where known
    (``length`` where solved, ``inf`` where unreachable, the chattering infimum, NaN where
    the search failed).
    """

    words: list[tuple[int, ...]]
    word: NDArray[np.intp]
    dur: Array
    mu: Array
    length: Array
    ties: list[list[set[int]]]
    status: NDArray[np.int8]
    infimum: Array
    stats: ContinuationStats = field(default_factory=ContinuationStats)


def _inverse_goals(x: Array, y: Array, theta: float) -> Array:
    """Goals ``q⁻¹`` for starts ``q = (x, y, θ)`` (start moved to the identity)."""
    c, s = math.cos(theta), math.sin(theta)
    gx = -(c * x + s * y)
    gy = -(-s * x + c * y)
    th = -theta
    th = math.pi - ((math.pi - th) % (2 * math.pi)) if not (-math.pi < th <= math.pi) else th
    return np.stack([gx, gy, np.full_like(gx, th)], axis=-1)


def _reduce(word: tuple[int, ...], dur: Array) -> tuple[tuple[int, ...], Array]:
    """Drop segments shorter than :data:`VANISHED` and merge equal neighbours."""
    ws: list[int] = []
    ds: list[float] = []
    for u, t in zip(word, dur.tolist(), strict=False):
        if t <= VANISHED:
            continue
        if ws and ws[-1] == u:
            ds[-1] += t
        else:
            ws.append(u)
            ds.append(t)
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


def continuation_labels(
    system: System,
    theta: float,
    x: Array,
    y: Array,
    *,
    stride: int | None = None,
    audit: int = 64,
    seed: int = 0,
    progress: Callable[[float, str], None] | None = None,
    search_options: dict[str, object] | None = None,
) -> Solved:
    """Optimal words, lengths and multipliers on the slice grid by continuation.

    Parameters
    ----------
    system : System
    theta : float
        Start heading of the slice; the goal is ``(0, 0, 0)``.
    x, y : ndarray
        Node coordinates.
    stride : int, optional
        Seed lattice spacing in nodes (default: about 12 seeds per axis).
    audit : int
        Nodes checked by the full search after the continuation.
    seed : int
        Random seed of the audit sample.
    progress : callable, optional
        ``progress(fraction, message)``.
    search_options : dict, optional
        Options of :func:`ksynth.solve.shortest_path` for seeds, fallbacks and audits.

    Returns
    -------
    Solved
    """
    from ..solve import SearchFailedError, shortest_path

    report = progress or (lambda f, m: None)
    opts = dict(search_options or {})
    ny, nx = len(y), len(x)
    xx, yy = np.meshgrid(x, y)
    goals = _inverse_goals(xx, yy, theta)  # (ny, nx, 3): start at identity, goal q⁻¹
    stats = ContinuationStats(nodes=nx * ny)
    words: list[tuple[int, ...]] = []
    index: dict[tuple[int, ...], int] = {}
    kmax = 8
    word = np.full((ny, nx), -1, dtype=np.intp)
    dur = np.zeros((ny, nx, kmax))
    mu = np.full((ny, nx, 3), np.nan)
    length = np.full((ny, nx), np.inf)
    ties: list[list[set[int]]] = [[set() for _ in range(nx)] for _ in range(ny)]
    # why the full search found no shortest path at a node (-1: never searched there)
    why = np.full((ny, nx), -1, dtype=np.int8)
    infimum = np.full((ny, nx), np.nan)
    polisher = _Polisher(system, kmax)
    # durations and multiplier of each tied word that is not a node's representative
    tie_seed: dict[tuple[int, int, int], tuple[Array, Array]] = {}

    def word_id(w: tuple[int, ...]) -> int:
        if w not in index:
            index[w] = len(words)
            words.append(w)
        return index[w]

    def full_search(j: int, i: int) -> tuple[tuple[int, ...], Array, Array, float] | None:
        start = np.array([x[i], y[j], theta])
        try:
            p = shortest_path(system, start, (0.0, 0.0, 0.0), method="pmp", **opts)  # type: ignore[arg-type]
        except NoMinimizerError as exc:  # chattering: the infimum is known, not attained
            why[j, i] = NO_MINIMIZER
            infimum[j, i] = float(getattr(exc, "infimum", np.nan))
            return None
        except SearchFailedError:  # reachable in principle, nothing found within bounds
            why[j, i] = NOT_FOUND
            return None
        except UnreachableGoalError:
            why[j, i] = UNREACHABLE
            infimum[j, i] = np.inf
            return None
        except KsynthError:
            why[j, i] = NOT_FOUND
            return None
        w = tuple(system.index(c) for c in p.controls)
        wr, dr = _reduce(w, p.durations)
        if len(wr) > kmax:  # longer than a node can store
            why[j, i] = NOT_FOUND
            return None
        cert = p.certificate()
        # the multiplier in the start-at-identity frame: k rotated, c = λ3 at the start
        k = np.asarray(cert.k, dtype=float)
        c, s = math.cos(theta), math.sin(theta)
        k_id = np.array([c * k[0] + s * k[1], -s * k[0] + c * k[1]])
        lam3 = float(k[0] * start[1] - k[1] * start[0] + cert.c)
        return wr, dr, np.array([k_id[0], k_id[1], lam3]), float(dr.sum())

    def set_node(j: int, i: int, w: tuple[int, ...], d: Array, m: Array, tie: set[int]) -> None:
        wid = word_id(w)
        word[j, i] = wid
        dur[j, i] = 0.0
        dur[j, i, : len(w)] = d
        mu[j, i] = m
        length[j, i] = float(d.sum())
        ties[j][i] = tie | {wid}

    def unset_node(j: int, i: int) -> None:
        word[j, i] = -1
        dur[j, i] = 0.0
        mu[j, i] = np.nan
        length[j, i] = np.inf
        ties[j][i] = set()

    def seed_at(j: int, i: int) -> bool:
        got = full_search(j, i)
        if got is None:
            return False
        w, d, m, _ = got
        set_node(j, i, w, d, m, set())
        return True

    st = stride or max(2, round(max(nx, ny) / 12))
    for j in range(0, ny, st):
        for i in range(0, nx, st):
            stats.seeds += seed_at(j, i)
    report(0.2, "seeds")

    nbrs = ((0, -1), (0, 1), (-1, 0), (1, 0))

    def candidates(
        nodes: list[tuple[int, int]],
    ) -> tuple[list[tuple[int, int]], list[tuple[int, ...]], Array, Array, Array]:
        owner, cw, cd, cm, cg = [], [], [], [], []
        for j, i in nodes:
            seen: set[int] = set()
            for dj, di in nbrs:
                jj, ii = j + dj, i + di
                if 0 <= jj < ny and 0 <= ii < nx and word[jj, ii] >= 0 and word[jj, ii] not in seen:
                    wid = int(word[jj, ii])
                    seen.add(wid)
                    owner.append((j, i))
                    cw.append(words[wid])
                    cd.append(dur[jj, ii])
                    cm.append(mu[jj, ii])
                    cg.append(goals[j, i])
        if not owner:
            return [], [], np.zeros((0, kmax)), np.zeros((0, 3)), np.zeros((0, 3))
        return owner, cw, np.array(cd), np.array(cm), np.array(cg)

    def solve_nodes(
        nodes: list[tuple[int, int]],
        improve_only: bool,
        touched: list[tuple[int, int]] | None = None,
    ) -> int:
        """Solve ``nodes`` from their neighbours' words; the changed ones go to ``touched``."""
        owner, cw, cd, cm, cg = candidates(nodes)
        if not owner:
            return 0
        d, m, ok = polisher.run(cw, cd, cm, cg)
        stats.newton_solves += len(owner)
        best: dict[tuple[int, int], list[tuple[float, tuple[int, ...], Array, Array]]] = {}
        for r, node in enumerate(owner):
            if ok[r]:
                wr, dr = _reduce(cw[r], d[r, : len(cw[r])])
                best.setdefault(node, []).append((float(dr.sum()), wr, dr, m[r]))
        changed = 0
        for node in nodes:
            j, i = node
            cands = best.get(node)
            if not cands:
                if not improve_only and word[j, i] < 0:
                    stats.fallbacks += 1
                    got = full_search(j, i)
                    if got is not None:
                        set_node(j, i, got[0], got[1], got[2], set())
                        changed += 1
                        if touched is not None:
                            touched.append(node)
                continue
            cands.sort(key=lambda c: c[0])
            top = cands[0][0]
            tie = set()
            for c in cands:
                if c[0] <= top + MAP_TIE_TOL * (1 + top):
                    tie.add(word_id(c[1]))
                    padded = np.zeros(kmax)
                    padded[: len(c[2])] = c[2]
                    tie_seed[(j, i, word_id(c[1]))] = (padded, c[3])
            if improve_only and not top < length[j, i] - MAP_TIE_TOL * (1 + top):
                if word[j, i] >= 0 and abs(top - length[j, i]) <= MAP_TIE_TOL * (1 + top):
                    ties[j][i] |= tie
                continue
            set_node(j, i, cands[0][1], cands[0][2], cands[0][3], tie)
            changed += 1
            if touched is not None:
                touched.append(node)
        return changed

    def waves() -> None:
        while True:
            solved = word >= 0
            near = np.zeros_like(solved)
            near[:, 1:] |= solved[:, :-1]
            near[:, :-1] |= solved[:, 1:]
            near[1:, :] |= solved[:-1, :]
            near[:-1, :] |= solved[1:, :]
            front = list(zip(*np.nonzero(near & ~solved), strict=True))
            if not front:
                return
            if not solve_nodes([(int(j), int(i)) for j, i in front], improve_only=False):
                return
            report(0.2 + 0.5 * float((word >= 0).mean()), "continuation")

    def relax() -> None:
        # A node's candidates are its four neighbours' words from their (t, μ): after the
        # first pass only the neighbours of nodes changed by the last pass can gain one
        # (the same candidates polish to the same result), so only they are solved again.
        todo = [(j, i) for j in range(ny) for i in range(nx)]
        for _ in range(50):
            stats.relaxation_passes += 1
            touched: list[tuple[int, int]] = []
            if not solve_nodes(todo, improve_only=True, touched=touched):
                return
            near = np.zeros((ny, nx), dtype=bool)
            for j, i in touched:
                near[max(0, j - 1) : j + 2, i] = True
                near[j, max(0, i - 1) : i + 2] = True
            todo = [(int(j), int(i)) for j, i in np.argwhere(near)]

    waves()
    relax()
    rng = np.random.default_rng(seed)
    picks = rng.choice(nx * ny, size=min(audit, nx * ny), replace=False)
    for flat in picks:
        j, i = divmod(int(flat), nx)
        stats.audited += 1
        got = full_search(j, i)
        if got is not None and got[3] < length[j, i] - 1e-8 * (1 + got[3]):
            stats.audit_corrections += 1
            set_node(j, i, got[0], got[1], got[2], set())
    if stats.audit_corrections:
        waves()
        relax()
    report(0.9, "audit")
    # Nodes the waves never reached (no seed solved near them: every goal unreachable, or
    # chattering everywhere) are searched in full, which gives each its reason; one found
    # this way seeds the waves again.
    for _ in range(ny * nx):
        todo = np.argwhere((word < 0) & (why < 0))
        if not len(todo):
            break
        found = False
        for j, i in todo.tolist():
            if seed_at(j, i):
                stats.fallbacks += 1
                found = True
                break
        if not found:
            break
        waves()
        relax()
    _check_chattering(system, theta, xx, yy, word, length, full_search, set_node, unset_node)
    complete_ties = _TieCompletion(system, theta, x, y, goals, polisher)
    for _ in range(6):  # until no tie is added (a tie found seeds its mirror next pass)
        if not complete_ties.run(
            words, word, dur, mu, length, ties, tie_seed, word_id, set_node, stats
        ):
            break
    stats.unsolved = int((word < 0).sum())
    solved = word >= 0
    status = np.where(solved, OK, np.where(why < 0, NOT_FOUND, why)).astype(np.int8)
    infimum = np.where(solved, length, infimum)
    return Solved(words, word, dur, mu, length, ties, status, infimum, stats)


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


def _check_chattering(
    system: System,
    theta: float,
    xx: Array,
    yy: Array,
    word: NDArray[np.intp],
    length: Array,
    full_search: Callable[[int, int], tuple[tuple[int, ...], Array, Array, float] | None],
    set_node: Callable[[int, int, tuple[int, ...], Array, Array, set[int]], None],
    unset_node: Callable[[int, int], None],
) -> None:
    """Where the system can chatter, confirm continued nodes against the relaxed infimum.

    A continued path certifies the necessary conditions only; for a system whose
    rotations average to a translation it does not have (references §2.6: the Dubins car
    with only ``L`` and ``R``), the infimum can lie below every certified path and is then
    not attained. The relaxed system (the controls plus those averaged translations) gives
    the infimum: by its closed form when it has one (``L``, ``R`` relax to the Dubins car),
    and every continued node longer than it is searched in full (which raises
    :class:`~ksynth.errors.NoMinimizerError` or finds the shorter path). Without a closed
    form, every continued node is searched in full.
    """
    from ..controls import Control
    from ..errors import ControlSetError
    from .oracle import ClosedForm

    virtual = system.chattering_translations()
    if not len(virtual):
        return
    relaxed = System(
        tuple(system.controls)
        + tuple(
            Control(f"_avg{i}", (float(v[0]), float(v[1]), 0.0)) for i, v in enumerate(virtual)
        ),
        name=f"relaxed {system.name}",
    )
    solved = word >= 0
    try:
        cf = ClosedForm.for_system(relaxed)
    except ControlSetError:
        suspect = solved
    else:
        starts = np.stack([xx, yy, np.full_like(xx, theta)], axis=-1)
        inf = cf.lengths(starts).min(axis=-1)
        suspect = solved & (length > inf + 1e-9 * (1.0 + inf))
    for j, i in np.argwhere(suspect).tolist():
        got = full_search(j, i)
        if got is None:  # no minimizer (or nothing found): the continued path is not optimal
            unset_node(j, i)
        elif got[3] < length[j, i] - 1e-8 * (1.0 + got[3]):
            set_node(j, i, got[0], got[1], got[2], set())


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
