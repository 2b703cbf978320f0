"""Random bodies: the generic search against a brute force over words and time reversal.

Bodies of 3–6 controls: rotations about centres anywhere in ``[-2, 2]²`` with ``|ω|`` in
0.3–1.5 of both signs, translations of speed 0.3–1.5 in any direction; rotation-only
bodies and bodies with one or several translations. Queries: start in
``[-3, 3]² × [-π, π)``, goal within ±3 of it in each coordinate. Checks, each against an
independent reference:

* never longer than the brute force (``tests/oracles/brute_force.py``: every word of at
  most 3 segments, multistart least squares; its paths are feasible, so an upper bound);
* equal to the time-reversed query (reversed twists, goal → start), which has the same
  optimum;
* a ``NoMinimizerError`` only when no path of the set (brute force) reaches its infimum.

The default size runs in CI (the reported body, whose answers were up to 5.6× too long,
and a few random bodies); ``KSYNTH_STRESS=N`` runs ``N`` random bodies of 20 queries.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from ksynth import Control, System, errors
from ksynth.solve import shortest_path
from oracles import brute_force as bf

RTOL = 1e-6

#: The body of the report: 4 of 50 queries were up to 5.6× too long.
REPORTED = System(
    [
        Control("C0", (-2.467784, 2.342736, 1.276)),
        Control("T1", (0.921, 0.73, 0.0)),
        Control("C2", (1.678527, -2.31246, 1.329)),
        Control("C3", (1.732792, 1.227784, -1.336)),
        Control("C4", (0.138741, -0.359649, -0.449)),
        Control("C5", (-0.35112, 0.44764, -0.76)),
    ],
    name="reported body",
)


def random_body(rng: np.random.Generator, kind: str) -> System:
    """A random body of 3–6 controls of the given kind ("rot", "one", "many")."""
    m = int(rng.integers(3, 7))
    nt = {"rot": 0, "one": 1, "many": int(rng.integers(2, max(3, m - 1)))}[kind]
    nt = min(nt, m - 2)
    ctr = []
    for q in range(m):
        if q < nt:
            sp = rng.uniform(0.3, 1.5)
            a = rng.uniform(-np.pi, np.pi)
            ctr.append(Control(f"T{q}", (sp * np.cos(a), sp * np.sin(a), 0.0)))
        else:
            w = rng.uniform(0.3, 1.5) * (1 if q % 2 else -1) * rng.choice([1, -1])
            cx, cy = rng.uniform(-2, 2, 2)
            ctr.append(Control(f"C{q}", (-w * cy, w * cx, w)))
    return System(ctr, name=f"random {kind} body")


def reversed_body(body: System) -> System:
    return System([Control(c.name, tuple(-np.asarray(c.twist))) for c in body.controls])


def queries(rng: np.random.Generator, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for _ in range(n):
        s = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-np.pi, np.pi)])
        out.append((s, s + rng.uniform(-3, 3, 3)))
    return out


def _answer(body, s, g):
    """("path", length) or ("inf", infimum); other failures propagate."""
    try:
        return "path", shortest_path(body, s, g).length
    except errors.NoMinimizerError as e:
        return "inf", float(e.infimum)  # type: ignore[attr-defined]


def _rel(s, g):
    from ksynth import se2

    return se2.relative(s, g)


def check_body(body, qs, brute=True):
    """Problems found on ``body`` for the queries ``qs`` (empty when all hold)."""
    rev = reversed_body(body)
    bad = []
    for s, g in qs:
        kind, T = _answer(body, s, g)
        kind_r, T_r = _answer(rev, g, s)
        if kind != kind_r or abs(T - T_r) > RTOL * max(T, T_r):
            bad.append(("reversal", s.tolist(), g.tolist(), (kind, T), (kind_r, T_r)))
        if brute:
            ref = bf.shortest(body.twists, _rel(s, g), n_max=3)
            if ref is not None and ref[0] < T * (1 - RTOL):
                what = "longer than brute force" if kind == "path" else "false NoMinimizerError"
                bad.append((what, s.tolist(), g.tolist(), T, ref[0], ref[1]))
    return bad


def test_reported_body_reported_query():
    p = shortest_path(REPORTED, (0.62114, 1.85251, -2.70893), (0.01687, 1.44985, -1.59959))
    assert p.length <= 0.84575 * (1 + 1e-4), (p.word, p.length)


def test_reported_body():
    rng = np.random.default_rng(2024)
    bad = check_body(REPORTED, queries(rng, 12))
    bad += check_body(REPORTED, queries(rng, 40), brute=False)
    assert not bad, bad


@pytest.mark.parametrize(("kind", "seed"), [("rot", 11), ("one", 12), ("many", 13)])
def test_random_bodies(kind, seed):
    rng = np.random.default_rng(seed)
    body = random_body(rng, kind)
    bad = check_body(body, queries(rng, 4))
    bad += check_body(body, queries(rng, 10), brute=False)
    assert not bad, (body.twists.tolist(), bad)


#: Two misses found by 8 000 random-body queries (December 2026), each a search bug, not a
#: sampling limit: ``dpsi=0.01`` missed them too. (a) A structure change whose first
#: differing visit is a translation on its mirror branch (no residual on either side) could
#: not be located, so the root 2e-4 beyond it (C1 C2 T0, 4.8016) was never bracketed and
#: C1 T0 C1 (6.3824) came back. (b) An arc of two controls with one rate passes through the
#: whirl multiplier (k = 0); a segment vanished and reappeared next to it, between two
#: samples with one word, and the root 3e-4 before the vanishing (C1 C2 C1, 4.5430) was
#: missed: ``SearchFailedError``. (c) A middle translation vanishing at a structure
#: change left a visit missing for 2e-13 beside it; the located change then lay within
#: the bisection's tolerance of the sample there, counted as no change, and the bracket
#: beyond it was dropped (T0 C3 C2, 9.4459, found only with ``dpsi=0.01``; 9.6439 before).
MISSES = [
    (
        [(0.7699266775776331, 0.8136978779751456, 0.0),
         (0.1314448531738743, 0.3569048815631394, -1.3643550013070673),
         (-0.6059437341114629, -1.9420470447416533, 1.090405680421353)],
        (-0.35813225951136074, 2.571041906675597, -1.0600114217636722),
        (-3.275502486628071, 3.4759535534334547, 0.059681657644192754),
    ),
    (
        [(-0.5729464336128465, 0.9613090743414486, -0.0),
         (-2.718040017217025, -0.5064286046957958, 1.3801298287260004),
         (2.189100637738938, 1.2955869827276898, 1.3041237982983251)],
        (3.960357455290903, 1.6684534449088786, -1.509361700036371),
        (2.7268765164290674, 0.7286455523834356, -1.5454854259905157),
    ),
    (
        [(1.0908204889626567, 0.044292241969631704, 0.0),
         (0.8216916209118997, -0.8931489122568602, 0.0),
         (-0.03736636535398423, 0.03532315429178042, 0.6551384698719482),
         (0.13888088244317792, -1.3082824663064359, -0.7267337269584467)],
        (0.6541646666402103, -0.35776478294645253, -0.7114209788509145),
        (-0.7959207361742469, 0.8101076571655477, -1.6936846966764154),
    ),
]  # fmt: skip


@pytest.mark.parametrize("case", range(len(MISSES)))
def test_found_misses(case):
    twists, s, g = MISSES[case]
    body = System(
        [Control(f"{'C' if t[2] else 'T'}{q}", t) for q, t in enumerate(twists)], name="miss"
    )
    bad = check_body(body, [(np.array(s), np.array(g))])
    assert not bad, bad


@pytest.mark.skipif(not os.environ.get("KSYNTH_STRESS"), reason="set KSYNTH_STRESS=N")
def test_stress_many_bodies():
    n = int(os.environ["KSYNTH_STRESS"])
    rng = np.random.default_rng(7)
    bad = []
    for b in range(n):
        body = random_body(rng, ("rot", "one", "many")[b % 3])
        for item in check_body(body, queries(rng, 20)):
            bad.append((body.twists.tolist(), item))
    assert not bad, (len(bad), bad[:5])
