"""``SynthesisMap.control_at``: the feedback law read from a map, against fresh queries.

Oracles: the Dubins and Reeds–Shepp closed forms' own ``shortest_path`` from the grid
node's start (independent of the map's all-word tables and tie rule), and for a map by
continuation the generic search from the node.
"""

from __future__ import annotations

import numpy as np
import pytest

import ksynth
from ksynth import systems
from ksynth.errors import DomainError, NonFiniteError, ShapeError


def _first(path: ksynth.Path) -> str:
    return next(n for n, t in zip(path.names, path.durations, strict=True) if t > 0)


@pytest.mark.parametrize("name", ["dubins", "reeds_shepp"])
def test_closed_form_maps_give_the_first_control_of_the_optimum(name: str) -> None:
    system = getattr(systems, name)()
    closed = getattr(ksynth, name)
    rng = np.random.default_rng(8)
    checked = 0
    for theta in (0.0, 1.3, -2.4):
        m = ksynth.synthesis(system, theta=theta, extent=(-3, 3, -2, 2), resolution=41)
        j = rng.integers(0, len(m.y), 300)
        i = rng.integers(0, len(m.x), 300)
        # off the node by less than half a step: the same node
        dx = rng.uniform(-0.45, 0.45, 300) * (m.x[1] - m.x[0])
        dy = rng.uniform(-0.45, 0.45, 300) * (m.y[1] - m.y[0])
        got = m.control_at(m.x[i] + dx, m.y[j] + dy)
        assert got.shape == (300,)
        for g, jj, ii in zip(got, j, i, strict=True):
            start = (m.x[ii], m.y[jj], theta)
            if np.hypot(*start[:2]) < 1e-12 and theta == 0.0:
                assert g == ""
                continue
            if len(m.label(jj, ii)) > 1:
                continue  # a tie: either word's first control is optimal
            ref = closed.shortest_path(start, (0, 0, 0))
            assert g == _first(ref), (name, theta, start, m.label(jj, ii), ref.word)
            checked += 1
    assert checked > 450  # of 900 (θ = 0 has the large tied LSL = RSR region)


def test_map_by_continuation_and_shapes() -> None:
    dd = systems.differential_drive()
    m = ksynth.synthesis(dd, theta=0.4, extent=(-2, 2, -2, 2), resolution=15)
    X, Y = np.meshgrid(m.x, m.y)
    got = m.control_at(X, Y)
    assert got.shape == X.shape
    rng = np.random.default_rng(3)
    for _ in range(25):
        j, i = int(rng.integers(0, len(m.y))), int(rng.integers(0, len(m.x)))
        if len(m.label(j, i)) > 1:
            continue
        ref = ksynth.shortest_path(dd, (m.x[i], m.y[j], 0.4), (0, 0, 0))
        assert got[j, i] == _first(ref)
    assert m.control_at(0.0, m.y[:, None]).shape == (len(m.y), 1)  # broadcasting
    with pytest.raises(DomainError, match="x"):
        m.control_at(2.5, 0.0)
    with pytest.raises(DomainError, match="y"):
        m.control_at(0.0, -3.0)
    with pytest.raises(NonFiniteError):
        m.control_at(np.nan, 0.0)
    with pytest.raises(ShapeError):
        m.control_at([0.0, 1.0], [0.0, 1.0, 0.5])
