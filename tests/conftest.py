"""Shared test settings."""

from hypothesis import settings

# CI machines are small and noisy: no per-example deadline, a fixed, modest example count.
settings.register_profile("course", deadline=None, max_examples=60, derandomize=True)
# For a hunt before a release: `pytest --hypothesis-profile=thorough -k property`.
settings.register_profile("thorough", deadline=None, max_examples=1000)
settings.load_profile("course")
