"""Bad arguments of synthesis/atlas get ksynth errors naming them; the memory guard fires first."""

import math
import tracemalloc

import numpy as np
import pytest

from ksynth import synthesis, systems
from ksynth.errors import DomainError, KsynthError, NonFiniteError, NonPositiveError, ShapeError
from ksynth.synthesis import (
    DEFAULT_MAX_MEMORY,
    SynthesisTooLargeError,
    atlas,
    estimate_memory,
)

D = systems.dubins()


def test_huge_resolution_is_refused_before_any_allocation():
    tracemalloc.start()
    try:
        with pytest.raises(SynthesisTooLargeError) as info:
            synthesis(D, 0.0, resolution=100_000)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 2**20  # nothing grid-sized was allocated (the grid would be ~1 TiB)
    msg = str(info.value)
    assert "resolution" in msg and "max_memory" in msg and "GiB" in msg and "4 GiB" in msg
    assert isinstance(info.value, DomainError) and isinstance(info.value, ValueError)


def test_max_memory_keyword():
    assert DEFAULT_MAX_MEMORY == 4 * 2**30
    with pytest.raises(SynthesisTooLargeError, match="max_memory"):
        synthesis(D, 0.0, resolution=41, max_memory=1e6)
    m = synthesis(D, 0.0, resolution=21, max_memory=1e9, curves=False)
    assert m.length.shape == (21, 21)
    with pytest.raises(NonPositiveError, match="max_memory"):
        synthesis(D, 0.0, resolution=21, max_memory=0)
    # 2001² Reeds–Shepp fits the default; 5001² does not (it needed ~18 GB before)
    assert estimate_memory(systems.reeds_shepp(), 2001) < DEFAULT_MAX_MEMORY
    assert estimate_memory(systems.reeds_shepp(), 5001) > DEFAULT_MAX_MEMORY


@pytest.mark.parametrize("make", [systems.dubins, systems.reeds_shepp])
def test_estimate_bounds_the_measured_peak(make):
    # tracemalloc sees every numpy array of the call; the estimate must cover its peak
    s = make()
    synthesis(s, 0.3, resolution=11)  # compile outside the measurement
    tracemalloc.start()
    try:
        synthesis(s, 1.0, resolution=301)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= estimate_memory(s, 301)


def test_atlas_memory_guard():
    with pytest.raises(SynthesisTooLargeError, match="resolution"):
        atlas(systems.reeds_shepp(), np.linspace(0, 1, 100), resolution=2001)


@pytest.mark.parametrize(
    ("kwargs", "error", "name"),
    [
        ({"resolution": 1}, DomainError, "resolution"),
        ({"resolution": 0}, DomainError, "resolution"),
        ({"resolution": -5}, DomainError, "resolution"),
        ({"resolution": 2.5}, DomainError, "resolution"),
        ({"resolution": 10.0}, DomainError, "resolution"),
        ({"resolution": math.nan}, NonFiniteError, "resolution"),
        ({"resolution": math.inf}, NonFiniteError, "resolution"),
        ({"resolution": True}, DomainError, "resolution"),
        ({"resolution": "many"}, DomainError, "resolution"),
        ({"resolution": None}, DomainError, "resolution"),
        ({"resolution": (10, 20, 30)}, ShapeError, "resolution"),
        ({"resolution": (10, 1)}, DomainError, "resolution"),
        ({"extent": (1, 1, 0, 2)}, DomainError, "extent"),
        ({"extent": (2, 1, 0, 2)}, DomainError, "extent"),
        ({"extent": (0, 1, 3, -3)}, DomainError, "extent"),
        ({"extent": (0, math.inf, 0, 1)}, NonFiniteError, "extent"),
        ({"extent": (0, math.nan, 0, 1)}, NonFiniteError, "extent"),
        ({"extent": (0, 1, 0)}, ShapeError, "extent"),
        ({"theta": math.nan}, NonFiniteError, "theta"),
        ({"theta": math.inf}, NonFiniteError, "theta"),
        ({"theta": [0.0, 1.0]}, ShapeError, "theta"),
        ({"theta": "north"}, ShapeError, "theta"),
    ],
)
def test_bad_arguments(kwargs, error, name):
    kw = dict(kwargs)
    theta = kw.pop("theta", 0.0)
    with pytest.raises(error, match=name) as info:
        synthesis(D, theta, **kw)
    assert isinstance(info.value, KsynthError)


def test_pairs_and_defaults_still_work():
    m = synthesis(D, np.float64(0.5), resolution=(11, 7), extent=(-2, 2, -1, 1), curves=False)
    assert m.length.shape == (7, 11)
    m = synthesis(D, 0, resolution=np.int64(5), curves=False)
    assert m.length.shape == (5, 5)
