"""The airplane search against the independent oracle of ``tests/oracles/se3_words.py``.

Runs the queries of ``tests/test_spatial_oracles.py`` (the same ones as
``KSYNTH_SPATIAL_STRESS=N``: ``--full`` full-pose goals at the ends of random 5–8 segment
flights, ``--free`` position-only goals) and prints, per query, ksynth's answer, the best
oracle bound and the time of each, then the counts: queries, ``NoMinimizerError``,
ksynth longer than a bound (or an infimum above one), goal missed (1e-9, flown with
``expm``), certificate not ok, other problems. Failing cases are printed in full (start,
goal, both words and lengths) and written as JSON to ``--json`` if given. Printed, never
asserted; the exit status is 1 if any query is longer than a bound or misses its goal.

    python benchmarks/check_spatial_oracles.py [--full 100] [--free 50] [--seed 16]
        [--json out.json]

With the default seed the queries are those of the tests; another ``--seed`` draws new
ones. The misses found so far (seed 16 query 13, seed 17 queries 24 and 57) are recorded
in the tests' ``KNOWN_MISSES``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import test_spatial_oracles as T


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", type=int, default=100, help="full-pose queries (default 100)")
    ap.add_argument("--free", type=int, default=50, help="position-only queries (default 50)")
    ap.add_argument("--first", type=int, default=0, help="index of the first query")
    ap.add_argument("--seed", type=int, default=T.SEED, help=f"query seed (default {T.SEED})")
    ap.add_argument("--json", type=Path, default=None, help="write the failing cases here")
    args = ap.parse_args(argv)
    T.SEED = args.seed  # the queries and the oracle's draws are seeded by it
    qs = [T.full_query(i) for i in range(args.first, args.first + args.full)]
    qs += [T.free_query(i) for i in range(args.first, args.first + args.free)]
    counts = {k: {"queries": 0, "no minimizer": 0, "longer": 0, "miss": 0, "cert": 0,
                  "other": 0, "no bound": 0} for k in ("full", "free")}  # fmt: skip
    secs: dict[str, list[float]] = {"ksynth": [], "oracle": []}
    failing = []
    print(f"{'query':<9} {'ksynth':<28} {'length':>10} {'best bound':<22} {'length':>10} "
          f"{'cert':>4} {'s ks':>6} {'s orc':>6}  problems")  # fmt: skip
    t_all = time.perf_counter()
    for q in qs:
        a, bounds, bad, s_orc = T.run_query(q)
        c = counts[q.kind]
        c["queries"] += 1
        c["no minimizer"] += a.kind == "inf"
        c["no bound"] += not bounds
        kinds = set()
        for s in bad:
            if "longer than" in s or "infimum above" in s:
                kinds.add("longer")
            elif "misses" in s:
                kinds.add("miss")
            elif "certificate" in s:
                kinds.add("cert")
            else:
                kinds.add("other")
        for k in kinds:
            c[k] += 1
        if kinds - {"cert"}:
            failing.append(T.record(q, a, bounds, bad))
        secs["ksynth"].append(a.seconds)
        secs["oracle"].append(s_orc)
        best = min(bounds, key=lambda b: b.length) if bounds else None
        bw = "-" if best is None else f"{best.source[:5]} {best.word}"
        bl = float("nan") if best is None else best.length
        kw = ("inf " if a.kind == "inf" else "") + a.word
        print(f"{q.kind} {q.index:<4} {kw[:28]:<28} {a.length:10.6f} {bw[:22]:<22} {bl:10.6f} "
              f"{'ok' if a.cert_ok else 'no':>4} {a.seconds:6.2f} {s_orc:6.2f}  "
              f"{'; '.join(s for s in bad if 'certificate' not in s)}", flush=True)  # fmt: skip
    print()
    for k, c in counts.items():
        print(f"{k}: " + ", ".join(f"{n} {v}" for n, v in c.items()))
    for k, v in secs.items():
        v = sorted(v)
        if v:
            print(f"{k} seconds per query: median {v[len(v) // 2]:.2f}, max {v[-1]:.2f}, "
                  f"total {sum(v):.0f}")  # fmt: skip
    print(f"wall {time.perf_counter() - t_all:.0f} s")
    for f in failing:
        print("FAILING", json.dumps(f))
    if args.json is not None:
        args.json.write_text(json.dumps(failing, indent=1))
    return 1 if any(c["longer"] or c["miss"] for c in counts.values()) else 0


if __name__ == "__main__":
    raise SystemExit(main())
