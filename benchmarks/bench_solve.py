"""Benchmark of the generic PMP search (``ksynth.shortest_path(..., method="pmp")``).

For each system: ``--n`` random queries (default 1000), start at the origin, goal uniform
in the disc of radius 10 turning radii (for the diff drive and the omni robot: 10 length
units) with a uniform heading. Prints, per system, the wall and CPU time per query
(median, 99th percentile, max) and the fraction of answers that are optimal to ``1e-8``
relative against an independent reference: the Dubins and Reeds–Shepp closed forms
(:mod:`ksynth.dubins`, :mod:`ksynth.reeds_shepp`), the Balkcom–Mason closed form of the
diff drive (``tests/oracles/diff_drive.py``); the omni robot has no closed form, so its
column is the fraction whose reversed query (``goal → start``, the set is ``U = -U``) gives
the same time. The last columns compare with the public Java solver of Lyu & Balkcom (IJRR
2016) as measured on this machine (issue 5): as shipped (median 2.4 / 3.6 / 2.5 / 18 ms,
27–46 % of its answers not optimal) and with tightened tolerances (3.9–5.3 ms, omni 21 ms).
Ratios > 1 mean ksynth is faster. Never asserts.

Run: ``.venv/bin/python benchmarks/bench_solve.py [--n 1000] [--systems dubins rs dd omni]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path as FsPath

import numpy as np

sys.path.insert(0, str(FsPath(__file__).resolve().parents[1] / "tests"))

from ksynth import dubins, reeds_shepp, shortest_path, shortest_paths, systems
from oracles import diff_drive as dd_oracle

#: Lyu–Balkcom Java solver on this machine: median ms as shipped, and with tightened
#: tolerances (issue 5 gives the range 3.9–5.3 ms for the three cars; the ratio uses its
#: lower end, the peer's best case).
PEER = {
    "dubins": (2.4, 3.9),
    "rs": (3.6, 3.9),
    "dd": (2.5, 3.9),
    "omni": (18.0, 21.0),
}


def _goals(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r = 10.0 * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(-np.pi, np.pi, n)
    return np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, n)], axis=-1)


def _reference(name: str, goals: np.ndarray) -> np.ndarray | None:
    z = np.zeros(3)
    if name == "dubins":
        return np.asarray(dubins.distance(z, goals, 1.0))
    if name == "rs":
        return np.asarray(reeds_shepp.distance(z, goals, 1.0))
    if name == "dd":
        return np.array([dd_oracle.time(z, g, 1.0) for g in goals])
    return None


def run(name: str, n: int, seed: int) -> dict[str, float]:
    system = {
        "dubins": systems.dubins(1.0),
        "rs": systems.reeds_shepp(1.0),
        "dd": systems.differential_drive(1.0),
        "omni": systems.omnidirectional(),
    }[name]
    goals = _goals(n, seed)
    shortest_path(system, (0, 0, 0), (1.0, 2.0, 0.5), method="pmp")  # load the kernels
    wall = np.empty(n)
    cpu = np.empty(n)
    T = np.empty(n)
    for i, g in enumerate(goals):
        t0, c0 = time.perf_counter(), time.process_time()
        T[i] = shortest_path(system, (0, 0, 0), g, method="pmp").length
        wall[i] = time.perf_counter() - t0
        cpu[i] = time.process_time() - c0
    ref = _reference(name, goals)
    if ref is not None:
        good = np.abs(T - ref) <= 1e-8 * np.maximum(ref, 1e-300)
        what = "optimal"
    else:
        back = np.array([shortest_path(system, g, (0, 0, 0), method="pmp").length for g in goals])
        good = np.abs(T - back) <= 1e-8 * T
        what = "reversal-consistent"
    w, c = wall * 1e3, cpu * 1e3
    return {
        "median": float(np.median(w)),
        "p99": float(np.percentile(w, 99)),
        "max": float(w.max()),
        "cpu_median": float(np.median(c)),
        "cpu_p99": float(np.percentile(c, 99)),
        "good": float(good.mean()),
        "what": what,  # type: ignore[dict-item]
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="queries per system (default 1000)")
    ap.add_argument("--seed", type=int, default=2016)
    ap.add_argument("--systems", nargs="+", default=["dubins", "rs", "dd", "omni"])
    ap.add_argument("--cores", action="store_true", help="also time shortest_paths on all cores")
    args = ap.parse_args(argv)
    print(f"ksynth generic PMP search, {args.n} queries per system, goals within 10 radii")
    head = (
        f"{'system':<7} {'median ms':>9} {'p99 ms':>8} {'max ms':>8} {'cpu med':>8} "
        f"{'cpu p99':>8} {'correct':>8}  {'peer/ours (shipped)':>19} {'(tightened)':>11}"
    )
    print(head)
    print("-" * len(head))
    for name in args.systems:
        r = run(name, args.n, args.seed)
        shipped, tight = PEER[name]
        print(
            f"{name:<7} {r['median']:9.2f} {r['p99']:8.2f} {r['max']:8.2f} "
            f"{r['cpu_median']:8.2f} {r['cpu_p99']:8.2f} {100 * r['good']:7.2f}%  "
            f"{shipped / r['median']:19.2f} {tight / r['median']:11.2f}"
            f"   ({r['what']})"
        )
        sys.stdout.flush()
    print(
        "peer: Lyu & Balkcom Java solver, as shipped 27-46 % of answers not optimal; "
        "'correct' = optimal to 1e-8 vs the closed form / oracle (omni: reversal check)"
    )
    if args.cores:
        cores(args.n, args.seed)
    return 0


def cores(n: int, seed: int) -> None:
    """``shortest_paths`` on ``n`` diff-drive queries: one process against every core."""
    import os

    dd = systems.differential_drive()
    goals = _goals(n, seed)
    shortest_paths(dd, (0, 0, 0), goals[:4], workers=1)  # kernels loaded
    t = time.perf_counter()
    one = shortest_paths(dd, (0, 0, 0), goals, workers=1)
    t1 = time.perf_counter() - t
    k = os.cpu_count() or 1
    t = time.perf_counter()
    many = shortest_paths(dd, (0, 0, 0), goals, workers=k)
    tk = time.perf_counter() - t
    same = [p.length for p in one] == [p.length for p in many]
    print(
        f"shortest_paths, diff drive, {n} queries: 1 process {t1:.2f} s, {k} processes "
        f"{tk:.2f} s = {t1 / tk:.2f}x (goal >= 1.8x on 2 cores); same answers: {same}; "
        f"load average {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    raise SystemExit(main())
