"""Benchmark of ksynth.dubins against OMPL's Python bindings (prints, never asserts).

Run: ``.venv/bin/python benchmarks/bench_dubins.py [--n 200000]``

* Batched ``distance`` on N random pairs (positions uniform in [-5, 5]², headings uniform,
  radius 1; one run, after a warm-up call on other pairs of the same size) against OMPL 2.0.1's
  ``DubinsStateSpace.distance`` in the Python loop a user writes (fill both states, call
  ``distance``), over the same pairs. Goal: >= 5x.
* ``shortest`` (word, segments, ties) and ``all_words`` relative to ``distance``. Goal
  (shortest): <= 2x.
* Single-query ``shortest_path`` latency (goal <= 20 µs) and scalar ``distance``.
* Cold ``python -c "import ksynth, ksynth.dubins; ksynth.dubins.distance(...)"`` in a
  subprocess with numba's cache warm (goal <= 1.5 s).
* The floor of the arithmetic: per query the kernel evaluates 2 sine-cosine pairs, 7 square
  roots and 6 arctangents (4 ``atan2`` and 2 ``acos`` through ``atan2``); the same number of
  libm calls on varying inputs in a compiled serial loop is the floor, and the batched
  ``distance`` is printed as a multiple of it (goal <= 2x).
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import subprocess
import sys
import time
import timeit

import numpy as np

from ksynth import dubins


def _pairs(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)

    def poses() -> np.ndarray:
        xy = rng.uniform(-5.0, 5.0, (n, 2))
        return np.column_stack([xy, rng.uniform(-math.pi, math.pi, n)])

    return poses(), poses()


def _once(f, *args) -> tuple[float, float, object]:
    """Wall and CPU seconds of one call (CPU time is robust to a busy shared machine)."""
    t, c = time.perf_counter(), time.process_time()
    out = f(*args)
    return time.perf_counter() - t, time.process_time() - c, out


def _ompl_loop(start: np.ndarray, goal: np.ndarray) -> tuple[float, float, np.ndarray] | None:
    try:
        from ompl import base as ob
    except ImportError:
        return None
    space = ob.DubinsStateSpace(1.0)
    a, b = space.allocState(), space.allocState()
    rows = list(zip(start.tolist(), goal.tolist(), strict=True))
    out = []
    t, c = time.perf_counter(), time.process_time()
    for (x0, y0, t0), (x1, y1, t1) in rows:
        a.setX(x0)
        a.setY(y0)
        a.setYaw(t0)
        b.setX(x1)
        b.setY(y1)
        b.setYaw(t1)
        out.append(space.distance(a, b))
    return time.perf_counter() - t, time.process_time() - c, np.array(out)


def _floor_kernel():
    from numba import njit

    @njit(cache=False)
    def floor(x: np.ndarray) -> float:  # pragma: no cover - compiled
        acc = 0.0
        for i in range(x.shape[0]):
            a, b = x[i, 0], x[i, 1]
            s1, c1 = math.sin(a), math.cos(a)
            s2, c2 = math.sin(b), math.cos(b)
            r = math.sqrt(a * a + 1.0) + math.sqrt(b * b + 1.0) + math.sqrt(s1 + 2.0)
            r += math.sqrt(c1 + 2.0) + math.sqrt(s2 + 2.0) + math.sqrt(c2 + 2.0)
            r += math.sqrt(r)
            t = math.atan2(s1, c2) + math.atan2(s2, c1) + math.atan2(a, r) + math.atan2(b, r)
            t += math.atan2(r, a + 3.0) + math.atan2(r, b + 3.0)
            acc += r + t
        return acc

    return floor


def _cold_import(reps: int = 5) -> tuple[list[float], list[float]]:
    """Wall and CPU (user + sys) seconds of a fresh interpreter's import and first call."""
    code = "import ksynth, ksynth.dubins; ksynth.dubins.distance((0, 0, 0), (1, 2, 3))"
    subprocess.run([sys.executable, "-c", code], check=True)  # warm numba's cache
    walls, cpus = [], []
    for _ in range(reps):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        walls.append(time.perf_counter() - t)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return walls, cpus


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200_000, help="number of random pairs")
    args = ap.parse_args()
    n = args.n

    # warm-up on other pairs of the same size: loads (or compiles) the kernels, and lets the
    # process touch its output memory once. On this VM the first touch of fresh memory is
    # very slow (all_words' 38 MB of outputs cost ~100 ms of page faults the first time),
    # which would otherwise dominate the one timed run.
    ws, wg = _pairs(n, seed=1)
    dubins.distance(ws, wg)
    dubins.shortest(ws, wg)
    dubins.all_words(ws, wg)
    dubins.shortest_path(ws[0], wg[0])

    start, goal = _pairs(n, seed=0)
    load = os.getloadavg()[0]
    print(f"ksynth.dubins benchmark: {n} random pairs, positions in [-5, 5]^2, radius 1")
    print(f"  (one run each; wall / CPU time; load average {load:.1f} on {os.cpu_count()} CPUs)")

    def row(name: str, wall: float, cpu: float, extra: str = "") -> None:
        print(
            f"  {name:30s} {wall * 1e3:8.2f} ms / {cpu * 1e3:8.2f} ms"
            f"  {wall / n * 1e9:7.1f} ns/query{extra}"
        )

    w_dist, c_dist, d = _once(dubins.distance, start, goal, 1.0)
    w_short, c_short, _ = _once(dubins.shortest, start, goal, 1.0)
    w_all, c_all, _ = _once(dubins.all_words, start, goal, 1.0)
    row("ksynth distance (batched)", w_dist, c_dist)
    row(
        "ksynth shortest (batched)",
        w_short,
        c_short,
        f"  = {w_short / w_dist:.2f}x (CPU {c_short / c_dist:.2f}x) distance (goal <= 2x)",
    )
    row("ksynth all_words (batched)", w_all, c_all, f"  = {w_all / w_dist:.2f}x distance")

    res = _ompl_loop(start, goal)
    if res is None:
        print("  OMPL not installed: no comparison (pip install ompl)")
    else:
        w_ompl, c_ompl, ref = res
        ok = np.abs(np.asarray(d) - ref) <= 1e-9 * np.maximum(ref, 1.0)
        row("OMPL distance (Python loop)", w_ompl, c_ompl)
        print(
            f"  speed-up over OMPL             {w_ompl / w_dist:8.1f}x wall, "
            f"{c_ompl / c_dist:.1f}x CPU (goal >= 5x)"
        )
        print(f"  agreement with OMPL (1e-9 rel) {ok.mean() * 100:8.3f} % of pairs")

    s1, g1 = tuple(start[0].tolist()), tuple(goal[0].tolist())
    reps = 20000
    lat = min(timeit.repeat(lambda: dubins.shortest_path(s1, g1), number=reps, repeat=5)) / reps
    lat_np = (
        min(timeit.repeat(lambda: dubins.shortest_path(start[0], goal[0]), number=reps, repeat=5))
        / reps
    )
    lat_d = min(timeit.repeat(lambda: dubins.distance(s1, g1), number=reps, repeat=5)) / reps
    print(
        f"  shortest_path, one query       {lat * 1e6:8.2f} µs (tuples)  {lat_np * 1e6:.2f} µs (arrays)  (goal <= 20 µs)"
    )
    print(f"  distance, one query            {lat_d * 1e6:8.2f} µs")

    floor = _floor_kernel()
    xs = np.column_stack([start[:, 0], goal[:, 1]])
    floor(xs[:10])  # compile
    w_floor = min(_once(floor, xs)[0] for _ in range(3))
    w_best = min(_once(dubins.distance, start, goal, 1.0)[0] for _ in range(3))
    print(
        f"  floor (2 sincos, 7 sqrt, 6 atan2 of libm per query, serial) {w_floor / n * 1e9:6.1f} ns"
        f"/query; distance {w_best / n * 1e9:.1f} ns/query = {w_best / w_floor:.2f}x the floor"
        " (goal <= 2x; the kernel's own polynomial sin/cos/atan2, on both cores)"
    )

    cold, cold_cpu = _cold_import()
    print(
        f"  cold import + first distance   {statistics.median(cold):8.2f} s median of {len(cold)}"
        f" (min {min(cold):.2f} s; CPU {statistics.median(cold_cpu):.2f} s; numba cache warm;"
        " goal <= 1.5 s)"
    )


if __name__ == "__main__":
    main()
