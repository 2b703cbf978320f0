"""Where a start lies in the synthesis: inside a region, or on a switching curve, with evidence.

Planar systems: on the start's orientation slice, by the closed forms (Dubins,
Reeds–Shepp) or a small synthesis map by continuation. Spatial (3-D) systems: on a plane
of start positions through the start (start orientation fixed), by full spatial searches
at the start and at probes on a small circle in that plane.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import ControlSetError
from ..geometry import se2
from . import curves as _curves
from .oracle import ClosedForm, multipliers

if TYPE_CHECKING:
    from ..spatial_search import SpatialQuery

Array = NDArray[np.float64]

__all__ = ["SPATIAL_TIE_TOL", "Classification", "Side", "classify"]


@dataclass(frozen=True)
class Side:
    """One side of a boundary (or the region itself), with its evidence.

    Attributes
    ----------
    label : frozenset of str
        The optimal word or tie class on this side.
    word : str
        Its representative word (the first in the table order); "" for a side without a
        shortest path (see :data:`ksynth.synthesis.STATUS`).
    length : float
        The optimal length on this side next to the point.
    k : ndarray, shape (2,) (planar) or (3,) (3-D)
    c : float (planar) or ndarray, shape (3,) (3-D)
        PMP multipliers of the representative path (NaN if not unique). 3-D: ``μ = (k, J)``
        of its certificate in the goal frame (goal at the identity, where the seed paper's
        Lagrange ``c`` equals ``J``); a component that the path's Lagrange family leaves
        free (a planar set written in 3-D: ``k_z``, ``J_x``, ``J_y``) is NaN, and all are
        NaN when the certificate fails.
    value_gradient : ndarray, shape (3,) (planar) or (6,) (3-D)
        ``-λ(0) = -(k1, k2, k × p + c)``: the gradient of the optimal time with respect to
        the start (references §2.9), in the goal frame. 3-D: ``-μ``, the derivative of the
        time along a spatial (goal-frame) twist perturbation of the start
        (:func:`ksynth.pmp.value_gradient`); its first three entries, ``-k``, are the
        gradient in the start position.
    """

    label: frozenset[str]
    word: str
    length: float
    k: Array = field(repr=False)
    c: float | Array
    value_gradient: Array = field(repr=False)


@dataclass(frozen=True)
class Classification:
    """The answer of :func:`classify`.

    Attributes
    ----------
    where : {"region", "curve"}
    label : frozenset of str
        The tie class at the point itself (on a cut curve, both sides' words).
    kind : {"cut", "jump", "degenerate"} or None
        The curve kind when ``where == "curve"``.
    sides : tuple of Side
        One side for a region; the two sides of a curve.
    tangent : ndarray, shape (2,) (planar) or (3,) (3-D), or None
        The curve's unit tangent on the slice: ``⊥ (k_a - k_b)`` for a cut curve,
        perpendicular to the line between the two sides' probe points otherwise. 3-D: a
        goal-frame vector in the slice's plane (``k`` projected on it).
    lengths : dict of str to float
        Every word's length at the point (inf where infeasible): the competing evidence.
        3-D: the words of the candidates the spatial search kept at the point (up to 12,
        shortest first); other words are absent.
    start : ndarray, shape (3,) (planar) or (4, 4) (3-D)
        The start expressed in the goal frame (goal at the origin with heading 0; 3-D the
        goal at the identity).
    radius : float
        The radius of the probe circle (length units).
    """

    where: str
    label: frozenset[str]
    kind: str | None
    sides: tuple[Side, ...]
    tangent: Array | None
    lengths: dict[str, float] = field(repr=False)
    start: Array = field(repr=False)
    radius: float = field(repr=False)


def _side(oracle: ClosedForm, start: Array, label: frozenset[str]) -> Side:
    lens, segs = oracle.lengths_segments(start[None])
    idx = [oracle.words.index(w) for w in label]
    w = min(idx, key=lambda i: (lens[0, i], i))
    slots, dur = oracle.slots(np.array([w]), segs[:, w])
    mu, _ = multipliers(oracle.system, start[None], slots, dur)
    k, c = mu[0, :2], float(mu[0, 2])
    lam3 = k[0] * start[1] - k[1] * start[0] + c
    return Side(label, oracle.words[w], float(lens[0, w]), k, c, -np.array([k[0], k[1], lam3]))


def classify(
    system: System,
    pose: ArrayLike,
    goal: ArrayLike | None = None,
    *,
    radius: float | None = None,
    samples: int | None = None,
    plane: str = "xz",
    free_orientation: bool = False,
    **options: Any,
) -> Classification:
    """Classify a start on its orientation slice: inside which region, or on which curve.

    The query ``pose → goal`` is moved to the goal frame by left-invariance (references
    §1.1), so the slice is the usual one (goal at the origin with heading 0, the start's
    heading fixed). The point is inside a region when every start on a small circle
    around it (radius ``radius``, in the slice) has the same tie class; otherwise it lies on
    a curve, typed as in :mod:`ksynth.synthesis.curves`.

    **Spatial systems** (3-D): the slice is the plane of start positions through the start
    spanned by the goal-frame axes ``plane``, the start orientation fixed. A full spatial
    search (:func:`ksynth.shortest_path`) runs at the start and at ``samples`` probes on a
    circle of radius ``radius`` around it in that plane; the tie class at each is the set
    of words (slivers below ``1e-6 ℓ`` dropped) of the candidates the search kept within
    ``SPATIAL_TIE_TOL (1 + L*)`` of the shortest. One class on the whole circle: a region.
    Otherwise a curve between the two most frequent classes: a ``jump`` when their
    lengths differ by more than ``max(JUMP_RTOL (1 + L*), 1e3 radius)``, a ``cut`` when
    both classes tie at the point itself or the two sides' paths at neighbouring probes
    are distinct paths, ``degenerate`` when those paths nearly coincide (within
    ``10 √(radius ℓ)``: a vanishing segment). Each side's multiplier is its path's
    certificate. The answer is as complete as the search (``docs/spatial_search.md``):
    a word the search misses is missed here. Cost: ``samples + 1`` searches (one more at
    the start for a system with relaxed pairs, the airplane), about 50 ms each for the
    Dubins car written in 3-D and 2 s for the airplane: about 0.5 s and 20 s with the
    default 8 probes.

    Parameters
    ----------
    system : System
        A planar or a spatial system. Planar: Dubins and Reeds–Shepp cars (up to frame,
        radius and speed) use the closed forms and a ring of ``samples`` probes; other
        systems a small synthesis map by continuation (9 × 9 nodes, half-width ``radius``,
        default ``1e-3 (1 + |p|)``) around the point, whose labels come from the certified
        search and continuation. Spatial: see above.
    pose : array_like, shape (3,); or (4, 4) or an ``(R, p)`` pair (3-D)
        The start.
    goal : array_like, optional
        Default: the origin ``(0, 0, 0)`` (planar) or the identity (3-D).
    radius : float, optional
        Probe radius; default ``1e-6 (1 + |p|)`` times the turning radius (planar closed
        forms) or ``1e-4 (ℓ + |p|)`` (3-D; ``ℓ`` the length unit
        :func:`ksynth.spatial_search.length_unit`, the turning radius of a car).
    samples : int, optional
        Points on the probe circle: default 64 (planar closed forms) or 8 (3-D).
    plane : {"xz", "xy", "yz"}
        3-D only: the goal-frame axes spanning the slice (as
        :func:`ksynth.synthesis.spatial_synthesis`), through the start. A planar set
        written in 3-D moves in ``"xy"``.
    free_orientation : bool
        3-D only: reach the goal position with any orientation.
    **options
        3-D only: options of the spatial search (:data:`ksynth.spatial_search.DEFAULTS`).

    Returns
    -------
    Classification

    Raises
    ------
    UnreachableGoalError, NoMinimizerError
        (systems without a closed form) If no shortest path reaches the goal from ``pose``:
        unreachable, or an infimum that no path attains (chattering).
    SearchFailedError
        (3-D) If the spatial search finds no path from the start or a probe.
    DomainError
        On a bad ``plane``, ``samples`` or ``radius``, or (planar) 3-D-only arguments.

    Examples
    --------
    >>> from ksynth import classify, systems
    >>> r = classify(systems.dubins(), (1.0, 1.0, 0.0))
    >>> r.where, sorted(r.label)
    ('region', ['LSL', 'RSR'])
    >>> round(r.lengths["LSR"], 10), round(r.sides[0].length, 10)
    (12.6002050008, 7.6973988696)
    """
    if not isinstance(system, System):
        raise ControlSetError(f"system must be a ksynth.System, got {system!r}")
    if system.dim == 3:
        return _classify_spatial(system, pose, goal, plane, radius, samples,
                                 free_orientation, options)  # fmt: skip
    if options or free_orientation:
        from ..errors import DomainError

        raise DomainError(
            "free_orientation and search options apply to spatial (3-D) systems only; got "
            + ", ".join(["free_orientation"] * bool(free_orientation) + sorted(options))
        )
    if samples is None:
        samples = 64
    q = _validate.finite(pose, "pose", (3,))
    g = _validate.finite((0.0, 0.0, 0.0) if goal is None else goal, "goal", (3,))
    if q.shape != (3,) or g.shape != (3,):
        raise _validate.ShapeError("pose and goal must each be one pose of shape (3,)")
    start = se2.relative(g, q)
    try:
        oracle = ClosedForm.for_system(system)
    except ControlSetError:
        return _classify_by_continuation(system, start, radius)
    r = float(radius) if radius is not None else 1e-6 * (1 + np.hypot(*start[:2])) * oracle.radius
    lens0 = oracle.lengths(start[None])[0]
    here = frozenset(np.array(oracle.words)[_curves.tied(lens0)].tolist())
    ang = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    ring = start[:2] + r * np.stack([np.cos(ang), np.sin(ang)], -1)
    ring_starts = np.c_[ring, np.full(samples, start[2])]
    lens = oracle.lengths(ring_starts)
    tm = _curves.tied(lens)
    labels = [frozenset(np.array(oracle.words)[m].tolist()) for m in tm]
    lengths = {w: float(v) for w, v in zip(oracle.words, lens0, strict=True)}
    distinct = sorted(set(labels), key=lambda lab: -labels.count(lab))
    if len(distinct) == 1:
        return Classification("region", here, None, (_side(oracle, start, here),), None,
                              lengths, start, r)  # fmt: skip
    a, b = distinct[0], distinct[1]
    ia = [i for i, lab in enumerate(labels) if lab == a]
    ib = [i for i, lab in enumerate(labels) if lab == b]
    pa, pb = ring_starts[ia].mean(axis=0), ring_starts[ib].mean(axis=0)
    side_a, side_b = _side(oracle, pa, a), _side(oracle, pb, b)
    best = lens.min(axis=1)
    # jump: the two sides' optimal lengths differ by far more than the ring can explain
    jump = abs(side_a.length - side_b.length) > max(_curves.JUMP_RTOL * (1 + best.min()), 1e3 * r)
    if jump:
        kind = "jump"
    else:
        la, lb = [oracle.words.index(w) for w in a], [oracle.words.index(w) for w in b]
        _, segs = oracle.lengths_segments(np.stack([pa, pb]))
        wa = min(la, key=lambda i: lens0[i])
        wb = min(lb, key=lambda i: lens0[i])
        same = bool(oracle.same_path(np.array([wa]), segs[:1, wa], np.array([wb]), segs[1:, wb])[0])
        kind = "degenerate" if same else "cut"
    # the curve separates the two arcs of the ring: normal from side b to side a
    d = pa[:2] - pb[:2]
    if kind == "cut":
        dk = side_a.k - side_b.k
        # k not unique (NaN) or equal on both sides: no normal from the multipliers
        if np.all(np.isfinite(dk)) and np.linalg.norm(dk) >= _curves.MIN_NORMAL:
            d = dk
    tangent = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    return Classification("curve", here, kind, (side_a, side_b), tangent, lengths, start, r)


def _classify_by_continuation(system: System, start: Array, radius: float | None) -> Classification:
    """Classify with a 9 × 9 synthesis map by continuation around ``start`` (goal frame)."""
    from .map import IncompleteSynthesisWarning, synthesis

    r = float(radius) if radius is not None else 1e-3 * (1 + float(np.hypot(*start[:2])))
    ext = (start[0] - r, start[0] + r, start[1] - r, start[1] + r)
    with warnings.catch_warnings():  # a start without a shortest path raises below
        warnings.simplefilter("ignore", IncompleteSynthesisWarning)
        m = synthesis(system, float(start[2]), extent=ext, resolution=9, trace=False)
    if m.status[4, 4] != 0:
        m.path(4, 4)  # raises UnreachableGoalError / NoMinimizerError / SearchFailedError
    labels = [m.label(j, i) for j in range(9) for i in range(9)]
    centre = m.label(4, 4)
    lengths: dict[str, float] = {w: np.inf for w in m.words}
    for w in centre:
        lengths[w] = float(m.length[4, 4])

    def side(j: int, i: int) -> Side:
        k = m.k[j, i]
        c = float(m.c[j, i])
        p = (m.x[i], m.y[j])
        lam3 = k[0] * p[1] - k[1] * p[0] + c
        lab = m.label(j, i)
        w = int(m.word[j, i])
        name = m.words[w] if w >= 0 else ""  # a node without a shortest path (status != ok)
        return Side(lab, name, float(m.length[j, i]), k, c,
                    -np.array([k[0], k[1], lam3]))  # fmt: skip

    if len(set(labels)) == 1:
        return Classification("region", centre, None, (side(4, 4),), None, lengths, start, r)
    counts = sorted(set(labels), key=lambda lab: -labels.count(lab))
    a, b = counts[0], counts[1]
    ja, ia = divmod(labels.index(a), 9)
    jb, ib = divmod(labels.index(b), 9)
    near = min(
        [c for c in m.curves if set(c.sides) == {a, b}] or list(m.curves),
        key=lambda c: float(np.min(np.linalg.norm(c.points - start[:2], axis=1))),
        default=None,
    )
    kind = near.kind if near is not None else None
    tangent = None
    if near is not None and len(near.tangents):
        tangent = near.tangents[int(np.argmin(np.linalg.norm(near.points - start[:2], axis=1)))]
    return Classification("curve", centre, kind, (side(ja, ia), side(jb, ib)), tangent,
                          lengths, start, r)  # fmt: skip


#: 3-D words tie when ``L_w <= L* + SPATIAL_TIE_TOL (1 + L*)`` (the spatial search solves
#: each word by Newton to a residual of ``1e-9``: looser than the closed forms' ``1e-9``).
SPATIAL_TIE_TOL = 1e-8


def _longer(Lv: float, L: float) -> bool:
    """Whether a word of length ``Lv`` is longer than ``L`` by more than the tie tolerance."""
    return Lv > L + SPATIAL_TIE_TOL * (1.0 + L)


def _spatial_candidates(
    query: SpatialQuery, start: Array
) -> list[tuple[float, tuple[str, ...], Array]]:
    """The spatial search's kept candidates from ``start`` (goal frame, goal the identity)
    with ``query``'s system and options: ``(length, control names, durations)``, shortest
    first (the keep list of :func:`ksynth.spatial_search.shortest_path_3d`, before its
    relaxed check)."""
    from ..errors import SearchFailedError
    from ..spatial_search import drop_short_segments, shortest_path_3d

    system, free, opts = query.system, query.free, query.options
    if query.family is not None:  # exact families
        p = shortest_path_3d(system, start, np.eye(4), free_orientation=free, **opts)
        return [(p.length, p.names, np.asarray(p.durations, float))]
    found = query.search(start)
    nmax, R0, p0 = found.max_segments, found.R0, found.p0
    lens, ns, words, durs, mus = found.lens, found.ns, found.words, found.durs, found.mus
    out = []
    viol = np.zeros(3)
    for c in range(len(lens)):
        if not np.isfinite(lens[c]):
            continue
        word = (words[c].copy(), int(ns[c]), durs[c].copy(), mus[c].copy())
        # drop short segments (up to 5 % of the length) wherever the shorter word, solved
        # again from these durations, ties and passes the maximum condition (as
        # spatial_synthesis does): one path, one word
        w, n, t, _, L = drop_short_segments(found.arrays, R0, p0, free, word, float(lens[c]),
                                            _longer, viol, follow=True)  # fmt: skip
        names = tuple(system.controls[int(w[j])].name for j in range(n))
        out.append((L, names, np.array(t[:n], float)))
    if not out:
        raise SearchFailedError(f"no word of up to {nmax} segments of {system.name!r} reaches "
                                "the goal from this start")  # fmt: skip
    return sorted(out, key=lambda x: x[0])


def _clean_word(system: System, names: tuple[str, ...], durs: Array, floor: float) -> str:
    """The word without segments of at most ``floor`` (slivers), equal neighbours merged."""
    from ..path import format_word

    kept: list[str] = []
    for n, t in zip(names, durs, strict=True):
        if t > floor and (not kept or kept[-1] != n):
            kept.append(n)
    return format_word(system, kept)


def _tie_class(
    system: System, tied: list[tuple[float, tuple[str, ...], Array]], floor: float
) -> frozenset[str]:
    """The words of tied candidates, less those that are another tied word with short
    segments inserted (at most 5 % of the length each, as
    :func:`ksynth.synthesis.spatial_synthesis` drops them).

    A planar set written in 3-D has such families: along a Dubins ``S`` (a singular arc,
    ``H_L = H_R = H_S``) a short turn costs nothing to first order, so ``LSRL`` ties with
    ``LSL`` to ``1e-8``; they are one path, labelled by its shortest word.
    """
    import itertools

    words = {_clean_word(system, c[1], c[2], floor) for c in tied}
    redundant = set()
    for L, names, durs in tied:
        w = _clean_word(system, names, durs, floor)
        short = [i for i, t in enumerate(durs) if t <= 0.05 * L]
        for k in range(1, min(len(short), 4) + 1):
            for drop in itertools.combinations(short, k):
                keep = [i for i in range(len(names)) if i not in drop]
                v = _clean_word(system, tuple(names[i] for i in keep), durs[keep], floor)
                if v != w and v in words:
                    redundant.add(w)
                    break
            if w in redundant:
                break
    return frozenset(words - redundant)


def _spatial_side(
    system: System,
    start: Array,
    label: frozenset[str],
    cands: list[tuple[float, tuple[str, ...], Array]],
    floor: float,
    free: bool = False,
) -> tuple[Side, Any]:
    """The side's evidence at ``start``: its shortest candidate whose word is in ``label``,
    certified; multiplier components the Lagrange family leaves free are NaN.

    With a free orientation the goal (the identity) only fixes a point: transversality
    gives ``J = g × k = 0`` and ``H_u = k · (linear part of the spatial twist)``, so ``k``
    solves the active segments' rows ``ξ_lin · k = 1`` (least squares; NaN where the rows
    leave it free, all NaN if the residual exceeds ``1e-6``) and ``c = 0``; the full-pose
    certificate does not apply.
    """
    from ..path import Path
    from ..pmp import spatial_twist

    mine = [c for c in cands if _clean_word(system, c[1], c[2], floor) in label]
    low = mine[0][0] + SPATIAL_TIE_TOL * (1.0 + mine[0][0])
    # among the tied ones the first word in alphabetical order (Dubins: LSL before RSR)
    L, names, durs = min(
        (c for c in mine if c[0] <= low), key=lambda c: _clean_word(system, c[1], c[2], floor)
    )
    path = Path(system, start, [(system[n], float(t)) for n, t in zip(names, durs, strict=True)])
    mu = np.full(6, np.nan)
    if free:
        poses = path.poses()[:-1]
        rows = np.array([spatial_twist(c, q)[0, :3] for (c, t), q in
                         zip(path.segments, poses, strict=True) if t > floor])  # fmt: skip
        k, *_ = np.linalg.lstsq(rows, np.ones(len(rows)), rcond=None)
        if np.abs(rows @ k - 1.0).max() <= 1e-6:
            _, sv, vt = np.linalg.svd(rows)
            rank = int(np.sum(sv > 1e-9 * float(sv[0])))
            mu[:3] = k
            if rank < 3:
                mu[:3][np.abs(vt[rank:]).max(axis=0) > 1e-9] = np.nan
            mu[3:] = 0.0
        word = _clean_word(system, names, durs, floor)
        return Side(label, word, L, mu[:3].copy(), mu[3:].copy(), -mu), path
    cert = path.certificate(1e-8)
    if cert.ok:
        mu = np.concatenate([np.asarray(cert.k, float), np.asarray(cert.c, float)])
        if cert.family.dim:
            free_ = np.abs(cert.family.basis).max(axis=0) > 1e-9
            mu[free_] = np.nan
    word = _clean_word(system, names, durs, floor)
    return Side(label, word, L, mu[:3].copy(), mu[3:].copy(), -mu), path


def _classify_spatial(
    system: System,
    pose: ArrayLike,
    goal: ArrayLike | None,
    plane: str,
    radius: float | None,
    samples: int | None,
    free_orientation: bool,
    options: dict[str, Any],
) -> Classification:
    """:func:`classify` for a spatial system: probes on a circle in ``plane``."""
    from ..errors import DomainError
    from ..spatial_search import length_unit, relaxed_pairs, shortest_path_3d, spatial_query
    from .spatial import PLANES

    query = spatial_query(system, pose, np.eye(4) if goal is None else goal,
                          free_orientation=free_orientation, options=options,
                          names=("pose", "goal"))  # fmt: skip
    if plane not in PLANES:
        raise DomainError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    n = 8 if samples is None else samples
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 3:
        raise DomainError(f"samples must be an integer >= 3, got {samples!r}")
    free = query.free
    start: Array = np.asarray(query.rel, dtype=np.float64)
    ell = length_unit(system)
    if radius is None:
        r = 1e-4 * (1.0 + float(np.linalg.norm(start[:3, 3])) / ell) * ell
    else:
        r = float(_validate.positive(radius, "radius"))
    floor = 1e-6 * ell
    a, b = PLANES[plane]
    ea, eb = np.eye(3)[a], np.eye(3)[b]
    if relaxed_pairs(system):  # the relaxed check of the search: raises where it chatters
        shortest_path_3d(system, start, np.eye(4), free_orientation=free, **options)

    def at(p: Array) -> tuple[frozenset[str], list[tuple[float, tuple[str, ...], Array]]]:
        st = start.copy()
        st[:3, 3] = p
        cands = _spatial_candidates(query, st)
        best = cands[0][0]
        tied = [c for c in cands if c[0] <= best + SPATIAL_TIE_TOL * (1.0 + best)]
        return _tie_class(system, tied, floor), cands

    p0 = start[:3, 3].copy()
    here, cands0 = at(p0)
    lengths: dict[str, float] = {}
    for L, names, durs in cands0:
        w = _clean_word(system, names, durs, floor)
        lengths[w] = min(lengths.get(w, np.inf), L)
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = p0 + r * (np.cos(ang)[:, None] * ea + np.sin(ang)[:, None] * eb)
    probes = [at(p) for p in ring]
    labels = [lab for lab, _ in probes]
    distinct = sorted(set(labels), key=lambda lab: (-labels.count(lab), sorted(lab)))

    def pose_at(p: Array) -> Array:
        st = start.copy()
        st[:3, 3] = p
        return st

    if len(distinct) == 1:
        side, _ = _spatial_side(system, start, here, cands0, floor, free)
        return Classification("region", here, None, (side,), None, lengths, start, r)
    la, lb = distinct[0], distinct[1]
    ia = [i for i, lab in enumerate(labels) if lab == la]
    ib = [i for i, lab in enumerate(labels) if lab == lb]

    def middle(idx: list[int]) -> int:
        """The probe nearest the circular mean of the side's probe angles."""
        m = np.angle(np.exp(1j * ang[idx]).sum())
        return min(idx, key=lambda i: abs(np.angle(np.exp(1j * (ang[i] - m)))))

    ja, jb = middle(ia), middle(ib)
    side_a, _ = _spatial_side(system, pose_at(ring[ja]), la, probes[ja][1], floor, free)
    side_b, _ = _spatial_side(system, pose_at(ring[jb]), lb, probes[jb][1], floor, free)
    best = min(c[0] for _, cs in probes for c in cs[:1])
    if abs(side_a.length - side_b.length) > max(_curves.JUMP_RTOL * (1 + best), 1e3 * r):
        kind = "jump"
    elif (here & la) and (here & lb):
        kind = "cut"  # both sides' words tie at the point itself
    else:
        # across the curve between neighbouring probes: the same path (a segment that
        # vanishes: length and path vary like the square root of the distance) or two
        # distinct paths of equal length
        pairs = [(i, (i + 1) % n) for i in range(n)]
        i0, i1 = next(((i, j) for i, j in pairs if {labels[i], labels[j]} == {la, lb}),
                      (ja, jb))  # fmt: skip
        ka, kb = (i0, i1) if labels[i0] == la else (i1, i0)
        _, pa = _spatial_side(system, pose_at(ring[ka]), la, probes[ka][1], floor)
        _, pb = _spatial_side(system, pose_at(ring[kb]), lb, probes[kb][1], floor)
        s = np.linspace(0.0, 1.0, 65)
        xa = pa.pose_at(s * pa.length)
        xb = pb.pose_at(s * pb.length)
        diff = float(np.abs(xa[..., :3, :] - xb[..., :3, :]).max())
        kind = "degenerate" if diff <= 10.0 * np.sqrt(r * ell) else "cut"
    d = (ring[ja] - ring[jb])[[a, b]]
    if kind == "cut":
        dk = (side_a.k - side_b.k)[[a, b]]
        if np.all(np.isfinite(dk)) and np.linalg.norm(dk) >= _curves.MIN_NORMAL:
            d = dk
    t2 = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    tangent = t2[0] * ea + t2[1] * eb
    return Classification("curve", here, kind, (side_a, side_b), tangent, lengths, start, r)
