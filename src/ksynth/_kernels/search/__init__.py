"""Numba kernels of the generic PMP search (:mod:`ksynth.solve`), internal, one module per seam.

Everything here works in a *normalised* frame: the start is the identity pose, the goal is
``g = start⁻¹ ∘ goal`` (left-invariance, references §1.1), and the twists are scaled so
that the fastest rotation has rate 1 and the fastest body point speed is 1 (see
:func:`ksynth.solve._normalise`). A system is passed as three arrays:

``tw`` (m, 3)
    body twists ``(vx, vy, ω)``;
``cb`` (m, 2)
    body rotation centres ``(-vy/ω, vx/ω)`` (zero for translations);
``rot`` (m,)
    True for rotations.

The multiplier is ``μ = (k1, k2, c)`` with the PMP ``c`` (references §2.1); since the start
is the identity, the spatial twist of control ``u`` at the start is its body twist, so
``H_u(start) = μ · tw[u]``.

The pieces (references §2.4–2.8, §3.2–3.4), in import order (each module imports only those
above it): ``common`` (constants), ``integrate`` (also the flow of a word), ``polish``,
``store`` (the candidates), ``arcs``, ``regular``, ``singular``, ``whirls``, ``driver`` (``search`` and
``finish``, called by :mod:`ksynth.solve`):

* ``integrate.integrate`` follows a normal extremal: the active control is the maximiser of
  ``H``; the next switch is the first upward crossing of another control's switching
  function, in closed form (references §2.5); ties at a switch are broken by the first
  and second derivatives (references §2.4).
* ``regular.scan_arc`` scans one arc of the curve of multipliers that are consistent with
  ``H`` at *both* ends (see :mod:`ksynth.solve`), records a scalar residual per visit of
  the goal's active control, and brackets and bisects its sign changes.
* ``singular.singular_family`` follows the isolated multipliers with ``|k| |v| = H`` (a
  translation of speed ``|v|`` can run along the control line: a singular arc, references
  §2.6) and branches at each singular encounter; the free duration of the singular arc
  enters the residual linearly, so it is solved exactly.
* ``whirls.whirls`` solves the ``k = 0`` family (all rotations of the extreme rate tie;
  references §2.2, §2.7) in closed form for up to three segments.
* ``polish.polish`` is Newton's method on the square Lagrange system of a fixed word
  (references §3.2: endpoint = goal and ``A(t) μ = 1``), ``polish.margin`` the exact maximum
  condition (references §2.3, §2.5).
"""
