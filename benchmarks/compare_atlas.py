"""Old vs new ksynth on the Dubins atlas to zarr, alternated, with the stores compared.

Each run is a fresh subprocess with ``PYTHONPATH`` set to one of two ``src`` folders (e.g.
a checkout of an older commit and this tree) and computes the Dubins atlas
``res × res × nt`` with ``ksynth.atlas(..., store=..., workers=2)``: the call's wall time
with its own cluster's start ("cold"; also the CPU seconds of the client and its
workers, user + system, and the workers' minor page faults: less sensitive to the load than
the wall time), then the same on a cluster already started and
warmed ("warm": ``ksynth.synthesis.atlas.local_cluster`` where the version has it, else a
plain ``LocalCluster`` as that version's benchmark used). Runs alternate old, new, old, …
``--rounds`` times; the load average is printed with every run. Afterwards every zarr array
of the first old and first new store is compared for equality (NaN equal to NaN).

Run: ``python benchmarks/compare_atlas.py --old /tmp/old/src --new src [--rounds 3]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

CHILD = r"""
import json, resource, sys, time
import numpy as np

def cpu():
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime, b.ru_minflt

def main(store, res, nt):
    import ksynth
    from ksynth import systems
    from ksynth.synthesis import atlas as at
    from distributed import Client, LocalCluster
    car = systems.dubins()
    th = np.linspace(-np.pi, np.pi, nt, endpoint=False)
    c0, f0 = cpu()
    t0 = time.perf_counter()
    ksynth.atlas(car, th, resolution=res, store=store, workers=2, progress=False)
    cold = time.perf_counter() - t0
    c1, f1 = cpu()  # the cold run's workers are reaped by now: their CPU is counted
    make = getattr(at, "local_cluster", None)
    cl = make(2) if make else LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=":0")
    c = Client(cl)
    try:
        ksynth.atlas(car, [0.1], resolution=9, client=c, progress=False)
        t0 = time.perf_counter()
        ksynth.atlas(car, th, resolution=res, store=store + ".warm", client=c, progress=False)
        warm = time.perf_counter() - t0
    finally:
        c.close()
        cl.close()
    print(json.dumps({"cold": cold, "warm": warm, "cpu": c1 - c0, "faults": f1 - f0}))

if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
"""


def _run(src: str, store: Path, res: int, nt: int, script: Path) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=str(Path(src).resolve()))
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    out = subprocess.run([sys.executable, str(script), str(store), str(res), str(nt)], env=env,
                         capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare(a: Path, b: Path) -> tuple[int, list[str]]:
    """Arrays compared and the names of those that differ."""
    import warnings

    import zarr

    warnings.filterwarnings("ignore", message="Object at .ksynth is not recognized")
    ga = zarr.open_group(str(a), mode="r", zarr_format=2, use_consolidated=False)
    gb = zarr.open_group(str(b), mode="r", zarr_format=2, use_consolidated=False)
    names = sorted(k for k, _ in ga.arrays())
    bad = [] if names == sorted(k for k, _ in gb.arrays()) else ["(array names)"]
    for k in names:
        x, y = np.asarray(ga[k][...]), np.asarray(gb[k][...])
        eq = x.dtype == y.dtype and x.shape == y.shape
        if eq and x.dtype.kind == "f":  # bit for bit, NaN included
            eq = np.array_equal(x.view(np.uint64), y.view(np.uint64))
        elif eq:
            eq = np.array_equal(x, y)
        if not eq:
            bad.append(k)
    return len(names), bad


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=True, help="src folder of the old version")
    ap.add_argument("--new", required=True, help="src folder of the new version")
    ap.add_argument("--res", type=int, default=512)
    ap.add_argument("--nt", type=int, default=128)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="compare_atlas_"))
    try:
        script = tmp / "child.py"
        script.write_text(CHILD)
        for name in ("old", "new"):  # load (or compile) each version's kernels, untimed
            _run(getattr(args, name), tmp / f"warmup-{name}.zarr", 16, 2, script)
        times: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
        for r in range(args.rounds):
            for name in ("old", "new"):
                st = tmp / f"{name}{r}.zarr"
                t = _run(getattr(args, name), st, args.res, args.nt, script)
                t["load"] = os.getloadavg()[0]
                times[name].append(t)
                print(f"round {r + 1} {name}: cold {t['cold']:.2f} s (CPU of client and "
                      f"workers {t['cpu']:.1f} s, worker page faults {t['faults'] / 1e6:.2f} M), "
                      f"warm {t['warm']:.2f} s, load {t['load']:.1f}", flush=True)  # fmt: skip
                shutil.rmtree(str(st) + ".warm")
                if r:
                    shutil.rmtree(st)
        n, bad = compare(tmp / "old0.zarr", tmp / "new0.zarr")
        print(f"\nDubins {args.res}x{args.res}x{args.nt} to zarr, 2 workers, "
              f"{args.rounds} alternated rounds (median / min)")  # fmt: skip
        for name, ts in times.items():
            c = [t["cold"] for t in ts]
            w = [t["warm"] for t in ts]
            u = [t["cpu"] for t in ts]
            print(f"  {name}: cold {np.median(c):.2f} / {min(c):.2f} s (CPU {np.median(u):.1f} / "
                  f"{min(u):.1f} s); warm {np.median(w):.2f} / {min(w):.2f} s")  # fmt: skip
        loads = [t["load"] for ts in times.values() for t in ts]
        print(f"  1-min load average {min(loads):.1f}-{max(loads):.1f} on {os.cpu_count()} CPUs")
        print(f"  stores: {n} arrays compared, "
              f"{'all bit-identical' if not bad else 'DIFFERENT: ' + ', '.join(bad)}")  # fmt: skip
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
