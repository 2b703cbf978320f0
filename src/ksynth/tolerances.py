"""The tolerances ksynth decides with, in one place.

Two tie rules, on purpose: words of one closed-form query tie *relatively*
(``L_w <= L* (1 + WORD_TIE_RTOL)``, the closed forms' exact lengths agree to rounding), and
the labels of a synthesis node tie with a floor (``L_w <= L* + MAP_TIE_TOL (1 + L*)``: lengths
from Newton on a word's Lagrange system are good to about 1e-12 of the query's size, and a
node within a few ulps of a curve must not flip its label). The values the compiled closed
forms use are the same numbers (``ksynth._kernels.dubins``/``reeds_shepp`` read them from
here at compile time).
"""

from __future__ import annotations

__all__ = [
    "LAGRANGE_TOL",
    "MAP_TIE_TOL",
    "MARGIN_TOL",
    "RESIDUAL_TOL",
    "VANISHED",
    "WORD_TIE_RTOL",
]

#: Words of one closed-form query tie when ``L_w <= L* (1 + WORD_TIE_RTOL)``.
WORD_TIE_RTOL = 1e-10
#: Labels of a synthesis node tie when ``L_w <= L* + MAP_TIE_TOL (1 + L*)``.
MAP_TIE_TOL = 1e-9
#: Endpoint residual accepted from Newton on a word's Lagrange system (times the query's
#: size ``1 + |goal|``).
RESIDUAL_TOL = 1e-9
#: The exact maximum condition holds when ``max_u H_u - H <= MARGIN_TOL``.
MARGIN_TOL = 1e-8
#: The Lagrange rows ``A(t) μ = 1`` hold when their largest residual is at most this.
LAGRANGE_TOL = 1e-7
#: A segment shorter than this (length units, or times ``1 + length`` where said) vanished.
VANISHED = 1e-9
