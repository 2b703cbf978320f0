"""One query at a time: ksynth's closed forms against OMPL's Python bindings, side by side.

Run: ``.venv/bin/python benchmarks/bench_single_query.py [--calls 10000]``

What a sampling-based planner pays per steering call from Python. Each row times the same
random pose pairs, cycled, in blocks of 100 calls; the table gives the median and the
minimum over the blocks of the time per call (µs), OMPL's state set-up included (a
planner fills two states per call). Goals (Dubins / RS): ``distance`` <= 1.0 / 2.0 µs,
``shortest_path`` <= 3 / 5 µs. The poses are tuples of floats, and for ``distance`` also
``(3,)`` arrays (no OMPL column). Prints, never asserts.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from collections.abc import Callable

import numpy as np

from ksynth import dubins
from ksynth import reeds_shepp as rs

BLOCK = 100


def _blocks(call: Callable[[int], object], n_calls: int, n_pairs: int) -> list[float]:
    """Seconds per call of each block of ``BLOCK`` calls (pair index cycling)."""
    out = []
    for b in range(n_calls // BLOCK):
        base = (b * BLOCK) % n_pairs
        t = time.perf_counter()
        for i in range(base, base + BLOCK):
            call(i % n_pairs)
        out.append((time.perf_counter() - t) / BLOCK)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=10_000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    n = 1000
    start = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    goal = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    s_l = [tuple(r) for r in start.tolist()]
    g_l = [tuple(r) for r in goal.tolist()]
    s_a, g_a = list(start), list(goal)  # (3,) arrays, as a planner holding arrays passes
    try:
        from ompl import base as ob
    except ImportError:
        ob = None
    print(
        f"single queries: {args.calls} calls in blocks of {BLOCK} over {n} random pairs; "
        f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; µs per call"
    )
    print(f"  {'call':34s} {'median':>8s} {'min':>8s}   {'OMPL median':>11s} {'ratio':>7s}")
    for label, mod, space_cls, goals in (
        ("Dubins", dubins, "DubinsStateSpace", (1.0, 3.0, 1.0)),
        ("RS", rs, "ReedsSheppStateSpace", (2.0, 5.0, 2.0)),
    ):
        mod.shortest_path(s_l[0], g_l[0])  # load the kernels
        ours = {
            "distance": lambda i, m=mod: m.distance(s_l[i], g_l[i], 1.0),
            "shortest_path": lambda i, m=mod: m.shortest_path(s_l[i], g_l[i], 1.0),
            "distance, (3,) arrays": lambda i, m=mod: m.distance(s_a[i], g_a[i], 1.0),
        }
        theirs: dict[str, Callable[[int], object]] = {}
        if ob is not None:
            space = getattr(ob, space_cls)(1.0)
            a, b = space.allocState(), space.allocState()

            def fill(i: int, a=a, b=b) -> None:
                a.setX(s_l[i][0])
                a.setY(s_l[i][1])
                a.setYaw(s_l[i][2])
                b.setX(g_l[i][0])
                b.setY(g_l[i][1])
                b.setYaw(g_l[i][2])

            theirs["distance"] = lambda i, s=space, a=a, b=b: (fill(i), s.distance(a, b))
            theirs["shortest_path"] = lambda i, s=space, a=a, b=b: (fill(i), s.getPath(a, b))
        for (name, f), goal_us in zip(ours.items(), goals, strict=True):
            t = _blocks(f, args.calls, n)
            med, lo = statistics.median(t) * 1e6, min(t) * 1e6
            if name in theirs:
                o = statistics.median(_blocks(theirs[name], args.calls, n)) * 1e6
                other = f"{o:11.2f} {med / o:6.2f}x"
            else:
                other = f"{'-':>11s} {'-':>7s}"
            print(
                f"  {label + ' ' + name:34s} {med:8.2f} {lo:8.2f}   {other}   (goal <= {goal_us:g} µs)"
            )
    print("  (OMPL's getPath is its path object; ksynth's shortest_path a ksynth.Path)")


if __name__ == "__main__":
    main()
