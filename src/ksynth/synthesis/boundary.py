"""The record of the first change of the optimal word along a ray (what boundary_along returns)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = ["Boundary"]


@dataclass(frozen=True)
class Boundary:
    """The first change of the optimal word along a ray (:func:`boundary_along`).

    Attributes
    ----------
    found : bool
        Whether the word changes within ``max_distance``; the other fields below are
        ``None`` (or NaN) when it does not.
    s : float
        Parameter of the point on the ray ``start + s · direction`` (NaN if not found).
    point : ndarray, shape (3,) or None
        ``start + s · direction`` (world frame), located to ``1e-10 (1 + |point|)`` in
        ``s · |direction|``.
    kind : {"cut", "jump", "degenerate"} or None
        As the curves of :func:`ksynth.synthesis` (references §5.1): a cut has equal
        lengths and different optimal paths on the two sides, a jump a discontinuous
        optimal length, a degenerate curve the same path on both sides (a segment
        vanishes).
    sides : tuple of two frozensets of str, or None
        The optimal word or tie class before the point (the start's side) and after it,
        in the word names of :attr:`ksynth.SynthesisMap.words` (the closed form's table
        for Dubins and Reeds–Shepp cars, :func:`ksynth.path.format_word` otherwise).
    words : tuple of two str, or None
        A representative word of each side.
    tangent : ndarray, shape (2,) or None
        Unit tangent of the curve in the orientation slice of the point (world axes):
        perpendicular to ``k_a - k_b`` for a cut (references §2.9); on a degenerate curve
        perpendicular to the gradient of the vanishing segment's duration; on a jump curve
        (closed forms) the line through the curve's crossings of two nearby lines. None
        where it is not determined (jumps of systems without a closed form).
    lengths : tuple of two float, or None
        Both sides' optimal lengths (times) at the point (limits from each side).
    multipliers : tuple of two ndarray (3,), or None
        Both sides' PMP multipliers ``(k1, k2, c)`` at the point, in the goal frame (the
        synthesis convention: goal at the origin with heading 0), as
        :class:`ksynth.synthesis.Side`; NaN where not unique.
    max_distance : float
        The length of the ray searched (in ``s``).
    evaluations : int
        Start poses at which word lengths were evaluated (closed forms) or Newton
        continuations run.
    searches : int
        Full certified searches run (systems without a closed form).
    """

    found: bool
    s: float
    point: Array | None = field(repr=False)
    kind: str | None
    sides: tuple[frozenset[str], frozenset[str]] | None
    words: tuple[str, str] | None = field(repr=False)
    tangent: Array | None = field(repr=False)
    lengths: tuple[float, float] | None
    multipliers: tuple[Array, Array] | None = field(repr=False)
    max_distance: float = field(repr=False, default=float("nan"))
    evaluations: int = field(repr=False, default=0)
    searches: int = field(repr=False, default=0)
