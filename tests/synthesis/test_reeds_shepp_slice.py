"""Reeds–Shepp θ-slices: labels against the closed form; the distance is continuous (no jumps)."""

import numpy as np
import pytest

from ksynth import reeds_shepp, systems
from ksynth.synthesis import synthesis


@pytest.fixture(scope="module")
def rs0():
    return synthesis(systems.reeds_shepp(1.0), 0.0, extent=(-4, 4, -4, 4), resolution=81)


def test_labels_equal_shortest(rs0):
    m = rs0
    xx, yy = np.meshgrid(m.x, m.y)
    sp = reeds_shepp.shortest(np.stack([xx, yy, 0 * xx], -1), (0, 0, 0))
    np.testing.assert_allclose(m.length, sp.length, rtol=1e-12, atol=1e-14)
    for j in range(0, len(m.y), 4):
        for i in range(0, len(m.x), 4):
            assert set(sp.tie_names((j, i))) == set(m.label(j, i))


def test_no_jump_curves_and_cuts_have_equal_lengths(rs0):
    m = rs0
    assert not [c for c in m.curves if c.kind == "jump"]
    assert [c for c in m.curves if c.kind == "cut"]
    for c in m.curves:
        if c.kind != "cut":
            continue
        L = reeds_shepp.all_words(np.c_[c.points, np.zeros(len(c.points))], (0, 0, 0))
        a = [reeds_shepp.WORDS.index(w) for w in c.sides[0]]
        b = [reeds_shepp.WORDS.index(w) for w in c.sides[1]]
        np.testing.assert_allclose(L[:, a].min(1), L[:, b].min(1), rtol=0, atol=1e-8)


def test_families_of_references_5_4(rs0):
    # CSC for |x| >~ 2; C|Cu Cu|C near the y axis for 0 < |y| < 2.4; S on y = 0
    from ksynth.reeds_shepp import FAMILIES, WORDS

    m = rs0

    def families(j, i):
        return {FAMILIES[WORDS.index(w)] for w in m.label(j, i)}

    i4 = int(np.argmin(np.abs(m.x - 3.8)))
    j1 = int(np.argmin(np.abs(m.y - 1.0)))
    assert families(j1, i4) == {"CSC"}
    i0 = int(np.argmin(np.abs(m.x - 0.1)))
    assert "C|CuCu|C" in families(j1, i0)
    j3 = int(np.argmin(np.abs(m.y - 3.5)))
    assert "C|C(pi/2)SC(pi/2)|C" in families(j3, i0)
    j0 = int(np.argmin(np.abs(m.y)))
    assert abs(m.y[j0]) < 1e-12
    for i in range(0, len(m.x), 7):
        assert m.length[j0, i] == pytest.approx(abs(m.x[i]), abs=1e-12)


def test_symmetric_in_x_and_y(rs0):
    m = rs0
    np.testing.assert_allclose(m.length, m.length[::-1, :], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(m.length, m.length[:, ::-1], rtol=1e-12, atol=1e-14)
