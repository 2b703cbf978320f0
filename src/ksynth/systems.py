"""Built-in systems: the classical vehicles as rigid bodies with body-fixed rotation centres.

All values are those of references §1.3 (2-D) and §6.4 (3-D). Speeds are 1 unless stated,
so path length equals time.

========================== ========================================= ================================
factory                    controls                                  source
========================== ========================================= ================================
:func:`dubins`             ``L``, ``S``, ``R`` (forward only)        Dubins 1957
:func:`reeds_shepp`        ``L+ S+ R+ L- S- R-``                     Reeds & Shepp 1990
:func:`differential_drive` ``F``, ``B``, spins ``L``, ``R``          Balkcom & Mason 2002
:func:`omnidirectional`    2 spins, 6 arcs, 6 axle translations      Balkcom, Kavathekar & Mason 2006
:func:`airplane`           ``S``, yaw ``L R``, pitch ``U D`` (+roll) references §6.4
========================== ========================================= ================================
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import _validate
from .controls import Control, System
from .errors import DomainError, ShapeError

__all__ = [
    "BUILTIN",
    "airplane",
    "differential_drive",
    "dubins",
    "omnidirectional",
    "reeds_shepp",
]


def _radius(radius: float) -> float:
    r = _validate.positive(radius, "radius")
    if r.shape != ():
        raise ShapeError(f"radius must be a scalar, got shape {r.shape}")
    return float(r)


def dubins(radius: float = 1.0) -> System:
    """The Dubins car: forward at unit speed, turning radius ``radius``.

    Controls, body twists ``(vx, vy, ω)``: ``L = (1, 0, 1/ρ)`` (CCW about body point
    ``(0, ρ)``), ``S = (1, 0, 0)``, ``R = (1, 0, -1/ρ)`` (CW about ``(0, -ρ)``).

    Raises
    ------
    NonPositiveError
        If ``radius <= 0``.
    """
    r = _radius(radius)
    return System(
        (
            Control("L", (1.0, 0.0, 1.0 / r)),
            Control("S", (1.0, 0.0, 0.0)),
            Control("R", (1.0, 0.0, -1.0 / r)),
        ),
        name=f"dubins(radius={r:g})",
    )


def reeds_shepp(radius: float = 1.0) -> System:
    """The Reeds–Shepp car: the Dubins controls in both gears.

    ``L+ = (1, 0, 1/ρ)``, ``S+ = (1, 0, 0)``, ``R+ = (1, 0, -1/ρ)``, and their reverses
    ``L- = (-1, 0, -1/ρ)``, ``S- = (-1, 0, 0)``, ``R- = (-1, 0, 1/ρ)``: ``L-`` turns about the
    same centre ``(0, ρ)`` as ``L+``, in the opposite sense.
    """
    r = _radius(radius)
    w = 1.0 / r
    return System(
        (
            Control("L+", (1.0, 0.0, w)),
            Control("S+", (1.0, 0.0, 0.0)),
            Control("R+", (1.0, 0.0, -w)),
            Control("L-", (-1.0, 0.0, -w)),
            Control("S-", (-1.0, 0.0, 0.0)),
            Control("R-", (-1.0, 0.0, w)),
        ),
        name=f"reeds_shepp(radius={r:g})",
    )


def differential_drive(
    spin_rate: float | None = None, wheel_distance: float | None = None
) -> System:
    """A differential drive with unit wheel speed (Balkcom & Mason 2002).

    The admissible body velocities form the wheel-speed square ``|v| + |ω|/W <= 1``; its
    vertices, the only controls of time-optimal paths, are ``F = (1, 0, 0)``,
    ``B = (-1, 0, 0)``, and the spins ``L = (0, 0, W)`` and ``R = (0, 0, -W)``.

    Parameters
    ----------
    spin_rate : float, optional
        ``W``, the rotation rate of a spin in place (rad per unit time). Default 1.
    wheel_distance : float, optional
        ``b``, the distance from the body origin to each wheel; ``W = 1/b``. Give one of
        the two, not both.

    Notes
    -----
    ``yuhanlyu/RigidBody`` uses ``W = 2`` and ``yuhanlyu/OptimalControl`` ``W = 1``;
    times convert by ``T_W(x, y, θ) = (2/W) T_2(W x/2, W y/2, θ)`` (references §4.3).
    """
    if spin_rate is not None and wheel_distance is not None:
        raise DomainError("give spin_rate or wheel_distance, not both")
    if wheel_distance is not None:
        w = 1.0 / float(_validate.positive(wheel_distance, "wheel_distance"))
    else:
        w = float(_validate.positive(1.0 if spin_rate is None else spin_rate, "spin_rate"))
    return System(
        (
            Control("F", (1.0, 0.0, 0.0)),
            Control("B", (-1.0, 0.0, 0.0)),
            Control("L", (0.0, 0.0, w)),
            Control("R", (0.0, 0.0, -w)),
        ),
        name=f"differential_drive(spin_rate={w:g})",
    )


# Omni wheel geometry: axles at 0°, 120°, 240°; wheels drive perpendicular to them, at
# 90°, 210°, 330°. Exact components, so the spins come out exactly (0, 0, ±1).
_H = math.sqrt(3.0) / 2.0
_OMNI_DRIVE = np.array([[0.0, 1.0], [-_H, -0.5], [_H, -0.5]])


def _omni_twist(s: tuple[float, float, float]) -> tuple[float, float, float]:
    """Body twist of wheel speeds ``s``: solve ``s_i = d_i·v + ω`` (wheel distance 1).

    ``Σ d_i = 0`` and ``Σ d_i d_iᵀ = (3/2) I`` give ``ω = Σ s_i / 3`` and ``v = (2/3) Σ s_i d_i``.
    """
    w = sum(s) / 3.0
    v = (2.0 / 3.0) * (np.asarray(s, dtype=float) @ _OMNI_DRIVE)
    return (float(v[0]) + 0.0, float(v[1]) + 0.0, w)


def omnidirectional() -> System:
    """A three-omniwheel robot: 2 spins, 6 arcs and 6 axle translations (references §1.3).

    Wheels at unit distance from the centre on axles at 0°, 120° and 240°, each driving
    perpendicular to its axle with speed at most 1; the wheel speeds ``s_i = d_i·v + ω``
    fill a cube. The controls are:

    * ``W+``, ``W-``: spins ``(0, 0, ±1)`` (the cube vertices ``±(1, 1, 1)``);
    * ``P1 P2 P3`` and ``N1 N2 N3``: arcs of speed 4/3 with ``ω = +1/3`` or ``-1/3``
      (centres at distance 4), from the other six vertices; the digit names the wheel
      whose speed has the odd sign;
    * ``T0 T60 ... T300``: translations of speed ``2/√3`` along the axle directions
      (degrees in the body frame), the midpoints of cube edges, which are singular arcs of
      the arcs' PMP (Balkcom, Kavathekar & Mason 2006; Lyu & Balkcom 2016 ``OmniDrive``).
    """
    controls = [Control("W+", _omni_twist((1, 1, 1))), Control("W-", _omni_twist((-1, -1, -1)))]
    for sign, prefix in ((1.0, "P"), (-1.0, "N")):
        for i in range(3):
            s = [sign] * 3
            s[i] = -sign
            controls.append(Control(f"{prefix}{i + 1}", _omni_twist((s[0], s[1], s[2]))))
    a = 1.0 / math.sqrt(3.0)  # speed 2/√3 along the axles: (2a, 0), (a, 1), (-a, 1), ...
    for deg, v in zip(
        range(0, 360, 60),
        [(2 * a, 0.0), (a, 1.0), (-a, 1.0), (-2 * a, 0.0), (-a, -1.0), (a, -1.0)],
        strict=True,
    ):
        controls.append(Control(f"T{deg}", (v[0], v[1], 0.0)))
    return System(tuple(controls), name="omnidirectional")


def airplane(radius: float = 1.0, roll: bool = False) -> System:
    """A Dubins-like airplane in 3-D: forward flight, yaw and pitch turns of radius ``radius``.

    Body twists ``(v, ω)`` (references §6.4):

    * ``S``: ``v = e_x``;
    * ``L``/``R`` (yaw): ``ω = ±e_z/ρ`` about the body point ``(0, ±ρ, 0)``;
    * ``U``/``D`` (pitch, nose up/down): ``ω = ∓e_y/ρ`` about ``(0, 0, ±ρ)``;
    * with ``roll=True``, ``roll+``/``roll-``: ``ω = ±e_x/ρ`` about the body origin.

    Every turn moves the body origin with velocity ``e_x`` and is a pure rotation
    (``v·ω = 0``).
    """
    r = _radius(radius)
    w = 1.0 / r
    controls = [
        Control("S", (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)),
        Control.rotation(center=(0.0, r, 0.0), omega=(0.0, 0.0, w), name="L"),
        Control.rotation(center=(0.0, -r, 0.0), omega=(0.0, 0.0, -w), name="R"),
        Control.rotation(center=(0.0, 0.0, r), omega=(0.0, -w, 0.0), name="U"),
        Control.rotation(center=(0.0, 0.0, -r), omega=(0.0, w, 0.0), name="D"),
    ]
    if roll:
        controls += [
            Control("roll+", (0.0, 0.0, 0.0, w, 0.0, 0.0)),
            Control("roll-", (0.0, 0.0, 0.0, -w, 0.0, 0.0)),
        ]
    return System(tuple(controls), name=f"airplane(radius={r:g}, roll={roll})")


#: The built-in systems by the names the CLI uses.
BUILTIN: dict[str, Callable[[], System]] = {
    "dubins": dubins,
    "reeds-shepp": reeds_shepp,
    "differential-drive": differential_drive,
    "omnidirectional": omnidirectional,
    "airplane": airplane,
}
