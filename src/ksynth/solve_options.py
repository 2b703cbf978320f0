"""Input checks of the planar front end: system, poses, method and search options."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate
from .controls import System
from .errors import DimensionMismatchError, DomainError, ShapeError, UnknownControlError

Array = NDArray[np.float64]


_METHODS = ("auto", "analytic", "pmp")
#: Default options of the generic search (see the module docstring).
DEFAULTS: dict[str, Any] = {
    "dpsi": 0.1,
    "maxdepth": 3,
    "max_events": 4,
    "max_revolutions": 3,
    "max_segments": 12,
    "certify_tol": 1e-8,
}


def _check_system(system: Any) -> System:
    if not isinstance(system, System):
        raise UnknownControlError(f"system must be a ksynth.System, got {system!r}")
    if system.dim != 2:
        raise DimensionMismatchError(
            f"shortest_path handles planar systems; system {system.name!r} is {system.dim}-D"
        )
    return system


def _check_pose(q: Any, name: str) -> Array:
    a = _validate.finite(q, name)
    if a.shape != (3,):
        raise ShapeError(f"{name} must be a planar pose of shape (3,), got shape {a.shape}")
    return a


def _check_method_3d(method: Any) -> None:
    if method not in ("auto", "analytic", "pmp", "words"):
        raise DomainError(
            "method of a spatial system must be 'auto', 'analytic', 'pmp' (the planar "
            "reduction where the set moves in parallel planes, else the word search) or "
            f"'words' (always the spatial word search), got {method!r}"
        )


def _check_method(method: Any) -> str:
    if method not in _METHODS:
        raise DomainError(f"method must be one of {', '.join(map(repr, _METHODS))}, got {method!r}")
    return str(method)


def _check_options(options: Mapping[str, Any]) -> dict[str, Any]:
    if not options and DEFAULTS == _CHECKED_DEFAULTS:
        return dict(DEFAULTS)  # the defaults as checked at import (the common call)
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise DomainError(
            f"unknown option(s) {', '.join(unknown)}; known: {', '.join(sorted(DEFAULTS))}"
        )
    opts = dict(DEFAULTS)
    opts.update(options)
    for key in ("dpsi", "certify_tol"):
        _validate.positive(opts[key], key)
    for key in ("maxdepth", "max_events", "max_revolutions", "max_segments"):
        v = opts[key]
        if not isinstance(v, int | np.integer) or v < 0:
            raise DomainError(f"{key} must be an integer >= 0, got {v!r}")
    return opts


#: ``DEFAULTS`` as checked once at import: a call without options that finds ``DEFAULTS``
#: unchanged skips the checks (their verdict cannot differ).
_CHECKED_DEFAULTS: dict[str, Any] = {}
_CHECKED_DEFAULTS.update(_check_options({"dpsi": DEFAULTS["dpsi"]}))
