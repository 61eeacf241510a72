"""Smooth fade-in / fade-out envelope w(t) with its first two derivatives (C² at every joint).

The ramp is the quintic "smootherstep" s(u) = 10u³ − 15u⁴ + 6u⁵, s(0) = 0, s(1) = 1, s' = s'' = 0 at both
ends, so a motion f(t) multiplied by w(t) starts and ends at rest with continuous velocity and acceleration
(the paper jumps from motion to its 1 s rest; we blend instead, see ``periodic`` and ``sea``).
"""
from __future__ import annotations

import numpy as np


def _smootherstep(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s(u), s'(u), s''(u) for u clipped to [0, 1]."""
    u = np.clip(u, 0.0, 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
    ds = 30.0 * u**2 * (1.0 - u) ** 2
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, ds, dds


def fade(t: np.ndarray, duration: float, ramp: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """w, ẇ, ẅ: 0 before 0, ramps up over [0, ramp], 1, ramps down over [duration − ramp, duration], 0 after.

    ``ramp = 0`` gives the rectangular window (a step at both ends). Requires 0 ≤ 2·ramp ≤ duration.
    """
    if not 0.0 <= 2.0 * ramp <= duration:
        raise ValueError(f"fade: need 0 <= 2*ramp <= duration, got ramp={ramp}, duration={duration}")
    t = np.asarray(t, dtype=float)
    inside = (t >= 0.0) & (t <= duration)
    w = inside.astype(float)
    dw = np.zeros_like(t)
    ddw = np.zeros_like(t)
    if ramp == 0.0:
        return w, dw, ddw
    up = inside & (t < ramp)
    s, ds, dds = _smootherstep(t[up] / ramp)
    w[up], dw[up], ddw[up] = s, ds / ramp, dds / ramp**2
    down = inside & (t > duration - ramp)
    s, ds, dds = _smootherstep((duration - t[down]) / ramp)
    w[down], dw[down], ddw[down] = s, -ds / ramp, dds / ramp**2
    return w, dw, ddw


def apply(w: tuple[np.ndarray, np.ndarray, np.ndarray], f: np.ndarray, df: np.ndarray,
          ddf: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Product rule for q = w·f: (q, q̇, q̈) with w given as (w, ẇ, ẅ) of shape (N,) and f as (N, k)."""
    w0, w1, w2 = (a[:, None] for a in w)
    return w0 * f, w1 * f + w0 * df, w2 * f + 2.0 * w1 * df + w0 * ddf
