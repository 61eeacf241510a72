"""Suite-wide settings: Hypothesis draws the same examples on every run, so a CI result never depends on the draw."""
from hypothesis import settings

settings.register_profile("deterministic", derandomize=True)
settings.load_profile("deterministic")
