"""Asymmetric bodies: the generic search against a brute force over words, and invariances.

The brute force (``tests/oracles/brute_force.py``) solves the endpoint equations of every
word of at most 3 segments by multistart Gauss–Newton and ``scipy.optimize.least_squares``;
it knows nothing of multipliers. On bodies whose optimal paths have at most 3 segments it
is exact; elsewhere it is an upper bound.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ksynth import Control, System, errors, se2
from ksynth.solve import shortest_path
from oracles import brute_force as bf

RTOL = 1e-8

#: Different left and right radii (1 and 2), forward only.
LOPSIDED = System(
    (
        Control.rotation((0, 1), 1.0, "L"),
        Control.rotation((0, -2), -0.5, "R"),
        Control("S", (1.0, 0.0, 0.0)),
    ),
    name="lopsided car",
)
#: Rotation centres off the body axes; the translation is the rotations' ω = 0 average, so
#: nothing chatters.
OFFAXIS = System(
    (
        Control.rotation((0.3, 1.0), 1.0, "L"),
        Control.rotation((-0.2, -1.5), -0.8, "R"),
        Control("S", (10 / 9, -2 / 9, 0.0)),
    ),
    name="off-axis car",
)
#: One translation and one rotation (turns left only).
LEFT_ONLY = System(
    (Control.rotation((0, 1), 1.0, "L"), Control("S", (1.0, 0.0, 0.0))), name="left-only car"
)
#: Rotations only, both counter-clockwise, different centres and rates.
ROT_ONLY = System(
    (Control.rotation((0, 1), 1.0, "a"), Control.rotation((1, -1), 0.7, "b")), name="rotor"
)


def _goals(n, seed, radius):
    rng = np.random.default_rng(seed)
    r = np.where(np.arange(n) % 2 == 0, radius, 0.5 * radius)
    return np.stack(
        [rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-np.pi, np.pi, n)], axis=-1
    )


@pytest.mark.parametrize(
    ("body", "n", "seed"), [(LOPSIDED, 100, 1), (OFFAXIS, 100, 2), (LEFT_ONLY, 100, 3)]
)
def test_agrees_with_brute_force(body, n, seed):
    for g in _goals(n, seed, 5.0):
        p = shortest_path(body, (0, 0, 0), g)
        assert p.meta["method"] == "pmp" and p.certificate().ok
        ref = bf.shortest(body.twists, g, n_max=3)
        assert ref is not None
        # the brute force's paths are feasible: never shorter than the optimum
        assert p.length <= ref[0] * (1 + RTOL) + 1e-12, (g.tolist(), p.word, p.length, ref)
        # and complete for words of at most 3 segments
        if len(p) <= 3:
            assert p.length == pytest.approx(ref[0], rel=RTOL), (g.tolist(), p.word, ref)


def test_rotations_only_upper_bound():
    """Optimal paths of two rotations may need more than 3 segments: brute force bounds."""
    for g in _goals(25, 4, 3.0):
        p = shortest_path(ROT_ONLY, (0, 0, 0), g)
        assert p.certificate().ok
        ref = bf.shortest(ROT_ONLY.twists, g, n_max=3)
        if ref is not None:
            assert p.length <= ref[0] * (1 + RTOL) + 1e-12


# ---------------------------------------------------------------------------------------
# metamorphic tests: transformations of the body or the queries with a known effect
# ---------------------------------------------------------------------------------------
def _negated(body):
    return System(tuple(c.reversed(c.name + "~") for c in body), name=f"-{body.name}")


def _mirrored(body):
    return System(
        tuple(Control(c.name, (c.twist[0], -c.twist[1] + 0.0, -c.twist[2] + 0.0)) for c in body),
        name=f"mirror {body.name}",
    )


def _reframed(body, h):
    """The same body seen from a body frame ``h`` (twists ``Ad_{h⁻¹}``)."""
    ca, sa = math.cos(h[2]), math.sin(h[2])
    out = []
    for c in body:
        vx, vy, w = c.twist
        ux, uy = vx - w * h[1], vy + w * h[0]  # velocity of the point h, body axes
        out.append(Control(c.name, (ca * ux + sa * uy, -sa * ux + ca * uy, w)))
    return System(tuple(out), name=f"reframed {body.name}")


def _mirror(q):
    return np.array([q[0], -q[1], -q[2]])


@pytest.mark.parametrize("body", [LOPSIDED, OFFAXIS, ROT_ONLY])
def test_invariances(body):
    rng = np.random.default_rng(7)
    neg, mir = _negated(body), _mirrored(body)
    h = np.array([0.35, -0.6, 1.1])
    ref = _reframed(body, h)
    for _ in range(12):
        a = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-np.pi, np.pi)])
        b = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-np.pi, np.pi)])
        T = shortest_path(body, a, b).length
        g = np.array([rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-np.pi, np.pi)])
        # left-invariance
        assert shortest_path(body, se2.compose(g, a), se2.compose(g, b)).length == pytest.approx(
            T, rel=RTOL
        )
        # time reversal: run backwards with every twist negated
        assert shortest_path(neg, b, a).length == pytest.approx(T, rel=RTOL)
        # mirror y → -y of the body and of both poses
        assert shortest_path(mir, _mirror(a), _mirror(b)).length == pytest.approx(T, rel=RTOL)
        # a different body frame: poses q ∘ h
        assert shortest_path(ref, se2.compose(a, h), se2.compose(b, h)).length == pytest.approx(
            T, rel=RTOL
        )


def test_scaling():
    """Twice the speeds and rates halve the time; lengths scaled by 3 keep it."""
    fast = System(tuple(Control(c.name, tuple(2 * v for v in c.twist)) for c in LOPSIDED))
    big = System(
        tuple(Control(c.name, (3 * c.twist[0], 3 * c.twist[1], c.twist[2])) for c in LOPSIDED)
    )
    for g in _goals(10, 9, 4.0):
        T = shortest_path(LOPSIDED, (0, 0, 0), g).length
        assert shortest_path(fast, (0, 0, 0), g).length == pytest.approx(T / 2, rel=RTOL)
        g3 = np.array([3 * g[0], 3 * g[1], g[2]])
        assert shortest_path(big, (0, 0, 0), g3).length == pytest.approx(T, rel=RTOL)


def test_restriction_never_shortens():
    for g in _goals(15, 10, 4.0):
        full = shortest_path(LOPSIDED, (0, 0, 0), g).length
        sub = System((LOPSIDED["L"], LOPSIDED["S"]), name="sub")
        assert shortest_path(sub, (0, 0, 0), g).length >= full * (1 - RTOL)


def test_chattering_body_reports_infimum():
    """Off-axis rotations with a translation that is not their average: where the relaxed
    optimum runs the average, no path attains it."""
    body = System(
        (OFFAXIS["L"], OFFAXIS["R"], Control("S", (1.0, 0.2, 0.0))), name="chattering car"
    )
    seen = 0
    for g in _goals(20, 11, 5.0):
        try:
            p = shortest_path(body, (0, 0, 0), g)
        except errors.NoMinimizerError as exc:
            seen += 1
            assert "chattering" in str(exc)
            # the infimum is below every path the body has: the brute force's included
            ref = bf.shortest(body.twists, g, n_max=3)
            assert ref is None or exc.infimum <= ref[0] * (1 + RTOL)  # type: ignore[attr-defined]
        else:
            assert p.certificate().ok
    assert seen > 0
