"""The batched result shared by the closed-form solvers (:mod:`ksynth.dubins`, :mod:`ksynth.reeds_shepp`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .controls import System
from .path import Path

__all__ = ["ShortestPaths"]


@dataclass(frozen=True, eq=False)
class ShortestPaths:
    """Shortest paths of a closed-form system for a batch of queries.

    All arrays share the broadcast leading shape ``(...)`` of the queries.

    Attributes
    ----------
    start, goal : ndarray, shape (..., 3)
        The queries.
    radius : ndarray, shape (...)
        Turning radius of each query.
    word : ndarray of int8, shape (...)
        Code of the optimal word: an index into :attr:`word_names`.
    word_names : tuple of str
        The word table, in the documented order of the module.
    segments : ndarray, shape (..., K)
        Signed segment lengths in length units, in execution order (``K = 3`` for Dubins,
        5 for Reeds–Shepp); negative means reverse gear; unused entries are 0.
    length : ndarray, shape (...)
        Optimal lengths.
    ties : ndarray of bool, shape (..., n_words)
        ``ties[..., w]`` is True when word ``w`` reaches the optimal length within the
        module's tie tolerance; the representative :attr:`word` is always True.
    """

    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    radius: NDArray[np.float64]
    word: NDArray[np.int8]
    word_names: tuple[str, ...]
    segments: NDArray[np.float64]
    length: NDArray[np.float64]
    ties: NDArray[np.bool_]
    _letters: tuple[str, ...]
    _system: Callable[[float], System]
    _gear: bool

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.length.shape)

    def __len__(self) -> int:
        return self.shape[0] if self.shape else 1

    def tie_names(self, i: int | tuple[int, ...] = ()) -> tuple[str, ...]:
        """Names of the words tied at query ``i`` (the representative first)."""
        mask = self.ties[i]
        rep = int(self.word[i])
        others = [self.word_names[w] for w in np.flatnonzero(mask) if w != rep]
        return (self.word_names[rep], *others)

    def path(self, i: int | tuple[int, ...] = ()) -> Path:
        """Query ``i`` as a :class:`~ksynth.Path` (zero-length segments dropped).

        The path's exact ``end()`` reaches the goal to rounding.
        """
        seg = self.segments[i]
        if seg.ndim != 1:
            raise IndexError(f"index {i!r} does not select a single query")
        radius = float(self.radius[i])
        system = self._system(radius)
        letters = self._letters[int(self.word[i])]
        segs = []
        for letter, s in zip(letters, seg, strict=False):
            if s == 0.0:
                continue
            name = letter + ("+" if s > 0 else "-") if self._gear else letter
            segs.append((name, abs(float(s))))  # unit speed: duration = length
        meta = {"method": "analytic", "word": self.word_names[int(self.word[i])]}
        return Path(system, self.start[i], segs, meta=meta)
