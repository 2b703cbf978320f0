"""Shared test configuration.

Numba kernels compile on their first call (about 0.5 s), which would trip hypothesis'
200 ms deadline, so the default profile has no deadline.
"""

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ksynth", deadline=None, max_examples=200, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("ksynth")
