"""Shared test configuration.

The test-only oracles in ``tests/oracles`` are importable as ``oracles``.

Numba kernels compile on their first call (about 0.5 s), which would trip hypothesis'
200 ms deadline, so the default profile has no deadline.
"""

import sys
from pathlib import Path

from hypothesis import HealthCheck, settings

# the test-only oracles (tests/oracles) import as ``oracles`` from every test directory
sys.path.insert(0, str(Path(__file__).parent))

settings.register_profile(
    "ksynth", deadline=None, max_examples=200, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("ksynth")
