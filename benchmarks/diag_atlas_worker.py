"""Why is an atlas block slower inside a dask worker? (issue 12 diagnostic).

Times one Dubins block of the 512×512×128 atlas (the default chunk ``(4, 256, 256)``),
computed by :func:`ksynth.synthesis._atlas_store.compute_block` and written to a zarr
store by ``run_block``'s own writes, in

* this plain process (numba held to 1 thread, as in the workers), with and without glibc's
  ``MALLOC_TRIM_THRESHOLD_=65536`` (a subprocess each: glibc reads it at start-up);
* a dask worker process (``processes=True``, 1 thread) as a plain ``LocalCluster`` starts it
  (dask's nanny sets ``MALLOC_TRIM_THRESHOLD_=65536`` and ``OMP/MKL/OPENBLAS_NUM_THREADS=1``
  before spawning), and as :func:`ksynth.synthesis.atlas.local_cluster` starts it (without
  that malloc setting);
* two such workers at once (the benchmark's cluster);
* a threaded worker (``processes=False``, 1 thread) in this process.

Per block: median wall seconds, CPU seconds of the calling thread (``thread_time``; what
the block costs whatever the load) and minor page faults (``ru_minflt``), measured *inside*
the process that computes (scheduling and transfer excluded); plus the first call (kernel
load from numba's cache, or compilation). Configurations are alternated ``--rounds`` times.

Run ``python benchmarks/diag_atlas_worker.py [--reps 5] [--rounds 2]``; prints a table.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

MALLOC = "MALLOC_TRIM_THRESHOLD_"


def _plan():
    from ksynth import systems
    from ksynth.synthesis.atlas import _plan as plan_of

    th = np.linspace(-np.pi, np.pi, 128, endpoint=False)
    return plan_of(systems.dubins(), th, (-4.0, 4.0, -4.0, 4.0), 512, None)


def timed_block(reps: int, block: tuple[int, int, int] = (5, 1, 0)) -> dict[str, float]:
    """Medians per block of compute + write (wall, thread CPU, page faults), here."""
    import numba
    import zarr

    from ksynth.synthesis import _atlas_store as st
    from ksynth.synthesis.atlas import _prepare

    numba.set_num_threads(1)
    plan = _plan()
    d = Path(tempfile.mkdtemp(prefix="diag_atlas_"))
    try:
        t0 = time.perf_counter()
        st.compute_block(plan, block)
        first = time.perf_counter() - t0
        small = _st_plan_small(plan)
        _prepare(d / "s.zarr", small)
        g = zarr.open_group(str(d / "s.zarr"), mode="r+", zarr_format=2, use_consolidated=False)
        rows: dict[str, list[float]] = {k: [] for k in ("wall", "cpu", "faults", "write")}
        for _ in range(reps):
            f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            c0, t0 = time.thread_time(), time.perf_counter()
            out = st.compute_block(plan, block)
            t1 = time.perf_counter()
            reg = small.region((0, 0, 0))
            values = {name: out[name] for name in st.CELL_VARS}
            values.update({st.SLOT_VAR: out["segments"], "optimal_word": out["word"],
                           "tied": out["tied"]})  # fmt: skip
            for name, value in values.items():  # as run_block writes them
                if not st.put_chunk(str(d / "s.zarr"), name, reg, value):
                    st.put(g, name, reg, value)
            t2 = time.perf_counter()
            rows["wall"].append(t1 - t0)
            rows["write"].append(t2 - t1)
            rows["cpu"].append(time.thread_time() - c0)
            rows["faults"].append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    res = {k: float(np.median(v)) for k, v in rows.items()}
    res["first"] = first
    res["malloc_env"] = float(os.environ.get(MALLOC) is not None)
    return res


def _st_plan_small(plan):
    """A one-block plan with the same chunk, to write into."""
    from dataclasses import replace

    c = plan.chunks
    return replace(plan, theta=plan.theta[: c[0]], y=plan.y[: c[1]], x=plan.x[: c[2]])


def _subprocess(reps: int, malloc: bool) -> dict[str, float]:
    env = dict(os.environ)
    env.pop(MALLOC, None)
    if malloc:
        env[MALLOC] = "65536"
    code = (f"import sys, json; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            f"import diag_atlas_worker as d; print(json.dumps(d.timed_block({reps})))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    import json

    return json.loads(out.stdout.strip().splitlines()[-1])


def _dask(reps: int, n: int, processes: bool, malloc: bool) -> list[dict[str, float]]:
    import dask
    from distributed import Client, LocalCluster

    from ksynth.synthesis.atlas import local_cluster

    if processes and not malloc:  # ksynth's own cluster: without the malloc setting
        cl = local_cluster(n)
    else:  # as dask starts it (its nanny also leaves the setting in this process's env)
        with dask.config.set({f"distributed.nanny.pre-spawn-environ.{MALLOC}": "65536"}):
            cl = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes,
                              dashboard_address=":0")  # fmt: skip
    c = Client(cl)
    try:
        futs = [c.submit(timed_block, reps, (5, 1, k % 2), pure=False) for k in range(n)]
        return c.gather(futs)
    finally:
        c.close()
        cl.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    configs = [
        ("plain process", lambda: [_subprocess(args.reps, False)]),
        ("plain process, MALLOC_TRIM_THRESHOLD_=65536", lambda: [_subprocess(args.reps, True)]),
        ("dask process worker, 1 of 1 (dask's env)", lambda: _dask(args.reps, 1, True, True)),
        ("dask process worker, 1 of 1, ksynth's local_cluster",
         lambda: _dask(args.reps, 1, True, False)),
        ("dask process workers, 2 at once (dask's env)", lambda: _dask(args.reps, 2, True, True)),
        ("dask process workers, 2 at once, ksynth's local_cluster",
         lambda: _dask(args.reps, 2, True, False)),
        ("dask threaded worker, in process", lambda: _dask(args.reps, 1, False, True)),
    ]  # fmt: skip
    results: dict[str, list[dict[str, float]]] = {name: [] for name, _ in configs}
    loads = []
    for _ in range(args.rounds):
        for name, f in configs:
            results[name].extend(f())
            loads.append(os.getloadavg()[0])
    base = float(np.median([r["wall"] for r in results["plain process"]]))
    basec = float(np.median([r["cpu"] for r in results["plain process"]]))
    print(f"\nblock 4x256x256 of Dubins 512x512x128; medians of {args.reps} calls x "
          f"{args.rounds} rounds (x workers); 1-min load average {min(loads):.1f}-{max(loads):.1f}"
          f" on {os.cpu_count()} CPUs")  # fmt: skip
    print(f"{'where':<52} {'first':>6} {'wall':>6} {'cpu':>6} {'write':>6} {'faults':>7}"
          f"  wall/plain  cpu/plain")  # fmt: skip
    for name, rs in results.items():
        m = {k: float(np.median([r[k] for r in rs])) for k in rs[0]}
        print(f"{name:<52} {m['first']:>6.2f} {m['wall']:>6.3f} {m['cpu']:>6.3f} "
              f"{m['write']:>6.3f} {m['faults']:>7.0f}  {m['wall'] / base:>9.2f}x "
              f"{m['cpu'] / basec:>9.2f}x")  # fmt: skip


if __name__ == "__main__":
    main()
