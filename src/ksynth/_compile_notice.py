"""A note on stderr when numba compiles ksynth's kernels (the first use after an install).

numba compiles a kernel on its first call and caches the machine code on disk; later runs
load it in well under a second. The first run after an install compiles for 20 s to a minute
on a small machine, silently unless told: the first compile of a ksynth kernel says
so once per process, and the end of a compile that took longer than 2 s says how long.
``ksynth warmup`` compiles every kernel ahead of use. Loads from the cache fire no compile
event, so a warm install prints nothing.
"""

from __future__ import annotations

import sys
import time

import numba.core.event as _ev

__all__ = ["install"]

#: Compiles longer than this (seconds, the outermost compile) report their duration.
REPORT_AFTER = 2.0


class _Notice(_ev.Listener):
    def __init__(self) -> None:
        self.announced = False
        self.depth = 0
        self.t0 = 0.0

    @staticmethod
    def _ours(event: _ev.Event) -> bool:
        data = event.data or {}
        func = getattr(data.get("dispatcher"), "py_func", None)
        return str(getattr(func, "__module__", "")).startswith("ksynth")

    def on_start(self, event: _ev.Event) -> None:
        if not self._ours(event):
            return
        if self.depth == 0:
            self.t0 = time.perf_counter()
            if not self.announced:
                self.announced = True
                print(
                    "ksynth: compiling numba kernels (first use after install: 20 s to a minute"
                    " on a small machine, cached on disk afterwards; `ksynth warmup` compiles"
                    " them all)",
                    file=sys.stderr,
                    flush=True,
                )
        self.depth += 1

    def on_end(self, event: _ev.Event) -> None:
        if not self._ours(event):
            return
        self.depth = max(0, self.depth - 1)
        took = time.perf_counter() - self.t0
        if self.depth == 0 and took > REPORT_AFTER:
            data = event.data or {}
            name = getattr(getattr(data.get("dispatcher"), "py_func", None), "__qualname__", "?")
            print(f"ksynth: compiled {name} in {took:.1f} s", file=sys.stderr, flush=True)


_listener: _Notice | None = None


def install() -> None:
    """Register the notice once per process (the kernel modules call this on import), and
    ksynth's cache locator (:mod:`ksynth._numba_cache`) before any kernel is defined."""
    global _listener
    from . import _numba_cache

    _numba_cache.install()
    if _listener is None:
        _listener = _Notice()
        _ev.register("numba:compile", _listener)
