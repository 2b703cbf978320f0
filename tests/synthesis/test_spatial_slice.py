"""Synthesis of spatial systems on a plane of start positions (``synthesis.spatial``).

Oracles: a planar control set written in 3-D on the ``xy`` plane is the planar problem, so
every node equals the Dubins closed form; the airplane's pitch controls ``U``, ``D`` and
``S`` alone are a Dubins car in the ``xz`` plane, so on that plane the airplane is never
slower than the planar closed form; every node's path reaches the goal.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import ksynth
from ksynth import Control, System, systems
from ksynth.errors import DimensionMismatchError, DomainError
from ksynth.synthesis import STATUS, spatial_synthesis


def _embed(U2: System) -> System:
    return System(
        tuple(Control(c.name, (c.twist[0], c.twist[1], 0, 0, 0, c.twist[2])) for c in U2.controls)
    )


@pytest.mark.parametrize("theta", [0.7, -2.0])
def test_embedded_dubins_slice_is_the_planar_closed_form(theta: float) -> None:
    U = _embed(systems.dubins())
    # verify="boundary": the continuation carries the words, full searches only on
    # lattices and beside changes of word
    s = spatial_synthesis(U, plane="xy", extent=(-3, 3, -2.5, 2.5), resolution=(17, 15),
                          orientation=(0, 0, theta), verify="boundary")  # fmt: skip
    assert s.searches < s.word.size  # the continuation labelled the other nodes itself
    X, Y = np.meshgrid(s.x, s.y)
    ref = ksynth.dubins.distance(np.stack([X, Y, np.full_like(X, theta)], -1), (0, 0, 0))
    assert (s.status == STATUS.index("ok")).all()
    np.testing.assert_allclose(s.length, ref, rtol=1e-8, atol=1e-10)
    for j, i in [(0, 0), (7, 8), (14, 16)]:
        p = s.path(j, i)
        assert np.abs(p.end() - np.eye(4)).max() < 1e-9
        assert p.length == pytest.approx(ref[j, i], rel=1e-8)


def test_airplane_pitch_plane_is_never_slower_than_planar_dubins() -> None:
    s = ksynth.synthesis(systems.airplane(), plane="xz", extent=(-2.5, 2.5, -2.5, 2.5),
                         resolution=3)  # fmt: skip
    X, Z = np.meshgrid(s.x, s.y)
    planar = ksynth.dubins.distance(np.stack([X, Z, np.zeros_like(X)], -1), (0, 0, 0))
    solved = np.isfinite(s.infimum)
    assert solved.all()
    assert (s.infimum <= planar * (1 + 1e-9) + 1e-12).all()
    assert (s.infimum >= np.hypot(X, Z) * (1 - 1e-12)).all()
    for j in range(len(s.y)):
        for i in range(len(s.x)):
            assert np.abs(s.path(j, i).end() - np.eye(4)).max() < 1e-9


def test_spatial_slice_bad_input() -> None:
    U = systems.airplane()
    with pytest.raises(DomainError, match="plane"):
        ksynth.synthesis(U, plane="xw")
    with pytest.raises(DimensionMismatchError, match="theta"):
        ksynth.synthesis(U, 0.5)
    with pytest.raises(DomainError, match="theta"):
        ksynth.synthesis(systems.dubins())
    with pytest.raises(DomainError, match="resolution"):
        ksynth.synthesis(U, resolution=1)
    with pytest.raises(DomainError, match="verify"):
        spatial_synthesis(U, verify="some")


def test_cli_maps_a_spatial_plane(tmp_path: Any, capsys: Any) -> None:
    import json

    from ksynth.cli import main

    f = tmp_path / "car3d.json"
    f.write_text(json.dumps(_embed(systems.dubins()).to_dict()))
    out = tmp_path / "slice.png"
    rc = main(["synthesis", str(f), "--plane", "xy", "--extent", "-2", "2", "-2", "2",
               "--resolution", "5", "--orientation", "0", "0", "0.5", "--out", str(out)])  # fmt: skip
    assert rc == 0 and out.stat().st_size > 0
    text = capsys.readouterr().out
    assert "starts on the xy plane, 5 x 5 nodes" in text and "ok            25 nodes" in text


@pytest.mark.parametrize("suffix", [".zarr", ".nc"])
def test_stored_slice_round_trips(tmp_path: Any, suffix: str) -> None:
    pytest.importorskip("xarray")
    from ksynth.synthesis.spatial_io import read

    U = _embed(systems.dubins())
    s = spatial_synthesis(U, plane="xy", extent=(-2, 2, -2, 2), resolution=(5, 4),
                          orientation=(0, 0, 0.4), verify="boundary")  # fmt: skip
    f = tmp_path / f"slice{suffix}"
    s.write(str(f))
    r = read(f)
    assert (r.plane, r.free_orientation, r.words, r.searches) == (
        s.plane, s.free_orientation, s.words, s.searches)  # fmt: skip
    assert r.system.controls == s.system.controls
    for name in ("orientation", "x", "y", "word", "length", "infimum", "status", "durations", "mu"):
        np.testing.assert_array_equal(getattr(r, name), getattr(s, name), err_msg=name)
    # the read slice's paths are the computed ones and reach the goal
    p = r.path(1, 2)
    np.testing.assert_allclose(p.end(), np.eye(4), atol=1e-9)
    assert p.length == pytest.approx(s.length[1, 2], rel=1e-12)


def test_cli_spatial_data(tmp_path: Any) -> None:
    pytest.importorskip("xarray")
    import json

    from ksynth.cli import main
    from ksynth.synthesis.spatial_io import read

    f = tmp_path / "car3d.json"
    f.write_text(json.dumps(_embed(systems.dubins()).to_dict()))
    store = tmp_path / "slice.zarr"
    rc = main(["synthesis", str(f), "--plane", "xy", "--extent", "-2", "2", "-2", "2",
               "--resolution", "3", "--data", str(store)])  # fmt: skip
    assert rc == 0
    s = read(store)
    assert s.length.shape == (3, 3) and np.all(np.isfinite(s.length))
