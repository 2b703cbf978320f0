"""An atlas on dask: the local cluster that ksynth starts, the client, the progress line."""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class _Progress:
    """``atlas: 12/128 chunks (9%), 3.1 s, ETA 20 s`` on stderr; the count only grows."""

    def __init__(self, total: int, done: int, enabled: bool, label: str):
        self.total, self.done, self.start_done = total, done, done
        self.enabled, self.label = enabled, label
        self.t0 = time.perf_counter()
        self.last = -math.inf
        self.tty = sys.stderr.isatty()
        self.show(force=True)

    def step(self) -> None:
        self.done += 1
        self.show(force=self.done == self.total)

    def show(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < (0.2 if self.tty else 2.0):
            return
        self.last = now
        el = now - self.t0
        ran = self.done - self.start_done
        left = self.total - self.done
        eta = f"ETA {el / ran * left:.0f} s" if ran and left else ("done" if not left else "ETA ?")
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(24 * frac)
        msg = (f"{self.label}: [{bar:<24}] {self.done}/{self.total} chunks ({frac:4.0%}), "
               f"{el:.1f} s, {eta}")  # fmt: skip
        if self.tty:
            print("\r" + msg, end="\n" if not left else "", file=sys.stderr, flush=True)
        else:
            print(msg, file=sys.stderr, flush=True)


#: glibc's malloc setting that dask's nanny exports to its workers by default
#: (``distributed.nanny.pre-spawn-environ``); ksynth's own cluster starts without it.
MALLOC_TRIM = "MALLOC_TRIM_THRESHOLD_"


def local_cluster(workers: int) -> Any:
    """The ``LocalCluster`` that :func:`atlas` starts: ``workers`` processes, one thread each.

    Its workers run with glibc's default malloc: dask's nanny exports
    ``MALLOC_TRIM_THRESHOLD_=65536`` to its workers, and an explicit trim threshold turns
    off glibc's sliding mmap threshold, so every array over 128 KiB is a fresh ``mmap``
    whose pages fault in on first touch (a ``(4, 256, 256)`` Dubins chunk: 30 000 page
    faults instead of 7 000, 25–30 % more CPU; ``benchmarks/diag_atlas_worker.py``).
    The nanny also leaves the variable in this process's environment, which later spawned
    workers inherit, so it is removed from the environment while the workers start and put
    back after. A cluster given by ``client=`` is used as it is.
    """
    import dask
    from distributed import LocalCluster

    had = os.environ.pop(MALLOC_TRIM, None)
    try:
        with dask.config.set({f"distributed.nanny.pre-spawn-environ.{MALLOC_TRIM}": None}):
            return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                dashboard_address=":0")  # fmt: skip
    finally:
        if had is not None:
            os.environ[MALLOC_TRIM] = had


@contextmanager
def _client(client: Any, workers: int | None) -> Iterator[Any]:
    """The given client, a client of the scheduler at an address, or a new LocalCluster."""
    from distributed import Client

    if client is not None and not isinstance(client, str):
        yield client
        return
    if isinstance(client, str):
        c = Client(client)
        try:
            yield c
        finally:
            c.close()
        return
    cluster = local_cluster(workers or os.cpu_count() or 1)
    c = Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()
