"""A brute-force shortest path over words, independent of the PMP search (test oracle).

For every word of at most ``n_max`` segments (no control twice in a row) it solves
``end(t) = goal`` for the durations ``t >= 0`` by multistart Gauss–Newton from a grid of
starts (vectorised over the starts, finite-difference Jacobians), polishes the best roots
with :func:`scipy.optimize.least_squares` (bounds ``t >= 0``), and returns the shortest
total time found. With ``n_max = 3`` the endpoint system of a 3-segment word is square, so
its solutions are isolated and the grid finds them; longer optima are out of its reach
(the result is then only an upper bound). Kinematics only: no multiplier, no maximum
condition, nothing shared with :mod:`ksynth.solve`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.optimize import least_squares

TWO_PI = 2.0 * math.pi


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % TWO_PI - math.pi


def _end(tw: np.ndarray, word: tuple[int, ...], t: np.ndarray) -> np.ndarray:
    """End poses from the identity for durations ``t`` of shape (K, n); returns (K, 3)."""
    K = t.shape[0]
    x = np.zeros(K)
    y = np.zeros(K)
    th = np.zeros(K)
    for q, u in enumerate(word):
        vx, vy, w = tw[u]
        tq = t[:, q]
        if w != 0.0:
            phi = w * tq
            s, c1 = np.sin(phi), 1.0 - np.cos(phi)
            bx = (vx * s - vy * c1) / w
            by = (vx * c1 + vy * s) / w
        else:
            phi = np.zeros(K)
            bx, by = vx * tq, vy * tq
        c, s = np.cos(th), np.sin(th)
        x = x + c * bx - s * by
        y = y + s * bx + c * by
        th = th + phi
    return np.stack([x, y, th], axis=-1)


def _residual(tw, word, t, goal):
    e = _end(tw, word, t)
    r = e - goal
    r[:, 2] = _wrap(r[:, 2])
    return r


def _residual_jac(tw, word, t, goal):
    """Residual (K, 3) and its exact Jacobian (K, 3, n) in the durations.

    The derivative of the end pose in ``t_q`` is the world twist of segment ``q`` acting on
    the end point: ``ω ẑ × (p_end - r_q)`` for a rotation about the world centre ``r_q``,
    the world velocity for a translation (product of exponentials).
    """
    K, n = t.shape
    x = np.zeros(K)
    y = np.zeros(K)
    th = np.zeros(K)
    starts = []
    for q, u in enumerate(word):
        starts.append((x, y, th))
        vx, vy, w = tw[u]
        tq = t[:, q]
        c, s = np.cos(th), np.sin(th)
        if w != 0.0:
            phi = w * tq
            sp, c1 = np.sin(phi), 1.0 - np.cos(phi)
            bx = (vx * sp - vy * c1) / w
            by = (vx * c1 + vy * sp) / w
        else:
            phi = 0.0
            bx, by = vx * tq, vy * tq
        x = x + c * bx - s * by
        y = y + s * bx + c * by
        th = th + phi
    J = np.empty((K, 3, n))
    for q, u in enumerate(word):
        vx, vy, w = tw[u]
        x0, y0, th0 = starts[q]
        c, s = np.cos(th0), np.sin(th0)
        if w != 0.0:
            rx = x0 + c * (-vy / w) - s * (vx / w)
            ry = y0 + s * (-vy / w) + c * (vx / w)
            J[:, 0, q] = -w * (y - ry)
            J[:, 1, q] = w * (x - rx)
            J[:, 2, q] = w
        else:
            J[:, 0, q] = c * vx - s * vy
            J[:, 1, q] = s * vx + c * vy
            J[:, 2, q] = 0.0
    r = np.stack([x - goal[0], y - goal[1], _wrap(th - goal[2])], axis=-1)
    return r, J


def _grid(tw, word, reach, k):
    axes = []
    for u in word:
        w = abs(tw[u, 2])
        hi = TWO_PI / w if w > 0 else reach
        axes.append(np.linspace(0.04 * hi, 0.96 * hi, k))
    return np.array(list(itertools.product(*axes)))


def solve_word(tw, word, goal, reach, k=6, iters=25, bound=math.inf):
    """Shortest durations of one word reaching ``goal`` (start at the identity), or None.

    Roots longer than ``bound`` (a time already reached by another word) are not polished.
    """
    goal = np.asarray(goal, dtype=float)
    n = len(word)
    if n == 1:
        u = word[0]
        vx, vy, w = tw[u]
        if w != 0:
            t = (math.copysign(1.0, w) * goal[2]) % TWO_PI / abs(w)
        else:
            sp = math.hypot(vx, vy)
            t = (goal[0] * vx + goal[1] * vy) / (sp * sp)
        if t < 0:
            return None
        r = _residual(tw, word, np.array([[t]]), goal)
        return (t, np.array([t])) if np.abs(r).max() < 1e-9 else None
    t = _grid(tw, word, reach, k)
    for _ in range(iters):
        r, J = _residual_jac(tw, word, t, goal)
        # drop starts that have wandered far off (they do not come back in a few steps)
        keep = np.abs(r).max(axis=1) < 10.0 * (1.0 + reach)
        t, r, J = t[keep], r[keep], J[keep]
        if not len(t):
            return None
        JT = np.swapaxes(J, 1, 2)
        A = JT @ J + 1e-12 * np.eye(n)
        b = -(JT @ r[:, :, None])[:, :, 0]
        try:
            step = np.linalg.solve(A, b[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            break
        t = np.maximum(t + step, 0.0)
        if np.abs(step).max() < 1e-13:
            break
    r = np.abs(_residual(tw, word, t, goal)).max(axis=1)
    good = np.flatnonzero(r < 1e-7)
    if not len(good):
        return None
    best = None
    order = good[np.argsort(t[good].sum(axis=1))]
    if t[order[0]].sum() > bound + 1e-6:
        return None
    for i in order[:2]:
        sol = least_squares(
            lambda z: _residual(tw, word, z[None, :], goal)[0],
            t[i],
            bounds=(0.0, np.inf),
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        if np.abs(sol.fun).max() < 1e-10:
            T = float(sol.x.sum())
            if best is None or T < best[0]:
                best = (T, sol.x)
    return best


def shortest(tw, goal, n_max=3, k=6):
    """Shortest time over all words of at most ``n_max`` segments (start at the identity).

    Returns ``(T, word, durations)`` or None.
    """
    tw = np.asarray(tw, dtype=float)
    goal = np.asarray(goal, dtype=float)
    m = len(tw)
    reach = (
        1.5 * (math.hypot(goal[0], goal[1]) + 2.0) / max(np.hypot(tw[:, 0], tw[:, 1]).max(), 1e-9)
    )
    best = None
    for n in range(1, n_max + 1):
        for word in itertools.product(range(m), repeat=n):
            if any(word[q] == word[q + 1] for q in range(n - 1)):
                continue
            got = solve_word(tw, word, goal, reach, k, bound=best[0] if best else math.inf)
            if got is not None and (best is None or got[0] < best[0]):
                best = (got[0], word, got[1])
    return best
