"""Reeds–Shepp distance: ksynth's batched kernel against OMPL 2.0.1 from Python.

The same 200,000 random pairs (positions uniform in [-5, 5]^2, headings uniform in
[-π, π), radius 1), one timed run each:

* ksynth ``reeds_shepp.distance`` on the whole batch (kernels loaded first);
* OMPL ``ReedsSheppStateSpace(1).distance`` in a Python loop that fills the two states of
  each pair (``a.setX(..); ...; s.distance(a, b)``).

Also: ``shortest`` relative to ``distance`` (best of three runs each; goal <= 2x), the latency of one
``shortest_path`` call (goal <= 20 µs), and a cold ``import ksynth`` plus first call in a
fresh interpreter with numba's cache warm (goal <= 1.5 s). Goal for the ratio: ksynth
>= 4x faster than OMPL. Prints; asserts nothing.

Run: ``python benchmarks/bench_reeds_shepp.py``
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from typing import TypeVar

import numba
import numpy as np

from ksynth import reeds_shepp as rs

N = 200_000
T = TypeVar("T")


def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(2024)
    start = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    goal = np.column_stack([rng.uniform(-5, 5, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    return start, goal


def _timed(f: Callable[[], T]) -> tuple[T, float, float]:
    w0, c0 = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - w0, time.process_time() - c0


def _ompl(start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
    try:
        from ompl import base as ob
    except ImportError:
        return None
    space = ob.ReedsSheppStateSpace(1.0)
    a, b = space.allocState(), space.allocState()
    out = np.empty(len(start))
    s, g = start.tolist(), goal.tolist()
    for i in range(len(s)):
        a.setX(s[i][0])
        a.setY(s[i][1])
        a.setYaw(s[i][2])
        b.setX(g[i][0])
        b.setY(g[i][1])
        b.setYaw(g[i][2])
        out[i] = space.distance(a, b)
    return out


def _cold_import() -> float:
    code = (
        "import time; t = time.perf_counter(); import ksynth; "
        "ksynth.reeds_shepp.distance((0, 0, 0), (1, 2, 3)); "
        "ksynth.reeds_shepp.distance([(0, 0, 0)], [(1, 2, 3)]); "
        "print(time.perf_counter() - t)"
    )
    env = dict(os.environ)
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, env=env)
    runs = [
        float(
            subprocess.run(
                [sys.executable, "-c", code], check=True, capture_output=True, env=env
            ).stdout
        )
        for _ in range(3)
    ]
    return min(runs)


def main() -> None:
    start, goal = _pairs(N)
    # load (or compile, the first time) the kernels outside the timings
    for m in (8, 4096):  # the serial (small batch) and the parallel kernels
        rs.distance(start[:m], goal[:m])
        rs.shortest(start[:m], goal[:m])
    rs.shortest_path(start[0], goal[0])

    d, wall_d, cpu_d = _timed(lambda: rs.distance(start, goal))
    print(
        f"ksynth distance : {N:,} pairs in {wall_d * 1e3:7.1f} ms wall "
        f"({wall_d / N * 1e9:5.0f} ns/query; CPU {cpu_d * 1e3:.1f} ms over the threads)"
    )
    ref, wall_o, _ = _timed(lambda: _ompl(start, goal))
    if ref is None:
        print("OMPL not installed: no comparison")
    else:
        print(
            f"OMPL distance   : {N:,} pairs in {wall_o * 1e3:7.1f} ms wall "
            f"({wall_o / N * 1e9:5.0f} ns/query, Python loop filling the states)"
        )
        rel = float(np.max(np.abs(d - ref) / np.maximum(ref, 1e-300)))
        print(
            f"ratio OMPL / ksynth: {wall_o / wall_d:.1f}x (goal >= 10x; ksynth on "
            f"{numba.get_num_threads()} numba threads, {os.cpu_count()} CPUs, OMPL on one); "
            f"max relative difference {rel:.1e}"
        )

    # the machine is shared: compare shortest and distance by the best of three runs each
    best_d = min(_timed(lambda: rs.distance(start, goal))[1] for _ in range(3))
    best_s = min(_timed(lambda: rs.shortest(start, goal))[1] for _ in range(3))
    print(
        f"ksynth shortest : {best_s * 1e3:7.1f} ms = {best_s / best_d:.2f}x distance "
        f"({best_d * 1e3:.1f} ms; best of 3 each; goal <= 2x)"
    )

    lat = []
    for i in range(3000):
        t0 = time.perf_counter()
        rs.shortest_path(start[i], goal[i])
        lat.append(time.perf_counter() - t0)
    print(
        f"shortest_path   : median {statistics.median(lat) * 1e6:.1f} µs per query "
        f"(goal <= 20 µs), scalar distance "
        f"{_scalar_distance(start, goal) * 1e6:.1f} µs"
    )
    print(
        f"cold import ksynth + first calls (numba cache warm): {_cold_import():.2f} s (goal <= 1.5 s)"
    )


def _scalar_distance(start: np.ndarray, goal: np.ndarray) -> float:
    s, g = start[:3000].tolist(), goal[:3000].tolist()
    t0 = time.perf_counter()
    for a, b in zip(s, g, strict=True):
        rs.distance(a, b)
    return (time.perf_counter() - t0) / len(s)


if __name__ == "__main__":
    main()
