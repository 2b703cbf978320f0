"""Input checks shared by every public function (internal)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import (
    FileFormatError,
    NegativeDurationError,
    NonFiniteError,
    NonPositiveError,
    ShapeError,
)


def _first_bad(a: NDArray[Any], bad: NDArray[np.bool_]) -> str:
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    where = f" at index {idx}" if a.ndim else ""
    v = a[idx] if a.ndim else a.item()
    # plain numbers in messages ("nan", not "np.float64(nan)")
    return f"{float(v)!r}{where}" if isinstance(v, float | np.floating) else f"{v!r}{where}"


def finite(x: Any, name: str, tail: tuple[int, ...] = ()) -> NDArray[np.float64]:
    """Return ``x`` as a float64 array whose trailing shape is ``tail``, all finite.

    Raises
    ------
    ShapeError
        If the trailing dimensions are not ``tail``.
    NonFiniteError
        If an entry is NaN or inf.
    """
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name} must be a numeric array, got {x!r}") from exc
    if tail:
        if a.ndim < len(tail) or a.shape[a.ndim - len(tail) :] != tail:
            want = "(..., " + ", ".join(map(str, tail)) + ")"
            raise ShapeError(f"{name} must have shape {want}, got shape {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        raise NonFiniteError(f"{name} must be finite, got {_first_bad(a, bad)}")
    return a


def positive(x: Any, name: str) -> NDArray[np.float64]:
    """Return ``x`` as a finite float64 array with every entry > 0."""
    a = finite(x, name)
    bad = ~(a > 0)
    if bad.any():
        raise NonPositiveError(f"{name} must be > 0, got {_first_bad(a, bad)}")
    return a


def durations(x: Any, name: str = "duration") -> NDArray[np.float64]:
    """Return ``x`` as a finite float64 array with every entry >= 0."""
    a = finite(x, name)
    bad = a < 0
    if bad.any():
        raise NegativeDurationError(f"{name} must be >= 0, got {_first_bad(a, bad)}")
    return a


def broadcast(*arrays: tuple[str, NDArray[Any], int]) -> tuple[int, ...]:
    """The common leading shape of arrays given as ``(name, array, n_trailing_dims)``."""
    shapes = [a.shape[: a.ndim - k] for _, a, k in arrays]
    try:
        return tuple(np.broadcast_shapes(*shapes))
    except ValueError as exc:
        desc = ", ".join(f"{n} {s}" for (n, _, _), s in zip(arrays, shapes, strict=True))
        raise ShapeError(f"leading shapes do not broadcast: {desc}") from exc


def read_text(path: str | os.PathLike[str], what: str) -> str:
    """The UTF-8 text of a file, or a :class:`~ksynth.errors.FileFormatError` naming it."""
    p = Path(path)
    if not p.exists():
        raise FileFormatError(f"{what} {str(p)!r} does not exist")
    if p.is_dir():
        raise FileFormatError(f"{what} {str(p)!r} is a directory, not a file")
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise FileFormatError(f"{what} {str(p)!r} is not UTF-8 text (a binary file?)") from None
    except OSError as exc:
        raise FileFormatError(f"{what} {str(p)!r} cannot be read: {exc.strerror}") from None


def parse_json(text: str, path: str | os.PathLike[str], what: str) -> Any:
    """Parse JSON text read from ``path``; a :class:`~ksynth.errors.FileFormatError` if invalid."""
    if not text.strip():
        raise FileFormatError(f"{what} {str(path)!r} is empty")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"{what} {str(path)!r} is not valid JSON: {exc}") from None


def writable_path(path: str | os.PathLike[str], what: str, *, store: bool = False) -> Path:
    """``path`` as a :class:`~pathlib.Path` whose folder exists and is writable, checked
    before any work; a :class:`~ksynth.errors.FileFormatError` naming ``what`` otherwise.

    A file target must not be a folder; a ``store`` (a zarr directory) may be one.
    """
    p = Path(path)
    if p.is_dir() and not store:
        raise FileFormatError(f"{what} {str(p)!r} is a directory; give a file name")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise FileFormatError(f"{what} {str(p)!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise FileFormatError(f"{what} {str(p)!r}: folder {str(folder)!r} is not writable")
    return p
