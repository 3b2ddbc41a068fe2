"""Shared test settings."""

from hypothesis import settings

# CI machines are small and noisy: no per-example deadline, a fixed, modest example count.
settings.register_profile("course", deadline=None, max_examples=60, derandomize=True)
settings.load_profile("course")
