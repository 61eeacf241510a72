"""A frame the estimator cannot support: it is marked invalid with a reason code, never given a number."""
from __future__ import annotations

REASONS = ("too_few_markers", "bow_missing", "ambiguous_markers", "degenerate_conic", "not_an_ellipse",
           "no_opposite_pairs", "pnp_failed")


class InvalidFrame(ValueError):
    """Raised by detection and estimation; ``reason`` is one of ``REASONS``."""

    def __init__(self, reason: str, detail: str = "") -> None:
        if reason not in REASONS:
            raise ValueError(f"unknown invalid-frame reason {reason!r}")
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
