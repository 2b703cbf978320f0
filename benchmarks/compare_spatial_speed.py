"""Old against new spatial search on the same goals: answers no longer, no less certified.

Runs ``ksynth.shortest_path`` of two source trees side by side, each in its own worker
process (its own ``PYTHONPATH``), the queries alternating between them one by one so that
both see the same machine load:

* **old**: ``--old DIR`` (a ``src`` directory), by default commit ``85ffb2e`` (the search
  before issue 16) extracted with ``git archive`` into a temporary directory;
* **new**: ``--new DIR``, by default this checkout's ``src``.

Goals: ``--n-airplane`` airplane goals (the ends of random 5–8 segment flights within 5
radii, as ``bench_spatial.py``: same generator, same seed) and ``--n-planar`` goals for
each of the embedded Dubins, Reeds–Shepp and diff-drive sets (start
``se3.from_se2(q)``, ``|q_xy| <= 5``, goal the identity).

Checked for every goal and printed as counts (a failing goal is printed in full):

* same outcome (a path, or ``NoMinimizerError``; then the infimum is compared);
* new never longer than old (``1e-9`` relative) and never longer than the flown path
  (airplane) or the planar closed form / oracle (embedded sets, ``1e-8`` relative);
* the answer (or the relaxed path) ends at the goal to ``1e-9``;
* the certificate is no worse (``ok`` for old implies ``ok`` for new; for
  ``NoMinimizerError`` the relaxed path's).

Times: median and p99 ms per query of both, and old / new of the medians. The first query
of each worker (numba compile or cache load) is left out. Prints, exits 1 if a check fails.

Run: ``.venv/bin/python benchmarks/compare_spatial_speed.py [--n-airplane 20]
[--n-planar 8] [--seed 0] [--old DIR] [--new DIR]``
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path as FsPath

import numpy as np

HERE = FsPath(__file__).resolve().parent
ROOT = HERE.parent
OLD_COMMIT = "85ffb2e"
PLANAR = ("dubins", "rs", "dd")


def goals(n_air: int, n_planar: int, seed: int) -> list[dict]:
    """The queries, as plain data: system family, start and goal (4x4), bound."""
    sys.path.insert(0, str(HERE))
    import bench_spatial as bs  # the same flights and starts as the benchmark
    from ksynth import se3, systems

    out: list[dict] = []
    ap = systems.airplane()
    rng = np.random.default_rng(seed)
    while sum(q["family"] == "airplane" for q in out) < n_air:
        f = bs._random_flight(ap, rng)
        if np.linalg.norm(f.end()[:3, 3]) > 5.0:
            continue
        out.append({"family": "airplane", "start": np.eye(4).tolist(),
                    "goal": f.end().tolist(), "bound": float(f.length),
                    "label": f"flown {f.word} {f.length:.4f}"})  # fmt: skip
    for name in PLANAR:
        rng = np.random.default_rng(seed)
        r = 5.0 * np.sqrt(rng.uniform(0.0, 1.0, n_planar))
        a = rng.uniform(-np.pi, np.pi, n_planar)
        qs = np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, n_planar)], -1)
        for q in qs:
            ref = bs._reference(name, q)
            out.append({"family": name, "start": se3.from_se2(q).tolist(),
                        "goal": np.eye(4).tolist(), "bound": ref,
                        "label": f"start {np.round(q, 4).tolist()}"})  # fmt: skip
    return out


def worker() -> int:
    """Answer the queries named on stdin (one index a line) with JSON lines on stdout."""
    sys.path.insert(0, str(HERE))
    import bench_spatial as bs
    import ksynth
    from ksynth import systems
    from ksynth.errors import NoMinimizerError

    spec = json.loads(sys.stdin.readline())
    qs = goals(spec["n_air"], spec["n_planar"], spec["seed"])
    system = {"airplane": systems.airplane()}
    for name in PLANAR:
        system[name] = bs.embed(bs.PLANAR[name]())
    print(json.dumps({"ready": True, "file": ksynth.__file__}), flush=True)
    for line in sys.stdin:
        k = int(line)
        q = qs[k]
        goal = np.asarray(q["goal"])
        res: dict = {"k": k}
        t0 = time.perf_counter()
        try:
            p = ksynth.shortest_path(system[q["family"]], np.asarray(q["start"]), goal)
            res["seconds"] = time.perf_counter() - t0
            res["kind"] = "path"
            res["length"] = float(p.length)
            res["cert"] = bool(p.meta["certificate"]["ok"])
            res["word"] = p.word
        except NoMinimizerError as exc:
            res["seconds"] = time.perf_counter() - t0
            res["kind"] = "NoMinimizerError"
            res["length"] = float(exc.infimum)  # type: ignore[attr-defined]
            res["cert"] = bool(exc.certified)  # type: ignore[attr-defined]
            p = exc.relaxed_path  # type: ignore[attr-defined]
            res["word"] = p.word
        except Exception as exc:  # reported as its own outcome
            res["seconds"] = time.perf_counter() - t0
            res["kind"] = type(exc).__name__
            res["length"] = float("inf")
            res["cert"] = False
            res["word"] = str(exc)[:100]
            p = None
        if p is not None:
            end = p.end()
            res["end_err"] = float(np.abs(end - goal).max())
        else:
            res["end_err"] = float("inf")
        print(json.dumps(res), flush=True)
    return 0


class Worker:
    def __init__(self, src: str, spec: dict) -> None:
        env = dict(os.environ, PYTHONPATH=src)
        self.p = subprocess.Popen([sys.executable, __file__, "--worker"], env=env,
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)  # fmt: skip
        assert self.p.stdin and self.p.stdout
        self.p.stdin.write(json.dumps(spec) + "\n")
        self.p.stdin.flush()
        self.file = json.loads(self.p.stdout.readline())["file"]

    def ask(self, k: int) -> dict:
        assert self.p.stdin and self.p.stdout
        self.p.stdin.write(f"{k}\n")
        self.p.stdin.flush()
        return json.loads(self.p.stdout.readline())

    def close(self) -> None:
        assert self.p.stdin
        self.p.stdin.close()
        self.p.wait()


def _old_tree() -> str:
    d = FsPath(tempfile.gettempdir()) / f"ksynth-{OLD_COMMIT}"
    if not (d / "src" / "ksynth").is_dir():
        d.mkdir(parents=True, exist_ok=True)
        arch = subprocess.run(["git", "-C", str(ROOT), "archive", OLD_COMMIT, "src"],
                              check=True, capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(d)], input=arch, check=True)
    return str(d / "src")


def _ms(x: list[float]) -> tuple[float, float]:
    a = np.asarray(x) * 1e3
    return float(np.median(a)), float(np.percentile(a, 99))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n-airplane", type=int, default=20)
    ap.add_argument("--n-planar", type=int, default=8, help="goals per embedded set")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--old", default=None, help=f"old src dir (default: {OLD_COMMIT})")
    ap.add_argument("--new", default=str(ROOT / "src"))
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker()
    spec = {"n_air": args.n_airplane, "n_planar": args.n_planar, "seed": args.seed}
    qs = goals(args.n_airplane, args.n_planar, args.seed)
    old = Worker(args.old or _old_tree(), spec)
    new = Worker(args.new, spec)
    print(f"old: {old.file}\nnew: {new.file}\nload before: {os.getloadavg()}")
    # the first query of each (compile or cache load), not timed
    old.ask(0)
    new.ask(0)
    fams = ["airplane", *PLANAR]
    times: dict[str, dict[str, list[float]]] = {f: {"old": [], "new": []} for f in fams}
    checks = {f: dict.fromkeys(("n", "outcome", "not longer", "bound", "end", "cert"), 0)
              for f in fams}  # fmt: skip
    stats = {f: {"shorter": 0, "equal": 0, "same": 0, "cert old": 0, "cert new": 0} for f in fams}
    failed = 0
    for k, q in enumerate(qs):
        # alternate which runs first
        if k % 2:
            a, b = old.ask(k), new.ask(k)
        else:
            b, a = new.ask(k), old.ask(k)
        f = q["family"]
        times[f]["old"].append(a["seconds"])
        times[f]["new"].append(b["seconds"])
        c = checks[f]
        c["n"] += 1
        ok_outcome = a["kind"] == b["kind"]
        ok_long = b["length"] <= a["length"] * (1 + 1e-9) + 1e-12
        rel = 1e-9 if f == "airplane" else 1e-8
        ok_bound = q["bound"] is None or b["length"] <= q["bound"] * (1 + rel) + 1e-12
        ok_end = b["end_err"] <= 1e-9
        ok_cert = b["cert"] or not a["cert"]
        for key, ok in (("outcome", ok_outcome), ("not longer", ok_long), ("bound", ok_bound),
                        ("end", ok_end), ("cert", ok_cert)):  # fmt: skip
            c[key] += bool(ok)
        s = stats[f]
        s["shorter"] += b["length"] < a["length"] * (1 - 1e-9)
        s["equal"] += abs(b["length"] - a["length"]) <= 1e-9 * a["length"]
        # the same answer to the last bit: word, length (and outcome)
        s["same"] += (
            a["kind"] == b["kind"] and a["word"] == b["word"] and a["length"] == b["length"]
        )
        s["cert old"] += a["cert"]
        s["cert new"] += b["cert"]
        if not (ok_outcome and ok_long and ok_bound and ok_end and ok_cert):
            failed += 1
            print(f"  FAIL {f} {q['label']}:\n    old {a}\n    new {b}")
        print(f"  {k:3d} {f:<8} old {a['kind'][:6]} {a['length']:.9f} {a['seconds'] * 1e3:7.0f} ms"
              f" | new {b['kind'][:6]} {b['length']:.9f} {b['seconds'] * 1e3:7.0f} ms "
              f"{b['word']}", flush=True)  # fmt: skip
    old.close()
    new.close()
    print(f"load after: {os.getloadavg()}")
    print(f"\n{'family':<9} {'n':>3} {'outcome':>8} {'<=old':>6} {'<=bound':>8} {'end':>4} "
          f"{'cert':>5} {'shorter':>8} {'equal':>6} {'same':>5} {'cert o/n':>9} {'old med':>8} "
          f"{'old p99':>8} {'new med':>8} {'new p99':>8} {'old/new':>8}")  # fmt: skip
    for f in fams:
        c, s = checks[f], stats[f]
        if not c["n"]:
            continue
        om, op = _ms(times[f]["old"])
        nm, np_ = _ms(times[f]["new"])
        print(f"{f:<9} {c['n']:>3} {c['outcome']:>8} {c['not longer']:>6} {c['bound']:>8} "
              f"{c['end']:>4} {c['cert']:>5} {s['shorter']:>8} {s['equal']:>6} {s['same']:>5} "
              f"{s['cert old']:>4}/{s['cert new']:<4} {om:8.1f} {op:8.1f} {nm:8.1f} {np_:8.1f} "
              f"{om / nm:8.2f}")  # fmt: skip
    print(
        "(counts of goals passing each check; equal: lengths within 1e-9 relative; same: the "
        "same outcome, word and length to the last bit; ms per query, wall; the first query "
        "of each worker untimed but checked)"
    )
    print("FAILED" if failed else "all checks passed", f"({failed} goals failing)")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
