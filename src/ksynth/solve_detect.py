"""Closed-form detection: a planar system recognised as a Dubins or Reeds–Shepp car."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .controls import PerSystem, System

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ClosedForm:
    """A system recognised as a Dubins or Reeds–Shepp car (see :func:`closed_form_of`).

    Attributes
    ----------
    kind : str
        ``"dubins"`` or ``"reeds_shepp"``.
    radius : float
        Turning radius ρ of the reference point.
    speed : float
        Speed of the reference point (time = length / speed).
    frame : ndarray, shape (3,)
        The reference frame in the body frame, ``(m_x, m_y, β)``: the closed form runs on
        the poses ``q ∘ frame``.
    index : dict of str to int
        Canonical control name (``"L" "S" "R"`` or ``"L+" ... "R-"``) → index in the
        user's system.
    """

    kind: str
    radius: float
    speed: float
    frame: Array
    index: dict[str, int]


def _ref_twist(tw: Array, m: Array, beta: float) -> Array:
    """A body twist seen at body point ``m`` in axes rotated by ``β``: ``Ad_{h⁻¹}``."""
    vx = tw[0] - tw[2] * m[1]
    vy = tw[1] + tw[2] * m[0]
    c, s = math.cos(beta), math.sin(beta)
    return np.array([c * vx + s * vy, -s * vx + c * vy, tw[2]])


def _dubins_triple(
    tw: Array, iS: int, iL: int, iR: int, rtol: float
) -> tuple[float, float, Array, float] | None:
    """``(ρ, v, m, β)`` when controls ``iS, iL, iR`` form a Dubins car, else None."""
    vS, vL, vR = tw[iS, :2], tw[iL, :2], tw[iR, :2]
    w = tw[iL, 2]
    if not (w > 0 and tw[iR, 2] < 0 and tw[iS, 2] == 0):
        return None
    scale = float(np.abs(tw[[iS, iL, iR]]).max())
    if abs(tw[iR, 2] + w) > rtol * scale:
        return None
    d = (vS - vL) / w  # ẑ × m = d  →  m = (d_y, -d_x)
    m = np.array([d[1], -d[0]])
    if np.abs(vR - (2 * vS - vL)).max() > rtol * scale:
        return None
    v = float(np.hypot(*vS))
    if v <= 0:
        return None
    beta = math.atan2(vS[1], vS[0])
    for idx, want in ((iS, (v, 0.0, 0.0)), (iL, (v, 0.0, w)), (iR, (v, 0.0, -w))):
        if np.abs(_ref_twist(tw[idx], m, beta) - want).max() > rtol * scale:
            return None
    return float(v / w), v, m, beta


def _find(tw: Array, t: Array, atol: float) -> int:
    d = np.abs(tw - t).max(axis=1)
    k = int(np.argmin(d))
    return k if d[k] <= atol else -1


def closed_form_of(system: System, rtol: float = 1e-12) -> ClosedForm | None:
    """Recognise a Dubins or Reeds–Shepp car from the twists, up to frame, radius and speed.

    A Dubins car is a translation ``S`` and two rotations of rates ``±w`` whose body-origin
    velocities average to that of ``S`` and whose centres are symmetric about the line of
    ``S`` through the reference point ``m``: seen from ``m`` in axes along ``S`` the
    twists are ``(v, 0, 0)``, ``(v, 0, ±w)``, a car of radius ``ρ = v / w`` and speed ``v``.
    A Reeds–Shepp car is a Dubins car together with the negated twists. Names are ignored.

    Parameters
    ----------
    system : System
    rtol : float
        Relative tolerance on the twist identities.

    Returns
    -------
    ClosedForm or None

    Examples
    --------
    >>> from ksynth import Control, System, systems
    >>> car = System([Control("go", (2.0, 0, 0)), Control("left", (2.0, 0, 0.8)),
    ...               Control("right", (2.0, 0, -0.8))])
    >>> cf = closed_form_of(car)
    >>> cf.kind, cf.radius, cf.speed
    ('dubins', 2.5, 2.0)
    >>> closed_form_of(systems.differential_drive()) is None
    True
    """
    if not isinstance(system, System) or system.dim != 2:
        return None
    tw = system.twists
    m = len(system)
    trans = [i for i in range(m) if tw[i, 2] == 0]
    pos = [i for i in range(m) if tw[i, 2] > 0]
    neg = [i for i in range(m) if tw[i, 2] < 0]
    if m == 3 and len(trans) == 1 and len(pos) == 1 and len(neg) == 1:
        got = _dubins_triple(tw, trans[0], pos[0], neg[0], rtol)
        if got is None:
            return None
        rho, v, mm, beta = got
        frame = np.array([mm[0], mm[1], beta])
        return ClosedForm("dubins", rho, v, frame, {"L": pos[0], "S": trans[0], "R": neg[0]})
    if m == 6 and len(trans) == 2 and len(pos) == 2 and len(neg) == 2:
        for iS in trans:
            for iL in pos:
                for iR in neg:
                    got = _dubins_triple(tw, iS, iL, iR, rtol)
                    if got is None:
                        continue
                    rho, v, mm, beta = got
                    scale = float(np.abs(tw).max())

                    jS, jL, jR = (_find(tw, -tw[k], rtol * scale) for k in (iS, iL, iR))
                    if min(jS, jL, jR) < 0:
                        continue
                    frame = np.array([mm[0], mm[1], beta])
                    index = {"L+": iL, "S+": iS, "R+": iR, "L-": jL, "S-": jS, "R-": jR}
                    return ClosedForm("reeds_shepp", rho, v, frame, index)
    return None


#: :func:`closed_form_of`, cached per System object (the detection costs more than a
#: closed-form query).
_closed_form_cached = PerSystem(closed_form_of)
