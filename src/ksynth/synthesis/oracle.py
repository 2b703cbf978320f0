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

from dataclasses import dataclass
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from .. import systems as _systems
from ..controls import System
from ..errors import ControlSetError
from ..path import Path

Array = NDArray[np.float64]

#: Relative tolerance of a tie on a synthesis map: ``L_w <= L* + TIE_RTOL (1 + L*)``.
TIE_RTOL = 1e-9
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
    from ._kernels import batch_multipliers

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


def closed_form_kind(system: System) -> tuple[str, float] | None:
    """``("dubins" | "reeds_shepp", radius)`` when ``system`` has exactly those controls.

    Detected from the twists (names are ignored): the set must equal the controls of
    :func:`ksynth.systems.dubins` or :func:`ksynth.systems.reeds_shepp` for the radius
    ``1/|ω|`` of its turns.
    """
    rates = {abs(c.twist[2]) for c in system if system.dim == 2 and c.is_rotation}
    if system.dim != 2 or len(rates) != 1:
        return None
    radius = 1.0 / rates.pop()
    mine = {c.twist for c in system}
    for kind, factory in (("dubins", _systems.dubins), ("reeds_shepp", _systems.reeds_shepp)):
        ref = {c.twist for c in factory(radius)}
        if len(ref) == len(mine) and all(
            any(np.allclose(a, b, rtol=1e-12, atol=1e-15) for b in ref) for a in mine
        ):
            return kind, radius
    return None


@dataclass(frozen=True)
class ClosedForm:
    """All-word lengths of a Dubins or Reeds–Shepp system on a θ-slice (goal at the origin).

    Attributes
    ----------
    system : System
        The reference system (``systems.dubins(radius)`` or ``systems.reeds_shepp(radius)``).
    words : tuple of str
        Word names, in the module's order.
    letters : tuple of str
        Letters of each word (``"LSR"``); gears come from the signs of the segments.
    """

    module: ModuleType
    radius: float
    system: System
    words: tuple[str, ...]
    letters: tuple[str, ...]
    gear: bool

    @classmethod
    def for_system(cls, system: System) -> ClosedForm:
        kind = closed_form_kind(system)
        if kind is None:
            raise ControlSetError(
                f"system {system.name!r} is not, up to scale, the Dubins or Reeds–Shepp car"
            )
        name, radius = kind
        if name == "dubins":
            from .. import dubins as mod

            return cls(mod, radius, _systems.dubins(radius), mod.WORDS, mod.WORDS, False)
        from .. import reeds_shepp as mod2

        return cls(mod2, radius, _systems.reeds_shepp(radius), mod2.WORDS, mod2.LETTERS, True)

    def lengths(self, starts: Array) -> Array:
        """Lengths ``(..., W)`` of every word from ``starts (..., 3)`` to the origin."""
        return np.asarray(self.module.all_words(starts, np.zeros(3), self.radius))

    def lengths_segments(self, starts: Array) -> tuple[Array, Array]:
        """Lengths ``(..., W)`` and signed segments ``(..., W, K)`` of every word."""
        lens, segs = self.module._all_words_segments(starts, np.zeros(3), self.radius)
        return np.asarray(lens), np.asarray(segs)

    def controls(self, word: int, segments: Array) -> list[tuple[str, float]]:
        """``(control name, duration)`` of word ``word`` with signed ``segments (K,)``, zeros dropped."""
        out = []
        for letter, s in zip(self.letters[word], segments, strict=False):
            if s == 0.0:
                continue
            out.append((letter + ("+" if s > 0 else "-") if self.gear else letter, abs(float(s))))
        return out

    def same_path(
        self, wa: NDArray[np.intp], sa: Array, wb: NDArray[np.intp], sb: Array
    ) -> NDArray[np.bool_]:
        """Whether words ``wa (n,)`` with segments ``sa (n, K)`` and ``wb``, ``sb`` are the
        same paths once vanishing segments are dropped (see :data:`SAME_PATH_TOL`)."""
        ia, da = self.slots(wa, sa)
        ib, db = self.slots(wb, sb)
        out = np.zeros(len(wa), dtype=bool)
        for r in range(len(wa)):
            a, b = reduced(ia[r], da[r]), reduced(ib[r], db[r])
            out[r] = len(a) == len(b) and all(
                x[0] == y[0] and abs(x[1] - y[1]) <= SAME_PATH_TOL
                for x, y in zip(a, b, strict=True)
            )
        return out

    def path(self, start: Array, word: int, segments: Array) -> Path:
        return Path(self.system, start, self.controls(word, segments))

    def slots(self, word: NDArray[np.intp], segments: Array) -> tuple[NDArray[np.intp], Array]:
        """Control indices and durations ``(..., K)`` of words ``word (...)`` with ``segments (..., K)``.

        Zero segments get index -1 (unused slot), so the result feeds
        :class:`~ksynth.PathBatch` and :func:`multipliers`.
        """
        k = segments.shape[-1]
        table = np.full((len(self.words), k, 2), -1, dtype=np.intp)  # [word, slot, sign]
        for w, letters in enumerate(self.letters):
            for j, letter in enumerate(letters):
                if self.gear:
                    table[w, j, 0] = self.system.index(letter + "-")
                    table[w, j, 1] = self.system.index(letter + "+")
                else:
                    table[w, j, :] = self.system.index(letter)
        pos = (segments > 0).astype(np.intp)
        idx = table[word[..., None], np.arange(k), pos]
        idx = np.where(segments == 0, -1, idx)
        return idx, np.abs(segments)
