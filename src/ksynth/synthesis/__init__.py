"""Control synthesis: which optimal word applies where on an orientation slice.

Goal at the origin with heading 0; the start heading θ is fixed and the start position
varies (references §0.1, §5.1).

The subpackage is itself callable: ``ksynth.synthesis(system, theta, ...)`` is
:func:`ksynth.synthesis.synthesis`, so that one name does not mean two things (the
function and the package of its parts: ``ksynth.synthesis.atlas``,
``ksynth.synthesis.io`` ...).
"""

import inspect as _inspect
import sys as _sys
import types as _types

from . import atlas, io  # noqa: F401 - by attribute; the atlas module calls as atlas.atlas
from .atlas import Atlas, AtlasInterruptedError, open_atlas
from .classify import Classification, Side, classify
from .curves import SwitchingCurve, trace_cut
from .map import (
    CONVENTION,
    DEFAULT_MAX_MEMORY,
    STATUS,
    IncompleteSynthesisWarning,
    SynthesisMap,
    SynthesisTooLargeError,
    estimate_memory,
    synthesis,
)
from .nearby import Boundary, boundary_along, nearby
from .regions import Region
from .seed import SeedProcedure, seed_procedure
from .spatial import SpatialSlice, spatial_synthesis

__all__ = [
    "CONVENTION",
    "DEFAULT_MAX_MEMORY",
    "STATUS",
    "Atlas",
    "AtlasInterruptedError",
    "Boundary",
    "Classification",
    "IncompleteSynthesisWarning",
    "Region",
    "SeedProcedure",
    "Side",
    "SpatialSlice",
    "SwitchingCurve",
    "SynthesisMap",
    "SynthesisTooLargeError",
    "atlas",
    "boundary_along",
    "classify",
    "estimate_memory",
    "nearby",
    "open_atlas",
    "seed_procedure",
    "spatial_synthesis",
    "synthesis",
    "trace_cut",
]


class _CallableModule(_types.ModuleType):
    """This subpackage, callable as :func:`synthesis`."""

    def __call__(self, *args, **kwargs):
        return synthesis(*args, **kwargs)


_self = _sys.modules[__name__]
_self.__class__ = _CallableModule
_self.__signature__ = _inspect.signature(synthesis)  # type: ignore[attr-defined]
del _self
