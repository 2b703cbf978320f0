"""Batched end pose of 10^6 random 3-segment planar paths (issue: foundation).

Goal: under 0.5 s on the 2-core reference machine. Prints the figure; asserts nothing.

Run: ``python benchmarks/bench_path.py``
"""

import time

import numpy as np

from ksynth import PathBatch, systems


def main(n: int = 1_000_000) -> None:
    rng = np.random.default_rng(0)
    car = systems.reeds_shepp()
    start = rng.uniform(-10, 10, size=(n, 3))
    idx = rng.integers(0, len(car), size=(n, 3))
    dur = rng.uniform(0, 3, size=(n, 3))
    batch = PathBatch(car, start, idx, dur)
    batch.end()  # warm caches
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        ends = batch.end()
        best = min(best, time.perf_counter() - t0)
    assert ends.shape == (n, 3)
    print(
        f"PathBatch.end: {n:,} paths x 3 segments in {best:.3f} s "
        f"({best / n * 1e9:.0f} ns per path; goal < 0.5 s)"
    )


if __name__ == "__main__":
    main()
