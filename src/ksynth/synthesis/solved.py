"""The per-node solutions of a slice (``Solved``), their status codes and the run's counts."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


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
