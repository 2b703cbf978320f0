"""A switching curve of a synthesis slice: its record, and the three kinds of boundary."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["JUMP_RTOL", "KINDS", "SwitchingCurve"]


#: A boundary is a ``jump`` when the optimal length changes by more than
#: ``JUMP_RTOL (1 + T)`` across the located point.
JUMP_RTOL = 1e-7
KINDS = ("cut", "jump", "degenerate")


@dataclass(frozen=True, eq=False)
class SwitchingCurve:
    """A switching curve on a synthesis slice.

    Attributes
    ----------
    kind : {"cut", "jump", "degenerate"}
        See the module docstring.
    sides : tuple of two frozensets of str
        The optimal word, or tie class, on each side.
    points : ndarray, shape (N, 2)
        Points of the curve in order, each located to <= 1e-8 (bisection or Newton on the
        exact lengths; degenerate points by bisection on the vanishing segment, whose
        duration there is <= 1e-8).
    tangents : ndarray, shape (N, 2)
        Unit tangents: perpendicular to ``k_a - k_b`` for a cut curve (by a numerical
        gradient of ``L_a - L_b`` where the multipliers are not unique), finite differences
        of ``points`` otherwise or where that fails. Never NaN: a point without a defined
        tangent (a one-point curve that is not a cut) has ``(0, 0)`` and
        ``tangent_known`` False.
    traced : bool
        True when the points come from predictor–corrector tracing (cut curves), False
        when they are the grid-edge crossings.
    tangent_known : ndarray of bool, shape (N,)
        Which rows of ``tangents`` are defined. Derived from ``tangents`` (finite, nonzero)
        when not given.
    """

    kind: str
    sides: tuple[frozenset[str], frozenset[str]]
    points: Array = field(repr=False)
    tangents: Array = field(repr=False)
    traced: bool = False
    tangent_known: NDArray[np.bool_] = field(
        default_factory=lambda: np.zeros(0, dtype=bool), repr=False
    )

    def __post_init__(self) -> None:
        t = np.asarray(self.tangents, dtype=float).reshape(-1, 2)
        known = np.asarray(self.tangent_known, dtype=bool)
        if known.shape != (len(t),):
            known = np.all(np.isfinite(t), axis=1) & np.any(t != 0, axis=1)
        known = known & np.all(np.isfinite(t), axis=1)
        object.__setattr__(self, "tangents", np.where(known[:, None], t, 0.0))
        object.__setattr__(self, "tangent_known", known)

    def __repr__(self) -> str:
        a, b = ("=".join(sorted(s)) for s in self.sides)
        return f"SwitchingCurve({self.kind!r}, {a} | {b}, {len(self.points)} points)"
