"""Words of a path: control names written as in the literature, and read back."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .controls import Control, System


def format_word(system: System, names: Sequence[str]) -> str:
    """The word of a control sequence, as written in the literature.

    Names are concatenated when every control name of the system is one character
    (Dubins ``"LSR"``) and separated by spaces otherwise (``"L+ R-"``). A ``|`` marks a
    cusp: consecutive controls whose body-origin velocities point in exactly opposite
    directions (Reeds–Shepp ``"L+ | R- L-"``, diff-drive ``"F|B"``).
    """
    sep = "" if all(len(n) == 1 for n in system.names) else " "
    out: list[str] = []
    prev: Control | None = None
    for n in names:
        c = system[n]
        if prev is not None and _is_cusp(prev, c):
            out.append("|")
        out.append(c.name)
        prev = c
    return sep.join(out)


def _is_cusp(a: Control, b: Control) -> bool:
    va, vb = a.velocity, b.velocity
    dot = float(va @ vb)
    scale = float(np.linalg.norm(va) * np.linalg.norm(vb))
    return dot < 0 and abs(abs(dot) - scale) <= 1e-12 * scale


def parse_word(system: System, word: str | Sequence[str]) -> tuple[str, ...]:
    """Control names of a word: the inverse of :func:`format_word` (``|`` is ignored).

    Accepts a sequence of names, a space-separated string, or (when no name is longer
    than one character) a plain string such as ``"LSL"``.

    Raises
    ------
    UnknownControlError
        If a name is not one of the system's controls.
    """
    if not isinstance(word, str):
        names = tuple(word)
    else:
        text = word.replace("|", " ")
        names = tuple(text.split())
        if all(len(n) == 1 for n in system.names):
            names = tuple("".join(names))
    for n in names:
        system.index(n)
    return names


def merge_segments(
    word: Sequence[int], durations: Sequence[float], drop: float
) -> tuple[list[int], list[float]]:
    """A word's segments with those of duration ``<= drop`` dropped and equal neighbours
    merged (their durations added, left to right).

    Parameters
    ----------
    word : sequence of int
        Control indices, one per segment.
    durations : sequence of float
        Their durations (time units); pairs beyond the shorter sequence are ignored.
    drop : float
        Segments this short or shorter vanish.

    Returns
    -------
    (list of int, list of float)

    Examples
    --------
    >>> merge_segments([0, 1, 0, 0, 2], [1.0, 1e-12, 0.5, 0.25, 2.0], 1e-9)
    ([0, 2], [1.75, 2.0])
    """
    ws: list[int] = []
    ds: list[float] = []
    for u, t in zip(word, durations, strict=False):
        if t <= drop:
            continue
        if ws and ws[-1] == u:
            ds[-1] += t
        else:
            ws.append(u)
            ds.append(t)
    return ws, ds
