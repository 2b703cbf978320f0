"""Regions of a synthesis map as vector polygons bounded by the switching curves.

:class:`~ksynth.synthesis.regions.Region` outlines follow the grid cells (a staircase half a
cell from the true boundary). Here the boundaries are the located switching curves
themselves (accurate to about 1e-8 where traced): the curves and the frame of the slice
are noded into a planar graph (``shapely.node``), its faces are formed
(``shapely.polygonize``), and each face takes the label held by most grid nodes inside it.
Faces of one label are merged. Where two labels meet and no curve was located within a
grid cell (a boundary the curve finder did not report), the cell edges between them close
the faces instead (the staircase of :class:`~ksynth.synthesis.regions.Region`, there only);
curve ends that stop short are extended along their last direction by up to ``snap`` to
meet them. A label of measure zero (a ray of nodes where words tie, with no curve
reported along it) can leave a sliver a cell or two long beside that ray.

Needs shapely (``pip install 'ksynth[data]'``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .map import SynthesisMap

__all__ = ["agrees_with_grid", "vector_regions"]


def _pieces(points: np.ndarray, gap: float) -> list[np.ndarray]:
    """Split a curve's ordered points where consecutive points are more than ``gap`` apart."""
    if len(points) < 2:
        return []
    d = np.hypot(*np.diff(points, axis=0).T)
    cuts = np.flatnonzero(d > gap) + 1
    return [p for p in np.split(points, cuts) if len(p) >= 2]


def _extend(p: np.ndarray, by: float) -> np.ndarray:
    """The polyline with both ends pushed out by ``by`` along their end directions."""
    out = p.copy()
    for end, nxt in ((0, 1), (-1, -2)):
        v = p[end] - p[nxt]
        n = float(np.hypot(*v))
        if n > 0:
            out[end] = p[end] + v / n * by
    return out


def _uncovered_edges(m: SynthesisMap, cell: float) -> list[Any]:
    """Cell edges between nodes of different labels with no curve point within a cell."""
    import shapely
    from scipy.spatial import cKDTree

    x, y, tie = m.x, m.y, m.tie
    hx = 0.5 * (x[1] - x[0]) if len(x) > 1 else 0.5
    hy = 0.5 * (y[1] - y[0]) if len(y) > 1 else 0.5
    jj, ii = np.nonzero(tie[:, 1:] != tie[:, :-1])  # vertical edges at x between ii, ii+1
    xm = 0.5 * (x[ii] + x[ii + 1])
    seg_v = np.stack([np.stack([xm, y[jj] - hy], -1), np.stack([xm, y[jj] + hy], -1)], 1)
    jj, ii = np.nonzero(tie[1:, :] != tie[:-1, :])  # horizontal edges
    ym = 0.5 * (y[jj] + y[jj + 1])
    seg_h = np.stack([np.stack([x[ii] - hx, ym], -1), np.stack([x[ii] + hx, ym], -1)], 1)
    segs = np.concatenate([seg_v, seg_h]) if len(seg_v) + len(seg_h) else np.zeros((0, 2, 2))
    pts = [np.asarray(c.points) for c in m.curves if len(c.points)]
    if pts and len(segs):
        d, _ = cKDTree(np.concatenate(pts)).query(segs.mean(axis=1))
        segs = segs[d > cell]
    if not len(segs):
        return []
    return list(shapely.get_parts(shapely.line_merge(shapely.MultiLineString(list(segs)))))


def vector_regions(m: SynthesisMap, *, snap: float | None = None) -> dict[frozenset[str], Any]:
    """The regions of ``m`` as shapely (Multi)Polygons bounded by its switching curves.

    Parameters
    ----------
    m : SynthesisMap
        A computed slice (its ``curves`` and grid labels ``tie``).
    snap : float, optional
        How far a curve end may be extended to meet another curve (length units). Default
        two grid cells or 2 % of the frame's width, whichever is larger (curves stop short
        of their junctions by about a fixed distance, not a fixed number of cells).

    Returns
    -------
    dict
        Label (frozenset of tied words) → polygon; the polygons tile the slice's frame.

    Examples
    --------
    >>> import ksynth
    >>> from ksynth.synthesis.vector import vector_regions
    >>> m = ksynth.synthesis(ksynth.systems.dubins(), 0.0, resolution=41)
    >>> shapes = vector_regions(m)
    >>> round(sum(s.area for s in shapes.values()), 6)  # the 8 × 8 frame, tiled
    64.0
    """
    import shapely
    import shapely.ops

    x, y = m.x, m.y
    dx = float(x[1] - x[0]) if len(x) > 1 else 1.0
    dy = float(y[1] - y[0]) if len(y) > 1 else 1.0
    cell = max(dx, dy)
    x0, x1, y0, y1 = m.extent
    snap = max(2.0 * cell, 0.02 * (x1 - x0)) if snap is None else float(snap)
    frame = shapely.box(x0, y0, x1, y1)
    pieces = [_extend(p, snap) for c in m.curves for p in _pieces(np.asarray(c.points), 2.5 * cell)]
    lines = [shapely.LineString(p) for p in pieces]
    lines.append(frame.exterior)
    lines.extend(_uncovered_edges(m, cell))
    # a curve end that meets no other line (a cusp: the ends run side by side) is joined
    # to the nearest other line within ``snap``
    for k, p in enumerate(pieces):
        others = shapely.union_all([g for q, g in enumerate(lines) if q != k])
        for e in (p[0], p[-1]):
            pt = shapely.Point(e)
            if 0.0 < shapely.distance(pt, others) <= snap:
                a, b = shapely.ops.nearest_points(pt, others)
                lines.append(shapely.LineString([(a.x, a.y), (b.x, b.y)]))
    noded = shapely.node(shapely.intersection(shapely.GeometryCollection(lines), frame))
    faces = list(shapely.get_parts(shapely.polygonize(shapely.get_parts(noded))))
    # label each face by the majority of the grid nodes inside it
    X, Y = np.meshgrid(x, y)
    px, py, lab = X.ravel(), Y.ravel(), m.tie.ravel()
    out: dict[int, list[Any]] = {}
    for f in faces:
        inside = shapely.contains_xy(f, px, py)
        if inside.any():
            vals, counts = np.unique(lab[inside], return_counts=True)
            j = int(vals[np.argmax(counts)])
        else:  # a sliver between curves: the node nearest its inside point
            q = f.representative_point()
            j = int(lab[np.argmin((px - q.x) ** 2 + (py - q.y) ** 2)])
        out.setdefault(j, []).append(f)
    return {m.tie_classes[j]: shapely.union_all(fs) for j, fs in out.items()}


def agrees_with_grid(m: SynthesisMap, shapes: dict[frozenset[str], Any]) -> bool:
    """Whether each label's polygon area is within half a cell along its outline of the area
    of its grid cells (a face that failed to close merges two labels and fails this)."""
    cell = float(max(m.x[1] - m.x[0], m.y[1] - m.y[0])) if len(m.x) > 1 else 1.0
    for r in m.regions:
        va = shapes[r.label].area if r.label in shapes else 0.0
        if abs(va - r.area) > 0.5 * cell * r.to_shapely().length + 1e-9:
            return False
    return True
