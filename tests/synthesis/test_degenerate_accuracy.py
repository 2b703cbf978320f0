"""Degenerate-curve points lie where the vanishing segment is zero (to <= 1e-8).

The vanishing segment is read from the closed forms' own segments at each located point
(``reeds_shepp`` / ``dubins`` ``_all_words_segments``, the same numbers ``all_words``
returns the lengths of), not from the map: for each side of the curve, the side's
shortest word there, and its shortest used segment; one of the two sides' words must
have a segment of (almost) zero length, and the two sides' lengths must agree.
"""

import numpy as np
import pytest

from ksynth import dubins, reeds_shepp, synthesis, systems


def _letters(module):
    return module.LETTERS if hasattr(module, "LETTERS") else module.WORDS


@pytest.mark.parametrize(
    ("make", "module", "theta"),
    [(systems.reeds_shepp, reeds_shepp, 1.0), (systems.dubins, dubins, 1.0)],
)
def test_vanishing_segment_at_every_degenerate_point(make, module, theta):
    m = synthesis(make(), theta, resolution=201)
    letters = _letters(module)
    deg = [c for c in m.curves if c.kind == "degenerate"]
    assert deg
    worst = 0.0
    count = 0
    for c in deg:
        st = np.c_[c.points, np.full(len(c.points), theta)]
        lens, segs = module._all_words_segments(st, np.zeros(3), 1.0)
        for k in range(len(st)):
            vanishing, side_len = [], []
            for side in c.sides:
                w = min((module.WORDS.index(n) for n in side), key=lambda i: lens[k, i])
                vanishing.append(np.abs(segs[k, w, : len(letters[w])]).min())
                side_len.append(lens[k, w])
            assert side_len[0] == pytest.approx(side_len[1], rel=1e-9, abs=1e-12)
            worst = max(worst, min(vanishing))
            count += 1
    assert count > 100
    assert worst <= 1e-8
