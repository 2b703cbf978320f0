"""Benchmark of ``ksynth.nearby`` (re-planning from a nearby start) and ``ksynth.boundary_along``.

``nearby``: for each system, ``--n`` random starts (uniform in ``[-3, 3]²``, uniform heading,
goal at the origin); the optimal path there from ``shortest_path``, then ``nearby`` to a
start moved by ``1e-3`` (in x, y and θ) — a step after which the word stays, as in
receding-horizon re-planning. Prints the median and 90th-percentile wall time per call
(each call timed on its own; the best of ``--repeat`` calls per start, so that another
process's burst on this shared machine does not count), the fraction of calls whose word
stayed, and the ratio to a fresh ``shortest_path`` from the same new start. ``nearby``
is called on the path ``shortest_path`` returned (its multiplier is computed once and
remembered) — the same as on a path ``nearby`` returned in a chain.

``boundary_along``: ``--rays`` random rays per system (start as above, direction uniform on
the circle), the default ``max_distance``; the median and 90th percentile ms per ray (the
best of ``--ray-repeat`` calls per ray, default 3, for the same reason; nothing is cached
between the calls), the fraction of rays that met a curve and the full searches per ray.

Run: ``.venv/bin/python benchmarks/bench_nearby.py [--n 300] [--rays 100]``; ``--rays-only``
skips ``nearby``. Never asserts. To compare two revisions, run it with ``PYTHONPATH`` set to
each one's ``src`` in turn, in one shell session, alternating.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable

import numpy as np

import ksynth
from ksynth import System, systems

SYSTEMS: dict[str, Callable[[], System]] = {
    "dubins": systems.dubins,
    "rs": systems.reeds_shepp,
    "dd": systems.differential_drive,
    "omni": systems.omnidirectional,
}


def _starts(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(-3, 3, (n, 2)), rng.uniform(-math.pi, math.pi, n)]


def bench_nearby(name: str, n: int, repeat: int, seed: int) -> dict[str, float]:
    system = SYSTEMS[name]()
    goal = (0.0, 0.0, 0.0)
    starts = _starts(n, seed)
    step = np.array([1e-3, 1e-3, 1e-3])
    # load the kernels
    p = ksynth.shortest_path(system, starts[0], goal)
    ksynth.nearby(p, starts[0] + step)
    t_near, t_full, stayed, segs = [], [], 0, []
    for q in starts:
        try:
            p = ksynth.shortest_path(system, q, goal)
        except ksynth.errors.KsynthError:
            continue
        new = q + step
        best = math.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            r = ksynth.nearby(p, new)
            best = min(best, time.perf_counter() - t0)
        stayed += bool(r.meta["same_region"])
        if r.meta["same_region"]:
            t_near.append(best)
            segs.append(len(r))
        t0 = time.perf_counter()
        ksynth.shortest_path(system, new, goal)
        t_full.append(time.perf_counter() - t0)
    a = np.array(t_near) * 1e6
    b = np.array(t_full) * 1e6
    return {
        "median": float(np.median(a)),
        "p90": float(np.percentile(a, 90)),
        "full": float(np.median(b)),
        "stayed": stayed / len(t_full),
        "segments": float(np.mean(segs)),
    }


def bench_rays(name: str, n: int, seed: int, repeat: int = 3) -> dict[str, float]:
    system = SYSTEMS[name]()
    rng = np.random.default_rng(seed + 1)
    starts = _starts(n, seed + 2)
    ang = rng.uniform(-math.pi, math.pi, n)
    ksynth.boundary_along(system, starts[0], (math.cos(ang[0]), math.sin(ang[0])))  # load
    ts, found, searches = [], 0, []
    for q, a in zip(starts, ang, strict=True):
        best = math.inf
        try:
            for _ in range(repeat):
                t0 = time.perf_counter()
                b = ksynth.boundary_along(system, q, (math.cos(a), math.sin(a)))
                best = min(best, time.perf_counter() - t0)
        except ksynth.errors.KsynthError:
            continue
        ts.append(best)
        found += b.found
        searches.append(b.searches)
    t = np.array(ts) * 1e3
    return {
        "median": float(np.median(t)),
        "p90": float(np.percentile(t, 90)),
        "found": found / len(ts),
        "searches": float(np.mean(searches)),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300, help="starts per system (default 300)")
    ap.add_argument("--rays", type=int, default=100, help="rays per system (default 100)")
    ap.add_argument("--repeat", type=int, default=5, help="calls per start, best kept")
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--ray-repeat", type=int, default=3, help="calls per ray, best kept")
    ap.add_argument("--rays-only", action="store_true", help="skip the nearby benchmark")
    ap.add_argument("--systems", nargs="+", default=list(SYSTEMS))
    args = ap.parse_args(argv)
    if not args.rays_only:
        _print_nearby(args)
    print(f"ksynth.boundary_along: {args.rays} random rays per system, best of {args.ray_repeat} "
          "calls per ray (goal 5 ms per ray)")  # fmt: skip
    head = f"{'system':<7} {'median ms':>9} {'p90 ms':>8} {'found':>7} {'searches':>8}"
    print(head)
    print("-" * len(head))
    for name in args.systems:
        r = bench_rays(name, args.rays, args.seed, args.ray_repeat)
        print(
            f"{name:<7} {r['median']:9.2f} {r['p90']:8.2f} {100 * r['found']:6.1f}% "
            f"{r['searches']:8.2f}"
        )
    return 0


def _print_nearby(args: argparse.Namespace) -> None:
    print(f"ksynth.nearby: {args.n} starts per system, step 1e-3 in x, y, θ (goal 50 µs)")
    head = (
        f"{'system':<7} {'median µs':>9} {'p90 µs':>8} {'segments':>8} {'stayed':>7} "
        f"{'shortest_path µs':>16} {'ratio':>7}"
    )
    print(head)
    print("-" * len(head))
    for name in args.systems:
        r = bench_nearby(name, args.n, args.repeat, args.seed)
        print(
            f"{name:<7} {r['median']:9.1f} {r['p90']:8.1f} {r['segments']:8.2f} "
            f"{100 * r['stayed']:6.1f}% {r['full']:16.1f} {r['full'] / r['median']:7.1f}"
        )
    print()


if __name__ == "__main__":
    raise SystemExit(main())
