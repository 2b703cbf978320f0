"""Chaining located crossings into ordered curves through shared grid squares, with tangents."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .crossings import Crossings
from .cut_tracing import unit_perp

Array = NDArray[np.float64]

__all__ = ["chains", "curve_tangents", "polyline_tangents"]


def chains(cr: Crossings) -> list[NDArray[np.intp]]:
    """Group crossings of one (kind, sides) into ordered chains through shared grid squares."""
    groups: dict[tuple[int, int, int], list[int]] = {}  # (kind, side bits, side bits)
    for i in range(len(cr.points)):
        if cr.kind[i] < 0:
            continue
        a, b = sorted((int(cr.side_a[i]), int(cr.side_b[i])))
        groups.setdefault((int(cr.kind[i]), a, b), []).append(i)
    out: list[NDArray[np.intp]] = []
    for members in groups.values():
        by_square: dict[int, list[int]] = {}
        for i in members:
            for s in cr.squares[i]:
                if s >= 0:
                    by_square.setdefault(int(s), []).append(i)
        nbr: dict[int, list[int]] = {i: [] for i in members}
        for ids in by_square.values():
            if len(ids) == 2:
                u, v = ids
                nbr[u].append(v)
                nbr[v].append(u)
            elif len(ids) > 2:  # saddle or triple point: link nearest pairs
                pts = cr.points[ids]
                d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
                np.fill_diagonal(d, np.inf)
                used: set[int] = set()
                for flat in np.argsort(d, axis=None):
                    r, c = divmod(int(flat), len(ids))
                    if r in used or c in used or r >= c:
                        continue
                    used |= {r, c}
                    nbr[ids[r]].append(ids[c])
                    nbr[ids[c]].append(ids[r])
        seen: set[int] = set()
        # start chains at ends (degree 1) first, then close loops
        order = sorted(members, key=lambda i: len(nbr[i]))
        for s in order:
            if s in seen:
                continue
            chain = [s]
            seen.add(s)
            cur = s
            while True:
                nxt = [v for v in nbr[cur] if v not in seen]
                if not nxt:
                    break
                cur = nxt[0]
                chain.append(cur)
                seen.add(cur)
            out.append(np.array(chain, dtype=np.intp))
    return out


def curve_tangents(
    kind: str, points: Array, normals: Array | None = None
) -> tuple[Array, NDArray[np.bool_]]:
    """Unit tangents ``(N, 2)`` of a curve's points and which are defined ``(N,)``.

    A cut curve's tangent is perpendicular to its normal ``normals (N, 2)`` (``k_a - k_b``,
    see :func:`robust_cut_normal`), oriented along the polyline; where the normal is NaN,
    and for the other kinds, central differences of the points. Rows defined by neither are
    ``(0, 0)`` with False: never NaN.
    """
    ref = polyline_tangents(points)
    if kind == "cut" and normals is not None:
        tang = unit_perp(normals)
        flip = np.einsum("ij,ij->i", tang, np.nan_to_num(ref)) < 0
        tang[flip] *= -1
        fill = ~np.all(np.isfinite(tang), axis=1)
        tang[fill] = ref[fill]
    else:
        tang = ref
    known = np.all(np.isfinite(tang), axis=1)
    return np.where(known[:, None], tang, 0.0), known


def polyline_tangents(points: Array) -> Array:
    """Unit tangents of a polyline by central differences (one-sided at the ends).

    Repeated points (two crossings located at one node) are skipped: each point's
    difference is taken between its nearest *distinct* neighbours. NaN where the polyline
    has no two distinct points.
    """
    p = np.asarray(points, dtype=float)
    n = len(p)
    out = np.full((n, 2), np.nan)
    if n < 2:
        return out
    step = np.any(p[1:] != p[:-1], axis=1)  # a move between i and i + 1
    # index of the next / previous point different from p[i]
    nxt = np.full(n, -1, dtype=np.intp)
    prv = np.full(n, -1, dtype=np.intp)
    last = -1
    for i in range(n - 2, -1, -1):
        if step[i]:
            last = i + 1
        nxt[i] = last
    last = -1
    for i in range(1, n):
        if step[i - 1]:
            last = i - 1
        prv[i] = last
    hi = np.where(nxt >= 0, nxt, np.arange(n))
    lo = np.where(prv >= 0, prv, np.arange(n))
    d = p[hi] - p[lo]
    nrm = np.linalg.norm(d, axis=1)
    ok = nrm > 0
    out[ok] = d[ok] / nrm[ok, None]
    return out
