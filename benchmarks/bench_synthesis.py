"""Synthesis speed (issue 6), against the grid solver people use instead.

The peer, agd/HamiltonFastMarching's ``Dubins2`` model, could not be run in this
environment (its binary is not on PyPI); the figure quoted is the one measured earlier on
this machine: 101×101×64 in 1.6–1.9 s at 3.3 % median error
(80 % max). ksynth's answers are exact (closed forms), so only time is compared.

Run: ``python benchmarks/bench_synthesis.py``. Prints; asserts nothing.
"""

import time

import numpy as np

from ksynth import systems
from ksynth.synthesis import synthesis
from ksynth.synthesis.atlas import closed_form_atlas as atlas
from ksynth.synthesis.continuation import continuation_labels

HFM_SECONDS = (1.6, 1.9)  # measured earlier here, see the module docstring


def best_of(f, n=3):
    best = np.inf
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    car = systems.dubins(1.0)
    thetas = np.linspace(-np.pi, np.pi, 64, endpoint=False)
    atlas(car, thetas[:2], resolution=11)  # compile / load kernels
    t, _ = best_of(lambda: atlas(car, thetas, resolution=101))
    lo, hi = HFM_SECONDS[0] / t, HFM_SECONDS[1] / t
    print(f"Dubins 101x101x64 exact labels + lengths: {t * 1e3:.1f} ms "
          f"(goal <= 100 ms); HFM Dubins2 {HFM_SECONDS[0]}-{HFM_SECONDS[1]} s -> {lo:.0f}-{hi:.0f}x faster")  # fmt: skip
    synthesis(car, 0.0, resolution=51)
    t, m = best_of(lambda: synthesis(car, 0.0, resolution=1001), n=2)
    n_pts = sum(len(c.points) for c in m.curves)
    print(f"Dubins 1001x1001 slice, regions + all curves ({len(m.curves)} curves, {n_pts} points): "
          f"{t:.2f} s (goal <= 2 s)")  # fmt: skip
    rs = systems.reeds_shepp(1.0)
    synthesis(rs, 0.0, resolution=51)
    t, m = best_of(lambda: synthesis(rs, 0.0, resolution=401), n=1)
    print(f"Reeds-Shepp 401x401 slice with curves: {t:.2f} s")
    dd = systems.differential_drive()
    synthesis(dd, 0.0, extent=(-1, 1, -1, 1), resolution=9)  # compile / load kernels
    t, m = best_of(lambda: synthesis(dd, 0.0, extent=(-4, 4, -4, 4), resolution=201), n=1)
    x = np.linspace(-4.0, 4.0, 201)
    t_lab, _ = best_of(lambda: continuation_labels(dd, 0.0, x, x), n=1)
    print(f"differential drive 201x201 slice by continuation, with curves: {t:.1f} s "
          f"(goal <= 5 s, issue 12): labels {t_lab:.1f} s, curves and the rest "
          f"{t - t_lab:.1f} s; {len(m.regions)} labels, {len(m.curves)} curves")  # fmt: skip


if __name__ == "__main__":
    main()
