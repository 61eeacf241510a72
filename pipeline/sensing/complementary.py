"""The paper's low-pass filter on tension data (Fig. 4.12b) and a complementary load-cell/encoder filter (§4.3).

Low-pass: first order on each new sample, y ← y + α (x − y), α = 1 − exp(−2π f_c Δt).

Complementary: the encoder-derived tension τ_e is timely and smooth but biased (homing error, stiffness
error); the load cell is unbiased but slow, late and noisy. The estimate τ̂ = τ_e + ô keeps the high
frequencies of τ_e and takes the low frequencies from the load cell through the offset
ô ← ô + β (z − τ_e(t_z)), β = 1 − exp(−2π f_x Δt_z), with τ_e(t_z) the encoder tension at the
load-cell sample's own time (its latency undone from a short history). NaN samples are skipped.
"""
from __future__ import annotations

from collections import deque

import numpy as np


def lowpass_alpha(cutoff_hz: float, dt: float) -> float:
    """α = 1 − exp(−2π f_c Δt) of a first-order low-pass sampled every Δt."""
    if not (cutoff_hz > 0 and dt > 0):
        raise ValueError(f"lowpass_alpha: cutoff and dt must be > 0, got {cutoff_hz}, {dt}")
    return float(1.0 - np.exp(-2.0 * np.pi * cutoff_hz * dt))


class LowPass:
    """First-order low-pass over n channels; NaN inputs leave a channel unchanged."""

    def __init__(self, n: int, alpha: float) -> None:
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"LowPass: alpha must be in (0, 1], got {alpha}")
        self.alpha = alpha
        self.y = np.full(n, np.nan)

    def update(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        ok = np.isfinite(x)
        first = ok & ~np.isfinite(self.y)
        self.y[first] = x[first]
        step = ok & ~first
        self.y[step] += self.alpha * (x[step] - self.y[step])
        return self.y.copy()


class Complementary:
    """τ̂ = τ_e + ô with ô low-passed from (load cell − encoder at the sample time), see module docstring; ``n``
    channels or an array shape of them (e.g. (runs, cables))."""

    def __init__(self, n: int | tuple[int, ...], crossover_hz: float, sample_dt: float, delay_ticks: int,
                 offset0: np.ndarray | None = None) -> None:
        if delay_ticks < 0:
            raise ValueError(f"Complementary: delay_ticks must be >= 0, got {delay_ticks}")
        self.beta = lowpass_alpha(crossover_hz, sample_dt)
        self.offset = np.zeros(n) if offset0 is None else np.array(offset0, dtype=float)
        self._seen = np.zeros(n, dtype=bool) if offset0 is None else np.isfinite(self.offset)
        self._history: deque[np.ndarray] = deque(maxlen=delay_ticks + 1)

    def encoder(self, tau_enc: np.ndarray) -> np.ndarray:
        """Record this tick's encoder tension; return the estimate τ_e + ô. Call before :meth:`loadcell`."""
        tau_enc = np.asarray(tau_enc, dtype=float)
        self._history.append(tau_enc.copy())
        return tau_enc + self.offset

    def loadcell(self, z: np.ndarray) -> None:
        """Fold in a load-cell sample taken ``delay_ticks`` ticks ago (NaN entries skipped)."""
        z = np.asarray(z, dtype=float)
        if not self._history:
            return
        innovation = z - self._history[0]
        ok = np.isfinite(innovation)
        first = ok & ~self._seen
        self.offset[first] = innovation[first]
        step = ok & self._seen
        self.offset[step] += self.beta * (innovation[step] - self.offset[step])
        self._seen |= ok
