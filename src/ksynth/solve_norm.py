"""A system in the search's units, and what the front end needs of it, cached per System."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .controls import Control, PerSystem, System

Array = NDArray[np.float64]


@dataclass(frozen=True)
class _Norm:
    """A system in the search's units: fastest rotation rate 1, fastest point speed 1."""

    tw: Array
    cb: Array
    rot: NDArray[np.bool_]
    speed: Array
    classes: Array
    tscale: float  # time unit of the search, in the system's time unit
    lscale: float  # length unit of the search


_NORM_CACHE: dict[tuple[float, ...], _Norm] = {}


def _normalise(tw_user: Array) -> _Norm:
    key = tuple(tw_user.ravel().tolist())
    hit = _NORM_CACHE.get(key)
    if hit is not None:
        return hit
    w = np.abs(tw_user[:, 2])
    wmax = float(w.max())
    tscale = 1.0 / wmax if wmax > 0 else 1.0
    vmax = float(np.hypot(tw_user[:, 0], tw_user[:, 1]).max())
    lscale = vmax * tscale if vmax > 0 else 1.0
    tw = tw_user.copy()
    tw[:, :2] *= tscale / lscale
    tw[:, 2] *= tscale
    rot = tw[:, 2] != 0
    cb = np.zeros((len(tw), 2))
    ws = np.where(rot, tw[:, 2], 1.0)
    cb[:, 0] = np.where(rot, -tw[:, 1] / ws, 0.0)
    cb[:, 1] = np.where(rot, tw[:, 0] / ws, 0.0)
    speed = np.hypot(tw[:, 0], tw[:, 1])
    cls: list[float] = []
    for s in speed[~rot]:
        if not any(abs(s - c) <= 1e-12 * max(1.0, c) for c in cls):
            cls.append(float(s))
    norm = _Norm(
        np.ascontiguousarray(tw), cb, rot, speed, np.array(cls, dtype=np.float64), tscale, lscale
    )
    if len(_NORM_CACHE) > 256:
        _NORM_CACHE.clear()
    _NORM_CACHE[key] = norm
    return norm


_NORM_OF: dict[int, tuple[System, _Norm]] = {}


def _normalise_system(system: System) -> _Norm:
    """:func:`_normalise` of the system's twists, cached per System object."""
    hit = _NORM_OF.get(id(system))
    if hit is not None and hit[0] is system:
        return hit[1]
    nm = _normalise(system.twists)
    if len(_NORM_OF) >= 256:
        _NORM_OF.clear()
    _NORM_OF[id(system)] = (system, nm)  # the reference keeps the id from being reused
    return nm


@dataclass(frozen=True)
class _Prep:
    """What :func:`_pmp` needs of a system, independent of the query (cached per System).

    Attributes
    ----------
    kind : str
        ``"translations"`` (no rotation), ``"single-centre"`` (every control rotates about
        one body point) or ``"search"``.
    centre : ndarray, shape (2,)
        The common centre (``"single-centre"``), else zeros.
    virtual : ndarray, shape (k, 2)
        :meth:`System.chattering_translations`.
    relaxed : System or None
        The system with the averaged translations of ``virtual`` added (``k > 0``).
    """

    kind: str
    centre: Array
    virtual: Array
    relaxed: System | None


def _compute_prep(system: System) -> _Prep:
    """:class:`_Prep` of ``system`` (cached per System object by :func:`_prep`)."""
    tw_user = system.twists
    rot = tw_user[:, 2] != 0
    kind, centre = "search", np.zeros(2)
    relaxed = None
    virtual = np.zeros((0, 2))
    if not rot.any():
        kind = "translations"
    else:
        centres = np.stack(
            [-tw_user[rot, 1] / tw_user[rot, 2], tw_user[rot, 0] / tw_user[rot, 2]], -1
        )
        spread = np.abs(centres - centres[0]).max()
        if rot.all() and spread <= 1e-12 * (1.0 + np.abs(centres).max()):
            kind, centre = "single-centre", centres[0]
        else:
            virtual = system.chattering_translations()
            if len(virtual):
                avg = tuple(
                    Control(f"_avg{i}", (float(v[0]), float(v[1]), 0.0))
                    for i, v in enumerate(virtual)
                )
                relaxed = System(tuple(system.controls) + avg, name=f"relaxed {system.name}")
    return _Prep(kind, centre, virtual, relaxed)


_prep = PerSystem(_compute_prep)
