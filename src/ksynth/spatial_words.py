"""Spatial words shortened: one segment dropped, or short ones where the path is the same."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _kernels

Array = NDArray[np.float64]


def without_segment(
    w: NDArray[np.int64], n: int, t: Array, d: int, rate: Array
) -> tuple[NDArray[np.int64], int, Array]:
    """The word ``w[:n]`` (durations ``t``) without segment ``d``, tidied by the kernel
    (neighbours merged, whole turns dropped; ``rate`` of :func:`kernel_arrays`): the new
    word, its number of segments and its durations (new arrays)."""
    K = _kernels.load("spatial")
    keep_ = [k_ for k_ in range(n) if k_ != d]
    wv = np.zeros_like(w)
    tv = np.zeros_like(t)
    wv[: n - 1] = w[keep_]
    tv[: n - 1] = t[keep_]
    return wv, int(K.tidy(wv, n - 1, tv, rate)), tv


def drop_short_segments(
    arrays: tuple[Any, ...],
    R0: Array,
    p0: Array,
    free: bool,
    word: tuple[NDArray[np.int64], int, Array, Array],
    length: float,
    longer: Callable[[float, float], bool],
    viol: Array,
    *,
    follow: bool = False,
) -> tuple[NDArray[np.int64], int, Array, Array, float]:
    """A word with its short segments dropped where the shorter word is the same path.

    ``word`` is ``(w, n, t, mu)``: control indices, segment count, durations and
    multipliers of a solution from the goal-frame start ``(R0, p0)`` (``arrays`` begin
    with ``V, W, rate, ax, cen`` of :func:`kernel_arrays`). Segments of at most 5 % of
    ``length`` are tried shortest first: the word without one (:func:`without_segment`) is
    solved again from these durations by Newton on its Lagrange system and kept where that
    converges (residual below ``1e-9``), ``longer(its length, length)`` is false and it
    passes the maximum condition (violation at most ``1e-7``; ``viol`` is the kernel's
    scratch); then again, until no segment drops. With ``follow`` each kept word's length
    becomes ``length``. Returns ``(w, n, t, mu, length)``.
    """
    K = _kernels.load("spatial")
    V, W, rate, ax, cen = arrays[:5]
    w, n, t, mu = word
    L = length
    changed = True
    while changed and n > 1:
        changed = False
        for d in sorted(range(n), key=lambda k_: float(t[k_])):
            if t[d] > 0.05 * L:
                break
            wv, nv, tv = without_segment(w, n, t, d, rate)
            mv = mu.copy()
            g = K.lagrange(wv, nv, tv[:nv], mv, R0, p0, V, W, rate, ax, cen, free, 30)
            Lv = float(tv[:nv].sum())
            if not g < 1e-9 or longer(Lv, L):
                continue
            if K.violation(wv, nv, tv, mv, R0, p0, V, W, rate, ax, cen, free, viol) > 1e-7:
                continue
            w, n, t, mu = wv, nv, tv, mv
            if follow:
                L = Lv
            changed = True
            break
    return w, n, t, mu, L
