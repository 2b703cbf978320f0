"""Colours and line styles shared by the figures (matplotlib) and the viewer (plotly).

Region labels take :func:`palette` (colour-blind-safe first, never cycling), switching
curves :data:`CURVE_STYLE` (one colour and dash per kind), path segments
:func:`control_colours` (dark colours, distinct from both) with reverse gear dashed.
Imports nothing from ksynth but its errors, so every layer may use it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .errors import DomainError

__all__ = ["CONTROL_COLOURS", "CURVE_STYLE", "SAFE_PALETTE", "control_colours", "palette"]

#: Paul Tol's *light* qualitative scheme (https://personal.sron.nl/~pault/), made for
#: filled areas under black lines and labels, and distinguishable with the common colour
#: vision deficiencies. Labels beyond these 9 get :func:`palette`'s generated colours.
SAFE_PALETTE: tuple[str, ...] = (
    "#77AADD",  # light blue
    "#EE8866",  # orange
    "#EEDD88",  # light yellow
    "#FFAABB",  # pink
    "#99DDFF",  # light cyan
    "#44BB99",  # mint
    "#BBCC33",  # pear
    "#AAAA00",  # olive
    "#DDDDDD",  # pale grey
)

#: Line style of each kind of switching curve: (colour, plotly dash, width in px).
CURVE_STYLE: dict[str, tuple[str, str, float]] = {
    "cut": ("#000000", "solid", 2.0),
    "jump": ("#D55E00", "dash", 2.4),  # Okabe–Ito vermilion
    "degenerate": ("#0072B2", "dot", 3.0),  # Okabe–Ito blue
}

#: Path segments, one colour per control of a system in order: dark Okabe–Ito and Tol
#: colours, none of them a region colour or a curve colour (cut black, jump vermilion,
#: degenerate blue), so a path reads against the map.
CONTROL_COLOURS: tuple[str, ...] = (
    "#3B0F70",  # deep purple
    "#117733",  # green
    "#882255",  # wine
    "#CC6677",  # rose
    "#332288",  # indigo
    "#999933",  # olive
    "#44AA99",  # teal
    "#AA4499",  # purple
    "#661100",  # brown
    "#6699CC",  # steel blue
)


def control_colours(n: int) -> list[str]:
    """Colours of ``n`` controls (:data:`CONTROL_COLOURS`, then the darker half of
    :func:`palette`'s extra hues); distinct for any ``n``."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise DomainError(f"n must be a non-negative integer, got {n!r}")
    out = list(CONTROL_COLOURS[: int(n)])
    m = int(n) - len(out)
    for q in range(m):
        c = None
        chroma = 0.12
        while c is None:
            c = _oklch_hex(0.45, chroma, 10.0 + 360.0 * q / m)
            chroma -= 0.01
        out.append(c if c not in out else _oklch_hex(0.35, 0.05, 10.0 + 360.0 * q / m) or c)
    return out


# -- colours ---------------------------------------------------------------------------
def _oklch_hex(lightness: float, chroma: float, hue_deg: float) -> str | None:
    """An OKLCH colour as ``#RRGGBB``, or None when it lies outside the sRGB gamut."""
    h = math.radians(hue_deg)
    a, b = chroma * math.cos(h), chroma * math.sin(h)
    lp = lightness + 0.3963377774 * a + 0.2158037573 * b
    mp = lightness - 0.1055613458 * a - 0.0638541728 * b
    sp = lightness - 0.0894841775 * a - 1.2914855480 * b
    lc, mc, sc = lp**3, mp**3, sp**3
    rgb = (
        4.0767416621 * lc - 3.3077115913 * mc + 0.2309699292 * sc,
        -1.2684380046 * lc + 2.6097574011 * mc - 0.3413193965 * sc,
        -0.0041960863 * lc - 0.7034186147 * mc + 1.7076147010 * sc,
    )
    if any(v < -1e-9 or v > 1 + 1e-9 for v in rgb):
        return None
    out = []
    for v in rgb:
        v = min(max(v, 0.0), 1.0)
        g = 12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
        out.append(round(255 * g))
    return "#{:02X}{:02X}{:02X}".format(*out)


def _hex_oklab(colour: str) -> tuple[float, float, float]:
    """``#RRGGBB`` → OKLab ``(L, a, b)``."""
    lin = []
    for k in (1, 3, 5):
        v = int(colour[k : k + 2], 16) / 255
        lin.append(v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4)
    r, g, b = lin
    lc = (0.4122214708 * r + 0.5363325363 * g + 0.0514459929 * b) ** (1 / 3)
    mc = (0.2119034982 * r + 0.6806995451 * g + 0.1073969566 * b) ** (1 / 3)
    sc = (0.0883024619 * r + 0.2817188376 * g + 0.6299787005 * b) ** (1 / 3)
    return (
        0.2104542553 * lc + 0.7936177850 * mc - 0.0040720468 * sc,
        1.9779984951 * lc - 2.4285922050 * mc + 0.4505937099 * sc,
        0.0259040371 * lc + 0.7827717662 * mc - 0.8086757660 * sc,
    )


_LIGHTNESS = (0.70, 0.78, 0.86, 0.93)
_CHROMA = (0.06, 0.10, 0.14)


def palette(n: int) -> list[str]:
    """``n`` distinct categorical colours (``#RRGGBB``) for region labels; never cycles.

    The first 9 are :data:`SAFE_PALETTE` (Paul Tol's *light* scheme, colour-blind safe
    and light enough for black curves on top). Beyond those, colour ``9 + m`` of the
    ``e = n - 9`` extra ones has the OKLCH hue ``25° + 360° m / e`` (evenly spaced in a
    perceptually uniform space); its lightness (0.70 to 0.93) and chroma (0.06 to 0.14,
    within the sRGB gamut) are the pair, of a fixed few, farthest in OKLab from every
    colour before it. The extra colours are distinct for normal vision (more than 0.02
    apart in OKLab up to 40 labels) but not all pairs are colour-blind safe; the hover text
    names every label.

    Parameters
    ----------
    n : int
        Number of labels, >= 0.

    Returns
    -------
    list of str, length n

    Raises
    ------
    DomainError
        If ``n`` is not a non-negative integer.

    Examples
    --------
    >>> palette(2)
    ['#77AADD', '#EE8866']
    >>> len(set(palette(40)))
    40
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise DomainError(f"n must be a non-negative integer, got {n!r}")
    n = int(n)
    out = list(SAFE_PALETTE[:n])
    labs = [np.array(_hex_oklab(c)) for c in out]
    taken = set(out)
    extra = n - len(out)
    for m in range(extra):
        hue = 25.0 + 360.0 * m / extra
        best: tuple[float, str, NDArray[np.float64]] | None = None
        for light in _LIGHTNESS:
            for chroma in _CHROMA:
                colour = _oklch_hex(light, chroma, hue)
                while colour is None:  # outside sRGB: less chroma
                    chroma -= 0.005
                    colour = _oklch_hex(light, chroma, hue)
                lab = np.array(_hex_oklab(colour))
                gap = float(np.linalg.norm(np.array(labs) - lab, axis=1).min()) if labs else 1.0
                if colour not in taken and (best is None or gap > best[0]):
                    best = (gap, colour, lab)
        shade = 0.0
        while best is None:  # thousands of labels: every candidate already taken
            shade += 0.002
            colour = _oklch_hex(0.80 + shade % 0.12, 0.04, hue)
            if colour is not None and colour not in taken:
                best = (0.0, colour, np.array(_hex_oklab(colour)))
        out.append(best[1])
        labs.append(best[2])
        taken.add(best[1])
    return out
