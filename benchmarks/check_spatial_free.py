"""Position-only goals of the airplane against every word of up to four segments.

``ksynth.shortest_path(airplane, I, goal, free_orientation=True)`` is compared with an
independent oracle written here with scipy only: for every word of 1 to 4 segments (no
control twice in a row), ``scipy.optimize.minimize`` (SLSQP) minimises the total time
subject to the body origin ending at the goal position, from several starts; the flow of
each segment is computed here from scipy's ``Rotation`` (a rotation about a body axis
through a body point, or a straight line). ksynth must never be longer than the oracle
(1e-6 relative) and must reach the goal position to 1e-9.

    python benchmarks/check_spatial_free.py [--n 3] [--seed 0] [--starts 2]

The issue asks for >= 50 goals; the oracle takes about 90-140 s per goal on this 2-core
machine (1 275 SLSQP runs with finite-difference Jacobians at 3 starts per word), so
``--n 50`` takes over an hour; the default is 3 goals at 2 starts.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

import ksynth
from ksynth import systems
from ksynth.errors import NoMinimizerError


def _flow(R: np.ndarray, p: np.ndarray, v: np.ndarray, w: np.ndarray, t: float):
    """Pose after a body twist (v, w) for time t from (R, p), computed with scipy."""
    rate = float(np.linalg.norm(w))
    if rate == 0.0:
        return R, p + t * (R @ v)
    axis = w / rate
    centre = np.cross(w, v) / rate**2  # the body point the rotation turns about
    Q = Rotation.from_rotvec(axis * rate * t).as_matrix()
    return R @ Q, p + R @ (centre - Q @ centre)


def _end(word: tuple[int, ...], t: np.ndarray, tw: np.ndarray) -> np.ndarray:
    R, p = np.eye(3), np.zeros(3)
    for u, d in zip(word, t, strict=True):
        R, p = _flow(R, p, tw[u, :3], tw[u, 3:], float(d))
    return p


def oracle(goal: np.ndarray, tw: np.ndarray, starts: int, rng: np.random.Generator) -> float:
    """The least time over every word of 1-4 segments reaching ``goal`` (position)."""
    m = len(tw)
    best = np.inf
    for n in range(1, 5):
        for word in itertools.product(range(m), repeat=n):
            if any(a == b for a, b in itertools.pairwise(word)):
                continue
            hi = np.where(np.linalg.norm(tw[list(word), 3:], axis=1) > 0, 2 * np.pi, 6.0)
            for _ in range(starts):
                t0 = rng.uniform(0.05, 1.0, n) * hi
                r = minimize(
                    lambda t: float(t.sum()),
                    t0,
                    jac=lambda t: np.ones_like(t),
                    bounds=[(0.0, float(h)) for h in hi],
                    constraints=[{"type": "eq", "fun": lambda t, w=word: _end(w, t, tw) - goal}],
                    method="SLSQP",
                    options={"ftol": 1e-12, "maxiter": 200},
                )
                if r.success and np.abs(_end(word, r.x, tw) - goal).max() < 1e-9:
                    best = min(best, float(r.x.sum()))
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3, help="goals (default 3; the issue asks 50)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--starts", type=int, default=2, help="oracle starts per word")
    args = ap.parse_args(argv)
    air = systems.airplane()
    tw = np.asarray(air.twists, float)
    rng = np.random.default_rng(args.seed)
    longer = worse_reach = 0
    print(
        f"{'goal':<28} {'ksynth':>10} {'oracle':>10} {'word':<16} {'s ksynth':>8} {'s oracle':>8}"
    )
    for _ in range(args.n):
        g = rng.uniform(-3, 3, 3)
        goal = np.eye(4)
        goal[:3, 3] = g
        t0 = time.perf_counter()
        try:
            p = ksynth.shortest_path(air, np.eye(4), goal, free_orientation=True)
            L, word, reach = p.length, p.word, float(np.abs(p.end()[:3, 3] - g).max())
        except NoMinimizerError as e:  # a relaxed path: its time bounds the infimum
            L, word = e.infimum, "relaxed " + e.relaxed_path.word  # type: ignore[attr-defined]
            reach = float(np.abs(e.relaxed_path.end()[:3, 3] - g).max())  # type: ignore[attr-defined]
        s1 = time.perf_counter() - t0
        t0 = time.perf_counter()
        ref = oracle(g, tw, args.starts, rng)
        s2 = time.perf_counter() - t0
        longer += L > ref * (1 + 1e-6)
        worse_reach += reach > 1e-9
        print(f"{np.array2string(g, precision=3):<28} {L:10.6f} {ref:10.6f} {word:<16} "
              f"{s1:8.2f} {s2:8.2f}")  # fmt: skip
    print(f"{args.n} goals: ksynth longer than the <=4-segment oracle on {longer}, "
          f"missed the goal position (1e-9) on {worse_reach}")  # fmt: skip
    return 1 if longer or worse_reach else 0


if __name__ == "__main__":
    raise SystemExit(main())
