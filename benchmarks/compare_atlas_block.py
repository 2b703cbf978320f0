"""Old vs new ksynth: the CPU of one Dubins atlas block, compute and compute + write.

Each run is a fresh subprocess with ``PYTHONPATH`` set to one of two ``src`` folders and
numba held to one thread (as in the atlas workers). It prepares a 512×512×128 Dubins
store, loads the kernels on a first block, then takes the process CPU time (user +
system, zarr's threads included) of ``compute_block`` on 12 blocks and of ``run_block``
(compute and write to the store) on 12 others; medians. Runs alternate old, new, old, …
``--rounds`` times; the load average is printed with every run. CPU time is far less
sensitive to other jobs on the machine than wall time; it is not immune (shared caches,
hyper-threads).

Run: ``python benchmarks/compare_atlas_block.py --old /tmp/old/src --new src [--rounds 3]``.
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
import json, shutil, tempfile, time
from pathlib import Path
import numpy as np
from ksynth import systems
from ksynth.synthesis import _atlas_store as st
from ksynth.synthesis.atlas import _plan, _prepare

th = np.linspace(-np.pi, np.pi, 128, endpoint=False)
plan = _plan(systems.dubins(), th, (-4.0, 4.0, -4.0, 4.0), 512, None)
d = Path(tempfile.mkdtemp(prefix="compare_block_"))
try:
    store = d / "s.zarr"
    _prepare(store, plan)
    blocks = plan.blocks()
    st.run_block(str(store), plan, blocks[0])  # kernels loaded, files created
    compute, run = [], []
    for b in blocks[1:13]:
        c0 = time.process_time()
        st.compute_block(plan, b)
        compute.append(time.process_time() - c0)
    for b in blocks[13:25]:
        c0 = time.process_time()
        st.run_block(str(store), plan, b)
        run.append(time.process_time() - c0)
finally:
    shutil.rmtree(d, ignore_errors=True)
print(json.dumps({"compute": float(np.median(compute)), "run_block": float(np.median(run))}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=True, help="src folder of the old version")
    ap.add_argument("--new", required=True, help="src folder of the new version")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="compare_atlas_block_"))
    try:
        script = tmp / "child.py"
        script.write_text(CHILD)
        res: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
        for r in range(args.rounds):
            for name in ("old", "new"):
                env = dict(os.environ, PYTHONPATH=str(Path(getattr(args, name)).resolve()),
                           NUMBA_NUM_THREADS="1")  # fmt: skip
                env.pop("MALLOC_TRIM_THRESHOLD_", None)
                out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                                     text=True, check=True)  # fmt: skip
                t = json.loads(out.stdout.strip().splitlines()[-1])
                res[name].append(t)
                print(f"round {r + 1} {name}: CPU per 4x256x256 block: compute "
                      f"{t['compute'] * 1e3:.0f} ms, compute + write {t['run_block'] * 1e3:.0f} ms; "
                      f"load {os.getloadavg()[0]:.1f}", flush=True)  # fmt: skip
        for k in ("compute", "run_block"):
            o = float(np.median([t[k] for t in res["old"]]))
            n = float(np.median([t[k] for t in res["new"]]))
            print(f"median {k}: old {o * 1e3:.0f} ms, new {n * 1e3:.0f} ms, old/new {o / n:.2f}x")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
