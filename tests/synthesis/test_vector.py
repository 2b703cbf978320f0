"""Regions as vector polygons bounded by the switching curves (``synthesis.vector``).

Oracles: the grid labels of the map, which come from the exact closed forms node by node
(Dubins, Reeds–Shepp) or the Balkcom–Mason-checked continuation (diff drive), and plain
geometry: the polygons tile the frame without overlap, every node away from the curves
lies in the polygon of its own label, and each label's area agrees with its cells' area to
within half a cell along its outline.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

shapely = pytest.importorskip("shapely")

import ksynth  # noqa: E402
from ksynth import systems  # noqa: E402
from ksynth.synthesis.vector import agrees_with_grid, vector_regions  # noqa: E402

CASES = [
    (systems.dubins, 0.0, 61),
    (systems.dubins, 0.0, 301),  # the demo's slice, finely: curves stop short of junctions
    (systems.dubins, 1.0, 61),
    (systems.dubins, -2.5, 61),
    (systems.reeds_shepp, 1.0, 61),
    (systems.reeds_shepp, np.pi, 41),
    (systems.differential_drive, 0.5, 41),
]


@pytest.mark.parametrize(("factory", "theta", "res"), CASES)
def test_vector_regions_tile_and_agree_with_the_grid(factory, theta, res):
    m = ksynth.synthesis(factory(), theta, resolution=res)
    shapes = vector_regions(m)
    x0, x1, y0, y1 = m.extent
    frame = (x1 - x0) * (y1 - y0)
    total = sum(s.area for s in shapes.values())
    union = shapely.union_all(list(shapes.values())).area
    assert total == pytest.approx(frame, rel=1e-9)
    assert union == pytest.approx(total, rel=1e-9)  # no overlaps
    assert agrees_with_grid(m, shapes)
    cell = float(m.x[1] - m.x[0])
    for r in m.regions:
        va = shapes[r.label].area if r.label in shapes else 0.0
        assert abs(va - r.area) <= 0.5 * cell * r.to_shapely().length + 1e-9, r.name
    # nodes farther than 1.5 cells from every curve lie in (or on the frame edge of) their
    # own label's polygon
    pts = np.concatenate([np.asarray(c.points) for c in m.curves if len(c.points)])
    X, Y = np.meshgrid(m.x, m.y)
    nodes = np.stack([X.ravel(), Y.ravel()], -1)
    d, _ = cKDTree(pts).query(nodes)
    far = d > 1.5 * cell
    lab = m.tie.ravel()
    wrong = 0
    thin = {r.label for r in m.regions if r.area <= 0.5 * cell * r.to_shapely().length}
    for j, label in enumerate(m.tie_classes):
        sel = far & (lab == j)
        if not sel.any() or label in thin:
            continue  # no wider than a cell: a ray of tied nodes (a curve), not a face
        inside = shapely.intersects_xy(shapes[label], nodes[sel, 0], nodes[sel, 1])
        wrong += int((~inside).sum())
    assert wrong == 0


def test_plot_map_draws_vector_regions():
    import matplotlib

    matplotlib.use("Agg")
    m = ksynth.synthesis(systems.dubins(), 0.0, resolution=81)
    ax = m.plot(vector=True)
    assert len(ax.patches) >= 4 and not ax.images
    ax2 = m.plot(vector=False)
    assert ax2.images


def test_agrees_with_grid_detects_a_merged_face():
    m = ksynth.synthesis(systems.dubins(), 1.0, resolution=61)
    shapes = vector_regions(m)
    assert agrees_with_grid(m, shapes)
    big = sorted(shapes, key=lambda k: -shapes[k].area)
    merged = dict(shapes)
    merged[big[0]] = shapely.union(shapes[big[0]], shapes[big[1]])
    del merged[big[1]]  # what a face that fails to close does
    assert not agrees_with_grid(m, merged)
