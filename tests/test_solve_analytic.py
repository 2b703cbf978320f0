"""``shortest_path`` on systems with a closed form: the closed form's answer, mapped to the
user's controls, cheap per query, and among tied words the shortest one that certifies."""

from __future__ import annotations

import math

import numpy as np

import ksynth
from ksynth import Control, System, pmp, systems
from ksynth import reeds_shepp as rs


def test_far_sideways_ties_return_a_certified_path():
    # Y / ρ from 1e4 to 1e6: tied words of equal length to rounding, not all extremals;
    # the closed form's representative fails its certificate on some of them
    car = systems.reeds_shepp(1e-5)
    goals = [(0.0, y, 0.0) for y in np.geomspace(0.1, 10.0, 60)]
    module_fails = 0
    for g in goals:
        p = ksynth.shortest_path(car, (0, 0, 0), g)
        q = rs.shortest_path((0, 0, 0), g, 1e-5)
        module_fails += not pmp.certify(q).ok
        assert p.certificate().ok, (g, p.word)
        assert abs(p.length - rs.distance((0, 0, 0), g, 1e-5)) <= 1e-13 * g[1]
        assert np.allclose(p.end(), g, rtol=0, atol=1e-9 * g[1])
    assert module_fails > 0  # the case this test is for does occur


def test_user_frame_and_names_are_kept():
    # a Reeds–Shepp car seen from a point 0.3 ahead of the axle, axes turned by 0.4
    rho, m, beta = 0.7, (0.3, 0.0), 0.4
    ctrls = []
    for gear in (1, -1):
        for name, w in (("l", 1 / rho), ("s", 0.0), ("r", -1 / rho)):
            # body twist at the reference point, seen at the body origin, in rotated axes
            vx, vy = gear * 1.0, gear * w * m[0]
            c, s = math.cos(beta), math.sin(beta)
            ctrls.append(Control(f"{name}{'f' if gear > 0 else 'b'}",
                                 (c * vx - s * vy, s * vx + c * vy, gear * w)))  # fmt: skip
    body = System(ctrls)
    rng = np.random.default_rng(5)
    for _ in range(50):
        st = np.concatenate([rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi, 1)])
        gl = np.concatenate([rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi, 1)])
        p = ksynth.shortest_path(body, st, gl)
        q = ksynth.shortest_path(body, st, gl, method="pmp")
        assert p.meta["method"] == "analytic" and set(p.names) <= set(body.names)
        assert np.allclose(p.end()[:2], gl[:2], atol=1e-9)
        assert abs(math.remainder(p.end()[2] - gl[2], 2 * math.pi)) <= 1e-9
        assert p.length <= q.length * (1 + 1e-9)  # never longer than the search's answer
        assert p.certificate().ok
