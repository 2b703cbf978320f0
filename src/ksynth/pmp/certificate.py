"""The PMP certificate of one path: :func:`certify` → :class:`Certificate`.

:func:`certify` builds the per-path model (:mod:`ksynth.pmp.model`), finds a multiplier
(the SVD of the Lagrange rows, the normal family and its best member, an abnormal one
when no normal member passes: :mod:`ksynth.pmp.family`), measures the maximum condition
exactly, records the singular arcs (:class:`SingularArc`) and states the verdict with
its reason. :meth:`ksynth.Path.certificate` is its alias (cached per ``tol``). The
conditions checked, the units and the tolerances are those of the package docstring
(:mod:`ksynth.pmp`).

Imports: numpy, :mod:`ksynth._validate`, :mod:`ksynth.controls`, :mod:`ksynth.errors`,
:mod:`ksynth.path`, and :mod:`ksynth.pmp.twists`, :mod:`ksynth.pmp.model`,
:mod:`ksynth.pmp.family`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..controls import System
from ..errors import DimensionMismatchError, NonPositiveError, UnknownControlError
from ..path import Path
from .family import Family, _minimize, _normal_member, _objective
from .model import (
    PathModel,
    _col_scale,
    _length_scale,
    _rounding,
    _scaled,
    extremes,
    path_model,
)
from .twists import _check_system, _cross, lagrange_c

__all__ = ["Certificate", "SingularArc", "certify"]

Array = NDArray[np.float64]

# Rank decisions are made on the nondimensional rows (see ``model._scaled``). Singular
# values below ``_RANK_RTOL`` of the largest count as free directions of the Lagrange
# family: solving along a direction with relative singular value s moves μ by ~eps/s
# under rounding, so such directions are not determined to tol = 1e-9, and the family
# search (whose objective keeps the residual) decides them. Singular values above
# ``_RANK_NUM`` of the largest are above the rounding of the rows: the least-squares
# solution along them is still meaningful, and it is the second starting point of the
# search when the first fails (a weakly determined but large multiplier: a path much
# shorter than the turning radius, references §4.6).
_RANK_RTOL = 1e-7
_RANK_NUM = 1e-12


@dataclass(frozen=True)
class SingularArc:
    """A segment on which other controls tie with the segment's control (references §2.6).

    Attributes
    ----------
    segment : int
        Index of the segment in the path.
    control : str
        The segment's control.
    tied : tuple of str
        Controls of the control set whose Hamiltonian equals ``H`` (to ``tol``) over the
        whole segment, other than the segment's own control.
    kind : str
        ``"translation-rotation"`` (a translation along the control line, rotations tied:
        Dubins/RS ``S``), ``"translation-translation"``, ``"whirl"`` (``k = 0``: rotations
        with the same rate tie, e.g. Reeds–Shepp C|C|C), ``"rotation-rotation"`` (same
        centre, only when abnormal), ``"rotation-translation"`` or ``"*-mixed"``.
    in_set : bool
        Whether the segment's control belongs to the control set. When it does not, the
        segment is an average of the tied controls and the arc is **chattering**.
    """

    segment: int
    control: str
    tied: tuple[str, ...]
    kind: str
    in_set: bool

    @property
    def chattering(self) -> bool:
        """True when the averaged control is not in the control set."""
        return not self.in_set


@dataclass(frozen=True)
class Certificate:
    """The PMP certificate of a path (see :mod:`ksynth.pmp` and :func:`certify`).

    Attributes
    ----------
    k : ndarray, shape (2,) or (3,)
        The force part of the multiplier.
    c : float (2-D) or ndarray, shape (3,) (3-D)
        The PMP constant (2-D ``c``, 3-D ``J``), goal-independent; see :attr:`c_lagrange`.
    H : float
        1.0 (normal) or 0.0 (abnormal).
    normal : bool
        True for ``H = 1``.
    unique : bool
        True when the Lagrange conditions determine the multiplier (``family.dim == 0``).
    family : Family
        All multipliers consistent with the Lagrange conditions. When not unique, ``k, c``
        is the member that minimises ``max(margin, |residual|)``.
    residuals : ndarray, shape (n,)
        ``H_{u_i} - H`` on each active segment (Lagrange residuals).
    segments : tuple of int
        Path indices of the active segments (duration above ``min_duration``).
    margin : float
        ``max over controls and instants of H_u - H`` for the reported multiplier: > 0
        means the maximum condition fails; found exactly from the closed-form switching
        functions (references §2.5), never by sampling.
    margin_at : tuple (int, str, float)
        Where the margin is reached: path segment index, control name, path time.
    singular_arcs : tuple of SingularArc
    chattering : bool
        True when a singular arc's averaged control is not in the control set.
    ok : bool
        All conditions hold to ``tol`` and nothing chatters.
    reason : str
        One sentence: which condition failed, where, and by how much (or why it passed).
    tol : float
    """

    k: Array
    c: Any
    H: float
    normal: bool
    unique: bool
    family: Family
    residuals: Array
    segments: tuple[int, ...]
    margin: float
    margin_at: tuple[int, str, float]
    singular_arcs: tuple[SingularArc, ...]
    chattering: bool
    ok: bool
    reason: str
    tol: float
    goal: Array = field(repr=False)

    @property
    def mu(self) -> Array:
        """``(k, c)`` as one array, shape (3,) or (6,)."""
        return np.concatenate([self.k, np.atleast_1d(self.c)])

    @property
    def residual(self) -> float:
        """Largest absolute Lagrange residual."""
        return float(np.abs(self.residuals).max(initial=0.0))

    @property
    def c_lagrange(self) -> Any:
        """The seed paper's Lagrange constant for this path's goal: ``c + k × g``."""
        out = lagrange_c(self.mu, self.goal)
        return float(out) if out.ndim == 0 else out

    def __str__(self) -> str:
        return f"Certificate(ok={self.ok}): {self.reason}"


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def _to_world(mu: Array, shift: Array, dim: int) -> Array:
    """Multiplier in the world frame from one in the frame translated by ``shift``.

    ``λ3 = k × (p - s) + c_local = k × p + (c_local - k × s)``; in 3-D likewise for ``J``.
    """
    out = mu.copy()
    if dim == 2:
        out[2] = mu[2] - (mu[0] * shift[1] - mu[1] * shift[0])
    else:
        out[3:] = mu[3:] - _cross(mu[:3], shift)
    return out


def _convex_combination(target: Array, pts: Array) -> bool:
    """Whether ``target`` is a convex combination of the rows of ``pts`` (to 1e-9)."""
    k = pts.shape[0]
    scale = max(1.0, float(np.abs(pts).max(initial=0.0)), float(np.abs(target).max()))
    for size in range(1, min(k, target.shape[0] + 1) + 1):
        for sub in combinations(range(k), size):
            M = np.vstack([pts[list(sub)].T, np.ones(size)])
            rhs = np.concatenate([target, [1.0]])
            w, *_ = np.linalg.lstsq(M, rhs, rcond=None)
            if np.all(w >= -1e-12) and np.abs(M @ w - rhs).max() <= 1e-9 * scale:
                return True
    return False


def _seg_kind(rot: bool) -> str:
    return "rotation" if rot else "translation"


def certify(
    path: Path,
    tol: float = 1e-9,
    *,
    controls: System | None = None,
    min_duration: float | None = None,
) -> Certificate:
    """Check the Pontryagin necessary conditions on a path; return the certificate.

    This is the implementation; ``path.certificate(tol)`` (:meth:`ksynth.Path.certificate`)
    is its alias: ``certify(path, tol)`` with the default ``controls`` and
    ``min_duration``, cached on the path per ``tol``.

    Parameters
    ----------
    path : Path
        A planar or spatial path.
    tol : float
        Tolerance (> 0) on the Lagrange residuals and the margin, in units of ``H``
        (``H = 1`` for a normal extremal; ``H`` is dimensionless, so ``tol`` is relative
        and the same at every scale). A Hamiltonian is compared with ``H`` to ``tol`` plus
        its rounding floor ``(n + 1) eps (|k|_1 size_lin + |c'|_1 size_ang)`` (``n``
        active segments, ``c' = c / ℓ``, sizes of the nondimensional twists along the
        path, at least 1 for the linear part): about ``1e-14`` for a path of the size of
        its turning radius, and larger only where the multiplier is huge (a path ``1e7``
        times shorter than its radius has ``|k| ~ 1e7``; the floor is then ``~1e-8``).
        Also the tie tolerance for singular arcs.
    controls : System, optional
        The control set ``U`` of the maximum condition; default ``path.system``. A path
        segment whose control is not in ``U`` must be an average of controls of ``U``
        tied with it (a relaxed, chattering arc).
    min_duration : float, optional
        Segments with duration ``<= min_duration`` do not count (they still move the
        pose). Default ``tol ℓ`` (``ℓ`` the length unit of the Notes; ``tol`` for unit
        speed and radius): zero-duration segments, and rounding-level ones such as the
        ``~1e-10`` slivers a closed form leaves when it clamps a degenerate segment, whose
        removal moves the path by less than ``tol ℓ``. Pass 0 to count every segment of
        positive duration.

    Returns
    -------
    Certificate

    Raises
    ------
    UnknownControlError
        If ``path`` is not a :class:`~ksynth.Path` or ``controls`` not a System.
    DimensionMismatchError
        If ``controls`` and the path differ in dimension.
    NonPositiveError
        If ``tol <= 0``.
    NegativeDurationError, NonFiniteError
        For a bad ``min_duration``.

    See Also
    --------
    ksynth.Path.certificate : The alias, cached per ``tol``.
    ksynth.pmp.certify_batch : Many planar paths at once.

    Notes
    -----
    How the multiplier is found (references §2.3, §6.2):

    0. **Units.** Everything is nondimensional: with the length unit
       ``ℓ = max |v| / max |ω|`` over the controls (the turning radius of a car, 1 when
       the controls lack rotation or translation), a row ``(lin, ω)`` becomes
       ``(lin, ω ℓ)``, times along translations ``τ / ℓ``, and the multiplier
       ``(k, c / ℓ)``; the Hamiltonians are the same numbers. Scaling the problem by
       ``s`` scales ``ℓ`` by ``s``, so the nondimensional problem, hence every decision
       below, is the same at every scale; ``c`` is mapped back (``c = ℓ c'``).
    1. The rows of ``A`` are the spatial twists of the active segments, computed in a
       frame translated to the path's start (for accuracy far from the origin; ``c`` is
       converted back to the world frame). An SVD of the nondimensional rows gives the
       rank, with singular values below ``1e-7`` of the largest treated as free: rounding
       (``~1e-16``) then moves the multiplier by at most ``~1e-9`` along the directions
       kept, and a nearly dependent direction is left to the family search below, which
       still enforces its row through the residual.
    2. **Normal**: a particular solution of ``A μ = 1`` (least squares) and the null-space
       basis give the family. With a null space, the member minimising
       ``max(margin, |residual|)`` is found by bisection or the ellipsoid method (convex)
       in a ball of radius ``100 max(1, |μ0|)``. When that fails and some singular values
       lie between rounding (``1e-12`` of the largest) and ``1e-7``, the search starts
       again from the least-squares solution that keeps those weakly determined
       directions; its norm sets the radius, so a large multiplier (``|k| ~ 1e7`` for a
       path ``1e7`` times shorter than its radius) is reached. The better member is kept;
       when it is the second, the family reported is that solution plus the directions
       below rounding.
    3. **Abnormal**: if no normal member passes and a null space exists, ``μ`` with
       ``|μ'| = 1`` (nondimensional: ``|k|² + |c / ℓ|² = 1``) in the null space and ``max H <= 0`` is searched the same way (the cone
       is met on the faces ``z_j = ±1`` of the null-space coordinates).
    4. The margin is the largest ``H_u - H`` over all controls and active segments, from
       the closed form of references §2.5 (in 3-D, the Hamiltonian along a rotation is
       ``C + A cos φ + B sin φ`` because the spatial twist is transported by the adjoint of
       a rotation about a fixed axis).

    Known limit: a path that reaches ``~1e12 ℓ`` or more from its start carries moments
    ``ω (k × p)`` that many times larger than its other rows; the rank decisions of step 1
    then lose its smaller rows and a true optimum can be rejected (a Dubins ``LSL`` to a
    goal ``2e32`` radii away fails). Up to ``1e12 ℓ`` the tests find no such rejection.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import Path, pmp, systems
    >>> lsl = Path(systems.dubins(), (1, 1, 0),
    ...            [("L", 5 * np.pi / 4), ("S", np.sqrt(2)), ("L", 3 * np.pi / 4)])
    >>> cert = pmp.certify(lsl)
    >>> cert.ok, cert.k.round(4).tolist(), round(cert.c, 4)
    (True, [-0.7071, -0.7071], 1.7071)
    """
    if not isinstance(path, Path):
        raise UnknownControlError(f"path must be a ksynth.Path, got {path!r}")
    if not (type(tol) is float and 0.0 < tol < math.inf):  # a plain float passes as is
        tol_a = _validate.finite(tol, "tol")
        if tol_a.shape != () or not tol_a > 0:
            raise NonPositiveError(f"tol must be a scalar > 0, got {tol!r}")
        tol = float(tol_a)
    U = path.system if controls is None else _check_system(controls, "controls")
    if U.dim != path.dim:
        raise DimensionMismatchError(
            f"controls are {U.dim}-D but the path is {path.dim}-D (system {path.system.name!r})"
        )
    ell = _length_scale(U, path)
    min_dur = (
        tol * ell
        if min_duration is None
        else float(_validate.durations(min_duration, "min_duration"))
    )
    model = path_model(path, U, min_dur)
    return _certify_model(model, tol, ell)


def _certify_model(model_w: PathModel, tol: float, ell: float = 1.0) -> Certificate:
    # every number below is nondimensional (lengths in units of ell, _scaled); the
    # multiplier is mapped back with mu = cs * mu' at the end
    model = _scaled(model_w, ell)
    cs = _col_scale(model.dim, ell)
    dim = model.dim
    D = 3 if dim == 2 else 6
    n, m = model.rows.shape[0], len(model.U)
    path = model.path
    goal = model.goal
    if n == 0:
        return Certificate(
            k=np.zeros(dim), c=0.0 if dim == 2 else np.zeros(3), H=0.0, normal=False,
            unique=False, family=Family(np.zeros(D), np.eye(D)), residuals=np.zeros(0),
            segments=(), margin=0.0, margin_at=(-1, "", 0.0), singular_arcs=(),
            chattering=False, ok=True, tol=tol, goal=goal,
            reason="no segment of positive duration: the path stays at its start, which "
            "is trivially optimal (every multiplier is allowed)",
        )  # fmt: skip
    A = model.rows
    Uf, s, Vt = np.linalg.svd(A, full_matrices=True)
    sl = s.tolist()  # counts on plain floats: the same comparisons, less overhead
    s0 = sl[0] if sl else 0.0
    rank = sum(v > _RANK_RTOL * s0 for v in sl) if s0 > 0 else 0
    rank_num = sum(v > _RANK_NUM * s0 for v in sl) if s0 > 0 else 0
    N = Vt[rank:]
    d = N.shape[0]
    target = min(1e-3 * tol, 1e-13)

    # --- normal: A μ = 1 --------------------------------------------------------------
    ones = np.ones(n)
    proj = Uf[:, :rank_num].T @ ones

    def pinv(r: int) -> Array:
        # truncated pseudo-inverse: μ0 = V_r diag(1/s_r) U_rᵀ 1
        return Vt[:r].T @ (proj[:r] / s[:r]) if r else np.zeros(D)

    mu0 = pinv(rank)
    # rounding floor of the Hamiltonians (see _rounding): tol is met on top of it;
    # computed only when a value exceeds tol itself (it is ~1e-14 for most paths)
    floor: list[tuple[float, float]] = []

    def tol_at(mu: Array, value: float = math.inf) -> float:
        if value <= tol:
            return tol
        if not floor:
            floor.append(_rounding(model))
        f_lin, f_ang = floor[0]
        ml = mu.tolist()
        return tol + f_lin * sum(map(abs, ml[:dim])) + f_ang * sum(map(abs, ml[dim:]))

    normal_mu, n_obj = _normal_member(model, mu0, N, target, tol_at(mu0) if d else tol)
    fam_basis = N
    if rank_num > rank and n_obj > tol_at(normal_mu, n_obj):
        # weakly determined directions (rounding < s < _RANK_RTOL): start again from the
        # least-squares solution that keeps them (its norm sets the search radius), and
        # keep whichever member is better
        mu1 = pinv(rank_num)
        mu1_b, obj1 = _normal_member(model, mu1, N, target, tol_at(mu1))
        if obj1 < n_obj:
            mu0, normal_mu, n_obj, fam_basis = mu1, mu1_b, obj1, Vt[rank_num:]
    n_val, n_arg, n_lo = extremes(model, normal_mu)
    n_res = A @ normal_mu - 1.0
    n_margin = float(n_val.max()) - 1.0
    n_worst = float(np.abs(n_res).max())
    n_tol = tol_at(normal_mu, max(n_worst, n_margin))
    n_pass = n_worst <= n_tol and n_margin <= n_tol

    chosen_mu, H, res, val, arg, lo = normal_mu, 1.0, n_res, n_val, n_arg, n_lo
    abnormal_note = ""
    if not n_pass and d:
        # --- abnormal: μ in null(A), |μ| = 1, max H <= 0 ---------------------------------
        def fun_a(zz: Array, fixed: int, sign: float) -> tuple[float, Array]:
            full = np.insert(zz, fixed, sign)
            v, g = _objective(model, full @ N, 0.0)
            return v, np.delete(N @ g, fixed)

        best: tuple[float, Array] | None = None
        faces = [(0, 1.0), (0, -1.0)] if d == 1 else [(f, sg) for f in range(d) for sg in (1, -1)]
        for fixed, sign in faces:
            if d == 1:
                full = np.array([sign])
            else:
                zz, _ = _minimize(
                    lambda q, f=fixed, sg=float(sign): fun_a(q, f, sg),
                    d - 1,
                    math.sqrt(d - 1.0),
                    target,
                    give_up=tol,
                )
                full = np.insert(zz, fixed, float(sign))
            mu_a = full @ N
            mu_a = mu_a / np.linalg.norm(mu_a)
            v, _ = _objective(model, mu_a, 0.0)
            if best is None or v < best[0]:
                best = (v, mu_a)
            if v <= target:
                break
        assert best is not None
        a_mu = best[1]
        a_val, a_arg, a_lo = extremes(model, a_mu)
        a_res = A @ a_mu
        a_margin = float(a_val.max())
        a_tol = tol_at(a_mu, max(float(np.abs(a_res).max()), a_margin))
        if float(np.abs(a_res).max()) <= a_tol and a_margin <= a_tol:
            chosen_mu, H, res, val, arg, lo = a_mu, 0.0, a_res, a_val, a_arg, a_lo
        else:
            abnormal_note = (
                f"; no abnormal multiplier either (best max H = {_fmt(a_margin)} > 0 with |μ| = 1)"
            )

    normal = H == 1.0
    val_max = float(val.max())
    margin = val_max - H
    flat = int(np.argmax(val))
    mi, mj = divmod(flat, m)
    m_time = float(model.t0[mi] + arg[mi, mj] / model.rate[mi])
    margin_at = (model.seg[mi], model.U.controls[mj].name, m_time)

    # --- singular arcs, foreign controls -------------------------------------------------
    # tol on top of the rounding floor of this multiplier (where anything exceeds tol)
    tol_e = tol_at(chosen_mu, max(float(np.abs(res).max()), val_max - H))
    tied = (val - H <= tol_e) & (H - lo <= tol_e)
    kvec = chosen_mu[:dim]
    arcs: list[SingularArc] = []
    foreign: list[str] = []
    tied_l = tied.tolist()
    own_l = model.own.tolist()
    for i in range(n):
        oi = own_l[i]
        ctrl = path.controls[model.seg[i]]
        row = tied_l[i]
        idx = [j for j in range(m) if row[j] and j != oi]
        if oi < 0:
            Utw = model.U._twists * cs  # nondimensional twists (ω ell), as the rows
            pts = Utw[idx] if idx else np.zeros((0, Utw.shape[1]))
            if not idx or not _convex_combination(np.asarray(ctrl.twist) * cs, pts):
                foreign.append(
                    f"segment {model.seg[i]} uses control {ctrl.name!r}, which is not in the "
                    f"control set {model.U.name!r} and is not an average of controls tied "
                    "with it"
                )
                continue
        if not idx:
            continue
        tk = {bool(model.U.controls[j].is_rotation) for j in idx}
        seg_rot = bool(model.rot[i])
        if seg_rot and True in tk and float(np.linalg.norm(kvec)) <= tol:
            kind = "whirl"
        else:
            other = "mixed" if len(tk) == 2 else _seg_kind(tk.pop())
            kind = f"{_seg_kind(seg_rot)}-{other}"
        arcs.append(
            SingularArc(
                segment=model.seg[i],
                control=ctrl.name,
                tied=tuple(model.U.controls[j].name for j in idx),
                kind=kind,
                in_set=oi >= 0,
            )
        )
    chattering = any(a.chattering for a in arcs)

    # --- world frame, original units, family ----------------------------------------------
    mu_w = _to_world(cs * chosen_mu, model.shift, dim)
    if normal:
        fam_mu0 = _to_world(cs * mu0, model.shift, dim)
        basis_l = fam_basis
    else:
        fam_mu0 = np.zeros(D)
        basis_l = N
    d = basis_l.shape[0]
    if basis_l.shape[0]:
        B = np.array([_to_world(cs * b, model.shift, dim) for b in basis_l])
        qm, _ = np.linalg.qr(B.T)
        basis_w = qm.T.copy()
    else:
        basis_w = np.zeros((0, D))
    family = Family(fam_mu0, basis_w)

    # --- verdict ---------------------------------------------------------------------------
    res_abs = np.abs(res)
    ri = int(np.argmax(res_abs))
    worst_res = float(res_abs[ri])
    kind_word = "normal (H = 1)" if normal else "abnormal (H = 0, |μ| = 1)"
    uniq = "a unique multiplier" if d == 0 else f"a {d}-dimensional family of multipliers"
    seg_i = model.seg[ri]
    floor_note = (
        f" + rounding floor {_fmt(tol_e - tol)} of the multiplier's size"
        if tol_e - tol > 1e-3 * tol
        else ""
    )
    if foreign:
        ok, reason = False, foreign[0]
    elif worst_res > tol_e:
        ok = False
        shape = f"the {n} segment rows (rank {rank} of {D})"
        reason = (
            f"Lagrange condition fails: no multiplier gives H = 1 on every segment; the best "
            f"fit of {shape} leaves a residual of {_fmt(float(res[ri]))} on segment {seg_i} "
            f"({path.controls[seg_i].name}){abnormal_note}"
        )
    elif margin > tol_e:
        ok = False
        seg_m, name_m, t_m = margin_at
        within = t_m - float(model.t0[mi])
        reason = (
            f"maximum condition fails: control {name_m} has H = {H:g} + {_fmt(margin)} > "
            f"H = {H:g} at time {_fmt(t_m)}, {_fmt(within)} into "
            f"segment {seg_m} ({path.controls[seg_m].name}), with {kind_word} "
            f"{'' if d == 0 else 'best '}multiplier k = {np.round(mu_w[:dim], 4).tolist()}"
            f"{abnormal_note}"
        )
    elif chattering:
        ok = False
        a0 = next(a for a in arcs if a.chattering)
        reason = (
            f"chattering: segment {a0.segment} ({a0.control}) is a singular arc on which "
            f"{' and '.join(a0.tied)} tie with H = {_fmt(H)}; their average {a0.control} is "
            f"not in the control set {model.U.name!r}, so the path is a relaxed extremal whose "
            "time no path of the set attains"
        )
    else:
        ok = True
        sing = ""
        if arcs:
            sing = "; singular arcs: " + ", ".join(
                f"segment {a.segment} ({a.control}: {a.kind}, tied {'/'.join(a.tied)})"
                for a in arcs
            )
        reason = (
            f"{kind_word} extremal with {uniq}: Lagrange residual {_fmt(worst_res)} on "
            f"{n} segment{'s' if n != 1 else ''}, maximum condition holds (margin "
            f"{_fmt(margin)} <= tol {_fmt(tol)}{floor_note}){sing}"
        )
    return Certificate(
        k=mu_w[:dim].copy(),
        c=float(mu_w[2]) if dim == 2 else mu_w[3:].copy(),
        H=H,
        normal=normal,
        unique=d == 0,
        family=family,
        residuals=res.copy(),
        segments=model.seg,
        margin=margin,
        margin_at=margin_at,
        singular_arcs=tuple(arcs),
        chattering=chattering,
        ok=ok,
        reason=reason,
        tol=tol,
        goal=goal,
    )
