"""The per-path model: the Lagrange system of a path's word and its switching functions.

For a path and a control set ``U``, :func:`path_model` returns a :class:`PathModel`: the
rows of the Lagrange system ``A μ = H 1`` (the spatial twists of the active segments'
own controls) and, for every active segment and every control of ``U``, the closed-form
coefficients of that control's spatial twist along the segment (``a + b cos s + e sin s``
along a rotation, ``a + e τ`` along a translation; references §2.5). :func:`extremes`
gives the largest and smallest Hamiltonian of every control over every segment for a
multiplier, exactly. Both run in the numba kernels of :mod:`ksynth._kernels.pmp`; their
numpy reference copies, kept only for the tests, are ``tests/oracles/pmp_model.py``.

Also here, for the certificate: the length unit ``ℓ`` of a control set and the model in
units of it (``_length_scale``, ``_col_scale``, ``_scaled``), and the rounding floor of
the Hamiltonians (``_rounding``).

Imports: numpy, :mod:`ksynth._kernels` (through its loader), :mod:`ksynth.controls`,
:mod:`ksynth.path`; nothing of :mod:`ksynth.pmp` (it needs no Hamiltonian helper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._kernels import load
from ..controls import Control, System
from ..path import Path

__all__ = ["PathModel", "extremes", "path_model", "planar_model", "spatial_model"]

Array = NDArray[np.float64]


@dataclass
class PathModel:
    """Everything :func:`ksynth.pmp.certify` needs, in a frame translated to the path's start.

    For active segment ``i`` and control ``j`` of ``U``, the spatial twist of ``j`` along
    segment ``i`` is ``a + b cos s + e sin s`` for ``s ∈ [0, span_i]`` (rotation segments,
    ``s`` the rotation angle) or ``a + e τ`` for ``τ ∈ [0, span_i]`` (translations). With
    ``n`` active segments, ``m`` controls in ``U`` and ``D = 3`` (2-D) or 6 (3-D):

    Attributes
    ----------
    dim : int
        2 or 3.
    rows : ndarray, shape (n, D)
        The Lagrange rows: the spatial twist of each active segment's own control.
    a, b, e : ndarray, shape (n, m, D)
        The coefficients above.
    rot : ndarray of bool, shape (n,)
        Whether each active segment rotates.
    span : ndarray, shape (n,)
        Rotation angle (rotations) or duration (translations) of each active segment.
    rate : ndarray, shape (n,)
        ``|ω|`` of rotation segments, 1 for translations: ``span / rate`` is the duration.
    t0 : ndarray, shape (n,)
        Path time at which each active segment starts.
    seg : tuple of int
        Path index of each active segment.
    own : ndarray of intp, shape (n,)
        Index in ``U`` of each active segment's control, -1 where it is not in ``U``.
    shift : ndarray, shape (2,) or (3,)
        The start position: the model's origin in world coordinates.
    U : System
        The control set.
    path : Path
        The path modelled.
    goal : ndarray, shape (3,) or (4, 4)
        The end pose of the path (world frame).
    """

    dim: int
    rows: Array  # (n, D) spatial twists of the active segments' own controls
    a: Array  # (n, m, D)
    b: Array
    e: Array
    rot: NDArray[np.bool_]  # (n,)
    span: Array  # (n,)
    rate: Array  # (n,) |ω| of rotation segments, 1 for translations
    t0: Array  # (n,) start time of each active segment
    seg: tuple[int, ...]  # path index of each active segment
    own: NDArray[np.intp]  # (n,) index in U of the segment's control, -1 if not in U
    shift: Array  # start position (the model's origin in world coordinates)
    U: System
    path: Path
    goal: Array  # the end pose of the path (world frame)


def _index_in(U: System, c: Control) -> int:
    for j, u in enumerate(U.controls):
        if u.twist == c.twist:
            return j
    tw = U.twists
    d = np.abs(tw - np.asarray(c.twist)).max(axis=1)
    j = int(np.argmin(d))
    return j if d[j] <= 1e-12 * max(1.0, float(np.abs(tw).max())) else -1


def _buffers(K: int, m: int, d: int) -> tuple[NDArray[Any], ...]:
    """The model kernel's outputs for ``K`` segments, ``m`` controls, twists of size ``d``:
    ``rows, a, b, e, rot, span, rate, t0, seg, own`` (filled by the kernel)."""
    rows = np.empty((K, d))
    a = np.empty((K, m, d))
    b = np.empty((K, m, d))
    e = np.empty((K, m, d))
    rot = np.empty(K, dtype=np.bool_)
    span = np.empty(K)
    rate = np.empty(K)
    t0 = np.empty(K)
    seg = np.empty(K, dtype=np.intp)
    own = np.empty(K, dtype=np.intp)
    return rows, a, b, e, rot, span, rate, t0, seg, own


def _assemble(
    dim: int,
    n: int,
    out: tuple[NDArray[Any], ...],
    p0: Array,
    U: System,
    path: Path,
    goal: Array,
) -> PathModel:
    """The :class:`PathModel` of the kernel's first ``n`` active segments (``out`` of
    :func:`_buffers`), each segment's control found in ``U`` where the kernel left -1."""
    rows, a, b, e, rot, span, rate, t0, seg, own = out
    own = own[:n]
    for i in np.flatnonzero(own < 0):
        own[i] = _index_in(U, path.controls[int(seg[i])])
    return PathModel(
        dim, rows[:n], a[:n], b[:n], e[:n], rot[:n], span[:n], rate[:n], t0[:n],
        tuple(int(v) for v in seg[:n]), own, p0, U, path, goal,
    )  # fmt: skip


def planar_model(path: Path, U: System, min_dur: float) -> PathModel:
    """The model of a planar path against the control set ``U`` (compiled kernel).

    Parameters
    ----------
    path : Path
        A planar path.
    U : System
        A planar control set.
    min_dur : float
        Segments of duration ``<= min_dur`` are not active.

    Returns
    -------
    PathModel
        Its numpy reference is ``planar_model`` in ``tests/oracles/pmp_model.py``.
    """
    K, m = len(path.controls), len(U)
    tw = np.array([c.twist for c in path.controls]).reshape(K, 3)
    out = _buffers(K, m, 3)
    goal = np.empty(3)
    st = np.array(path.start)  # writeable copies: one compiled signature
    n = load("pmp").model2d(st, tw, np.array(path.durations), U.twists, min_dur, *out, goal)
    return _assemble(2, n, out, st[:2].copy(), U, path, goal)


def spatial_model(path: Path, U: System, min_dur: float) -> PathModel:
    """The model of a spatial path against the control set ``U`` (compiled kernel).

    Parameters
    ----------
    path : Path
        A spatial path.
    U : System
        A spatial control set.
    min_dur : float
        Segments of duration ``<= min_dur`` are not active.

    Returns
    -------
    PathModel
        Its numpy reference is ``spatial_model`` in ``tests/oracles/pmp_model.py``.
    """
    K, m = len(path.controls), len(U)
    tw = np.array([c.twist for c in path.controls]).reshape(K, 6)
    out = _buffers(K, m, 6)
    goal = np.eye(4)
    st = np.array(path.start)
    n = load("pmp").model3d(
        st[:3, :3].copy(), tw, np.array(path.durations), U.twists, min_dur, *out, goal
    )
    goal[:3, 3] += st[:3, 3]
    return _assemble(3, n, out, st[:3, 3].copy(), U, path, goal)


def path_model(path: Path, controls: System, min_duration: float) -> PathModel:
    """The model of ``path`` against the control set ``controls``.

    Parameters
    ----------
    path : Path
        A planar or spatial path.
    controls : System
        The control set ``U`` of the maximum condition, of the path's dimension.
    min_duration : float
        Segments of duration ``<= min_duration`` are not active (they still move the pose).

    Returns
    -------
    PathModel
        In the frame translated to the path's start; see :func:`planar_model`,
        :func:`spatial_model`.
    """
    if path.dim == 2:
        return planar_model(path, controls, min_duration)
    return spatial_model(path, controls, min_duration)


_SPEEDS: dict[int, tuple[System, float, float]] = {}


def _speeds(U: System) -> tuple[float, float]:
    """``(max |v|, max |ω|)`` over the body twists of ``U`` (cached per System object)."""
    hit = _SPEEDS.get(id(U))
    if hit is not None and hit[0] is U:
        return hit[1], hit[2]
    nl = 2 if U.dim == 2 else 3
    tw = U._twists
    # norms without overflow: rates of 1e300 (radii of 1e-300) square to inf
    v = float(max((math.hypot(*row) for row in tw[:, :nl].tolist()), default=0.0))
    w = float(max((math.hypot(*row) for row in tw[:, nl:].tolist()), default=0.0))
    if len(_SPEEDS) >= 256:
        _SPEEDS.clear()
    _SPEEDS[id(U)] = (U, v, w)  # the reference keeps the id from being reused
    return v, w


def _length_scale(U: System, path: Path) -> float:
    """The length unit of :func:`ksynth.pmp.certify`: ``max |v| / max |ω|`` over the controls.

    Over the controls of ``U`` and of the path's system. For a car it is the turning
    radius ρ (Dubins, Reeds–Shepp, the airplane); for a differential drive the ratio of
    its speed to its spin rate. Scaling positions and radii by ``s`` scales it by ``s``,
    which makes the nondimensional problem of :func:`_scaled` the same at every scale.
    1 when the controls have no rotation or no translation (then the controls define no
    length).
    """
    v, w = _speeds(U)
    if path.system is not U and path.system != U:
        v2, w2 = _speeds(path.system)
        v, w = max(v, v2), max(w, w2)
    if v > 0.0 and w > 0.0:
        ell = v / w
        if math.isfinite(ell) and ell > 0.0:
            return ell
    return 1.0


def _twist_len(dim: int) -> int:
    """Length of a body twist: 3 in 2-D, 6 in 3-D."""
    return 3 if dim == 2 else 6


def _col_scale(dim: int, ell: float) -> Array:
    """``cs`` with ``μ = cs μ'``: the angular columns of the rows scale by the length ``ell``."""
    cs = np.ones(_twist_len(dim))
    cs[2 if dim == 2 else 3 :] = ell
    return cs


def _scaled(model: PathModel, ell: float) -> PathModel:
    """The model in units of the length ``ell``: lengths ``/ ell``, times ``/ ell``.

    Angular rates become ``ω ell``, so a spatial twist ``(lin, ω)`` becomes
    ``(lin, ω ell)`` (``lin = R v + ω J(p)`` is unchanged: ``ω J(p) = ω ell J(p / ell)``),
    the multiplier ``(k, c)`` becomes ``(k, c / ell)`` and every Hamiltonian is the same
    number. Along a translation the time ``τ`` becomes ``τ / ell``, so its slope ``e``
    is multiplied by ``ell``; rotation angles do not change. ``rate`` becomes span per
    *original* time, so ``t0 + arg / rate`` is still the original path time.
    """
    if ell == 1.0:
        return model
    cs = _col_scale(model.dim, ell)
    tr = np.where(model.rot, 1.0, ell)
    return PathModel(
        model.dim, model.rows * cs, model.a * cs, model.b * cs,
        model.e * cs * tr[:, None, None], model.rot, model.span / tr, model.rate / tr,
        model.t0, model.seg, model.own, model.shift, model.U, model.path, model.goal,
    )  # fmt: skip


def _hvals(model: PathModel, mu: Array) -> tuple[Array, Array]:
    """Largest Hamiltonian of every control over every active segment, ``(n, m)``, and
    where it is reached (angle or time within the segment)."""
    vmax, amax, _ = extremes(model, mu)
    return vmax, amax


def extremes(model: PathModel, mu: Array) -> tuple[Array, Array, Array]:
    """Max, its argument, and min of every control's Hamiltonian over every segment.

    Along a rotation the Hamiltonian of a control is ``C + A cos s + B sin s`` with
    ``(C, A, B) = (a, b, e) · μ``, along a translation ``C + B τ``: both are maximised in
    closed form (references §2.5), never by sampling (compiled kernel).

    Parameters
    ----------
    model : PathModel
        ``n`` active segments, ``m`` controls.
    mu : ndarray, shape (D,)
        The multiplier, in the model's frame and units.

    Returns
    -------
    vmax, amax, vmin : ndarray, shape (n, m)
        The largest value, where it is reached (angle or time within the segment), and
        the smallest value. The numpy reference is ``extremes`` in
        ``tests/oracles/pmp_model.py``.
    """
    n, m = model.a.shape[:2]
    vmax = np.empty((n, m))
    amax = np.empty((n, m))
    vmin = np.empty((n, m))
    load("pmp").extreme(model.a, model.b, model.e, model.rot, model.span, mu, vmax, amax, vmin)
    return vmax, amax, vmin


def _xi_at(model: PathModel, i: int, j: int, par: float) -> Array:
    if model.rot[i]:
        return model.a[i, j] + model.b[i, j] * math.cos(par) + model.e[i, j] * math.sin(par)
    return model.a[i, j] + model.e[i, j] * par


def _rounding(model: PathModel) -> tuple[float, float]:
    """Rounding floor of the Hamiltonians: ``(f_k, f_c)`` per unit of ``|k|_1``, ``|c|_1``.

    The coefficients of the rows and of the switching functions are computed from poses
    and twists whose entries have absolute rounding ``~eps`` times their size: ``~eps (1 +
    |lin|)`` for the linear parts (``|lin|`` grows with the path's extent in units of the
    length scale) and ``~eps |ω|`` for the angular parts, and they accumulate over the
    segments. A Hamiltonian ``k·lin + c·ω`` is therefore known only to
    ``f_k |k|_1 + f_c |c|_1`` with ``f = (n + 1) eps × size``. It is ~1e-14 for a path
    of the size of its turning radius with ``|μ| ~ 1``; it matters only for a multiplier
    that is huge in nondimensional units (a path much shorter than its radius: its
    ``|k|`` grows like radius / length) or for a path very far from its start.
    """
    nl = 2 if model.dim == 2 else 3
    if not model.rows.shape[0]:
        return 0.0, 0.0
    tr = np.where(model.rot, 1.0, model.span)[:, None, None]
    lin = np.abs(model.a[..., :nl]) + np.abs(model.b[..., :nl]) + np.abs(model.e[..., :nl]) * tr
    ang = np.abs(model.a[..., nl:]) + np.abs(model.b[..., nl:]) + np.abs(model.e[..., nl:])
    f = (model.rows.shape[0] + 1) * np.finfo(np.float64).eps
    return f * max(1.0, float(lin.max())), f * float(ang.max())
