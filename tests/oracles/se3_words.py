"""Feasible paths of a spatial body over fixed words: upper bounds for the spatial search.

A test oracle written with numpy and scipy only; nothing here calls ksynth. A body is a
``(m, 6)`` array of constant body twists ``(v, ω)`` (linear part first); a segment of
duration ``t`` moves the pose ``q`` to ``q · exp(t ξ̂)``, computed in closed form
(Rodrigues' formula for the rotation, the screw formula for the translation) by
:func:`exp_twist` and, independently, by :func:`scipy.linalg.expm` of the 4×4 twist
matrix in :func:`end_expm` (used to check every path this module reports).

For a word ``u_1 ⋯ u_n`` the end pose as a function of the durations is a product of
exponentials. :func:`reach` solves ``end(t) = goal`` (the full pose, or the position only)
by Levenberg–Marquardt on the 12 (or 3) entries of the pose error, vectorised over many
words and starting durations at once, with the exact derivative of the end pose in each
duration (the segment's spatial twist at the pose where it starts: ``dE/dt_i = ξ̂_i^s E``).
:func:`slide` then shortens each reached path along the word's family of solutions
(where the word has more durations than equations) by projected-gradient steps on
``Σ t`` followed by Levenberg–Marquardt corrections back onto the goal.
:func:`shortest` runs both over a list of words and returns every path whose
independently computed end (``expm``) reaches the goal to ``tol``: each is a feasible
path, so its length is an **upper bound** on the optimum (never a lower bound).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.linalg import expm

Word = tuple[int, ...]


def hat(w: np.ndarray) -> np.ndarray:
    """The skew matrix of ``w`` (shape (..., 3) -> (..., 3, 3))."""
    w = np.asarray(w, float)
    z = np.zeros(w.shape[:-1])
    return np.stack(
        [
            np.stack([z, -w[..., 2], w[..., 1]], -1),
            np.stack([w[..., 2], z, -w[..., 0]], -1),
            np.stack([-w[..., 1], w[..., 0], z], -1),
        ],
        -2,
    )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def exp_twist(twist: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``exp(t ξ̂)`` for body twists ``twist`` (..., 6) and durations ``t`` (...):
    rotation (..., 3, 3) and translation (..., 3), in closed form."""
    twist = np.asarray(twist, float)
    t = np.asarray(t, float)
    v, w = twist[..., :3], twist[..., 3:]
    r = np.linalg.norm(w, axis=-1)
    rot = r > 0
    rs = np.where(rot, r, 1.0)
    a = w / rs[..., None]  # unit axis (0 for a translation)
    th = r * t
    s, c = np.sin(th), np.cos(th)
    A = hat(a)
    AA = A @ A
    eye = np.broadcast_to(np.eye(3), A.shape)
    R = eye + s[..., None, None] * A + (1 - c)[..., None, None] * AA
    # translation: ∫_0^t R(s) v ds = (t I + (1 - c)/r A + (t - s/r) A²) v
    coef1 = np.where(rot, (1 - c) / rs, 0.0)
    coef2 = np.where(rot, t - s / rs, 0.0)
    p = (
        t[..., None] * v
        + coef1[..., None] * _cross(a, v)
        + coef2[..., None] * _cross(a, _cross(a, v))
    )
    return R, p


def twist_matrix(twist: np.ndarray) -> np.ndarray:
    m = np.zeros((4, 4))
    m[:3, :3] = hat(np.asarray(twist[3:], float))
    m[:3, 3] = twist[:3]
    return m


def end_expm(start: np.ndarray, twists: Sequence[np.ndarray], t: Sequence[float]) -> np.ndarray:
    """The end pose of a path, segment by segment with :func:`scipy.linalg.expm`."""
    q = np.array(start, float)
    for tw, d in zip(twists, t, strict=True):
        q = q @ expm(float(d) * twist_matrix(np.asarray(tw, float)))
    return q


def end_closed(start: np.ndarray, twists: Sequence[np.ndarray], t: Sequence[float]) -> np.ndarray:
    """The end pose of a path with :func:`exp_twist` (closed form)."""
    q = np.array(start, float)
    for tw, d in zip(twists, t, strict=True):
        R, p = exp_twist(np.asarray(tw, float), np.asarray(float(d)))
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = R, p
        q = q @ m
    return q


def periods(tw: np.ndarray) -> np.ndarray:
    """``2π / |ω|`` for pure rotations (``v · ω = 0``: a whole turn is the identity), inf
    otherwise."""
    r = np.linalg.norm(tw[:, 3:], axis=1)
    pure = (r > 0) & (np.abs(np.einsum("ij,ij->i", tw[:, :3], tw[:, 3:])) < 1e-14 * (1 + r))
    return np.where(pure, 2 * math.pi / np.where(r > 0, r, 1.0), np.inf)


def chain(tws: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """End poses from the identity of ``K`` paths (twists (K, n, 6), durations (K, n)):
    ``R`` (K, 3, 3), ``p`` (K, 3), and each segment's spatial twist at the pose where it
    starts, ``vs`` and ``ws`` (K, n, 3)."""
    K, n = t.shape
    R = np.broadcast_to(np.eye(3), (K, 3, 3)).copy()
    p = np.zeros((K, 3))
    vs = np.zeros((K, n, 3))
    ws = np.zeros((K, n, 3))
    Q, b = exp_twist(tws, t)  # (K, n, 3, 3), (K, n, 3)
    for i in range(n):
        w = np.einsum("kab,kb->ka", R, tws[:, i, 3:])
        ws[:, i] = w
        vs[:, i] = np.einsum("kab,kb->ka", R, tws[:, i, :3]) + _cross(p, w)
        p = p + np.einsum("kab,kb->ka", R, b[:, i])
        R = R @ Q[:, i]
    return R, p, vs, ws


def _residual(
    tws: np.ndarray, t: np.ndarray, gR: np.ndarray, gp: np.ndarray, free: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Pose error (K, 12) or position error (K, 3) and its Jacobian (K, ., n)."""
    R, p, vs, ws = chain(tws, t)
    dp = vs + _cross(ws, p[:, None, :])  # velocity of the end point (K, n, 3)
    ep = p - gp
    if free:
        return ep, np.transpose(dp, (0, 2, 1))
    dR = hat(ws) @ R[:, None]  # (K, n, 3, 3)
    e = np.concatenate([ep, (R - gR).reshape(len(t), 9)], axis=1)
    Jm = np.concatenate([dp, dR.reshape(len(t), -1, 9)], axis=2)
    return e, np.transpose(Jm, (0, 2, 1))


def _tangent(tws: np.ndarray, t: np.ndarray, free: bool) -> np.ndarray:
    """The constraint Jacobian (K, 6 or 3, n) whose null space is the family's tangent."""
    _, p, vs, ws = chain(tws, t)
    dp = vs + _cross(ws, p[:, None, :])
    J = dp if free else np.concatenate([dp, ws], axis=2)
    return np.transpose(J, (0, 2, 1))


def _wrap(t: np.ndarray, per: np.ndarray) -> np.ndarray:
    t = np.maximum(t, 0.0)
    fin = np.isfinite(per)
    return np.where(fin, np.mod(t, np.where(fin, per, 1.0)), t)


def _lm(
    tws: np.ndarray,
    t: np.ndarray,
    per: np.ndarray,
    gR: np.ndarray,
    gp: np.ndarray,
    free: bool,
    iters: int,
    lam0: float = 1e-3,
) -> tuple[np.ndarray, np.ndarray]:
    """Batched Levenberg–Marquardt on the pose error; returns durations and |error|.
    Rows stop once converged (|e|² < 1e-28) or stalled (damping above 1e10); rows still
    above 1e-2 after 30 iterations are given up."""
    K, n = t.shape
    t = t.copy()
    e, J = _residual(tws, t, gR, gp, free)
    f = np.einsum("ki,ki->k", e, e)
    lam = np.full(K, lam0)
    eye = np.eye(n)
    live = np.flatnonzero(f > 1e-28)
    for it in range(iters):
        if it == 30:
            live = live[f[live] < 1e-4]
        if not len(live):
            break
        Jl, el = J[live], e[live]
        JtJ = np.transpose(Jl, (0, 2, 1)) @ Jl
        g = np.einsum("kin,ki->kn", Jl, el)
        D = np.einsum("knn->kn", JtJ) + 1e-12
        A = JtJ + lam[live, None, None] * D[:, :, None] * eye
        step = -np.linalg.solve(A, g[..., None])[..., 0]
        tn = _wrap(t[live] + step, per[live])
        en, Jn = _residual(tws[live], tn, gR, gp, free)
        fn = np.einsum("ki,ki->k", en, en)
        ok = fn < f[live]
        acc = live[ok]
        t[acc], e[acc], J[acc], f[acc] = tn[ok], en[ok], Jn[ok], fn[ok]
        lam[live] = np.where(ok, np.maximum(lam[live] / 3, 1e-12), lam[live] * 4)
        live = live[(f[live] > 1e-28) & (lam[live] < 1e10)]
    return t, np.sqrt(f)


def reach(
    twists: np.ndarray,
    words: Sequence[Word],
    t0: np.ndarray,
    goal: np.ndarray,
    free: bool,
    iters: int = 80,
) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg–Marquardt from durations ``t0`` (K, n) for words ``words`` (K of length n),
    from the identity to ``goal`` (4×4); returns durations and the error norm."""
    idx = np.asarray(words, int)
    tws = twists[idx]
    per = periods(twists)[idx]
    return _lm(tws, _wrap(t0, per), per, goal[:3, :3], goal[:3, 3], free, iters)


def slide(
    twists: np.ndarray,
    words: Sequence[Word],
    t: np.ndarray,
    goal: np.ndarray,
    free: bool,
    rounds: int = 40,
    tol: float = 1e-11,
) -> np.ndarray:
    """Shorten reached paths along their word's family of solutions: a step of the
    projected gradient of ``Σ t`` (trust radius ``h`` per row, halved on failure), then
    Levenberg–Marquardt back onto the goal; a row keeps a step only if the corrected path
    reaches the goal to ``tol`` and is shorter. Rows with no free direction are unchanged."""
    idx = np.asarray(words, int)
    tws = twists[idx]
    per = periods(twists)[idx]
    gR, gp = goal[:3, :3], goal[:3, 3]
    K, n = t.shape
    t = t.copy()
    if n <= (3 if free else 6):
        return t
    h = np.full(K, 0.3)
    L = t.sum(axis=1)
    live = np.arange(K)
    for _ in range(rounds):
        if not len(live):
            break
        J = _tangent(tws[live], t[live], free)
        # the all-ones vector (the gradient of Σ t) projected on the null space of J
        JJt = J @ np.transpose(J, (0, 2, 1)) + 1e-14 * np.eye(J.shape[1])
        y = np.linalg.solve(JJt, J.sum(axis=2)[..., None])
        g = 1.0 - (np.transpose(J, (0, 2, 1)) @ y)[..., 0]
        gn = np.linalg.norm(g, axis=1)
        keep = gn > 1e-9
        live, g, gn = live[keep], g[keep], gn[keep]
        step = -g * (h[live] / gn)[:, None]
        tn = np.maximum(t[live] + step, 0.0)
        tn, err = _lm(tws[live], tn, per[live], gR, gp, free, 8, 1e-6)
        Ln = tn.sum(axis=1)
        ok = (err < tol) & (Ln < L[live] - 1e-13)
        acc = live[ok]
        t[acc], L[acc] = tn[ok], Ln[ok]
        h[live] = np.where(ok, np.minimum(h[live] * 1.5, 1.0), h[live] / 2)
        live = live[h[live] >= 1e-6]
    return t


def words_up_to(m: int, n_max: int, n_min: int = 1) -> list[Word]:
    """Every word of ``n_min``..``n_max`` segments over ``m`` controls, no control twice in
    a row."""
    out: list[Word] = []
    for n in range(n_min, n_max + 1):
        out += [
            w
            for w in itertools.product(range(m), repeat=n)
            if all(a != b for a, b in itertools.pairwise(w))
        ]
    return out


def random_words(rng: np.random.Generator, m: int, n: int, count: int) -> list[Word]:
    out: list[Word] = []
    while len(out) < count:
        w = [int(rng.integers(m))]
        while len(w) < n:
            c = int(rng.integers(m))
            if c != w[-1]:
                w.append(c)
        out.append(tuple(w))
    return out


def shortest(
    twists: np.ndarray,
    start: np.ndarray,
    goal: np.ndarray,
    words: Iterable[Word],
    starts: int,
    rng: np.random.Generator,
    free: bool = False,
    tol: float = 1e-9,
    hi: float = 2 * math.pi,
    seeds: Sequence[tuple[Word, Sequence[float]]] = (),
    keep: int = 4,
) -> list[tuple[float, Word, np.ndarray]]:
    """Feasible paths from ``start`` to ``goal`` (position only where ``free``) over
    ``words``, each from ``starts`` random durations (uniform in ``[0, hi]``, a rotation's
    capped at its period), plus the given ``seeds`` (word, durations); reached paths are
    slid shorter. Returns the ``keep`` shortest as ``(length, word, durations)``, shortest
    first, each checked with ``expm`` to reach the goal to ``tol`` (max entry of the 4×4
    difference, or of the position). Empty if none reaches."""
    twists = np.asarray(twists, float)
    rel = np.linalg.solve(start, goal)  # left-invariance: from the identity to start⁻¹ goal
    per = periods(twists)
    by_n: dict[int, tuple[list[Word], list[np.ndarray]]] = {}
    for w in words:
        cap = np.minimum(per[list(w)], hi)
        for _ in range(starts):
            by_n.setdefault(len(w), ([], []))
            by_n[len(w)][0].append(tuple(w))
            by_n[len(w)][1].append(rng.uniform(0.0, 1.0, len(w)) * cap)
    for w, t in seeds:
        by_n.setdefault(len(w), ([], []))
        by_n[len(w)][0].append(tuple(w))
        by_n[len(w)][1].append(np.asarray(t, float))
    found: list[tuple[float, Word, np.ndarray]] = []
    for ws, ts in by_n.values():
        t0 = np.array(ts)
        for lo in range(0, len(ws), 4096):
            wb, tb = ws[lo : lo + 4096], t0[lo : lo + 4096]
            t, err = reach(twists, wb, tb, rel, free)
            good = err < 1e-10
            if not good.any():
                continue
            # slide the two shortest reached paths of each word
            order = np.flatnonzero(good)[np.argsort(t[good].sum(axis=1))]
            seen: dict[Word, int] = {}
            pick = []
            for k in order:
                if seen.get(wb[k], 0) < 2:
                    seen[wb[k]] = seen.get(wb[k], 0) + 1
                    pick.append(k)
            wg = [wb[k] for k in pick]
            tg = slide(twists, wg, t[pick], rel, free)
            for w, d in zip(wg, tg, strict=True):
                found.append((float(d.sum()), w, d))
    found.sort(key=lambda x: x[0])
    out: list[tuple[float, Word, np.ndarray]] = []
    for L, w, d in found:
        end = end_expm(start, [twists[u] for u in w], d)
        miss = np.abs(end[:3, 3] - goal[:3, 3]).max() if free else np.abs(end - goal).max()
        if miss < tol and all(abs(L - o[0]) > 1e-12 * (1 + L) or o[1] != w for o in out):
            out.append((L, w, d))
            if len(out) >= keep:
                break
    return out
