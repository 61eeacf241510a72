"""``decimation(rate_hz, dt)``: which samples of a uniformly sampled series to keep for a lower rate."""
from __future__ import annotations


def decimation(rate_hz: float, dt: float) -> int:
    """Keep every n-th sample of a series spaced ``dt`` (s) for about ``rate_hz``: n = max(1, round(1 / (rate dt)))."""
    return max(1, int(round(1.0 / (rate_hz * dt))))
