"""ksynth's compiled (numba) kernels, internal: one module per topic, loaded on first use.

Every front end reaches its kernels through :func:`load` (``load("dubins")``,
``load("search.driver")``), so ``import ksynth`` imports no numba code; the first use of a
kernel module imports it and loads its machine code from numba's cache (or compiles it,
the first time after an install; :mod:`ksynth._compile_notice` says so on stderr).

Modules: ``geometry`` (the exact SE(2) flow), ``dubins`` and ``reeds_shepp`` (closed forms),
``pmp`` (the certificate's extremes), ``search`` (the generic search, a subpackage),
``continuation`` (Newton on many words at once), ``synthesis`` (multipliers of closed-form
slices), ``nearby`` (re-planning by continuation), ``spatial`` (the 3-D search).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["load"]

_loaded: dict[str, ModuleType] = {}


def load(name: str) -> ModuleType:
    """The kernel module ``ksynth._kernels.<name>``, imported on first use."""
    mod = _loaded.get(name)
    if mod is None:
        mod = _loaded[name] = importlib.import_module(f"{__name__}.{name}")
    return mod
