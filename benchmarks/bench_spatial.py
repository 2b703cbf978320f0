"""Benchmark of the spatial (SE(3)) search, ``ksynth.shortest_path`` on a 3-D system.

Prints, never asserts (``docs/spatial_search.md`` quotes its figures).

(a) **Planar control sets written in 3-D.** Each control ``(vx, vy, ω)`` of
``systems.dubins()``, ``systems.reeds_shepp()`` and ``systems.differential_drive()``
becomes ``Control(name, (vx, vy, 0, 0, 0, ω))``; the start is ``se3.from_se2((x, y, θ))``
with ``(x, y)`` uniform in the disc of radius 5 (turning radii, spin-rate units for the
diff drive) and ``θ`` uniform, the goal is the identity (references §6.5 item 1: the 3-D
optimum is the planar one). The 3-D length is compared with the planar closed forms
(:func:`ksynth.dubins.distance`, :func:`ksynth.reeds_shepp.distance`; for the diff drive
the Balkcom–Mason oracle of ``tests/oracles/diff_drive.py``) and with the planar search
``ksynth.shortest_path(planar, q, (0, 0, 0), method="pmp")`` run on the same query in the
same loop, to ``1e-8`` relative. Times: median and p99 ms per query of both searches, and
the ratio of the medians (the issue's goal: embedded Dubins within 5x of the planar
search). ``--method auto`` (default) times what ``ksynth.shortest_path`` does with these
sets (their planar reduction, :mod:`ksynth.spatial_planar`); ``--method words`` forces the
spatial word search.

(b) **Airplane** (``systems.airplane()``). A random word of 5–8 segments (no control
twice in a row, durations uniform in [0.2, 1.5]) is flown from the identity with
:class:`ksynth.Path`; its end is the goal (redrawn, and counted, when it lies farther than
5 radii from the start) and its length an upper bound on the optimum. Prints median and
p99 ms per query, the fraction of answers whose certificate holds, and how many answers
are longer than the flown path (they cannot be optimal).

Every query that raises is counted (by exception type) and printed once; nothing is
skipped silently. The first call of each search (numba compile or cache load) is timed
separately and left out of the per-query figures.

Run: ``.venv/bin/python benchmarks/bench_spatial.py [--n 20] [--seed 0]
[--families dubins rs dd airplane] [--method auto|words]``
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path as FsPath

import numpy as np

import ksynth
from ksynth import Control, Path, System, dubins, reeds_shepp, se3, systems
from ksynth.errors import NoMinimizerError

sys.path.insert(0, str(FsPath(__file__).resolve().parents[1] / "tests"))
try:
    from oracles import diff_drive as dd_oracle
except ImportError:  # a checkout without tests/: the planar search is then the reference
    dd_oracle = None

REL = 1e-8
#: A segment this short (time units; the turning radius is 1) is counted as a sliver.
SLIVER = 1e-6
PLANAR = {
    "dubins": systems.dubins,
    "rs": systems.reeds_shepp,
    "dd": systems.differential_drive,
}


def embed(planar: System) -> System:
    """The planar control set as spatial controls ``(vx, vy, 0, 0, 0, ω)``."""
    return System(
        tuple(Control(c.name, (c.twist[0], c.twist[1], 0.0, 0.0, 0.0, c.twist[2]))
              for c in planar.controls),
        name=f"{planar.name} in 3-D",
    )  # fmt: skip


def _ms(x: list[float]) -> tuple[float, float]:
    if not x:
        return float("nan"), float("nan")
    a = np.asarray(x) * 1e3
    return float(np.median(a)), float(np.percentile(a, 99))


def _note_error(errors: Counter, exc: Exception, where: str) -> None:
    name = type(exc).__name__
    if name not in errors:
        print(f"  [{where}] {name}: {str(exc)[:200]}")
    errors[name] += 1


def _reference(name: str, q: np.ndarray) -> float | None:
    if name == "dubins":
        return float(dubins.distance(q, (0.0, 0.0, 0.0), 1.0))
    if name == "rs":
        return float(reeds_shepp.distance(q, (0.0, 0.0, 0.0), 1.0))
    if dd_oracle is not None:
        return float(dd_oracle.time(q, np.zeros(3), 1.0))
    return None


def _has_sliver(p: Path) -> bool:
    """Whether the answer keeps a segment shorter than ``SLIVER`` (zero included)."""
    return bool((p.durations < SLIVER).any())


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= REL * max(abs(b), 1e-300)


def planar_family(name: str, n: int, seed: int, method: str = "auto") -> dict:
    planar = PLANAR[name]()
    s3 = embed(planar)
    rng = np.random.default_rng(seed)
    r = 5.0 * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(-np.pi, np.pi, n)
    qs = np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, n)], -1)
    t0 = time.perf_counter()
    ksynth.shortest_path(s3, se3.from_se2((1.0, 2.0, 0.5)), np.eye(4), method=method)
    first3 = time.perf_counter() - t0
    t0 = time.perf_counter()
    ksynth.shortest_path(planar, (1.0, 2.0, 0.5), (0.0, 0.0, 0.0), method="pmp")
    first2 = time.perf_counter() - t0
    t3: list[float] = []
    t2: list[float] = []
    errors: Counter = Counter()
    out = Counter()
    for q in qs:
        L3 = L2 = None
        try:
            t0 = time.perf_counter()
            p3 = ksynth.shortest_path(s3, se3.from_se2(q), np.eye(4), method=method)
            t3.append(time.perf_counter() - t0)
            L3 = p3.length
            out["cert ok"] += bool(p3.meta["certificate"]["ok"])
            out["slivers"] += _has_sliver(p3)
        except Exception as exc:  # counted and printed
            _note_error(errors, exc, f"{name} 3-D, start {np.round(q, 4).tolist()}")
        try:
            t0 = time.perf_counter()
            L2 = ksynth.shortest_path(planar, q, (0.0, 0.0, 0.0), method="pmp").length
            t2.append(time.perf_counter() - t0)
        except Exception as exc:  # counted and printed
            _note_error(errors, exc, f"{name} planar, start {np.round(q, 4).tolist()}")
        ref = _reference(name, q)
        if ref is None:
            ref = L2
        if L3 is None or ref is None:
            continue
        if _same(L3, ref):
            out["agree ref"] += 1
        elif L3 > ref:
            out["longer"] += 1
        else:
            out["shorter"] += 1
        if L2 is not None and _same(L3, L2):
            out["agree planar"] += 1
    m3, p3_ = _ms(t3)
    m2, p2_ = _ms(t2)
    return {
        "n": n,
        "solved": len(t3),
        "errors": sum(errors.values()),
        "agree ref": out["agree ref"],
        "agree planar": out["agree planar"],
        "longer": out["longer"],
        "shorter": out["shorter"],
        "cert ok": out["cert ok"],
        "no minimizer": out["no minimizer"],
        "relaxed certified": out["relaxed certified"],
        "slivers": out["slivers"],
        "3d med": m3,
        "3d p99": p3_,
        "2d med": m2,
        "2d p99": p2_,
        "ratio": m3 / m2,
        "first": (first3, first2),
    }


def _random_flight(system: System, rng: np.random.Generator) -> Path:
    m = len(system.controls)
    k = int(rng.integers(5, 9))
    idx = [int(rng.integers(m))]
    while len(idx) < k:
        j = int(rng.integers(m))
        if j != idx[-1]:
            idx.append(j)
    return Path(system, np.eye(4),
                [(system.controls[j], float(rng.uniform(0.2, 1.5))) for j in idx])  # fmt: skip


def airplane(n: int, seed: int) -> dict:
    ap = systems.airplane()
    rng = np.random.default_rng(seed)
    flights: list[Path] = []
    redrawn = 0
    while len(flights) < n:
        f = _random_flight(ap, rng)
        if np.linalg.norm(f.end()[:3, 3]) > 5.0:
            redrawn += 1
            continue
        flights.append(f)
    t0 = time.perf_counter()
    ksynth.shortest_path(ap, np.eye(4), se3.pose(1.0, 0.5, 0.2, yaw=0.3))
    first = time.perf_counter() - t0
    times: list[float] = []
    errors: Counter = Counter()
    out = Counter()
    segs: list[int] = []
    margins: list[float] = []
    for f in flights:
        try:
            t0 = time.perf_counter()
            p = ksynth.shortest_path(ap, np.eye(4), f.end())
            times.append(time.perf_counter() - t0)
        except NoMinimizerError as exc:  # chattering: a relaxed path beat every real one
            times.append(time.perf_counter() - t0)
            out["no minimizer"] += 1
            out["relaxed certified"] += bool(exc.certified)  # type: ignore[attr-defined]
            if exc.infimum > f.length * (1.0 + 1e-9) + 1e-12:  # type: ignore[attr-defined]
                out["longer"] += 1
            continue
        except Exception as exc:  # counted and printed
            _note_error(errors, exc, f"airplane, flown word {f.word}")
            continue
        cert = p.meta["certificate"]
        out["cert ok"] += bool(cert["ok"])
        if not cert["ok"]:
            margins.append(cert["margin"])
        out["slivers"] += _has_sliver(p)
        segs.append(int((p.durations >= SLIVER).sum()))
        if p.length > f.length * (1.0 + 1e-9) + 1e-12:
            out["longer"] += 1
            print(f"  longer than the flown path: {p.word} {p.length:.6f} > {f.word} "
                  f"{f.length:.6f}")  # fmt: skip
        elif p.length < f.length * (1.0 - 1e-9):
            out["shorter"] += 1
    med, p99 = _ms(times)
    return {
        "n": n,
        "redrawn": redrawn,
        "solved": len(times),
        "errors": sum(errors.values()),
        "cert ok": out["cert ok"],
        "no minimizer": out["no minimizer"],
        "relaxed certified": out["relaxed certified"],
        "slivers": out["slivers"],
        "margin": float(np.median(margins)) if margins else float("nan"),
        "longer": out["longer"],
        "shorter": out["shorter"],
        "med": med,
        "p99": p99,
        "first": first,
        "segments": (min(segs), float(np.median(segs)), max(segs)) if segs else None,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20, help="queries per family (default 20)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--families", nargs="+", default=["dubins", "rs", "dd", "airplane"],
                    choices=["dubins", "rs", "dd", "airplane"])  # fmt: skip
    ap.add_argument("--method", choices=["auto", "words"], default="auto",
                    help="3-D method of the planar sets: 'auto' (their planar reduction, what "
                    "shortest_path does) or 'words' (the spatial word search)")  # fmt: skip
    args = ap.parse_args(argv)
    print(f"ksynth spatial search, {args.n} queries per family, seed {args.seed}")
    planar = [f for f in args.families if f in PLANAR]
    if planar:
        ref = {"dubins": "dubins.distance", "rs": "reeds_shepp.distance",
               "dd": "Balkcom-Mason" if dd_oracle else "planar search"}  # fmt: skip
        print(
            "\n(a) planar control sets in 3-D: start se3.from_se2(q), |q_xy| <= 5, goal I; "
            f"3-D method={args.method!r}"
        )
        head = (f"{'family':<7} {'solved':>7} {'err':>4} {'=ref':>5} {'=2d':>5} {'long':>5} "
                f"{'short':>5} {'cert':>5} {'sliv':>5} {'3d med':>8} {'3d p99':>8} "
                f"{'2d med':>7} {'2d p99':>7} {'3d/2d':>6}  reference")  # fmt: skip
        print(head)
        print("-" * len(head))
        firsts = []
        for name in planar:
            r = planar_family(name, args.n, args.seed, args.method)
            firsts.append((name, r["first"]))
            print(f"{name:<7} {r['solved']:>3}/{r['n']:<3} {r['errors']:>4} {r['agree ref']:>5} "
                  f"{r['agree planar']:>5} {r['longer']:>5} {r['shorter']:>5} "
                  f"{r['cert ok']:>5} {r['slivers']:>5} {r['3d med']:8.1f} {r['3d p99']:8.1f} "
                  f"{r['2d med']:7.2f} {r['2d p99']:7.2f} {r['ratio']:6.1f}  {ref[name]}",
                  flush=True)  # fmt: skip
        print("(ms per query; =ref / =2d: 3-D length equal to the reference / the planar "
              "search (method='pmp') to 1e-8\nrelative; long / short: against the reference; "
              "cert: 3-D certificate ok; sliv: 3-D answers keeping\na segment shorter than "
              f"{SLIVER:g} (zero included); 3d/2d: ratio of the medians)")  # fmt: skip
        for name, (f3, f2) in firsts:
            print(f"  first call {name}: 3-D {f3:.2f} s, planar {f2:.2f} s (compile or cache load)")
    if "airplane" in args.families:
        print("\n(b) airplane, goals = ends of random 5-8 segment flights within 5 radii")
        r = airplane(args.n, args.seed)
        head = (f"{'solved':>7} {'err':>4} {'cert ok':>8} {'margin':>8} {'longer':>7} "
                f"{'shorter':>8} {'sliv':>5} {'med ms':>8} {'p99 ms':>8}  segments")  # fmt: skip
        print(head)
        print("-" * len(head))
        seg = r["segments"]
        seg_s = f"{seg[0]}/{seg[1]:g}/{seg[2]}" if seg else "-"
        paths = r["solved"] - r["no minimizer"]
        print(f"{r['solved']:>3}/{r['n']:<3} {r['errors']:>4} {r['cert ok']:>4}/{paths:<3} "
              f"{r['margin']:8.2g} {r['longer']:>7} {r['shorter']:>8} {r['slivers']:>5} "
              f"{r['med']:8.0f} {r['p99']:8.0f}  {seg_s}")  # fmt: skip
        print("(margin: median maximum-condition violation of the failed certificates; "
              "longer / shorter: than the\nflown path, an upper bound; sliv: answers keeping "
              f"a segment shorter than {SLIVER:g}; segments: min/median/max\nsegments of at "
              f"least {SLIVER:g}; {r['redrawn']} flights redrawn for ending beyond 5 radii; "
              f"first call {r['first']:.2f} s)")  # fmt: skip
        print(f"  of the solved: {r['no minimizer']} NoMinimizerError (a relaxed path, chattering, "
              f"shorter than every path found; {r['relaxed certified']} of them certified), "
              f"{paths} paths")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
