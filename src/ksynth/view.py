"""HTML export of synthesis maps: a self-contained interactive viewer (the ``view`` extra).

:func:`to_html` writes one page for one :class:`~ksynth.synthesis.SynthesisMap` or for
several slices of one system at different start headings θ; :func:`figure` returns the
same picture as a plotly ``Figure`` (it displays inline in Jupyter). Convention as in
:mod:`ksynth.synthesis`: the **goal is the origin with heading 0**, the start heading θ is
fixed on a slice and the start position ``(x, y)`` varies.

The page shows

* the regions, coloured by label (the optimal word, or the tie class of words within the
  tie tolerance), with a legend; colours from :func:`palette`;
* the switching curves by kind: ``cut`` solid black, ``jump`` dashed vermilion,
  ``degenerate`` dotted blue (distinct by dash pattern as well as by colour);
* the goal pose, a black triangle at the origin pointing along +x;
* a θ slider over the slices (the title shows the current θ);
* on hover: the start, its optimal word and tie set, the optimal length and the PMP
  multipliers ``(k1, k2, c)`` of :class:`~ksynth.synthesis.SynthesisMap` (``nan`` where the
  multiplier is not unique);
* on click (page only, not :func:`figure`): the optimal path from the clicked grid node to
  the goal, computed in the browser from the embedded control indices and durations of that
  node with the exact flow of a constant body twist (``pose · exp(t u)``, as
  :func:`ksynth.geometry.se2.flow`), drawn as a fine polyline with the body outline at a
  few poses, and its segments listed under the plot.

The page embeds plotly.js (about 4.7 MB) and the data, so it opens with no network. The
data are one JSON block (``<script type="application/json" id="ksynth-data">``) whose grid
arrays are base64 little-endian (``{"dtype", "shape", "b64"}``); per slice they are
``word`` (int16, ``(ny, nx)``, into ``words``), ``tie`` (int16 or int32, into
``tie_classes``), ``length`` (float64), and the paths as ``code`` (into the row table
``table`` of control indices, -1 for an unused slot) and ``dur`` (float64 durations,
``(ny, nx, K)``); the multipliers travel as the heatmap's ``customdata`` (float32). Sizes
grow with the nodes: about 100 bytes per node per slice on top of plotly.js (a 201 × 201
slice adds about 4 MB).

The pieces: :mod:`ksynth.view_data` (inputs and per-node tables), :mod:`ksynth.view_figure`
(the plotly figure), :mod:`ksynth.view_page` (the HTML page) and :mod:`ksynth.view_path3d`
(one spatial path in 3-D); this module re-exports their names.
"""

from __future__ import annotations

# the colours are shared with the matplotlib figures (ksynth.style); re-exported here
from .style import CURVE_STYLE as CURVE_STYLE
from .style import SAFE_PALETTE as SAFE_PALETTE
from .style import control_colours as control_colours
from .style import palette as palette
from .view_data import _hover_text as _hover_text
from .view_data import _is_atlas as _is_atlas
from .view_data import _label as _label
from .view_data import _Labels as _Labels
from .view_data import _maps as _maps
from .view_data import _out_path as _out_path
from .view_data import _theta_text as _theta_text
from .view_data import _title as _title
from .view_data import path_slots as path_slots
from .view_figure import _AXIS as _AXIS
from .view_figure import _GOAL_COLOUR as _GOAL_COLOUR
from .view_figure import _LEGEND_AREA as _LEGEND_AREA
from .view_figure import _PATH_COLOUR as _PATH_COLOUR
from .view_figure import _build as _build
from .view_figure import _first as _first
from .view_figure import _plotly as _plotly
from .view_figure import figure as figure
from .view_page import _BODY_POSES as _BODY_POSES
from .view_page import _DIV as _DIV
from .view_page import _JS as _JS
from .view_page import _PAGE as _PAGE
from .view_page import _b64 as _b64
from .view_page import _int_dtype as _int_dtype
from .view_page import _page_data as _page_data
from .view_page import to_html as to_html
from .view_path3d import path_figure as path_figure
from .view_path3d import path_to_html as path_to_html

__all__ = [
    "CURVE_STYLE",
    "SAFE_PALETTE",
    "figure",
    "palette",
    "path_figure",
    "path_to_html",
    "to_html",
]
