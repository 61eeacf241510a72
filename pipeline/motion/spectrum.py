"""Wave spectra S(ω) (one-sided, m²·s/rad) and the cos-2s directional spreading function.

* Bretschneider / ITTC two-parameter spectrum in terms of significant wave height H_s and modal (peak)
  period T_p, ω_p = 2π/T_p:  S(ω) = (5/16) H_s² ω_p⁴ ω⁻⁵ exp(−(5/4)(ω_p/ω)⁴),  m0 = H_s²/16 exactly.
  (Fossen 2011, *Handbook of Marine Craft Hydrodynamics and Motion Control*, ch. 8, modified
  Pierson–Moskowitz / ITTC spectra; Lloyd 1989, *Seakeeping*, ch. 4; Price & Bishop 1974, ch. 4.)
* JONSWAP (Hasselmann et al. 1973): the same shape times γ^r, r = exp(−(ω − ω_p)²/(2σ²ω_p²)),
  σ = 0.07 for ω ≤ ω_p and 0.09 above, scaled numerically so that m0 = H_s²/16 (the usual closed-form
  factor 1 − 0.287 ln γ is within about 1 % of it).
* Spreading (Longuet-Higgins et al. 1963; Mitsuyasu et al. 1975): D(θ) = C(s) cos^{2s}(θ/2), θ ∈ (−π, π],
  C(s) = 2^{2s−1} Γ(s+1)² / (π Γ(2s+1)), ∫D dθ = 1.

Moments m_n = ∫₀^∞ ωⁿ S(ω) dω; H_s = 4 √m0; mean zero-crossing period T_z = 2π √(m0/m2).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy import integrate, special

from pipeline.motion.names import SPECTRA


@dataclass(frozen=True)
class WaveSpectrum:
    """A point spectrum: ``kind`` in :data:`~pipeline.motion.names.SPECTRA`, H_s (m), modal period T_p (s),
    JONSWAP peak factor γ."""

    kind: str
    hs: float
    tp: float
    gamma: float

    def __post_init__(self) -> None:
        if self.kind not in SPECTRA:
            raise ValueError(f"WaveSpectrum.kind: {self.kind!r} not in {SPECTRA}")
        if not (self.hs > 0 and self.tp > 0 and self.gamma >= 1):
            raise ValueError(f"WaveSpectrum: need hs > 0, tp > 0, gamma >= 1, got {self}")

    @property
    def omega_p(self) -> float:
        """Modal (peak) frequency ω_p = 2π/T_p (rad/s)."""
        return 2.0 * np.pi / self.tp

    def _shape(self, omega: np.ndarray) -> np.ndarray:
        """Bretschneider with H_s = 1, times the JONSWAP peak enhancement for kind 'jonswap'."""
        w = np.asarray(omega, dtype=float)
        wp = self.omega_p
        out = np.zeros_like(w)
        pos = w > 0
        x = wp / w[pos]
        out[pos] = 5.0 / 16.0 * wp**4 / w[pos] ** 5 * np.exp(-1.25 * x**4)
        if self.kind == "jonswap":
            sigma = np.where(w[pos] <= wp, 0.07, 0.09)
            out[pos] *= self.gamma ** np.exp(-((w[pos] - wp) ** 2) / (2.0 * sigma**2 * wp**2))
        return out

    @functools.cached_property
    def _scale(self) -> float:
        if self.kind == "bretschneider":
            return self.hs**2
        return self.hs**2 / (16.0 * self._integral(0, lambda w: self._shape(w)))

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        """S(ω) in m²·s/rad (0 for ω ≤ 0)."""
        return self._scale * self._shape(omega)

    def _integral(self, n: int, f, lo: float = 0.0, hi: float = np.inf) -> float:
        wp = self.omega_p
        cuts = [c for c in (0.6 * wp, 0.9 * wp, 1.1 * wp, 1.5 * wp, 3.0 * wp) if lo < c < hi]
        edges = [lo, *cuts, hi]
        total = 0.0
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            val, _ = integrate.quad(lambda w: w**n * float(f(np.array([w]))[0]), a, b, limit=200,
                                    epsabs=0.0, epsrel=1e-10)
            total += val
        return total

    def moment(self, n: int, lo: float = 0.0, hi: float = np.inf) -> float:
        """m_n = ∫_lo^hi ωⁿ S(ω) dω (numerical quadrature)."""
        return self._integral(n, self, lo, hi)

    def band(self, m0_tail: float = 1e-4, m2_tail: float = 0.01) -> tuple[float, float]:
        """[ω_lo, ω_hi] leaving ``m0_tail`` of m0 below ω_lo and ``m2_tail`` of m2 above ω_hi.

        The ω⁻⁵ tail makes m2 converge slowly (Bretschneider: 1 % of m2 lies above ≈ 11 ω_p), so the upper
        cut is set by m2; the lower by m0, where the spectrum vanishes like exp(−(5/4)(ω_p/ω)⁴).
        """
        w = self.omega_p * np.geomspace(0.05, 200.0, 40001)
        s = self(w)
        c0 = integrate.cumulative_trapezoid(s, w, initial=0.0)
        c2 = integrate.cumulative_trapezoid(w**2 * s, w, initial=0.0)
        lo = float(np.interp(m0_tail * c0[-1], c0, w))
        hi = float(np.interp((1.0 - m2_tail) * c2[-1], c2, w))
        return lo, hi


def cos2s(theta: np.ndarray, s: float) -> np.ndarray:
    """Directional spreading D(θ) = C(s) cos^{2s}(θ/2) (rad⁻¹), θ measured from the mean direction."""
    if not s > 0:
        raise ValueError(f"cos2s: spreading exponent s must be > 0, got {s}")
    log_c = (2 * s - 1) * np.log(2.0) + 2 * special.gammaln(s + 1) - np.log(np.pi) - special.gammaln(2 * s + 1)
    theta = np.asarray(theta, dtype=float)
    c = np.abs(np.cos(theta / 2.0))
    out = np.zeros_like(theta)
    ok = (np.abs(theta) <= np.pi) & (c > 0)
    out[ok] = np.exp(log_c + 2 * s * np.log(c[ok]))
    return out


def sample_cos2s(u: np.ndarray, s: float, grid: int = 4001) -> np.ndarray:
    """Directions θ with density :func:`cos2s`, from uniform numbers ``u`` ∈ [0, 1) (inverse CDF)."""
    theta = np.linspace(-np.pi, np.pi, grid)
    cdf = integrate.cumulative_trapezoid(cos2s(theta, s), theta, initial=0.0)
    cdf /= cdf[-1]
    return np.interp(u, cdf, theta)
