"""Word-length oracles on a synthesis slice (internal).

A synthesis slice fixes the goal at the origin with heading 0 and the start heading θ; the
start position varies (references §0.1, §5.1). An oracle returns, for many starts at once,
the length of every candidate word and its signed segments, so that labels, ties and
boundaries all come from the same exact numbers.

:class:`ClosedForm` serves systems that are, up to scale, the Dubins or Reeds–Shepp car
(its lengths are exact closed forms); generic systems are labelled by continuation
(:mod:`ksynth.synthesis.continuation`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from types import ModuleType
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import System
from ..errors import ControlSetError
from ..path import Path

Array = NDArray[np.float64]

#: Two paths are the same path when, after dropping segments shorter than this and merging
#: equal neighbours, their segments agree to this (length units). Loose on purpose: where a
#: segment vanishes its length grows like the square root of the distance to the curve, so
#: a point located to 1e-12 can leave segments of about 1e-6.
SAME_PATH_TOL = 1e-4


def reduced(idx: NDArray[np.intp], dur: Array) -> list[tuple[int, float]]:
    """Segments ``(control index, duration)`` without short ones, equal neighbours merged."""
    out: list[tuple[int, float]] = []
    for c, t in zip(idx.tolist(), dur.tolist(), strict=True):
        if c < 0 or t <= SAME_PATH_TOL:
            continue
        if out and out[-1][0] == c:
            out[-1] = (c, out[-1][1] + t)
        else:
            out.append((c, t))
    return out


class Oracle(Protocol):
    """What the map and the curve locator need from a source of word lengths on a slice."""

    @property
    def system(self) -> System: ...
    @property
    def words(self) -> tuple[str, ...]: ...
    def lengths(self, starts: Array) -> Array: ...
    def lengths_segments(
        self,
        starts: Array,
        words: NDArray[np.bool_] | None = None,
        certified: NDArray[np.bool_] | None = None,
    ) -> tuple[Array, Array]:
        """Lengths ``(..., W)`` and segments ``(..., W, K)``; ``words (..., W)``, if given,
        marks the words the caller needs at each start (the others may be ``inf``);
        ``certified (..., W)`` those known to certify on both sides of it (an oracle may
        skip their exact certificate)."""
        ...

    def slots(self, word: NDArray[np.intp], segments: Array) -> tuple[NDArray[np.intp], Array]: ...
    def same_path(
        self, wa: NDArray[np.intp], sa: Array, wb: NDArray[np.intp], sb: Array
    ) -> NDArray[np.bool_]: ...
    def path(self, start: Array, word: int, segments: Array) -> Path: ...
    def slot_count(self, word: NDArray[np.intp]) -> NDArray[np.intp]: ...
    def segment_root(
        self, word: NDArray[np.intp], segments: Array, length: Array, slot: NDArray[np.intp]
    ) -> Array: ...


def same_paths(
    slots: Callable[[NDArray[np.intp], Array], tuple[NDArray[np.intp], Array]],
    wa: NDArray[np.intp],
    sa: Array,
    wb: NDArray[np.intp],
    sb: Array,
) -> NDArray[np.bool_]:
    """Whether words ``wa (n,)`` with segments ``sa (n, K)`` and ``wb``, ``sb`` are the same
    paths once vanishing segments are dropped (see :data:`SAME_PATH_TOL`)."""
    ia, da = slots(wa, sa)
    ib, db = slots(wb, sb)
    out = np.zeros(len(wa), dtype=bool)
    for r in range(len(wa)):
        a, b = reduced(ia[r], da[r]), reduced(ib[r], db[r])
        out[r] = len(a) == len(b) and all(
            x[0] == y[0] and abs(x[1] - y[1]) <= SAME_PATH_TOL for x, y in zip(a, b, strict=True)
        )
    return out


def multipliers(
    system: System, starts: Array, controls: NDArray[np.intp], durations: Array
) -> tuple[Array, Array]:
    """PMP multipliers ``μ = (k1, k2, c)`` of many planar paths, by least squares on ``A μ = 1``.

    Row ``i`` of ``A`` is the spatial twist of segment ``i`` at its start pose,
    ``(v_x + ω p_y, v_y - ω p_x, ω)`` with the world velocity ``v = R(θ_i) v_u``
    (references §2.3); only segments of positive duration count. With fewer than three
    independent rows the multiplier is not unique and NaN is returned.

    Parameters
    ----------
    system : System
        A planar system.
    starts : ndarray, shape (N, 3)
    controls : ndarray of int, shape (N, K)
        Control indices, -1 for unused slots.
    durations : ndarray, shape (N, K)

    Returns
    -------
    mu : ndarray, shape (N, 3)
        ``(k1, k2, c)`` with ``c`` the PMP constant (goal-independent).
    residual : ndarray, shape (N,)
        ``max_i |A_i μ - 1|`` (0 up to rounding for a stationary path; NaN with μ).

    Notes
    -----
    Compiled (numba, parallel over paths): Cramer's rule on ``A`` for three active rows,
    on the normal equations for more.
    """
    batch_multipliers = load("synthesis").batch_multipliers

    n = controls.shape[0]
    mu = np.empty((n, 3))
    res = np.empty(n)
    batch_multipliers(
        np.ascontiguousarray(starts, dtype=np.float64),
        np.ascontiguousarray(controls, dtype=np.intp),
        np.ascontiguousarray(durations, dtype=np.float64),
        system.twists,
        mu,
        res,
    )
    return mu, res


@dataclass(frozen=True)
class ClosedForm:
    """All-word lengths of a Dubins or Reeds–Shepp system on a θ-slice (goal at the origin).

    The system may be any control set that :func:`ksynth.solve.closed_form_of` recognises
    (any names, radius, speed and reference point); lengths are times and segments signed
    durations in the user's system, whose control names the paths carry.

    Attributes
    ----------
    system : System
        The user's system.
    words : tuple of str
        Word names (in the reference car's letters), in the closed-form module's order.
    letters : tuple of str
        Letters of each word (``"LSR"``); gears come from the signs of the segments.
    """

    module: ModuleType
    radius: float
    speed: float
    frame: Array
    system: System
    index: dict[str, int]
    words: tuple[str, ...]
    letters: tuple[str, ...]
    gear: bool

    @classmethod
    def for_system(cls, system: System) -> ClosedForm:
        from ..solve import closed_form_of

        cf = closed_form_of(system) if isinstance(system, System) else None
        if cf is None:
            raise ControlSetError(
                f"system {getattr(system, 'name', system)!r} is not, up to frame, radius and "
                "speed, the Dubins or Reeds–Shepp car"
            )
        from .. import dubins, reeds_shepp

        if cf.kind == "dubins":
            mod: ModuleType = dubins
            letters: tuple[str, ...] = dubins.WORDS
        else:
            mod, letters = reeds_shepp, reeds_shepp.LETTERS
        return cls(mod, cf.radius, cf.speed, np.asarray(cf.frame, dtype=float), system,
                   dict(cf.index), mod.WORDS, letters, cf.kind == "reeds_shepp")  # fmt: skip

    def _reference(self, starts: Array) -> Array:
        """Starts seen by the reference point: ``f⁻¹ ∘ q ∘ f`` (goal ``f⁻¹ ∘ 0 ∘ f = 0``)."""
        if not np.any(self.frame):
            return starts
        from ..geometry import se2

        return se2.compose(se2.inverse(self.frame), se2.compose(starts, self.frame))

    def lengths(self, starts: Array) -> Array:
        """Times ``(..., W)`` of every word from ``starts (..., 3)`` to the origin."""
        lens = self.module.all_words(self._reference(starts), np.zeros(3), self.radius)
        return np.asarray(lens) / self.speed

    def lengths_segments(
        self,
        starts: Array,
        words: NDArray[np.bool_] | None = None,
        certified: NDArray[np.bool_] | None = None,
    ) -> tuple[Array, Array]:
        """Times ``(..., W)`` and signed segment durations ``(..., W, K)`` of every word.

        ``words`` and ``certified`` (see :class:`Oracle`) are ignored: the closed forms
        compute every word at once, exactly.
        """
        lens, segs = self.module._all_words_segments(
            self._reference(starts), np.zeros(3), self.radius
        )
        if self.speed == 1.0:  # x / 1.0 == x: skip two passes over (n, W, K)
            return np.asarray(lens), np.asarray(segs)
        return np.asarray(lens) / self.speed, np.asarray(segs) / self.speed

    def _user(self, letter: str, forward: bool) -> int:
        return self.index[letter + ("+" if forward else "-") if self.gear else letter]

    def controls(self, word: int, segments: Array) -> list[tuple[str, float]]:
        """``(user control name, duration)`` of word ``word`` with signed ``segments (K,)``."""
        out = []
        for letter, s in zip(self.letters[word], segments, strict=False):
            if s == 0.0:
                continue
            out.append((self.system.names[self._user(letter, s > 0)], abs(float(s))))
        return out

    def same_path(
        self, wa: NDArray[np.intp], sa: Array, wb: NDArray[np.intp], sb: Array
    ) -> NDArray[np.bool_]:
        """See :func:`same_paths`."""
        return same_paths(self.slots, wa, sa, wb, sb)

    def path(self, start: Array, word: int, segments: Array) -> Path:
        return Path(self.system, start, self.controls(word, segments))

    def slot_count(self, word: NDArray[np.intp]) -> NDArray[np.intp]:
        """Letters of each word ``word (n,)``: the segment slots it uses."""
        counts = np.array([len(letters) for letters in self.letters], dtype=np.intp)
        return counts[np.asarray(word, dtype=np.intp)]

    def segment_root(
        self, word: NDArray[np.intp], segments: Array, length: Array, slot: NDArray[np.intp]
    ) -> Array:
        """Root function of slot ``slot (n,)`` of words ``word (n,)`` (segments ``(n, K)``,
        lengths ``(n,)``): the segment's duration where the word exists and a turn has not
        wrapped past half a revolution (a Dubins turn shrinking through 0 reappears near a
        full turn), else -1. It crosses zero linearly where the segment vanishes."""
        rows = np.arange(len(word))
        s = np.abs(segments[rows, slot])
        letter = np.array([self.letters[int(w)][int(k)] for w, k in zip(word, slot, strict=True)])
        half = np.pi * self.radius / self.speed
        wrapped = (letter != "S") & (s > half)
        return np.where(np.isfinite(length) & ~wrapped, s, -1.0)

    @cached_property
    def slot_table(self) -> NDArray[np.intp]:
        """Control index ``[word, slot, segment > 0]`` of the user's system, ``(W, K, 2)``
        (-1 past a word's last letter)."""
        k = max(len(letters) for letters in self.letters)
        table = np.full((len(self.words), k, 2), -1, dtype=np.intp)
        for w, letters in enumerate(self.letters):
            for j, letter in enumerate(letters):
                table[w, j, 0] = self._user(letter, False)
                table[w, j, 1] = self._user(letter, True)
        return table

    def slots(self, word: NDArray[np.intp], segments: Array) -> tuple[NDArray[np.intp], Array]:
        """Control indices and durations ``(..., K)`` of words ``word (...)`` with ``segments (..., K)``.

        Zero segments get index -1 (unused slot), so the result feeds
        :class:`~ksynth.PathBatch` and :func:`multipliers`.
        """
        k = segments.shape[-1]
        table = self.slot_table[:, :k]
        pos = (segments > 0).astype(np.intp)
        idx = table[word[..., None], np.arange(k), pos]
        idx = np.where(segments == 0, -1, idx)
        return idx, np.abs(segments)
