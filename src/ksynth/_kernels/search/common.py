"""Constants and small helpers shared by the search kernels."""

from __future__ import annotations

import math

from numba import njit

from ..._compile_notice import install as _notice

_notice()  # say once on stderr when the search kernels compile (first use after install)


TWO_PI = 2.0 * math.pi
INF = math.inf

#: Hamiltonian values within this of ``H`` count as tied at a switch (μ is a unit vector;
#: switch times are exact to rounding, and a looser tolerance mistakes a control that only
#: touches ``H`` later for one that is tied now).
TIE_H = 1e-14
#: Tie tolerance among the rotations at a singular encounter (a structural tie).
TIE_SING = 1e-9
#: First/second derivative thresholds of the tie-break rule.
EPS_D = 1e-10
#: Largest number of segments of one integrated extremal.
MAXSEG = 64
#: Largest number of visits of the goal's control recorded per extremal.
NJ = 24
#: Candidate slots.
MAXC = 512
#: Largest number of segments of a candidate path.
MAXN = MAXSEG + 2


@njit(cache=True)
def mod2pi(a):  # pragma: no cover - compiled
    r = a - TWO_PI * math.floor(a / TWO_PI)
    if r >= TWO_PI:
        r -= TWO_PI
    if r < 0.0:
        r = 0.0
    return r
