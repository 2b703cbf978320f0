"""Regions of a synthesis map: the cells of one label, as a mask and as polygons.

A region is the union of the grid cells that carry one label (a word, or a tie class of
words). Its polygons are the exact outlines of that union of cells: each cell is the square
of side ``(dx, dy)`` centred on its grid node, so the outlines run half-way between nodes.
They are exact as pixel sets; the switching curves (:mod:`ksynth.synthesis.curves`) give the
true boundaries to 1e-8.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Region", "mask_polygons"]


@dataclass(frozen=True, eq=False)
class Region:
    """The cells of a synthesis map that share one label.

    Attributes
    ----------
    label : frozenset of str
        The optimal word, or the set of tied words (a tie class).
    mask : ndarray of bool, shape (ny, nx)
        Which grid nodes carry the label.
    polygons : tuple of ndarray, each shape (n, 2)
        Closed outlines (first vertex not repeated) of the union of the label's cells,
        in (x, y) coordinates; outer outlines run counter-clockwise, holes clockwise.
    area : float
        Total area of the label's cells.
    """

    label: frozenset[str]
    mask: NDArray[np.bool_] = field(repr=False)
    polygons: tuple[NDArray[np.float64], ...] = field(repr=False)
    area: float

    @property
    def name(self) -> str:
        """The label as text: ``"LSR"`` or ``"LSL=RSR"`` for a tie class."""
        return "=".join(sorted(self.label))

    def to_shapely(self) -> Any:
        """The region as a shapely ``MultiPolygon`` (needs shapely)."""
        import shapely

        # Outlines never cross, so the even-odd rule (symmetric difference) nests holes and
        # islands correctly.
        shape = shapely.Polygon()
        for p in self.polygons:
            shape = shape.symmetric_difference(shapely.Polygon(p))
        return shape


def mask_polygons(
    mask: NDArray[np.bool_], x: NDArray[np.float64], y: NDArray[np.float64]
) -> tuple[NDArray[np.float64], ...]:
    """Outlines of the union of the cells where ``mask`` is True.

    Parameters
    ----------
    mask : ndarray of bool, shape (ny, nx)
    x : ndarray, shape (nx,)
        Node coordinates (uniform spacing).
    y : ndarray, shape (ny,)

    Returns
    -------
    tuple of ndarray, each shape (n, 2)
        Closed loops, CCW around the cells (holes come out CW). Collinear vertices are
        removed.
    """
    ny, nx = mask.shape
    dx = (x[-1] - x[0]) / (nx - 1) if nx > 1 else 1.0
    dy = (y[-1] - y[0]) / (ny - 1) if ny > 1 else 1.0
    xe = np.concatenate([[x[0] - dx / 2], x + dx / 2])  # cell edges, (nx + 1,)
    ye = np.concatenate([[y[0] - dy / 2], y + dy / 2])
    m = np.pad(mask, 1)
    # Directed boundary edges, cells on the left (CCW around the region), on corner indices.
    nxt: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def add(a: tuple[int, int], b: tuple[int, int]) -> None:
        nxt.setdefault(a, []).append(b)

    inside = m[1:-1, 1:-1]
    below = m[:-2, 1:-1]
    above = m[2:, 1:-1]
    left = m[1:-1, :-2]
    right = m[1:-1, 2:]
    # corner (i, j) = (column edge index, row edge index)
    for j, i in zip(*np.nonzero(inside & ~below), strict=True):
        add((i, j), (i + 1, j))
    for j, i in zip(*np.nonzero(inside & ~right), strict=True):
        add((i + 1, j), (i + 1, j + 1))
    for j, i in zip(*np.nonzero(inside & ~above), strict=True):
        add((i + 1, j + 1), (i, j + 1))
    for j, i in zip(*np.nonzero(inside & ~left), strict=True):
        add((i, j + 1), (i, j))

    loops: list[NDArray[np.float64]] = []
    while nxt:
        start = next(iter(nxt))
        loop = [start]
        cur = start
        prev_dir: tuple[int, int] | None = None
        while True:
            outs = nxt[cur]
            # At a pinch corner (two cells touching diagonally) turn left first so loops
            # stay simple.
            if len(outs) > 1 and prev_dir is not None:
                d0 = prev_dir
                outs.sort(key=lambda b: _turn(d0, (b[0] - cur[0], b[1] - cur[1])))
            b = outs.pop(0)
            if not outs:
                del nxt[cur]
            prev_dir = (b[0] - cur[0], b[1] - cur[1])
            cur = b
            if cur == start:
                break
            loop.append(cur)
        pts = np.array([[xe[i], ye[j]] for i, j in _drop_collinear(loop)])
        loops.append(pts)
    return tuple(loops)


def _turn(d0: tuple[int, int], d1: tuple[int, int]) -> int:
    """0 for a left turn, 1 straight, 2 right (sort key)."""
    cross = d0[0] * d1[1] - d0[1] * d1[0]
    return 0 if cross > 0 else (1 if cross == 0 else 2)


def _drop_collinear(loop: list[tuple[int, int]]) -> list[tuple[int, int]]:
    n = len(loop)
    out = []
    for k in range(n):
        a, b, c = loop[k - 1], loop[k], loop[(k + 1) % n]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) != 0:
            out.append(b)
    return out
