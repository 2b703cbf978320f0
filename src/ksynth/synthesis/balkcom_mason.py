"""The differential drive's optimal time in closed form (Balkcom & Mason 2002), as a value.

:func:`ksynth.boundary_along` uses it on a differential drive to know, at every point of
its walk, whether the word it follows is still the shortest — and to accept a candidate
word beyond a switching curve without a full search — instead of running the certified
search at the end of the walk and beyond the point. Only the optimal *time* is computed
here (no word); the walk's words still come from Newton continuations and the search.

The formula is references §4.3 (written for the spin rate ``W = 2``, the start in the
goal frame, after the time-preserving symmetries of the control set); other spin rates and
speeds follow by scaling time and space.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["diff_drive_rates", "optimal_time"]


def diff_drive_rates(tw: NDArray[np.float64]) -> tuple[float, float] | None:
    """``(speed, spin rate)`` if the control set is a differential drive, else None.

    Parameters
    ----------
    tw : ndarray, shape (U, 3)
        Body twists ``(vx, vy, ω)`` of the controls.

    Returns
    -------
    tuple of two float, or None
        ``(a, w)`` when the controls are exactly ``(±a, 0, 0)`` and ``(0, 0, ±w)``
        (``a, w > 0``, any order): the vertices of a differential drive's wheel-speed
        square in its axle-centre frame (:func:`ksynth.systems.differential_drive`).
    """
    if tw.shape != (4, 3):
        return None
    rows = {tuple(float(v) for v in r) for r in tw}
    a = max(abs(float(r[0])) for r in tw)
    w = max(abs(float(r[2])) for r in tw)
    want = {(a, 0.0, 0.0), (-a, 0.0, 0.0), (0.0, 0.0, w), (0.0, 0.0, -w)}
    if a > 0 and w > 0 and rows == want:
        return a, w
    return None


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def _time_w2(x: float, y: float, phi: float) -> float:
    """Optimal time from the start ``(x, y, φ)`` (goal frame) to the origin, ``W = 2``,
    unit speed (references §4.3)."""
    phi = _wrap(phi)
    if phi < 0.0:  # mirror: (x, y, φ) -> (x, -y, -φ)
        phi, y = -phi, -y
    # the symmetries about the bisector of the two headings map (x', y') to (|x'|, |y'|)
    c, s = math.cos(0.5 * phi), math.sin(0.5 * phi)
    u, v = abs(c * x + s * y), abs(-s * x + c * y)
    x, y = c * u - s * v, s * u + c * v
    d = math.hypot(x, y)
    vt = math.atan2(y, x)
    if vt <= phi:  # spin, straight, spin with the straight between the headings
        return d + 0.5 * (abs(vt - phi) + abs(vt))
    if y <= 1.0 - math.cos(phi):  # straight, spin, straight
        sn = math.sin(phi)
        if sn == 0.0:
            return abs(x)
        return abs(y / sn) + 0.5 * phi + abs(y * math.cos(phi) / sn - x)
    if d >= math.tan(0.5 * vt):
        return d + 0.5 * (abs(vt - phi) + abs(vt))
    # spin, straight, spin, straight
    ts = math.acos(1.0 - y)
    return 0.5 * (abs(ts - phi) + ts) + y / math.sin(ts) + abs(y * math.cos(ts) / math.sin(ts) - x)


def optimal_time(x: float, y: float, theta: float, speed: float, spin: float) -> float:
    """Optimal time of a differential drive from the start ``(x, y, θ)`` to the origin.

    Parameters
    ----------
    x, y : float
        The start's position in the goal frame (length units).
    theta : float
        The start's heading relative to the goal's (radians, any branch).
    speed : float
        ``a``, the forward speed of ``F`` (length per time unit).
    spin : float
        ``w``, the rotation rate of a spin in place (radians per time unit).

    Returns
    -------
    float
        The shortest time (time units). With ``W = w / a`` the unit-speed drive's time is
        ``T_W(x, y, θ) = (2 / W) T_2(W x / 2, W y / 2, θ)`` (references §4.3), and speed
        ``a`` divides it by ``a``.
    """
    big_w = spin / speed
    return (2.0 / big_w) * _time_w2(0.5 * big_w * x, 0.5 * big_w * y, theta) / speed
