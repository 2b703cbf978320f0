"""Benchmark of the generic PMP search (``ksynth.shortest_path(..., method="pmp")``).

For each system: ``--n`` random queries (default 1000), start at the origin, goal uniform
in the disc of radius 10 turning radii (for the diff drive and the omni robot: 10 length
units) with a uniform heading. Prints, per system, the wall and CPU time per query
(median, 99th percentile, max) and the fraction of answers that are optimal to ``1e-8``
relative against an independent reference: the Dubins and Reeds–Shepp closed forms
(:mod:`ksynth.dubins`, :mod:`ksynth.reeds_shepp`), the Balkcom–Mason closed form of the
diff drive (``tests/oracles/diff_drive.py``); the omni robot has no closed form, so its
column is the fraction whose reversed query (``goal → start``, the set is ``U = -U``) gives
the same time.

``--peer DIR`` runs the public Java solver of Lyu & Balkcom (IJRR 2016,
``github.com/yuhanlyu/OptimalControl``) on the same queries in the same run, as shipped
(``FreePlanner``), through a small driver class ``LyuBench`` that calls its public classes,
and prints its median and p99 time per query (JIT warmed by 200 other queries first), how
many of its answers are longer than the reference (1e-8 relative), and the ratio of the
medians (> 1: ksynth is faster). ``DIR`` holds the compiled solver (``build/``, the
repository's ``bin/``) and the driver (``driver/``); build it with ``javac`` from the
repository's ``src`` (without its tests and its truncated ``ui/Viewer.java``). Without
``--peer`` only ksynth is timed. Run nothing else beside it: the JVM uses both cores.
Never asserts.

``--box B`` draws the queries as the issue's side-by-side measurement does: start uniform in
``[-B, B]²`` with any heading, goal at the origin (the peer's warm-up poses come from the
same box; its Reeds–Shepp solver throws "Singular Error" on warm-up poses within 10 radii).

Run: ``.venv/bin/python benchmarks/bench_solve.py [--n 1000] [--systems dubins rs dd omni]
[--peer DIR] [--box 2]``
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path as FsPath

import numpy as np

sys.path.insert(0, str(FsPath(__file__).resolve().parents[1] / "tests"))

from ksynth import dubins, reeds_shepp, se2, shortest_path, shortest_paths, systems
from oracles import diff_drive as dd_oracle

#: The peer's names of the systems (its ``DiffDrive`` spins at rate 1, as ours by default;
#: its ``OmniDrive`` has the 14 controls of ``systems.omnidirectional()``).
PEER_ROBOT = {"dubins": "dubins", "rs": "rs", "dd": "diffdrive", "omni": "omni"}


def _queries(n: int, seed: int, box: float | None) -> tuple[np.ndarray, np.ndarray]:
    """``(starts, goals)``: start at the origin and goal in the disc of radius 10 (default),
    or with ``box``, start uniform in ``[-box, box]²`` (any heading) and goal at the origin."""
    if box is None:
        return np.zeros((n, 3)), _goals(n, seed)
    rng = np.random.default_rng(seed)
    st = np.stack([rng.uniform(-box, box, n), rng.uniform(-box, box, n),
                   rng.uniform(-np.pi, np.pi, n)], -1)  # fmt: skip
    return st, np.zeros((n, 3))


def _goals(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r = 10.0 * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(-np.pi, np.pi, n)
    return np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, n)], axis=-1)


def _reference(name: str, starts: np.ndarray, goals: np.ndarray) -> np.ndarray | None:
    if name == "dubins":
        return np.asarray(dubins.distance(starts, goals, 1.0))
    if name == "rs":
        return np.asarray(reeds_shepp.distance(starts, goals, 1.0))
    if name == "dd":
        return np.array([dd_oracle.time(a, g, 1.0) for a, g in zip(starts, goals, strict=True)])
    return None


def run(name: str, n: int, seed: int, box: float | None = None) -> dict[str, float]:
    system = {
        "dubins": systems.dubins(1.0),
        "rs": systems.reeds_shepp(1.0),
        "dd": systems.differential_drive(1.0),
        "omni": systems.omnidirectional(),
    }[name]
    starts, goals = _queries(n, seed, box)
    shortest_path(system, (0, 0, 0), (1.0, 2.0, 0.5), method="pmp")  # load the kernels
    wall = np.empty(n)
    cpu = np.empty(n)
    T = np.empty(n)
    for i, (a, g) in enumerate(zip(starts, goals, strict=True)):
        t0, c0 = time.perf_counter(), time.process_time()
        T[i] = shortest_path(system, a, g, method="pmp").length
        wall[i] = time.perf_counter() - t0
        cpu[i] = time.process_time() - c0
    ref = _reference(name, starts, goals)
    if ref is not None:
        good = np.abs(T - ref) <= 1e-8 * np.maximum(ref, 1e-300)
        what = "optimal"
    else:
        back = np.array([shortest_path(system, g, a, method="pmp").length
                         for a, g in zip(starts, goals, strict=True)])  # fmt: skip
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


def peer(
    name: str, n: int, seed: int, peer_dir: str, box: float | None = None, timeout: float = 20.0
) -> dict[str, float]:
    """The Java solver on the queries of :func:`run` (same seed), as shipped.

    The peer takes the start in the goal's frame with the goal at the origin: the query
    ``0 → g`` becomes ``g⁻¹ → 0`` (left-invariance). A query past ``timeout`` seconds ends
    the JVM; the rest resume in a new one (the timed-out query counts as not optimal).
    """
    starts, goals = _queries(n, seed, box)
    inv = se2.relative(goals, starts)  # the start in the goal's frame (left-invariance)
    cp = os.pathsep.join(os.path.join(peer_dir, d) for d in ("build", "bin", "driver"))
    props = os.path.join(peer_dir, "nolog.properties")
    flags = [f"-Djava.util.logging.config.file={props}"] if os.path.exists(props) else []
    times = np.full(n, np.nan)
    T = np.full(n, np.inf)
    with tempfile.TemporaryDirectory() as tmp:
        qfile = os.path.join(tmp, "queries.txt")
        np.savetxt(qfile, inv, fmt="%.17g")
        start = 0
        wseed = seed
        while start < n:
            cmd = ["java", *flags, "-cp", cp, "LyuBench", PEER_ROBOT[name], "default", qfile,
                   str(start), "200", str(timeout), str(wseed)]  # fmt: skip
            out = subprocess.run(cmd, capture_output=True, text=True, check=False)
            last = start - 1
            for line in out.stdout.splitlines():
                f = line.split(",")
                if len(f) < 7 or not f[0].isdigit():
                    continue
                i = int(f[0])
                last = max(last, i)
                times[i] = float(f[4]) * 1e-6
                T[i] = float(f[5]) if f[5] != "nan" else np.inf
            if out.returncode == 3:  # a query timed out: resume after it
                start = last + 1
            elif out.returncode == 0:
                start = n
            elif last < start and wseed < seed + 5:
                wseed += 1  # the peer threw during its warm-up queries: other warm-up poses
            else:
                raise RuntimeError(
                    f"the Java peer failed (exit {out.returncode}): {out.stderr[-300:]}"
                )
    ref = _reference(name, starts, goals)
    if ref is None:  # omni: our own answers are the (reversal-checked) reference
        sys_ = systems.omnidirectional()
        ref = np.array([shortest_path(sys_, a, g, method="pmp").length
                        for a, g in zip(starts, goals, strict=True)])  # fmt: skip
    longer = ~(T <= ref * (1 + 1e-8) + 1e-12)
    return {
        "median": float(np.nanmedian(times)),
        "p99": float(np.nanpercentile(times, 99)),
        "longer": float(longer.mean()),
    }


def _load() -> str:
    """The 1, 5 and 15 minute load averages (timings on a loaded machine are not comparable)."""
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:  # pragma: no cover - not on every platform
        return "n/a"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="queries per system (default 1000)")
    ap.add_argument("--seed", type=int, default=2016)
    ap.add_argument("--systems", nargs="+", default=["dubins", "rs", "dd", "omni"])
    ap.add_argument("--cores", action="store_true", help="also time shortest_paths on all cores")
    ap.add_argument("--peer", metavar="DIR", help="the built Java solver of Lyu & Balkcom")
    ap.add_argument("--box", type=float, help="starts in [-BOX, BOX]^2, goal at the origin")
    args = ap.parse_args(argv)
    where = (f"starts in [-{args.box:g}, {args.box:g}]^2, goal at the origin" if args.box
             else "start at the origin, goals within 10 radii")  # fmt: skip
    print(f"ksynth generic PMP search, {args.n} queries per system, {where}")
    print(f"load average at start: {_load()}")
    head = (
        f"{'system':<7} {'median ms':>9} {'p99 ms':>8} {'max ms':>8} {'cpu med':>8} "
        f"{'cpu p99':>8} {'correct':>8}"
    )
    if args.peer:
        head += f"  {'peer med':>8} {'peer p99':>8} {'peer longer':>11} {'peer/ours':>9}"
    print(head)
    print("-" * len(head))
    for name in args.systems:
        r = run(name, args.n, args.seed, args.box)
        line = (
            f"{name:<7} {r['median']:9.2f} {r['p99']:8.2f} {r['max']:8.2f} "
            f"{r['cpu_median']:8.2f} {r['cpu_p99']:8.2f} {100 * r['good']:7.2f}%"
        )
        if args.peer:
            q = peer(name, args.n, args.seed, args.peer, args.box)
            line += (
                f"  {q['median']:8.2f} {q['p99']:8.2f} {100 * q['longer']:10.1f}%"
                f" {q['median'] / r['median']:9.2f}"
            )
        print(line + f"   ({r['what']})")
        sys.stdout.flush()
    print(
        "'correct' = optimal to 1e-8 vs the closed form / oracle (omni: reversal check); "
        "'peer longer' = the peer's answers longer than that reference (omni: than ours)"
    )
    print(f"load average at end: {_load()}")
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
