"""Switching curves of a synthesis slice: located by root finding, typed, traced.

Three kinds of boundary (references §5.1):

``cut``
    Two different optimal paths have equal length; the value is continuous with a kink.
    The tangent is perpendicular to ``k_a - k_b`` because ``∇_p T = -k`` on each side
    (references §2.9). Traced by a predictor along that tangent and a Newton corrector on
    ``L_a - L_b = 0``.
``jump``
    The optimal length is discontinuous: the optimal word on one side stops existing (its
    circles become tangent, a segment reaches a bound). Dubins has these; Reeds–Shepp does
    not.
``degenerate``
    The value is continuous and the optimal paths of both sides converge to the *same*
    path on the curve: a segment shrinks to zero length (for example the Dubins ``S`` ray
    on the negative x axis, where ``RSL`` and ``LSR`` both become ``S``). This widens the
    seed paper's "same word, a segment passes through zero" to the case where the two
    sides' words differ only by the vanishing segment.

Points are located on every grid edge whose end labels differ, by bisection on the sign of
``min_{w∈A} L_w - min_{w∈B} L_w`` (the two sides' word sets ``A`` and ``B``), 52 halvings, so
to about ``1e-15`` of the grid step where that difference crosses zero linearly (cut and
jump curves); lengths are the exact closed forms. On a degenerate curve the difference is
flat (it vanishes to third order or so) and that bisection stops about ``1e-5`` short, so
degenerate points are then located on the vanishing segment's duration, which crosses
zero linearly (:func:`refine_degenerate`): the segment is ``<= 1e-8`` at every point.

The pieces: :mod:`ksynth.synthesis.switching_curve` (the record and its kinds),
:mod:`ksynth.synthesis.crossings` (points on grid edges), :mod:`ksynth.synthesis.degenerate`
(degenerate points on the vanishing segment), :mod:`ksynth.synthesis.chains` (crossings
chained into curves) and :mod:`ksynth.synthesis.cut_tracing` (cut curves traced); this
module re-exports their names.
"""

from __future__ import annotations

from .chains import chains as chains
from .chains import curve_tangents as curve_tangents
from .chains import polyline_tangents as polyline_tangents
from .crossings import Crossings as Crossings
from .crossings import LengthsSegments as LengthsSegments
from .crossings import SamePath as SamePath
from .crossings import _bits as _bits
from .crossings import _merge as _merge
from .crossings import _probe as _probe
from .crossings import _refine as _refine
from .crossings import boundary_labels as boundary_labels
from .crossings import locate as locate
from .crossings import locate_edges as locate_edges
from .crossings import tied as tied
from .cut_tracing import MIN_NORMAL as MIN_NORMAL
from .cut_tracing import Lengths as Lengths
from .cut_tracing import WordK as WordK
from .cut_tracing import cut_normal as cut_normal
from .cut_tracing import densify_cut as densify_cut
from .cut_tracing import fd_cut_normal as fd_cut_normal
from .cut_tracing import newton_cut as newton_cut
from .cut_tracing import robust_cut_normal as robust_cut_normal
from .cut_tracing import trace_cut as trace_cut
from .cut_tracing import unit_perp as unit_perp
from .degenerate import EVAL_BLOCK as EVAL_BLOCK
from .degenerate import SegmentRoot as SegmentRoot
from .degenerate import SlotCount as SlotCount
from .degenerate import refine_degenerate as refine_degenerate
from .switching_curve import JUMP_RTOL as JUMP_RTOL
from .switching_curve import KINDS as KINDS
from .switching_curve import Array as Array
from .switching_curve import SwitchingCurve as SwitchingCurve

__all__ = ["JUMP_RTOL", "SwitchingCurve"]
