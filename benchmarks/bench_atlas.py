"""Atlas speed and memory on dask (issue 12): Dubins to zarr, diff drive 2 workers vs 1, RSS.

Figures (each a fresh ``LocalCluster`` of worker processes, one thread each, as
``ksynth.atlas`` starts it, unless said):

* a 512×512×128 Dubins atlas written to zarr (goal <= 10 s), the call's wall time with
  the cluster's start, and again on a cluster already started (and warmed: its workers
  have loaded the kernels, 1–3 s each, outside the timing — a benchmark choice; the first
  figure is what a user waits);
* a 64-slice differential-drive atlas by continuation on 2 workers vs 1 (goal >= 1.7×), at
  ``--dd-resolution`` (default 21: 201² slices take about 15 s each, i.e. 16 min a run);
* peak resident memory (``ru_maxrss``) of the client process and of each worker for the
  Dubins atlas at 512²×128 and at 1001²×64: bounded by the chunk, not the grid;
* with ``--scaling`` only the 1001²×64 Dubins part and the 512²×128 Dubins atlas on a
  started cluster of 1 worker against 2, alternated (goal >= 1.7×).

Run: ``python benchmarks/bench_atlas.py [--dd-resolution N] [--quick] [--dubins-only]
[--scaling]``.
Prints a table; asserts nothing. Old against new, alternated, with the stores compared:
``benchmarks/compare_atlas.py``; one block inside and outside a worker:
``benchmarks/diag_atlas_worker.py``. Store folders are made in a temporary directory and removed.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

import ksynth
from ksynth import systems


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _cluster(n: int):
    """The cluster ``ksynth.atlas`` itself starts (``local_cluster``: glibc's default malloc
    in the workers, not dask's ``MALLOC_TRIM_THRESHOLD_``; see docs/atlas.md)."""
    from distributed import Client

    from ksynth.synthesis.atlas import local_cluster

    cl = local_cluster(n)
    return cl, Client(cl)


def _warm(client, system) -> None:
    """Import ksynth and load its kernels on every worker (outside the timing)."""
    ksynth.atlas(system, [0.1], resolution=9, client=client, progress=False)


def dubins_to_zarr(tmp: Path, res: int, nt: int, rows: list[tuple[str, str]]) -> None:
    th = np.linspace(-np.pi, np.pi, nt, endpoint=False)
    car = systems.dubins()
    t0 = time.perf_counter()
    ksynth.atlas(car, th, resolution=res, store=tmp / "cold.zarr", progress=False)
    cold = time.perf_counter() - t0
    cl, c = _cluster(2)
    try:
        _warm(c, car)
        t0 = time.perf_counter()
        ksynth.atlas(car, th, resolution=res, store=tmp / "warm.zarr", client=c, progress=False)
        warm = time.perf_counter() - t0
        peaks = c.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    finally:
        c.close()
        cl.close()
    size = sum(f.stat().st_size for f in (tmp / "warm.zarr").rglob("*") if f.is_file())
    nodes = res * res * nt
    rows.append((f"Dubins {res}x{res}x{nt} to zarr, cluster start included (goal <= 10 s)",
                 f"{cold:.2f} s"))  # fmt: skip
    rows.append((f"Dubins {res}x{res}x{nt} to zarr, cluster already started",
                 f"{warm:.2f} s ({warm / nodes * 1e9:.0f} ns/node; store {size / 2**20:.0f} MiB)"))  # fmt: skip
    rows.append((f"  peak RSS per worker ({res}x{res}x{nt})",
                 ", ".join(f"{v:.0f} MB" for v in peaks.values())))  # fmt: skip
    shutil.rmtree(tmp / "cold.zarr")
    shutil.rmtree(tmp / "warm.zarr")


def diff_drive_scaling(tmp: Path, res: int, nt: int, rows: list[tuple[str, str]]) -> None:
    dd = systems.differential_drive()
    th = np.linspace(-np.pi, np.pi, nt, endpoint=False)
    times = {}
    for n in (1, 2):
        cl, c = _cluster(n)
        try:
            _warm(c, dd)
            t0 = time.perf_counter()
            ksynth.atlas(dd, th, resolution=res, store=tmp / f"dd{n}.zarr", client=c,
                         progress=False)  # fmt: skip
            times[n] = time.perf_counter() - t0
        finally:
            c.close()
            cl.close()
    same = all(
        (tmp / "dd1.zarr" / p.relative_to(tmp / "dd2.zarr")).read_bytes() == p.read_bytes()
        for p in (tmp / "dd2.zarr").rglob("*")
        if p.is_file() and ".ksynth" not in p.parts
    )
    rows.append((f"diff drive {res}x{res}x{nt} by continuation, 1 worker", f"{times[1]:.1f} s"))
    rows.append((f"diff drive {res}x{res}x{nt} by continuation, 2 workers",
                 f"{times[2]:.1f} s -> {times[1] / times[2]:.2f}x (goal >= 1.7x); "
                 f"stores identical: {same}"))  # fmt: skip


def dubins_scaling(tmp: Path, res: int, nt: int, rows: list[tuple[str, str]],
                   rounds: int = 2) -> None:  # fmt: skip
    """The Dubins atlas to zarr on a started (warmed) cluster of 1 worker and of 2,
    alternated ``rounds`` times (1, 2, 1, 2, ...); the load average after each run."""
    import os

    car = systems.dubins()
    th = np.linspace(-np.pi, np.pi, nt, endpoint=False)
    times: dict[int, list[float]] = {1: [], 2: []}
    for r in range(rounds):
        for n in (1, 2):
            cl, c = _cluster(n)
            try:
                _warm(c, car)
                t0 = time.perf_counter()
                ksynth.atlas(car, th, resolution=res, store=tmp / f"s{n}.zarr", client=c,
                             progress=False)  # fmt: skip
                times[n].append(time.perf_counter() - t0)
            finally:
                c.close()
                cl.close()
            shutil.rmtree(tmp / f"s{n}.zarr")
            print(f"    round {r + 1}, {n} worker(s): {times[n][-1]:.2f} s, "
                  f"load {os.getloadavg()[0]:.1f}", flush=True)  # fmt: skip
    ratios = [a / b for a, b in zip(times[1], times[2], strict=True)]
    rows.append((f"Dubins {res}x{res}x{nt} to zarr, started cluster, 1 worker",
                 ", ".join(f"{t:.2f} s" for t in times[1])))  # fmt: skip
    rows.append((f"Dubins {res}x{res}x{nt} to zarr, started cluster, 2 workers",
                 ", ".join(f"{t:.2f} s" for t in times[2])
                 + f" -> {', '.join(f'{q:.2f}x' for q in ratios)} (goal >= 1.7x)"))  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dd-resolution", type=int, default=21)
    ap.add_argument("--dd-slices", type=int, default=64)
    ap.add_argument("--quick", action="store_true", help="smaller grids (a smoke run)")
    ap.add_argument("--dubins-only", action="store_true", help="only the 512x512x128 Dubins part")
    ap.add_argument("--scaling", action="store_true",
                    help="only Dubins 1001x1001x64 (RSS) and 512x512x128 on 1 vs 2 workers")  # fmt: skip
    args = ap.parse_args()
    rows: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        if args.dubins_only:
            parts = [(dubins_to_zarr, 512, 128)]
        elif args.scaling:
            parts = [(dubins_to_zarr, 1001, 64), (dubins_scaling, 512, 128)]
        elif args.quick:
            parts = [(dubins_to_zarr, 128, 16), (diff_drive_scaling, 9, 8)]
        else:
            parts = [(dubins_to_zarr, 512, 128), (dubins_to_zarr, 1001, 64),
                     (diff_drive_scaling, args.dd_resolution, args.dd_slices)]  # fmt: skip
        for f, res, nt in parts:
            n = len(rows)
            f(tmp, res, nt, rows)
            for a, b in rows[n:]:  # as measured, in case a later part fails
                print(f"  {a}: {b}", flush=True)
    rows.append(("peak RSS of the client process", f"{_rss_mb():.0f} MB"))
    import os

    rows.append(("machine", f"{os.cpu_count()} CPUs; numba threads per worker: 1"))
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    w = max(len(a) for a, _ in rows)
    for a, b in rows:
        print(f"{a:<{w}}  {b}")


if __name__ == "__main__":
    main()
