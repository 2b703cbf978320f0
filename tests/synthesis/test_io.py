"""Synthesis maps round-trip through xarray, netCDF and zarr."""

import numpy as np
import pytest

from ksynth import synthesis, systems
from ksynth.synthesis.io import from_xarray, read

pytest.importorskip("xarray")


@pytest.fixture(scope="module")
def m():
    return synthesis(systems.dubins(0.8), 0.4, extent=(-3, 3, -3, 3), resolution=41)


def same(a, b):
    for f in ("x", "y", "word", "length", "tie", "k", "c", "segments", "status", "infimum"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    assert a.tie_classes == b.tie_classes and a.words == b.words and a.system == b.system
    assert a.theta == b.theta and len(a.curves) == len(b.curves)
    for p, q in zip(a.curves, b.curves, strict=True):
        assert p.kind == q.kind and p.sides == q.sides
        np.testing.assert_array_equal(p.points, q.points)
        np.testing.assert_array_equal(p.tangents, q.tangents)
        np.testing.assert_array_equal(p.tangent_known, q.tangent_known)
    assert [r.label for r in a.regions] == [r.label for r in b.regions]


def test_xarray_round_trip(m):
    ds = m.to_xarray()
    assert ds["length"].dims == ("theta", "y", "x") and ds.sizes["theta"] == 1
    assert "goal at the origin" in ds.attrs["convention"]
    same(m, from_xarray(ds))


def test_netcdf_and_zarr(m, tmp_path):
    m.to_netcdf(str(tmp_path / "m.nc"))
    same(m, read(tmp_path / "m.nc"))
    pytest.importorskip("zarr")
    m.to_zarr(str(tmp_path / "m.zarr"))
    same(m, read(tmp_path / "m.zarr"))


def test_regions_to_shapely_cover_the_grid(m):
    shapely = pytest.importorskip("shapely")
    total = sum(r.to_shapely().area for r in m.regions)
    dx, dy = m.x[1] - m.x[0], m.y[1] - m.y[0]
    assert total == pytest.approx(len(m.x) * len(m.y) * dx * dy)
    r = max(m.regions, key=lambda r: r.area)
    xx, yy = np.meshgrid(m.x, m.y)
    assert np.array_equal(shapely.contains_xy(r.to_shapely(), xx, yy), r.mask)


def test_plot_draws(m):
    import matplotlib

    matplotlib.use("Agg")
    ax = m.plot()
    # the convention is stated once, above the figure, and the slice in the axes title
    assert "goal at the origin" in ax.figure.texts[0].get_text()
    assert "θ = " in ax.get_title()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("jump" in t for t in labels) and any("cut" in t for t in labels)


def test_one_name_one_thing():
    # ksynth.synthesis is the subpackage and calls as the function; ksynth.se2 imports
    import importlib

    import ksynth

    pkg = importlib.import_module("ksynth.synthesis")
    assert ksynth.synthesis is pkg and callable(pkg)
    assert ksynth.synthesis.atlas is not None and ksynth.synthesis.io.read is not None
    m = ksynth.synthesis(ksynth.systems.dubins(), 0.5, resolution=7)
    assert isinstance(m, ksynth.SynthesisMap)
    assert importlib.import_module("ksynth.se2") is ksynth.se2
    assert importlib.import_module("ksynth.se3") is ksynth.se3
