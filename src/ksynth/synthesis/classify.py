"""Where a start lies in the synthesis: inside a region, or on a switching curve, with evidence."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _validate
from ..controls import System
from ..errors import ControlSetError
from ..geometry import se2
from . import curves as _curves
from .oracle import ClosedForm, multipliers

Array = NDArray[np.float64]

__all__ = ["Classification", "Side", "classify"]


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
    k : ndarray, shape (2,)
    c : float
        PMP multipliers of the representative path (NaN if not unique).
    value_gradient : ndarray, shape (3,)
        ``-λ(0) = -(k1, k2, k × p + c)``: the gradient of the optimal time with respect to
        the start (references §2.9), in the goal frame.
    """

    label: frozenset[str]
    word: str
    length: float
    k: Array = field(repr=False)
    c: float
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
    tangent : ndarray, shape (2,) or None
        The curve's unit tangent on the slice: ``⊥ (k_a - k_b)`` for a cut curve,
        perpendicular to the line between the two sides' probe points otherwise.
    lengths : dict of str to float
        Every word's length at the point (inf where infeasible): the competing evidence.
    start : ndarray, shape (3,)
        The start expressed in the goal frame (goal at the origin with heading 0).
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
    goal: ArrayLike = (0.0, 0.0, 0.0),
    *,
    radius: float | None = None,
    samples: int = 64,
) -> Classification:
    """Classify a start on its orientation slice: inside which region, or on which curve.

    The query ``pose → goal`` is moved to the goal frame by left-invariance (references
    §1.1), so the slice is the usual one (goal at the origin with heading 0, the start's
    heading fixed). The point is inside a region when every start on a small circle
    around it (radius ``radius``, in the slice) has the same tie class; otherwise it lies on
    a curve, typed as in :mod:`ksynth.synthesis.curves`.

    Parameters
    ----------
    system : System
        A planar system. Dubins and Reeds–Shepp cars (up to frame, radius and speed) use
        the closed forms and a ring of ``samples`` probes; other systems a small synthesis
        map by continuation (9 × 9 nodes, half-width ``radius``, default ``1e-3 (1 + |p|)``)
        around the point, whose labels come from the certified search and continuation.
    pose : array_like, shape (3,)
        The start.
    goal : array_like, shape (3,)
    radius : float, optional
        Probe radius; default ``1e-6 (1 + |p|)`` times the turning radius.
    samples : int
        Points on the probe circle.

    Returns
    -------
    Classification

    Raises
    ------
    UnreachableGoalError, NoMinimizerError
        (systems without a closed form) If no shortest path reaches the goal from ``pose``:
        unreachable, or an infimum that no path attains (chattering).

    Examples
    --------
    >>> from ksynth import classify, systems
    >>> r = classify(systems.dubins(), (1.0, 1.0, 0.0))
    >>> r.where, sorted(r.label)
    ('region', ['LSL', 'RSR'])
    >>> round(r.lengths["LSR"], 10), round(r.sides[0].length, 10)
    (12.6002050008, 7.6973988696)
    """
    q = _validate.finite(pose, "pose", (3,))
    g = _validate.finite(goal, "goal", (3,))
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
