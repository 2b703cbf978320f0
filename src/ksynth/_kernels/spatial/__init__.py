"""Compiled kernels of the spatial search (numba), loaded on first use.

Everything here works in the *goal frame* (the goal pose is the identity) with lengths in
units of the system's turning length (the front end scales), so a pose error is the
6-vector ``e = (p_end, log R_end)`` and a multiplier ``μ = (k, J)`` pairs with a spatial
twist ``ξ = (v, ω)`` as ``k·v + J·ω`` (references §6.2). With a free final orientation only
``p_end`` counts and ``J = p_end × k`` (= 0 at the goal: the transversality condition).

Controls are given as arrays: body velocity ``V`` (m, 3), body angular velocity ``W``
(m, 3), rate ``RATE`` (m,) (0 for a translation), unit axis ``AX`` (m, 3) and body centre
``CEN`` (m, 3) of each rotation (references §6.1: ``v = ω × (0 - r)``).

The search (:func:`search`) enumerates words, solves each word's reach equations by
Levenberg–Marquardt, minimises its length on the solution set by Newton on the square
Lagrange system in ``(t, μ)`` (references §3.2; the Jacobian's ``∂ξ_i/∂t_j`` for ``j < i``
is the Lie bracket ``[ξ_j, ξ_i]``), and lengthens a candidate where the maximum condition
fails (a control whose ``H_u`` exceeds ``H = 1`` somewhere is inserted there, which
shortens the path to first order).

Modules, each importing only those before it: ``common`` (sizes, tolerances), ``chain``
(serial chains, pose errors, Hamiltonian values), ``newton`` (one word: reach and Lagrange
Newton, the maximum-condition violation), ``words`` (tidying, solving and storing words),
``extremal`` (exact extremals, the sampling stage), ``driver`` (the search).
"""

from __future__ import annotations

from ..._compile_notice import install as _notice

_notice()  # say once on stderr when these kernels compile (first use after install)

from .chain import chain, residual  # noqa: E402
from .common import KEEP, MAXN, NSAMP, SLIVER, TOL_INSERT, TOL_KKT, TOL_REACH  # noqa: E402
from .driver import insert_stage, refine, search  # noqa: E402
from .extremal import extremal, sample_stage  # noqa: E402
from .newton import lagrange, reach, solve_pivoted, violation  # noqa: E402
from .words import solve_word, tidy  # noqa: E402

__all__ = ["KEEP", "MAXN", "NSAMP", "SLIVER", "TOL_INSERT", "TOL_KKT", "TOL_REACH", "chain",
           "extremal", "insert_stage", "lagrange", "reach", "refine", "residual", "sample_stage",
           "search", "solve_pivoted", "solve_word", "tidy", "violation"]  # fmt: skip
