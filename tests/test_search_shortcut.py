"""The search's exact shortcut of rotation segments (``_kernels.search.store.shortcut``).

A rotation about a body-fixed centre by a whole turn is the identity, and by ``φ`` it is
the rotation about the same centre by ``φ - 2π`` (the other way). Oracle: the endpoint of
the original and of the shortened word, each integrated by :class:`ksynth.Path` (the
geometry kernels, not the search's own flow), and the lengths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import Control, Path, System
from ksynth._kernels.search.store import shortcut


def _body(rng):
    """Rotations in opposite pairs about shared random centres (rates of both signs and
    different sizes), a rotation with no partner, and a translation."""
    controls = []
    for k in range(2):
        cx, cy = rng.uniform(-2, 2, 2)
        w1, w2 = rng.uniform(0.3, 1.5), -rng.uniform(0.3, 1.5)
        for w, tag in ((w1, "p"), (w2, "m")):
            # twist of a rotation about body point c at rate w: (w cy, -w cx, w)
            controls.append(Control(f"C{k}{tag}", (w * cy, -w * cx, w)))
    cx, cy = rng.uniform(-2, 2, 2)
    w = rng.uniform(0.3, 1.5)
    controls.append(Control("solo", (w * cy, -w * cx, w)))
    a = rng.uniform(-math.pi, math.pi)
    controls.append(Control("T", (math.cos(a), math.sin(a), 0.0)))
    return System(controls)


@pytest.mark.parametrize("seed", range(40))
def test_shortcut_is_an_exact_shortening(seed):
    rng = np.random.default_rng(seed)
    system = _body(rng)
    tw = np.ascontiguousarray(system.twists)
    n = int(rng.integers(1, 6))
    word = rng.integers(0, len(system.controls), n).astype(np.int64)
    per = np.where(
        tw[word, 2] != 0, 2 * np.pi / np.abs(np.where(tw[word, 2] != 0, tw[word, 2], 1)), 1.0
    )
    dur = rng.uniform(0, 2.5, n) * per  # many segments beyond half a turn, some beyond a turn
    w2, d2 = word.copy(), dur.copy()
    T2 = shortcut(tw, w2, d2, n)
    assert T2 == pytest.approx(d2.sum(), rel=1e-15)
    assert T2 <= dur.sum() * (1 + 1e-15)
    start = rng.uniform(-3, 3, 3)
    a = Path(
        system, start, [(system.controls[u], float(d)) for u, d in zip(word, dur, strict=True)]
    )
    b = Path(system, start, [(system.controls[u], float(d)) for u, d in zip(w2, d2, strict=True)])
    scale = 1 + np.abs(a.end()[:2]).max() + dur.sum()
    assert np.allclose(a.end()[:2], b.end()[:2], rtol=0, atol=1e-12 * scale)
    assert abs(math.remainder(a.end()[2] - b.end()[2], 2 * math.pi)) < 1e-12 * scale
    for u, d in zip(w2, d2, strict=True):
        w = tw[u, 2]
        if w == 0:
            continue
        turn = abs(w) * d
        assert turn < 2 * math.pi + 1e-12
        # no partner (same centre, other sense) would do the same turn in less time
        c = np.array([-tw[u, 1], tw[u, 0]]) / w
        for v in range(len(tw)):
            wv = tw[v, 2]
            if wv * w < 0 and np.allclose(np.array([-tw[v, 1], tw[v, 0]]) / wv, c, atol=1e-12):
                assert d <= (2 * math.pi - turn) / abs(wv) + 1e-12 or turn <= math.pi


def test_far_near_straight_diff_drive_takes_the_short_way():
    """The reported failure: L F L with a final turn of 2π - 1e-10 instead of L F R."""
    from ksynth import shortest_path, systems

    p = shortest_path(systems.differential_drive(), (0, 0, 0), (1e6, 1e-4, 0.0))
    assert p.length == pytest.approx(1e6 + 2e-10, rel=1e-15, abs=1e-9)
    assert p.meta["certificate"]["ok"]
