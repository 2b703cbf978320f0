"""The grid of a synthesis slice: its resolution and heading checked, its memory bounded."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..controls import System
from ..errors import ControlSetError, DomainError, NonFiniteError, OutOfRangeError, ShapeError
from .oracle import ClosedForm

Array = NDArray[np.float64]

__all__ = ["DEFAULT_MAX_MEMORY", "SynthesisTooLargeError", "estimate_memory"]


#: Default of :func:`synthesis`'s ``max_memory``: 4 GiB.
DEFAULT_MAX_MEMORY = 4 * 2**30


class SynthesisTooLargeError(DomainError):
    """The grid asked of :func:`synthesis` would need more memory than ``max_memory``."""


def _resolution(resolution: Any) -> tuple[int, int]:
    """``(nx, ny)`` from an int or a pair of ints, each >= 2 (else a ksynth error)."""
    if isinstance(resolution, bool | np.bool_):
        raise DomainError(f"resolution must be an int >= 2 or (nx, ny), got {resolution!r}")
    try:
        res = np.atleast_1d(np.asarray(resolution))
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"resolution must be an int >= 2 or (nx, ny), got {resolution!r}") from exc
    if res.shape == (1,):
        res = np.array([res[0], res[0]])
    if res.shape != (2,):
        raise ShapeError(
            f"resolution must be an int >= 2 or a pair (nx, ny), got shape {res.shape}: "
            f"{resolution!r}"
        )
    if res.dtype.kind == "f" and not np.all(np.isfinite(res)):
        raise NonFiniteError(f"resolution must be finite, got {resolution!r}")
    if res.dtype.kind not in "iu" or any(isinstance(r, bool | np.bool_) for r in res.tolist()):
        raise DomainError(
            f"resolution must be an int >= 2 or (nx, ny) of ints, got {resolution!r} "
            f"(dtype {res.dtype})"
        )
    if np.any(res < 2):
        raise DomainError(f"resolution must be >= 2 nodes per axis, got {resolution!r}")
    return int(res[0]), int(res[1])


def _theta(theta: Any) -> float:
    th = _validate.finite(theta, "theta")
    if th.shape != ():
        raise ShapeError(f"theta must be one heading (a scalar, radians), got shape {th.shape}")
    turn = abs(math.remainder(float(th), 2 * math.pi))
    if 0.0 < turn < _MIN_TURN:
        # the node at the goal would be a turn in place by less than double precision
        # resolves in units of the radius (the closed forms refuse such a query)
        raise OutOfRangeError(
            f"theta = {float(th)!r} rad is within {_MIN_TURN:g} rad of a whole turn without "
            "being one: the start at the goal would turn in place by less than the closed "
            "forms resolve; round theta to 0"
        )
    return float(th)


#: The smallest heading change the closed forms resolve (their ``MIN_SCALE``, radians).
_MIN_TURN = 1e-150


def estimate_memory(system: System, resolution: int | Sequence[int]) -> int:
    """Peak memory (bytes) that :func:`synthesis` needs for ``system`` on this grid.

    Closed forms (``W`` words of at most ``K`` segments: Dubins 6 and 3, Reeds–Shepp 48
    and 5): ``(128 + 2 W)`` bytes per cell, plus the word-length temporaries of one block
    of :data:`CHUNK_CELLS` cells (``16 W (K + 1)`` bytes per cell of the block), plus
    :data:`BASE_BYTES`. Measured growth of the peak resident memory between 1001² and
    1601² grids (θ = 0, curves traced): 122 bytes per cell for Dubins, 159 for
    Reeds–Shepp (the estimate's 140 and 224 leave room for more tie classes, whose region
    masks take a byte per cell each), and a fixed part of about 53 MB for Reeds–Shepp.
    Maps by continuation: :data:`CONTINUATION_BYTES_PER_CELL` per cell (Python objects
    per node: tie sets, candidates; measured tracemalloc peak growth 680 bytes per cell
    for the differential drive between 17² and 33²).

    Parameters
    ----------
    system : System
    resolution : int or (nx, ny)

    Returns
    -------
    int
        Estimated peak bytes.
    """
    nx, ny = _resolution(resolution)
    try:
        closed = ClosedForm.for_system(system)
    except ControlSetError:
        return int(CONTINUATION_BYTES_PER_CELL * nx * ny) + BASE_BYTES
    w = len(closed.words)
    k = max(len(letters) for letters in closed.letters)
    block = min(CHUNK_CELLS, nx * ny) * 16 * w * (k + 1)
    return int(_bytes_per_cell(system) * nx * ny) + block + BASE_BYTES


#: Fixed part of :func:`estimate_memory` (curves, word tables, compiled kernels' buffers): bytes.
BASE_BYTES = 32 * 2**20
#: Bytes per cell of a map by continuation (see :func:`estimate_memory`).
CONTINUATION_BYTES_PER_CELL = 2048


def _bytes_per_cell(system: System) -> float:
    try:
        closed = ClosedForm.for_system(system)
    except ControlSetError:
        return CONTINUATION_BYTES_PER_CELL
    return 128.0 + 2.0 * len(closed.words)


def _check_memory(
    need: int, cells: int, system: System, resolution: Any, max_memory: float, what: str = ""
) -> None:
    """Raise :class:`SynthesisTooLargeError` if ``need`` bytes exceed ``max_memory``."""
    limit = _validate.positive(max_memory, "max_memory")
    if limit.shape != ():
        raise ShapeError(f"max_memory must be a scalar (bytes), got shape {limit.shape}")
    if need > float(limit):
        raise SynthesisTooLargeError(
            f"resolution {resolution!r}{what} ({cells:,} cells) needs about "
            f"{need / 2**30:.3g} GiB ({_bytes_per_cell(system):.0f} bytes per cell for "
            f"{system.name!r}), over the limit max_memory = {float(limit) / 2**30:.3g} GiB; "
            "lower resolution, or raise max_memory"
        )


def _grid(
    extent: Sequence[float],
    resolution: int | Sequence[int],
    system: System | None = None,
    max_memory: float = DEFAULT_MAX_MEMORY,
) -> tuple[Array, Array]:
    ext = _validate.finite(extent, "extent")
    if ext.shape != (4,):
        raise ShapeError(f"extent must be (xmin, xmax, ymin, ymax), got shape {ext.shape}")
    if not (ext[0] < ext[1] and ext[2] < ext[3]):
        raise DomainError(
            f"extent must have xmin < xmax and ymin < ymax, got {tuple(ext.tolist())}"
        )
    nx, ny = _resolution(resolution)
    if system is not None:
        _check_memory(estimate_memory(system, (nx, ny)), nx * ny, system, resolution, max_memory)
    dx, dy = (ext[1] - ext[0]) / (nx - 1), (ext[3] - ext[2]) / (ny - 1)
    if not (dx > 0 and dy > 0):  # an extent too narrow for the grid to have distinct nodes
        raise DomainError(
            f"extent {tuple(ext.tolist())} is too narrow for resolution {(nx, ny)}: nodes coincide"
        )
    return np.linspace(ext[0], ext[1], nx), np.linspace(ext[2], ext[3], ny)


#: Grid cells whose word lengths are evaluated at once (bounds the ``(cells, W, K)``
#: temporaries of the closed forms).
CHUNK_CELLS = 1 << 13
