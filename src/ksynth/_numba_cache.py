"""numba's on-disk cache for ksynth's kernels, invalidated when *any* kernel module changes.

numba keys a cached kernel on the source of the file that defines it, but a kernel that
calls kernels of other modules carries their compiled code too: after an edit of
``_kernels/search/store.py`` the cached ``driver.regular_stage`` would still run the old
``add_candidate`` (found the hard way). This locator stamps every ksynth kernel with one
hash of all of ksynth's kernel sources (everything under ``_kernels/``), so a change
anywhere among them recompiles all of them once. Functions of
other packages keep numba's own locators. Installed by :func:`ksynth._compile_notice.install`,
which every kernel module calls before it defines a kernel.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

from numba.core import caching

_ROOT = Path(__file__).resolve().parent


def _kernel_files() -> list[Path]:
    # the kernels read their tolerances from ``tolerances.py`` at compile time
    return sorted([*(_ROOT / "_kernels").rglob("*.py"), _ROOT / "tolerances.py"])


@functools.lru_cache(maxsize=8)
def _digest(stats: tuple[tuple[str, int, int], ...]) -> bytes:
    h = hashlib.sha256()
    for name, _mtime, _size in stats:
        h.update(name.encode())
        h.update(Path(name).read_bytes())
    return h.digest()


def kernel_stamp() -> bytes:
    """One hash of every kernel source of ksynth (recomputed when a file's stat changes)."""
    stats = []
    for p in _kernel_files():
        st = p.stat()
        stats.append((str(p), st.st_mtime_ns, st.st_size))
    return _digest(tuple(stats))


def _ours(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(_ROOT)
    except (OSError, ValueError):
        return False


class _Stamped:
    """Mixin: ksynth's files only, stamped with :func:`kernel_stamp`."""

    def get_source_stamp(self) -> bytes:
        return kernel_stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _ours(py_file):
            return None
        return super().from_function(py_func, py_file)


def _numba(name: str) -> type:
    """A numba locator class by its public name (numba >= 0.62) or its older private one."""
    cls = getattr(caching, name, None) or getattr(caching, "_" + name)
    assert isinstance(cls, type)
    return cls


class _UserDir(_Stamped, _numba("UserProvidedCacheLocator")):  # type: ignore[misc]
    pass


class _InTree(_Stamped, _numba("InTreeCacheLocator")):  # type: ignore[misc]
    pass


class _UserWide(_Stamped, _numba("UserWideCacheLocator")):  # type: ignore[misc]
    pass


_installed = False


def install() -> None:
    """Put ksynth's locators first (once per process; before any kernel is defined)."""
    global _installed
    if _installed:
        return
    _installed = True
    if os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES"):
        return  # the user chose the locators
    impl = _numba("CacheImpl")
    impl._locator_classes = [_UserDir, _InTree, _UserWide, *impl._locator_classes]  # type: ignore[attr-defined]
