"""Random bodies at scale: the generic search against itself at a finer step and reversed.

Each body is drawn by the generator of ``tests/test_solve_stress.py`` (3–6 controls:
rotations about centres anywhere in ``[-2, 2]²`` with ``|ω|`` 0.3–1.5 of both signs,
translations of speed 0.3–1.5 in any direction; rotation-only bodies and bodies with one
or several translations, in turn), with 20 queries each (start in ``[-3, 3]² × [-π, π)``,
goal within ±3). Every answer is compared with

* the same query at ``dpsi=0.01`` (ten times the default sampling density): a shorter
  answer there means the default missed a root;
* the time-reversed query (reversed twists, goal → start), which has the same optimum.

A ``NoMinimizerError`` counts by its infimum. Prints each disagreement as one JSON line
(body twists, start, goal, the three answers) and a summary; never asserts.
``docs/generic_search.md`` quotes its figures (seeds 202, 303, 404 at 400 bodies).

Run: ``.venv/bin/python benchmarks/check_random_bodies.py [--seed 202] [--bodies 400]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path as FsPath

import numpy as np

from ksynth import errors
from ksynth.solve import shortest_path

sys.path.insert(0, str(FsPath(__file__).resolve().parents[1] / "tests"))
from test_solve_stress import queries, random_body, reversed_body


def _answer(body, s, g, **kw):
    """The length, the infimum of a ``NoMinimizerError``, or None for any other failure."""
    try:
        return float(shortest_path(body, s, g, **kw).length), "path"
    except errors.NoMinimizerError as e:
        return float(e.infimum), "infimum"  # type: ignore[attr-defined]
    except (errors.SearchFailedError, ValueError) as e:
        return None, type(e).__name__


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=202)
    ap.add_argument("--bodies", type=int, default=400)
    ap.add_argument("--queries", type=int, default=20)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    bad = 0
    n = 0
    t0 = time.perf_counter()
    for b in range(args.bodies):
        body = random_body(rng, ("rot", "one", "many")[b % 3])
        rev = reversed_body(body)
        for s, g in queries(rng, args.queries):
            n += 1
            a = _answer(body, s, g)
            f = _answer(body, s, g, dpsi=0.01)
            r = _answer(rev, g, s)
            va, vf, vr = a[0], f[0], r[0]
            wrong = (
                va is None
                or vf is None
                or vr is None
                or va > vf * (1 + 1e-6) + 1e-9
                or abs(va - vr) > 1e-6 * max(1.0, va)
            )
            if wrong:
                bad += 1
                rec = {
                    "body": b,
                    "twists": body.twists.tolist(),
                    "start": s.tolist(),
                    "goal": g.tolist(),
                    "default": a,
                    "dpsi=0.01": f,
                    "reversed": r,
                }
                print(json.dumps(rec), flush=True)
    dt = time.perf_counter() - t0
    print(f"seed {args.seed}: {bad} of {n} queries disagree ({args.bodies} bodies, {dt:.0f} s)")


if __name__ == "__main__":
    main()
