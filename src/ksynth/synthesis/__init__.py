"""Control synthesis: which optimal word applies where on an orientation slice.

Goal at the origin with heading 0; the start heading θ is fixed and the start position
varies (references §0.1, §5.1).
"""

from .atlas import Atlas, atlas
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
from .regions import Region
from .seed import SeedProcedure, seed_procedure

__all__ = [
    "CONVENTION",
    "DEFAULT_MAX_MEMORY",
    "STATUS",
    "Atlas",
    "Classification",
    "IncompleteSynthesisWarning",
    "Region",
    "SeedProcedure",
    "Side",
    "SwitchingCurve",
    "SynthesisMap",
    "SynthesisTooLargeError",
    "atlas",
    "classify",
    "estimate_memory",
    "seed_procedure",
    "synthesis",
    "trace_cut",
]
