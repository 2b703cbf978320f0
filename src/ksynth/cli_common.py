"""Helpers of the ``ksynth`` command: a ``SYSTEM`` argument, numbers, output paths, progress."""

from __future__ import annotations

import sys
from pathlib import Path as FsPath
from typing import Any


def _system(name: str, radius: float | None = None) -> Any:
    """A built-in system (with ``radius`` where it has one) or a system file."""
    from . import systems
    from .controls import System
    from .errors import UnknownControlError

    key = name.replace("_", "-").lower()
    if key in systems.BUILTIN:
        factory = systems.BUILTIN[key]
        if radius is not None:
            if key not in ("dubins", "reeds-shepp", "airplane"):
                raise UnknownControlError(f"--radius does not apply to system {name!r}")
            return factory(radius)  # type: ignore[call-arg]
        return factory()
    if FsPath(name).exists() or FsPath(name).suffix.lower() in (".json", ".toml"):
        return System.from_file(name)  # a clear FileFormatError for a missing or bad file
    raise UnknownControlError(
        f"SYSTEM must be one of {', '.join(systems.BUILTIN)} or a JSON/TOML file, got {name!r}"
    )


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def _writable(path: str | None, option: str, *, store: bool = False) -> None:
    """Check, before any work, that the output ``path`` of ``option`` can be written."""
    from ._validate import writable_path

    if path is not None:
        writable_path(path, option, store=store)


def _progress_bar() -> Any:
    def report(fraction: float, message: str) -> None:
        n = int(30 * fraction)
        print(
            f"\r[{'#' * n}{'.' * (30 - n)}] {fraction:4.0%} {message:<20}", end="", file=sys.stderr
        )
        if fraction >= 1:
            print(file=sys.stderr)

    return report


def _save_plot(drawing: Any, out: str) -> None:
    """Draw ``drawing.plot()`` with matplotlib's Agg backend into the figure file ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    ax = drawing.plot()
    ax.figure.savefig(out, dpi=110, bbox_inches="tight")
    print(f"wrote {out}")
