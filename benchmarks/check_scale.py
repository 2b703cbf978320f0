"""A larger correctness run of the generic search at scale and on near-straight goals.

The families of ``tests/test_solve_scale.py`` at the sizes issue 9 asks for (the test runs
fewer): far goals, ``--n`` random ones at each distance 1e1 … 1e6 (uniform direction and
heading), and 240 near-straight goals (lateral/forward ratio 1e-12 … 1e-3, forward
1e-3 … 1e6, headings 0, ±1e-9, -1e-7, 1e-12). Reference: the Balkcom–Mason closed form of
the diff drive (``tests/oracles/diff_drive.py``), the Dubins and Reeds–Shepp closed forms
(the search runs with ``method="pmp"`` for those). Prints, per family, the answers longer
than the reference (1e-8 relative) and the queries that raised. Never asserts.

Run: ``.venv/bin/python benchmarks/check_scale.py dd|dubins|rs [--n 200]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path as FsPath

import numpy as np

sys.path.insert(0, str(FsPath(__file__).resolve().parents[1] / "tests"))

from ksynth import dubins, reeds_shepp, systems
from ksynth.solve import shortest_path
from oracles import diff_drive as dd_oracle


def _far(dist: float, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi, n)
    return np.stack([dist * np.cos(a), dist * np.sin(a), rng.uniform(-np.pi, np.pi, n)], -1)


def _near_straight() -> np.ndarray:
    out = []
    for ratio in (1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3):
        for fwd in (1e-3, 1.0, 100.0, 1e4, 1e6):
            for sgn in (1.0, -1.0):
                for th in (0.0, sgn * 1e-9, -1e-7, 1e-12):
                    out.append((fwd, sgn * ratio * fwd, th))
    return np.array(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("system", choices=["dd", "dubins", "rs"])
    ap.add_argument("--n", type=int, default=200, help="far goals per distance (default 200)")
    args = ap.parse_args(argv)
    system = {"dd": systems.differential_drive(), "dubins": systems.dubins(),
              "rs": systems.reeds_shepp()}[args.system]  # fmt: skip
    method = "auto" if args.system == "dd" else "pmp"

    def ref(g: np.ndarray) -> float:
        if args.system == "dd":
            return float(dd_oracle.time(np.zeros(3), g, 1.0))
        mod = dubins if args.system == "dubins" else reeds_shepp
        return float(mod.distance(np.zeros(3), g, 1.0))

    families = [(f"far {d:g}", _far(d, args.n, 5 + int(math.log10(d))))
                for d in (1e1, 1e2, 1e3, 1e4, 1e5, 1e6)]  # fmt: skip
    families.append(("near-straight", _near_straight()))
    t0 = time.perf_counter()
    for name, goals in families:
        wrong, failed, first = 0, 0, None
        for g in goals:
            r = ref(g)
            try:
                p = shortest_path(system, (0, 0, 0), g, method=method)
                if abs(p.length - r) > 1e-8 * r:
                    wrong += 1
                    first = first or (g.tolist(), p.word, p.length - r)
            except Exception as e:  # counted and shown, never hidden
                failed += 1
                first = first or (g.tolist(), type(e).__name__)
        tail = f"  e.g. {first}" if first else ""
        print(f"{args.system} {name:>14}: {wrong} longer, {failed} raised of {len(goals)}{tail}")
        sys.stdout.flush()
    print(f"{time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
