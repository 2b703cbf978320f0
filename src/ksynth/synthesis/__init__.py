"""Control synthesis: which optimal word applies where on an orientation slice.

Goal at the origin with heading 0; the start heading θ is fixed and the start position
varies (references §0.1, §5.1).
"""

from .curves import SwitchingCurve
from .map import CONVENTION, SynthesisMap, synthesis
from .regions import Region

__all__ = ["CONVENTION", "Region", "SwitchingCurve", "SynthesisMap", "synthesis"]
