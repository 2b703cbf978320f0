"""Pontryagin necessary conditions as a public certificate, in 2-D and 3-D.

A time-optimal path of a rigid body whose controls are a finite set ``U`` of constant
body twists satisfies the Pontryagin Maximum Principle (PMP) with a *constant* momentum
``μ`` (references §2.1, §6.2):

* **2-D** ``μ = (k1, k2, c)``. The Hamiltonian of control ``u`` at pose ``q = (p, θ)`` is
  ``H_u(q) = k·R(θ)v_u + ω_u (k × p + c)`` (seed paper Eq. 2d_generic). For a rotation it
  equals ``ω_u (k × r_u + c)`` with ``r_u`` the world rotation centre: ``ω |k|`` times the
  signed distance from ``r_u`` to the *control line* ``{z : k × z + c = 0}``
  (Furtuna & Balkcom 2011).
* **3-D** ``μ = (k, J) ∈ R⁶`` and ``H_u = k·v_w + ω_w·(k × p_o) + ω_w·J``.

Both are the pairing ``H_u = ⟨μ, ξ_u(q)⟩`` of the constant wrench ``μ`` with the *spatial
twist* of ``u`` at ``q`` (the velocity of the material point at the world origin, then
``ω``; references §2.2), which is the form every function here computes with.

``c`` here is always the **PMP constant**, which does not depend on the goal. The seed
paper's Lagrange form ``k·(ω̂ × r g) + ω̂·c_L = 1`` uses ``c_L = c + k × g`` (references
§0.2 item 2, §6.2; in 3-D ``J = c_L + g × k``); convert with :func:`lagrange_c` and
:func:`pmp_c`.

Necessary conditions checked by :func:`certify` (references §2.3–2.7):

1. **Lagrange/stationarity** (seed paper §3; Balkcom, Furtuna & Wang 2018, "equal joint
   torques"): ``H_{u_i} = H`` on every segment ``i`` of positive duration, with ``H = 1``
   (normal) or ``H = 0`` (abnormal, ``μ ≠ 0``). Row ``i`` of the linear system
   ``A μ = H 1`` is the spatial twist of segment ``i`` (constant along the segment).
2. **Maximum condition**: no control of ``U`` has a larger Hamiltonian at any instant.
   Along a segment the Hamiltonian of every control is ``C + A cos φ + B sin φ`` in the
   segment's rotation angle (or linear in time along a translation), references §2.5, so
   the largest value over the segment is found in closed form, never by sampling.

The certificate is **necessary, not sufficient** (references §2.3: every Dubins CSC path
passes it; a continued LSR path beyond its region passes it while 0.09 too long).

Multipliers and families
------------------------
The solution set of the Lagrange equations ``A μ = 1`` is an affine *family*
``mu0 + span(basis)``, returned as :class:`Family`; it is a single point when the active
segments' twists span the whole space (3 in 2-D, 6 in 3-D), i.e. generically with >= 3
segments in 2-D and >= 6 in 3-D. With more segments than the dimension the system is
overdetermined and its residual is a real test. When the family has positive dimension
(a single arc; two segments; any planar path embedded in 3-D), :func:`certify` reports
the member that minimises ``max(margin, |residual|)`` — a convex function of the family
coordinates, minimised by bisection (one free dimension) or the central-cut ellipsoid
method (more) — and flags ``unique = False``. That member is *a* multiplier that proves
the conditions hold, not *the* multiplier; the whole family is in ``Certificate.family``.
The least-squares minimum-norm solution is only the starting point of that search. When
the search fails it stops as soon as its lower bound proves that no member (within a
ball of radius ``100 max(1, |mu0|)`` in the nondimensional units below) reaches ``tol``, so the margin then reported is that
of the best member found: an upper bound on the least violation.

When no member of the normal family satisfies the conditions and the twists leave a
null space, an **abnormal** multiplier (``H = 0``, ``|μ| = 1`` in the nondimensional units of :func:`certify`) is searched in that null
space the same way (references §2.7). A normal certificate is preferred when both exist.

Singular arcs and chattering
----------------------------
A control ``u' ≠ u_i`` whose Hamiltonian stays within ``tol`` of ``H`` over the whole of
segment ``i`` is *tied* with it there: the segment is a **singular arc** (references §2.6),
recorded with its type (``translation-rotation`` for a straight segment along the control
line with the rotations tied, e.g. Dubins ``S``; ``translation-translation``; ``whirl``
for ``k = 0``, where all rotations with the same ``ω`` tie, e.g. Reeds–Shepp C|C|C).
:func:`certify` accepts a control set ``controls`` other than the path's own system; a
segment whose control is not in that set is allowed only as the *average of tied
controls of the set* (a relaxed control). Such a singular arc means **chattering**: the
path is a relaxed extremal whose time no path of the control set attains (Dubins with
only ``L`` and ``R``: chattering between them approximates ``S``; seed paper §1,
Furtuna's thesis). A chattering certificate is not ``ok``.

Segments, tolerance, speed
--------------------------
Only *active* segments count: duration ``> min_duration`` (default ``tol`` times the
length unit ``ℓ`` below), so zero segments and rounding-level slivers are dropped (they
still move the pose). ``tol`` bounds the residuals and the margin in units of ``H``
(``H = 1``), on top of the rounding floor of the multiplier's size.

**Scale invariance.** Scaling positions and radii by ``s`` scales durations by ``s``,
leaves ``k`` and ``H`` unchanged and scales ``c`` (3-D ``J``) by ``s``. :func:`certify`
works in the units of the length ``ℓ = max |v| / max |ω|`` over the controls (the
turning radius of a car): twists ``(v, ω ℓ)``, times and lengths ``/ ℓ``, multiplier
``(k, c / ℓ)``; rank decisions, the family search and the tests are made there, so the
verdict does not depend on the scale. The per-path models and the
closed-form extremes run in numba kernels (:mod:`ksynth._kernels.pmp`, loaded on the first
certificate, so ``import ksynth.pmp`` needs numpy only); their numpy reference formulas
live with the tests (``tests/oracles/pmp_model.py``), which check the kernels against them.
:func:`certify_batch` is numpy over the path axis.

One way to certify
------------------
:func:`certify` is the implementation; ``path.certificate(tol)``
(:meth:`ksynth.Path.certificate`) is its alias, ``certify(path, tol)`` cached on the path
per ``tol``. Call :func:`certify` for the keyword options (``controls``, ``min_duration``).

Modules
-------
One module per idea, each importing only those above it in this list (and numpy and the
modules of ksynth below the certificate layer: ``_validate``, ``errors``, ``controls``,
``path``, the kernels through their loader); this package re-exports their public names:

* :mod:`ksynth.pmp.twists` -- spatial twists, :func:`hamiltonian`, :func:`moment`,
  :func:`lagrange_c`, :func:`pmp_c`;
* :mod:`ksynth.pmp.model` -- the per-path model, the Lagrange system of a word and its
  closed-form switching functions (``PathModel``, ``path_model``, ``extremes``);
* :mod:`ksynth.pmp.family` -- :class:`Family` and the convex search for its best member;
* :mod:`ksynth.pmp.certificate` -- :func:`certify`, :class:`Certificate`,
  :class:`SingularArc`;
* :mod:`ksynth.pmp.gradients` -- :func:`grad_k`, :func:`grad_q`, :func:`value_gradient`;
* :mod:`ksynth.pmp.batch` -- :func:`certify_batch`, :class:`BatchCertificate`.

Sources: references §2 (PMP for finite control sets), §4.6 (worked multipliers), §6.2–6.3
(3-D momentum, gradients); the seed paper (Wang & Li) Eqs. 2d_generic, nc_generic,
grad_q, grad_k, delta_relation; Furtuna & Balkcom 2011 (control line); Lyu & Balkcom 2016
(critical ``H`` values of translations along the control line).
"""

from __future__ import annotations

from .batch import BatchCertificate, certify_batch
from .certificate import Certificate, SingularArc, certify
from .family import Family
from .gradients import grad_k, grad_q, value_gradient
from .twists import hamiltonian, lagrange_c, moment, pmp_c, spatial_twist

__all__ = [
    "BatchCertificate",
    "Certificate",
    "Family",
    "SingularArc",
    "certify",
    "certify_batch",
    "grad_k",
    "grad_q",
    "hamiltonian",
    "lagrange_c",
    "moment",
    "pmp_c",
    "spatial_twist",
    "value_gradient",
]
