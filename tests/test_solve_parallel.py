"""``shortest_paths`` over several processes gives the answers of one process, in order."""

from __future__ import annotations

import numpy as np
import pytest

import ksynth
from ksynth import systems
from ksynth.errors import DomainError, UnreachableGoalError


def test_workers_give_the_same_paths_in_order():
    rng = np.random.default_rng(11)
    goals = np.column_stack([rng.uniform(-5, 5, (40, 2)), rng.uniform(-3, 3, 40)])
    dd = systems.differential_drive()
    one = ksynth.shortest_paths(dd, (0, 0, 0), goals, workers=1)
    two = ksynth.shortest_paths(dd, (0, 0, 0), goals, workers=2)
    assert [p.word for p in one] == [p.word for p in two]
    assert [p.length for p in one] == [p.length for p in two]
    for p, g in zip(two, goals, strict=True):
        assert np.allclose(p.end(), g, atol=1e-9) and p.certificate().ok


def test_workers_errors():
    dd = systems.differential_drive()
    for bad in (0, -1, 1.5, True):
        for system in (dd, systems.dubins()):  # checked for closed forms too
            with pytest.raises(DomainError, match="workers"):
                ksynth.shortest_paths(system, (0, 0, 0), np.ones((2, 3)), workers=bad)
    # a failing goal raises in the caller, as one process would
    trans = ksynth.System([ksynth.Control.translation((1, 0), name="F"),
                           ksynth.Control.translation((0, 1), name="U")])  # fmt: skip
    with pytest.raises(UnreachableGoalError):
        ksynth.shortest_paths(trans, (0, 0, 0), [(1, 1, 0), (1, 1, 1.0)], workers=2)
