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
