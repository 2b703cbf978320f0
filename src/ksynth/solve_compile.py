"""The search kernels' first compile on a cold cache, split over two processes."""

from __future__ import annotations

import os
import subprocess
import sys
from typing import Any

import numpy as np

from . import systems
from ._kernels import load
from .solve_norm import _Norm, _normalise

_child_started = False


def _body(K: Any, nm: _Norm) -> Any:
    """The search kernels' record of a normalised system."""
    return K.Body(nm.tw, nm.cb, nm.rot, nm.speed, nm.classes)


def _start_parallel_compile(K: Any) -> subprocess.Popen[bytes] | None:
    """On a cold cache, compile the regular stage in a second process; ``None`` otherwise.

    Runs once per process. This process compiles the other stages meanwhile and waits for
    the child (:func:`_compile_rest`) before it calls the regular stage, which then loads
    from the cache; if the child fails, the regular stage simply compiles here.
    """
    global _child_started
    if _child_started:
        return None
    _child_started = True
    if os.environ.get("KSYNTH_COMPILE_CHILD") or (os.cpu_count() or 1) < 2:
        return None
    if not K.is_cold(K.regular_stage):
        return None
    code = "from ksynth.solve import _compile_regular_stage; _compile_regular_stage()"
    env = dict(os.environ, KSYNTH_COMPILE_CHILD="1")
    try:
        return subprocess.Popen(
            [sys.executable, "-c", code], env=env, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )  # fmt: skip
    except OSError:
        return None


def _compile_regular_stage() -> None:
    """The child of :func:`_start_parallel_compile`: compile the regular stage for exactly
    the argument types :func:`_search` passes (a car normalised by :func:`_normalise`)."""
    K = load("search.driver")
    nm = _normalise(systems.dubins().twists)
    body = _body(K, nm)
    gx, gy, gth = 1.0, 0.5, 0.3
    K.regular_stage(body, K.arcs_of(body, gx, gy, gth), gx, gy, gth, 20.0, 0.1, 3, 12,
                    K.new_store(), 0)  # fmt: skip


def _compile_rest(K: Any, body: Any, child: Any) -> None:
    """While the child compiles the regular stage: compile what comes after it here (the
    final polish and the certificate's kernels, on empty inputs), then wait for the child."""
    e = np.zeros(0)
    K.finish(body, 0.0, 0.0, 0.0, K.new_store(), 0, 1e-6, np.zeros(0, np.bool_), e, e.copy())
    load("pmp").warm()
    child.wait()
