"""ksynth's numba cache locator: one stamp over every kernel source (``ksynth._numba_cache``).

numba stamps a cached kernel with its own file only, so a kernel that calls kernels of
other modules would keep running their old code after those change. The oracle here is
the file system: the stamp must change when any kernel file changes, and every ksynth
kernel must use the stamped locators.
"""

from __future__ import annotations

from ksynth import _numba_cache
from ksynth._kernels.search import driver, store


def test_kernels_use_the_stamped_locator():
    stamped = (_numba_cache._UserDir, _numba_cache._InTree, _numba_cache._UserWide)
    for k in (driver.exact_stage, driver.regular_stage, driver.finish, store.add_candidate):
        loc = k._cache._impl.locator
        assert isinstance(loc, stamped)
        assert loc.get_source_stamp() == _numba_cache.kernel_stamp()


def test_stamp_covers_every_kernel_file(tmp_path, monkeypatch):
    files = [tmp_path / "a_kernels.py", tmp_path / "b.py"]
    for f in files:
        f.write_text("x = 1\n")
    monkeypatch.setattr(_numba_cache, "_kernel_files", lambda: files)
    s0 = _numba_cache.kernel_stamp()
    files[1].write_text("x = 22\n")  # an edit of a callee's module (another size: the
    # digest is cached per (mtime, size), and two writes can share an mtime tick)
    s1 = _numba_cache.kernel_stamp()
    assert s1 != s0
    files[1].write_text("x = 1\n")
    assert _numba_cache.kernel_stamp() == s0  # content, not time


def test_the_kernel_files_are_the_kernel_modules():
    names = {p.name for p in _numba_cache._kernel_files()}
    assert {"store.py", "driver.py", "geometry.py", "pmp.py", "dubins.py"} <= names
    assert "cli.py" not in names and "solve.py" not in names
