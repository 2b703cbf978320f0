"""Cells without a shortest path: per-cell status, infimum, one warning, zarr round trip.

Oracles: the Dubins car with only ``L`` and ``R`` relaxes (chattering averages ``L`` and
``R`` to ``S``) to the full Dubins car, so its infimum is ``dubins.distance``, attained
exactly where a Dubins optimum needs no ``S`` (a CCC or CC path). Rotations about one
body point keep that point fixed: only the start that puts it where the goal has it
reaches the goal.
"""

import math
import warnings

import numpy as np
import pytest

from ksynth import Control, System, dubins, synthesis, systems
from ksynth.errors import NoMinimizerError, UnreachableGoalError
from ksynth.synthesis import STATUS, IncompleteSynthesisWarning

LR = System((Control("L", (1.0, 0.0, 1.0)), Control("R", (1.0, 0.0, -1.0))), name="LR")
OK, UNREACHABLE, NO_MINIMIZER = (STATUS.index(s) for s in ("ok", "unreachable", "no_minimizer"))


def _build(system, theta, **kw):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = synthesis(system, theta, **kw)
    return m, [w for w in rec if issubclass(w.category, IncompleteSynthesisWarning)]


@pytest.fixture(scope="module", params=[0.0, 1.0])
def lr_map(request):
    return _build(LR, request.param, extent=(-3, 3, -3, 3), resolution=9)


def test_chattering_cells_are_no_minimizer_with_the_dubins_infimum(lr_map):
    m, warned = lr_map
    assert len(warned) == 1 and "no_minimizer" in str(warned[0].message)
    assert set(np.unique(m.status)) == {OK, NO_MINIMIZER}
    xx, yy = np.meshgrid(m.x, m.y)
    starts = np.stack([xx, yy, np.full_like(xx, m.theta)], -1)
    inf = dubins.distance(starts, (0, 0, 0))
    lens = dubins.all_words(starts, (0, 0, 0))
    ccc = lens[..., [dubins.WORDS.index("LRL"), dubins.WORDS.index("RLR")]].min(-1)
    ok, nm = m.status == OK, m.status == NO_MINIMIZER
    np.testing.assert_allclose(m.infimum, inf, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(m.length[ok], inf[ok], rtol=1e-9, atol=1e-12)
    # attained: a Dubins optimum without S (or the empty path at the goal itself)
    assert np.all((ccc[ok] <= inf[ok] + 1e-9) | (inf[ok] == 0))
    assert np.all(ccc[nm] > inf[nm] + 1e-9)  # the infimum needs S: chattering
    assert np.all(np.isinf(m.length[nm])) and np.all(m.word[nm] == -1)
    j, i = np.argwhere(nm)[0]
    with pytest.raises(NoMinimizerError, match="no_minimizer"):
        m.path(j, i)
    j, i = np.argwhere(ok)[0]
    end = m.path(j, i).end()
    assert np.abs(end[:2]).max() < 1e-9


def test_single_centre_unreachable_but_one_node():
    # both controls turn about the body point (0, 1); from (x, y, π/2) it sits at
    # (x - 1, y), so only the start (1, 1) reaches the goal, by turning -π/2 (time π/2)
    spin = System(
        (Control.rotation((0.0, 1.0), 1.0, "P"), Control.rotation((0.0, 1.0), -1.0, "M")),
        name="spin",
    )
    m, warned = _build(spin, math.pi / 2, extent=(-2, 2, -2, 2), resolution=9)
    assert len(warned) == 1 and "unreachable" in str(warned[0].message)
    xx, yy = np.meshgrid(m.x, m.y)
    reach = np.isclose(xx, 1.0) & np.isclose(yy, 1.0)
    assert reach.sum() == 1
    assert np.all(m.status[reach] == OK) and np.all(m.status[~reach] == UNREACHABLE)
    assert m.length[reach][0] == pytest.approx(math.pi / 2, rel=1e-12)
    assert np.all(np.isinf(m.infimum[~reach])) and np.all(np.isinf(m.length[~reach]))
    assert m.status_counts() == {"ok": 1, "unreachable": 80}
    with pytest.raises(UnreachableGoalError):
        m.path(0, 0)


def test_complete_maps_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", IncompleteSynthesisWarning)
        m = synthesis(systems.dubins(), 0.3, resolution=21)
    assert m.status.dtype == np.int8 and np.all(m.status == OK) and m.ok.all()
    np.testing.assert_array_equal(m.infimum, m.length)


def test_status_and_infimum_round_trip_through_zarr(lr_map, tmp_path):
    pytest.importorskip("xarray")
    pytest.importorskip("zarr")
    from ksynth.synthesis.io import read

    m, _ = lr_map
    m.to_zarr(str(tmp_path / "m.zarr"))
    r = read(tmp_path / "m.zarr")
    assert r.status.dtype == np.int8
    np.testing.assert_array_equal(r.status, m.status)
    np.testing.assert_array_equal(r.infimum, m.infimum)
    np.testing.assert_array_equal(r.length, m.length)


def test_classify_a_chattering_start_raises():
    from ksynth import classify

    # (3, 0, 0) -> origin: the Dubins optimum is S-heavy (LSL / RSR), so L, R only chatter
    with pytest.raises(NoMinimizerError):
        classify(LR, (3.0, 0.5, 0.0))
    r = classify(LR, (0.0, 0.0, 1.0))  # a pure turn: attained
    assert r.sides[0].word != "" and np.isfinite(r.sides[0].length)
