"""Constants and small helpers shared by the search kernels."""

from __future__ import annotations

import math
from collections import namedtuple
from typing import Any

from numba import njit

from ..._compile_notice import install as _notice

_notice()  # say once on stderr when the search kernels compile (first use after install)

#: The decorator of the kernels that only other kernels call: cached, without the CPython
#: and cfunc entry points numba would otherwise build for each (about 13 % of the compile
#: work of a cold cache); the stages, ``finish`` and ``shortcut`` keep plain ``njit``.
_INTERNAL: dict[str, Any] = {"cache": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}
internal = njit(**_INTERNAL)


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

#: A normalised system (see the package docstring): body twists ``tw`` (m, 3), body
#: rotation centres ``cb`` (m, 2), ``rot`` (m,) True for rotations, ``speed`` (m,) the
#: speed of each translation, ``classes`` (nc,) the distinct translation speeds.
Body = namedtuple("Body", ["tw", "cb", "rot", "speed", "classes"])
#: The candidate store: words ``cw`` (MAXC, MAXN), durations ``cd``, lengths ``cn``,
#: multipliers ``cmu`` (MAXC, 3), times ``cT``, families ``cfam`` (0 regular, 1 singular,
#: 2 whirl) and the search's ``counters`` (8,).
Store = namedtuple("Store", ["cw", "cd", "cn", "cmu", "cT", "cfam", "counters"])
#: The arcs of consistent multipliers of one query: great-circle ``basis`` (na, 2, 3), the
#: angle range ``lo``/``hi``, the (start, goal) control pair ``i``/``j``, the singular
#: multipliers found on each arc ``sp`` (na, 16) / ``nsp``, and the goal's spatial twists
#: ``xg`` (m, 3) and rotation centres ``rg`` (m, 2).
Arcs = namedtuple("Arcs", ["basis", "lo", "hi", "i", "j", "sp", "nsp", "rg", "xg"])


@internal
def mod2pi(a):  # pragma: no cover - compiled
    r = a - TWO_PI * math.floor(a / TWO_PI)
    if r >= TWO_PI:
        r -= TWO_PI
    if r < 0.0:
        r = 0.0
    return r
