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

The pieces: :mod:`ksynth.synthesis.solved` (the :class:`Solved` record, its status codes,
:class:`ContinuationStats`), :mod:`ksynth.synthesis.polisher` (the batched Newton polish
and certificate, the goals of a slice's starts, tidied words),
:mod:`ksynth.synthesis.tie_completion` (tie sets completed from neighbours and mirror
images), :mod:`ksynth.synthesis.chattering` (continued nodes confirmed against the relaxed
infimum) and :mod:`ksynth.synthesis.continuation_oracle` (word lengths near a solved grid).
This module holds :func:`continuation_labels` and re-exports every moved name.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..controls import System
from ..errors import KsynthError, NoMinimizerError, UnreachableGoalError
from ..tolerances import MAP_TIE_TOL
from .chattering import _check_chattering
from .continuation_oracle import ContinuationOracle as ContinuationOracle
from .polisher import NEWTON_ITERATIONS as NEWTON_ITERATIONS
from .polisher import SERIAL_ROWS as SERIAL_ROWS
from .polisher import _inverse_goals, _Polisher, _reduce
from .solved import NO_MINIMIZER, NOT_FOUND, OK, UNREACHABLE, ContinuationStats, Solved
from .tie_completion import TIE_WINDOW as TIE_WINDOW
from .tie_completion import _TieCompletion
from .tie_completion import mirror_permutation as mirror_permutation

Array = NDArray[np.float64]

__all__ = ["ContinuationStats", "Solved", "continuation_labels"]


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
