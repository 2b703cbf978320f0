"""Labels and lengths over a whole ``(θ, y, x)`` grid of starts: many slices at once.

Goal at the origin with heading 0 (references §0.1). Each node gets the optimal length,
the representative optimal word and its tie set, from the exact closed forms in one
compiled batch (no per-slice curve location; use :func:`ksynth.synthesis.synthesis` for one
slice's regions and curves).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from .map import (
    BASE_BYTES,
    CONVENTION,
    DEFAULT_MAX_MEMORY,
    _bytes_per_cell,
    _check_memory,
    _grid,
    _resolution,
)
from .oracle import ClosedForm

Array = NDArray[np.float64]

__all__ = ["Atlas", "atlas"]


@dataclass(frozen=True, eq=False)
class Atlas:
    """Optimal words and lengths on a ``(θ, y, x)`` grid of starts (goal at the origin).

    Attributes
    ----------
    system : System
    theta : ndarray, shape (nθ,)
    y : ndarray, shape (ny,)
    x : ndarray, shape (nx,)
    words : tuple of str
    word : ndarray of int8, shape (nθ, ny, nx)
        Representative optimal word (index into ``words``).
    length : ndarray, shape (nθ, ny, nx)
    ties : ndarray of bool, shape (nθ, ny, nx, W)
        Which words reach the optimum within the closed form's tie tolerance.
    """

    system: System
    theta: Array = field(repr=False)
    y: Array = field(repr=False)
    x: Array = field(repr=False)
    words: tuple[str, ...] = field(repr=False)
    word: NDArray[np.int8] = field(repr=False)
    length: Array = field(repr=False)
    ties: NDArray[np.bool_] = field(repr=False)

    @property
    def convention(self) -> str:
        return CONVENTION

    def __repr__(self) -> str:
        return (
            f"Atlas({self.system.name}, grid {len(self.theta)}×{len(self.y)}×{len(self.x)} "
            f"(θ, y, x); {CONVENTION})"
        )


def atlas(
    system: System,
    theta: ArrayLike,
    *,
    extent: Sequence[float] = (-4.0, 4.0, -4.0, 4.0),
    resolution: int | Sequence[int] = 101,
    max_memory: float = DEFAULT_MAX_MEMORY,
) -> Atlas:
    """Exact optimal words and lengths for every start of a ``(θ, y, x)`` grid.

    Parameters
    ----------
    system : System
        Up to scale the Dubins or Reeds–Shepp car.
    theta : array_like, shape (nθ,)
        Start headings of the slices.
    extent : (xmin, xmax, ymin, ymax)
    resolution : int or (nx, ny)
        Grid nodes per axis (ints >= 2).
    max_memory : float
        Limit (bytes) on the estimated peak memory, checked before anything is allocated:
        ``(128 + 2 W)`` bytes per start (``W`` words) plus
        :data:`~ksynth.synthesis.map.BASE_BYTES`; measured peak resident growth 119 bytes
        per start for Dubins, 177 for Reeds–Shepp (8 slices of 401² and 801²). Default
        4 GiB.

    Returns
    -------
    Atlas

    Raises
    ------
    NonFiniteError, ShapeError, DomainError
        For bad ``theta``, ``extent`` or ``resolution`` (see :func:`~ksynth.synthesis.synthesis`).
    ControlSetError
        If ``system`` is not, up to scale, the Dubins or Reeds–Shepp car.
    SynthesisTooLargeError
        If the estimate exceeds ``max_memory``.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import systems
    >>> from ksynth.synthesis import atlas
    >>> a = atlas(systems.dubins(), np.linspace(-np.pi, np.pi, 8, endpoint=False), resolution=21)
    >>> a.length.shape, a.words[a.word[4, 10, 0]]      # θ = 0, start (-4, 0): straight ahead
    ((8, 21, 21), 'LSL')
    """
    th = _validate.finite(theta, "theta")
    th = np.atleast_1d(th)
    if th.ndim != 1:
        raise _validate.ShapeError(f"theta must be 1-D, got shape {th.shape}")
    oracle = ClosedForm.for_system(system)
    nx, ny = _resolution(resolution)
    cells = len(th) * nx * ny
    need = int(_bytes_per_cell(system) * cells) + BASE_BYTES
    _check_memory(need, cells, system, resolution, max_memory, f" × {len(th)} slices")
    x, y = _grid(extent, resolution)
    tt, yy, xx = np.meshgrid(th, y, x, indexing="ij")
    sp = oracle.module.shortest(np.stack([xx, yy, tt], axis=-1), np.zeros(3), oracle.radius)
    return Atlas(system, th, y, x, oracle.words, sp.word, sp.length, sp.ties)
