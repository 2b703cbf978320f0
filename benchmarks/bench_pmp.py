"""PMP certificates: single-path latency and batched throughput (issue: pmp).

Goals on the 2-core reference machine: ``pmp.certify`` of a 3- to 5-segment planar path
<= 200 µs; ``pmp.certify_batch`` of 10^5 optimal Dubins paths <= 1 s. Prints the figures;
asserts nothing.

Run: ``python benchmarks/bench_pmp.py``
"""

from __future__ import annotations

import time

import numpy as np

from ksynth import Path, PathBatch, dubins, pmp, reeds_shepp, se3, systems


def _poses(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack(
        [rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(-np.pi, np.pi, n)]
    )


def _per_path(paths: list[Path], repeat: int = 3) -> float:
    for p in paths[:20]:
        pmp.certify(p)  # warm
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for p in paths:
            pmp.certify(p)
        best = min(best, time.perf_counter() - t0)
    return best / len(paths)


def main(n_single: int = 2000, n_batch: int = 100_000) -> None:
    rng = np.random.default_rng(0)
    sp = dubins.shortest(_poses(rng, n_single), _poses(rng, n_single), 1.0)
    dub = [sp.path(i) for i in range(n_single)]
    dub3 = [p for p in dub if len(p) == 3]
    t = _per_path(dub3)
    print(f"certify, optimal Dubins paths (3 segments): {t * 1e6:.0f} µs per path (goal <= 200)")

    sr = reeds_shepp.shortest(_poses(rng, n_single), _poses(rng, n_single), 1.0)
    rsp = [sr.path(i) for i in range(n_single)]
    for k in (3, 4, 5):
        sel = [p for p in rsp if len(p) == k]
        if sel:
            t = _per_path(sel)
            print(
                f"certify, optimal Reeds–Shepp paths ({k} segments, {len(sel)} paths): "
                f"{t * 1e6:.0f} µs per path (goal <= 200)"
            )

    car = systems.dubins()
    bad = [
        Path(car, rng.uniform(-3, 3, 3), [(car.names[j], rng.uniform(0.1, 2)) for j in w])
        for w in rng.integers(0, 3, size=(500, 4))
    ]
    t = _per_path(bad)
    print(
        f"certify, random 4-segment Dubins-car paths (mostly rejected): {t * 1e6:.0f} µs per path"
    )

    air = systems.airplane()
    car3 = [
        Path(air, se3.from_se2(p.start), [(c.name, d) for c, d in p.segments]) for p in dub3[:300]
    ]
    t = _per_path(car3, repeat=1)
    print(f"certify, Dubins optima embedded in the 3-D airplane (family dim 3): {t * 1e6:.0f} µs")

    spb = dubins.shortest(_poses(rng, n_batch), _poses(rng, n_batch), 1.0)
    word_ctrl = np.array([[car.index(ch) for ch in w] for w in dubins.WORDS])
    batch = PathBatch(car, spb.start, word_ctrl[spb.word], spb.segments)
    pmp.certify_batch(
        PathBatch(car, spb.start[:100], word_ctrl[spb.word[:100]], spb.segments[:100])
    )
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        bc = pmp.certify_batch(batch)
        best = min(best, time.perf_counter() - t0)
    print(
        f"certify_batch, {n_batch:,} optimal Dubins paths: {best:.3f} s "
        f"({best / n_batch * 1e9:.0f} ns per path; goal <= 1 s); "
        f"{int(bc.ok.sum()):,} ok, {int(bc.fallback.sum())} by the scalar fallback, "
        f"worst margin {np.nanmax(bc.margin):.1e}, worst residual {bc.residual.max():.1e}"
    )


if __name__ == "__main__":
    main()
