"""The airplane search against feasible paths found by an independent oracle (issue 16).

``ksynth.shortest_path(systems.airplane(), start, goal)`` is compared on random queries
with upper bounds from ``tests/oracles/se3_words.py`` (numpy/scipy only: closed-form
exponentials, batched Levenberg–Marquardt on the durations of fixed words, checked with
``scipy.linalg.expm``; nothing of ksynth's search or kernels):

(a) full-pose goals, each the end of a random flight of 5–8 segments (controls drawn with
    no control twice in a row, durations uniform in [0.2, 1.5]) from a random start. The
    bounds: the flight's length; the flight's word slid shorter along its family of
    solutions (7 and 8 segments); and ``WORDS`` random words each of 6, 7 and 8 segments,
    ``STARTS`` random durations each, that reach the goal (slid shorter where the word
    has more than 6 segments);
(b) position-only goals (``free_orientation=True``): every word of at most 4 segments
    (425 words), ``FREE_STARTS`` random durations each, whose paths reach the goal
    position (slid shorter on the 4-segment words). Half the goals are the end of a random
    flight of 2–4 segments (so some short word reaches them), half uniform in a box of
    ±3 around the start, in its frame.

Every oracle path is a feasible path, so its length is an upper bound on the optimum.
Checked for every query: ksynth is never longer than any bound (1e-6 relative); its path
starts at the start, uses the airplane's controls with non-negative durations whose sum is
the reported length, and reaches the goal to 1e-9 (flown here with ``expm``, not by
ksynth); its certificate is ``ok``. A ``NoMinimizerError`` must have an infimum below
every bound, its relaxed path must reach the goal (flown here) with segments that are
convex combinations of two airplane controls, and the infimum is the relaxed path's
length and at most ``best_path_length``.

The default run has ``DEFAULT_FULL`` and ``DEFAULT_FREE`` queries (the first queries of
the full set). ``KSYNTH_SPATIAL_STRESS=N`` runs ``N`` full-pose queries and ``N // 2``
position-only ones (N >= 100 for the issue's sizes; 1–4 s per airplane query on a quiet
machine, plus the oracle); ``benchmarks/check_spatial_oracles.py`` runs the same queries
and prints the counts.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import ksynth
from ksynth import systems
from ksynth.errors import NoMinimizerError
from oracles import se3_words as orc

RTOL = 1e-6  # ksynth may exceed a bound by this much (relative)
REACH = 1e-9  # max entry of the 4x4 end-pose difference (position only: of the position)
WORDS = 100  # random words of each length 6, 7, 8 per full-pose query
STARTS = 4  # random durations per word (full pose)
FREE_STARTS = 8  # random durations per word (position only)
DEFAULT_FULL = 3
DEFAULT_FREE = 2
SEED = 16  # query i is drawn from np.random.default_rng([SEED, kind, i])

PLANE = systems.airplane()
TWISTS = np.asarray(PLANE.twists, float)


def _pose(rng: np.random.Generator) -> np.ndarray:
    """A random pose built here (scipy): position ~ N(0, 1), any orientation."""
    m = np.eye(4)
    m[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    m[:3, 3] = rng.normal(size=3)
    return m


def _flight(rng: np.random.Generator, lo: int, hi: int) -> tuple[orc.Word, np.ndarray]:
    n = int(rng.integers(lo, hi + 1))
    word = orc.random_words(rng, len(TWISTS), n, 1)[0]
    return word, rng.uniform(0.2, 1.5, n)


@dataclass
class Query:
    kind: str  # "full" or "free"
    index: int
    start: np.ndarray
    goal: np.ndarray
    flown: tuple[orc.Word, np.ndarray] | None = None
    seed: int = SEED


def full_query(i: int, seed: int | None = None) -> Query:
    seed = SEED if seed is None else seed
    rng = np.random.default_rng([seed, 0, i])
    start = _pose(rng)
    word, t = _flight(rng, 5, 8)
    goal = orc.end_expm(start, [TWISTS[u] for u in word], t)
    return Query("full", i, start, goal, (word, t), seed)


def free_query(i: int, seed: int | None = None) -> Query:
    seed = SEED if seed is None else seed
    rng = np.random.default_rng([seed, 1, i])
    start = _pose(rng)
    goal = _pose(rng)  # its orientation is ignored
    if i % 2 == 0:
        word, t = _flight(rng, 2, 4)
        goal[:3, 3] = orc.end_expm(start, [TWISTS[u] for u in word], t)[:3, 3]
        return Query("free", i, start, goal, (word, t), seed)
    goal[:3, 3] = start[:3, 3] + start[:3, :3] @ rng.uniform(-3, 3, 3)
    return Query("free", i, start, goal, None, seed)


@dataclass
class Bound:
    length: float
    word: str
    durations: list[float]
    source: str


def _name(word: orc.Word) -> str:
    return "".join(PLANE.names[u] for u in word)


def oracle_bounds(q: Query) -> list[Bound]:
    """Feasible paths for ``q`` found by the oracle (their lengths bound the optimum)."""
    rng = np.random.default_rng([q.seed, 2 if q.kind == "full" else 3, q.index])
    free = q.kind == "free"
    out: list[Bound] = []
    seeds: list[tuple[orc.Word, np.ndarray]] = []
    if q.flown is not None:
        w, t = q.flown
        out.append(Bound(float(t.sum()), _name(w), t.tolist(), "flown"))
        seeds.append((w, t))
    if free:
        words = orc.words_up_to(len(TWISTS), 4)
        starts = FREE_STARTS
    else:
        words = [w for n in (6, 7, 8) for w in orc.random_words(rng, len(TWISTS), n, WORDS)]
        starts = STARTS
    for L, w, d in orc.shortest(TWISTS, q.start, q.goal, words, starts, rng, free=free,
                                seeds=seeds):  # fmt: skip
        out.append(Bound(L, _name(w), d.tolist(), "least squares"))
    return out


@dataclass
class Answer:
    kind: str  # "path" or "inf" (NoMinimizerError)
    length: float  # path length, or the infimum
    start: np.ndarray
    twists: list[np.ndarray]
    durations: np.ndarray
    word: str
    cert_ok: bool
    best_path_length: float = np.nan
    seconds: float = 0.0


def ksynth_answer(q: Query) -> Answer:
    """ksynth's path, or for a ``NoMinimizerError`` its relaxed path and infimum."""
    t0 = time.perf_counter()
    free = q.kind == "free"
    try:
        p = ksynth.shortest_path(PLANE, q.start, q.goal, free_orientation=free)
    except NoMinimizerError as e:
        info: Any = e  # infimum, relaxed_path, certified, best_path_length
        r = info.relaxed_path
        return Answer("inf", float(info.infimum), np.asarray(r.start),
                      [np.asarray(c.twist) for c, _ in r.segments], np.asarray(r.durations, float),
                      r.word, bool(info.certified), float(info.best_path_length),
                      time.perf_counter() - t0)  # fmt: skip
    return Answer("path", float(p.length), np.asarray(p.start),
                  [np.asarray(c.twist) for c, _ in p.segments], np.asarray(p.durations, float),
                  p.word, bool(p.meta["certificate"]["ok"]), seconds=time.perf_counter() - t0)  # fmt: skip


def _is_control(tw: np.ndarray) -> bool:
    return bool((np.abs(TWISTS - tw).max(axis=1) == 0).any())


def _is_relaxed(tw: np.ndarray) -> bool:
    """A convex combination of two airplane controls (what a relaxed control must be)."""
    for a in range(len(TWISTS)):
        for b in range(a + 1, len(TWISTS)):
            A = np.stack([TWISTS[a], TWISTS[b]], axis=1)
            lam = np.linalg.lstsq(A, tw, rcond=None)[0]
            if (np.abs(A @ lam - tw).max() < 1e-12 and abs(lam.sum() - 1) < 1e-12
                    and (lam >= -1e-12).all()):  # fmt: skip
                return True
    return False


def problems(q: Query, a: Answer, bounds: list[Bound]) -> list[str]:
    """What is wrong with ksynth's answer ``a`` to ``q`` given the oracle's ``bounds``
    (empty when every check holds)."""
    bad: list[str] = []
    if np.abs(a.start - q.start).max() > 0:
        bad.append("path does not start at the start")
    if (a.durations < 0).any():
        bad.append("negative duration")
    own = float(a.durations.sum())
    if abs(own - a.length) > 1e-9 * (1 + own):
        bad.append(f"reported length {a.length!r} is not the durations' sum {own!r}")
    ok_controls = [(_is_control if a.kind == "path" else _is_relaxed)(tw) for tw in a.twists]
    if a.kind == "inf" and all(_is_control(tw) for tw in a.twists):
        bad.append("relaxed path uses no relaxed control")
    if not all(ok_controls):
        bad.append(
            "segment twist is not an airplane control" + (" combination" * (a.kind == "inf"))
        )
    end = orc.end_expm(q.start, a.twists, a.durations)
    miss = float(np.abs(end[:3, 3] - q.goal[:3, 3]).max() if q.kind == "free"
                 else np.abs(end - q.goal).max())  # fmt: skip
    if not miss <= REACH:
        bad.append(f"end misses the goal by {miss:.3g}")
    if not a.cert_ok:
        bad.append("certificate not ok")
    if a.kind == "inf" and not a.length <= a.best_path_length * (1 + 1e-12):
        bad.append(f"infimum {a.length} above best_path_length {a.best_path_length}")
    for b in bounds:
        if not a.length <= b.length * (1 + RTOL):
            what = "longer than" if a.kind == "path" else "infimum above"
            bad.append(
                f"{what} {b.source} bound {b.word} {b.length:.9f} (ksynth {a.word} {a.length:.9f})"
            )
    return bad


def run_query(q: Query) -> tuple[Answer, list[Bound], list[str], float]:
    a = ksynth_answer(q)
    t0 = time.perf_counter()
    bounds = oracle_bounds(q)
    return a, bounds, problems(q, a, bounds), time.perf_counter() - t0


def record(q: Query, a: Answer, bounds: list[Bound], bad: list[str]) -> dict[str, Any]:
    """A failing case, enough to rerun it."""
    best = min(bounds, key=lambda b: b.length) if bounds else None
    return {"kind": q.kind, "seed": q.seed, "index": q.index, "start": q.start.tolist(), "goal": q.goal.tolist(),
            "ksynth": (a.kind, a.word, a.length, a.durations.tolist()),
            "best bound": None if best is None else (best.source, best.word, best.length, best.durations),
            "problems": bad}  # fmt: skip


# -- the oracle itself -------------------------------------------------------------------


def test_oracle_flow_is_expm_and_its_paths_reach() -> None:
    rng = np.random.default_rng(0)
    tw = rng.normal(size=(6, 6))
    tw[0, 3:] = 0.0  # a translation
    for i in range(6):
        t = float(rng.uniform(0, 4))
        R, p = orc.exp_twist(tw[i], np.asarray(t))
        m = orc.end_expm(np.eye(4), [tw[i]], [t])
        assert np.abs(m[:3, :3] - R).max() < 1e-13 and np.abs(m[:3, 3] - p).max() < 1e-13
    # the Jacobian of the pose error is that of finite differences
    words = np.array([(0, 1, 2, 3), (3, 4, 5, 0)])
    t = rng.uniform(0, 2, (2, 4))
    goal = _pose(rng)
    for free in (False, True):
        _, J = orc._residual(tw[words], t, goal[:3, :3], goal[:3, 3], free)
        for j in range(4):
            dt = np.zeros_like(t)
            dt[:, j] = 1e-6
            ep, _ = orc._residual(tw[words], t + dt, goal[:3, :3], goal[:3, 3], free)
            em, _ = orc._residual(tw[words], t - dt, goal[:3, :3], goal[:3, 3], free)
            assert np.abs((ep - em) / 2e-6 - J[:, :, j]).max() < 1e-8
    # a goal made by a 7-segment flight: the oracle reaches it, no longer than the flight
    q = full_query(0)
    bounds = oracle_bounds(q)
    assert bounds[0].source == "flown" and len(bounds) >= 2
    for b in bounds:
        tws = [TWISTS[PLANE.names.index(c)] for c in b.word]
        assert np.abs(orc.end_expm(q.start, tws, b.durations) - q.goal).max() < REACH
    assert min(b.length for b in bounds) <= bounds[0].length


# -- the search against the oracle -------------------------------------------------------


@pytest.fixture(scope="module")
def default_runs() -> list[tuple[Query, Answer, list[Bound], list[str]]]:
    qs = [full_query(i) for i in range(DEFAULT_FULL)] + [free_query(i) for i in range(DEFAULT_FREE)]
    out = []
    for q in qs:
        a, bounds, bad, _ = run_query(q)
        out.append((q, a, bounds, bad))
    return out


CERT = "certificate not ok"


def test_airplane_is_never_longer_than_the_oracle(default_runs: list[Any]) -> None:
    """Lengths, reach, controls (everything but the certificate, next test)."""
    bad = [record(q, a, b, p) for q, a, b, p in default_runs if set(p) - {CERT}]
    assert not bad, bad
    assert all(len(b) >= 1 for q, _, b, _ in default_runs if q.kind == "full")


@pytest.mark.xfail(
    strict=True,
    reason="full-pose airplane answers usually fail their certificate (docs/spatial_search.md,"
    " 'Uncertified answers'): here full 0 (DSUR 5.030757, the oracle's best equal to it) and"
    " full 1 (relaxed U R S L U R D L+D D 4.959622, not certified)",
)
def test_airplane_certificates_are_ok(default_runs: list[Any]) -> None:
    bad = [(q.kind, q.index, a.word) for q, a, _, p in default_runs if CERT in p]
    assert not bad, bad


def test_the_checks_can_fail(default_runs: list[Any]) -> None:
    """A deliberately worsened answer or a lowered bound trips the checks."""
    q, a, bounds, bad = next(r for r in default_runs if r[0].kind == "full")
    assert set(bad) <= {CERT}
    best = min(b.length for b in bounds)
    # a longer path to the same goal: a whole turn of L appended (it still reaches)
    L = TWISTS[PLANE.names.index("L")]
    longer = Answer(a.kind, a.length + 2 * np.pi, a.start, [*a.twists, L],
                    np.append(a.durations, 2 * np.pi), a.word + "L", a.cert_ok, a.best_path_length + 2 * np.pi)  # fmt: skip
    p = problems(q, longer, bounds)
    assert any("longer than" in s or "infimum above" in s for s in p) and not any(
        "misses" in s for s in p
    )
    # the same answer against a bound just below it
    low = [*bounds, Bound(a.length * (1 - 1e-5), "X", [], "lowered")]
    assert any("lowered" in s for s in problems(q, a, low))
    assert best >= a.length * (1 - RTOL)  # (the real bounds are above it)
    # a duration off by 1e-7: the end misses the goal
    d = a.durations.copy()
    d[-1] += 1e-7
    off = Answer(
        a.kind, a.length + 1e-7, a.start, a.twists, d, a.word, a.cert_ok, a.best_path_length + 1e-7
    )
    assert any("misses" in s for s in problems(q, off, bounds))
    # a failed certificate; a path of some other control
    assert CERT in problems(q, Answer(**{**a.__dict__, "cert_ok": False}), bounds)
    other = Answer(**{**a.__dict__, "twists": [t * 1.01 for t in a.twists]})
    assert any("not an airplane control" in s for s in problems(q, other, bounds))


#: Real paths shorter than ksynth's answer, found by ``benchmarks/check_spatial_oracles.py``
#: (2026-12-18; seed 16 = the queries of ``KSYNTH_SPATIAL_STRESS=100``, and ``--seed 17``),
#: keyed by (kind, seed, index): the oracle's word and durations, and what ksynth answered.
#: Each oracle word has a sliver (1.5e-7 to 2.5e-7) and is in effect a 6-segment word that
#: the default search enumerates: seed misses of the default 8 seeds (``starts=16``: 16/13
#: raises 4.039299, certified; 17/24 returns DRSURU 5.979553; 17/57 raises 5.936175).
KNOWN_MISSES: dict[tuple[str, int, int], tuple[str, list[float], str]] = {
    ("full", 16, 13): (
        "URDRULR",
        [2.3254972478730117e-07, 0.7416485435696986, 0.09937218276289755, 0.5567617129823706,
         0.5575099045274641, 0.31203179035607786, 1.8142539786545908],
        "NoMinimizerError, infimum 4.100094 (relaxed R R+D R U S R) above the real path 4.081578",
    ),
    ("full", 17, 24): (
        "LDRSURU",
        [1.5436431625855368e-07, 1.121039843203155, 0.5909102620577881, 1.9128974279369533,
         0.142027678644648, 0.834092509847422, 1.3785851171957715],
        "path DRLRLURU 6.010068 longer than the real path 5.979553",
    ),
    ("full", 17, 57): (
        "DURSULU",
        [1.0735296762011937, 2.52536452000153e-07, 0.2958196458132741, 3.3609278607121795,
         0.6132750425179785, 0.11904135661682422, 0.48621501809332685],
        "path DRUSLU 5.952110 longer than the real path 5.948809",
    ),
}  # fmt: skip


@pytest.mark.parametrize(
    "key",
    [
        pytest.param(k, id=f"{k[0]}-seed{k[1]}-{k[2]}", marks=pytest.mark.xfail(
            strict=True, reason=f"{k[0]}_query({k[2]}, seed={k[1]}): ksynth's {v[2]} ({v[0]})"))
        for k, v in KNOWN_MISSES.items()
    ],
)  # fmt: skip
def test_known_miss(key: tuple[str, int, int]) -> None:
    kind, seed, i = key
    word, t, _ = KNOWN_MISSES[key]
    q = (full_query if kind == "full" else free_query)(i, seed)
    tws = [TWISTS[PLANE.names.index(c)] for c in word]
    assert np.abs(orc.end_expm(q.start, tws, t) - q.goal).max() < REACH  # a real path
    a = ksynth_answer(q)
    bad = problems(q, a, [Bound(float(np.sum(t)), word, t, "recorded")])
    assert not set(bad) - {CERT}, bad


@pytest.mark.skipif(
    not os.environ.get("KSYNTH_SPATIAL_STRESS"), reason="set KSYNTH_SPATIAL_STRESS=N"
)
def test_stress_airplane_against_the_oracle() -> None:
    n = int(os.environ["KSYNTH_SPATIAL_STRESS"])
    qs = [full_query(i) for i in range(n)] + [free_query(i) for i in range(n // 2)]
    bad = []
    uncertified = 0
    known = 0
    for q in qs:
        a, bounds, p, _ = run_query(q)
        uncertified += CERT in p
        if (q.kind, q.seed, q.index) in KNOWN_MISSES:  # asserted by test_known_miss
            known += 1
            continue
        if set(p) - {CERT}:
            bad.append(record(q, a, bounds, p))
    # certificates are counted, not asserted (test_airplane_certificates_are_ok)
    print(f"{len(qs)} queries, {uncertified} certificates not ok, {known} known misses")
    assert not bad, (len(bad), bad[:5])
