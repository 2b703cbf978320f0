"""Continued nodes confirmed against the relaxed infimum where the system can chatter."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..controls import System

Array = NDArray[np.float64]


def _check_chattering(
    system: System,
    theta: float,
    xx: Array,
    yy: Array,
    word: NDArray[np.intp],
    length: Array,
    full_search: Callable[[int, int], tuple[tuple[int, ...], Array, Array, float] | None],
    set_node: Callable[[int, int, tuple[int, ...], Array, Array, set[int]], None],
    unset_node: Callable[[int, int], None],
) -> None:
    """Where the system can chatter, confirm continued nodes against the relaxed infimum.

    A continued path certifies the necessary conditions only; for a system whose
    rotations average to a translation it does not have (references §2.6: the Dubins car
    with only ``L`` and ``R``), the infimum can lie below every certified path and is then
    not attained. The relaxed system (the controls plus those averaged translations) gives
    the infimum: by its closed form when it has one (``L``, ``R`` relax to the Dubins car),
    and every continued node longer than it is searched in full (which raises
    :class:`~ksynth.errors.NoMinimizerError` or finds the shorter path). Without a closed
    form, every continued node is searched in full.
    """
    from ..controls import Control
    from ..errors import ControlSetError
    from .oracle import ClosedForm

    virtual = system.chattering_translations()
    if not len(virtual):
        return
    relaxed = System(
        tuple(system.controls)
        + tuple(
            Control(f"_avg{i}", (float(v[0]), float(v[1]), 0.0)) for i, v in enumerate(virtual)
        ),
        name=f"relaxed {system.name}",
    )
    solved = word >= 0
    try:
        cf = ClosedForm.for_system(relaxed)
    except ControlSetError:
        suspect = solved
    else:
        starts = np.stack([xx, yy, np.full_like(xx, theta)], axis=-1)
        inf = cf.lengths(starts).min(axis=-1)
        suspect = solved & (length > inf + 1e-9 * (1.0 + inf))
    for j, i in np.argwhere(suspect).tolist():
        got = full_search(j, i)
        if got is None:  # no minimizer (or nothing found): the continued path is not optimal
            unset_node(j, i)
        elif got[3] < length[j, i] - 1e-8 * (1.0 + got[3]):
            set_node(j, i, got[0], got[1], got[2], set())
