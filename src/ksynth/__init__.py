"""ksynth: time-optimal kinematic paths, their Pontryagin certificates, and control synthesis.

Rigid bodies in the plane (SE(2)) and in space (SE(3)) whose controls are a discrete set
of constant body-frame motions: rotations about body-fixed centres and translations.

Conventions (references §0.1): a planar pose is ``(x, y, θ)`` with θ in radians CCW from
+x; a query runs ``start → goal``; the length of a path is its duration; synthesis slices
put the goal at the origin with heading 0.
"""

import sys as _sys

from . import (
    dubins,
    errors,
    pmp,
    reeds_shepp,
    solve,
    synthesis,
    systems,
)
from .controls import Control, System
from .geometry import se2, se3
from .path import Path, PathBatch
from .solve import shortest_path, shortest_paths
from .synthesis import SynthesisMap, classify, seed_procedure
from .synthesis.atlas import atlas
from .synthesis.nearby import boundary_along, nearby

# ``import ksynth.se2`` as the README writes it: the modules live in ksynth.geometry
_sys.modules[__name__ + ".se2"] = se2
_sys.modules[__name__ + ".se3"] = se3

__version__ = "0.1.0"

__all__ = [
    "Control",
    "Path",
    "PathBatch",
    "SynthesisMap",
    "System",
    "__version__",
    "atlas",
    "boundary_along",
    "classify",
    "dubins",
    "errors",
    "nearby",
    "pmp",
    "reeds_shepp",
    "se2",
    "se3",
    "seed_procedure",
    "shortest_path",
    "shortest_paths",
    "solve",
    "synthesis",
    "systems",
]
