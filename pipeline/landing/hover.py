"""The drone's hover position-hold error, and its future given what the drone knows of it now.

Per axis, a first-order Gauss–Markov process e₁ (std σ√2, time constant τ) through a first-order lag of the same
τ (the drone's position loop) gives the error e₂ (std σ, rate std σ/τ). On a grid of step dt, φ = exp(−dt/τ),
g = √(1−φ²), x = (e₁, e₂):

    e₁,k = φ e₁,k−1 + g σ√2 w_k,   e₂,k = φ e₂,k−1 + (1−φ) e₁,k,   i.e. x_k = F x_k−1 + b w_k,

F = [[φ, 0], [(1−φ) φ, φ]], b = g σ√2 (1, 1−φ). F = φ (I + N) with N² = 0, so Fⁿ = φⁿ [[1, 0], [n (1−φ), 1]].
From x₀ ~ N(μ, P): E xₙ = Fⁿ μ, Cov xₙ = Fⁿ P Fⁿᵀ + Σ − Fⁿ Σ Fⁿᵀ, Σ = F Σ Fᵀ + b bᵀ the stationary covariance
(continuous limit σ² [[2, 1], [1, 1]]: e.g. Var e₂(t | x₀) = σ² (1 − e^{−2u} (1 + 2u + 2u²)), u = t/τ).

What the drone knows at a decision (ASSUMED, landing.hover.known_*): its own state estimate, the position error
e₂ and its rate ė₂ = (e₁ − e₂)/τ, each with an independent Gaussian error (std s_p, s_v; a fresh draw per camera
frame). Conditioning the stationary prior on y = H x + v, H = [[0, 1], [1/τ, −1/τ]], R = diag(s_p², s_v²):
μ = K y, P = Σ − K H Σ, K = Σ Hᵀ (H Σ Hᵀ + R)⁻¹.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_discrete_lyapunov
from scipy.signal import lfilter


@dataclass(frozen=True)
class GaussMarkov:
    """The hover error's process on a grid of step ``dt``: std ``std`` of e₂, time constant ``tc``."""

    std: float
    tc: float
    dt: float

    @property
    def phi(self) -> float:
        return float(np.exp(-self.dt / self.tc))

    @property
    def F(self) -> np.ndarray:
        p = self.phi
        return np.array([[p, 0.0], [(1 - p) * p, p]])

    @property
    def b(self) -> np.ndarray:
        p = self.phi
        return np.sqrt(1 - p * p) * self.std * np.sqrt(2.0) * np.array([1.0, 1 - p])

    @property
    def stationary(self) -> np.ndarray:
        """Σ = F Σ Fᵀ + b bᵀ."""
        return np.asarray(solve_discrete_lyapunov(self.F, np.outer(self.b, self.b)))

    def power(self, n: np.ndarray) -> np.ndarray:
        """Fⁿ (len(n), 2, 2) in closed form (module docstring)."""
        n = np.asarray(n, float)
        p = self.phi ** n
        out = np.zeros((len(n), 2, 2))
        out[:, 0, 0] = out[:, 1, 1] = p
        out[:, 1, 0] = p * n * (1 - self.phi)
        return out

    def moments(self, n: np.ndarray, mu: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean (len(n), 2) and covariance (len(n), 2, 2) of xₙ from x₀ ~ N(mu, P)."""
        Fn = self.power(n)
        S = self.stationary
        return Fn @ mu, Fn @ (P - S) @ np.swapaxes(Fn, 1, 2) + S

    def paths(self, w: np.ndarray, x0: np.ndarray) -> np.ndarray:
        """States x (N, ..., 2): x[0] = x₀ (..., 2), x[k] = F x[k−1] + b w[k] for k ≥ 1 (standard normals w (N, ...),
        w[0] unused)."""
        p = self.phi
        b = self.b
        e1 = lfilter([b[0]], [1.0, -p], w[1:], axis=0, zi=p * x0[None, ..., 0])[0]
        e2 = lfilter([1 - p], [1.0, -p], e1, axis=0, zi=p * x0[None, ..., 1])[0]
        return np.concatenate([x0[None], np.stack([e1, e2], axis=-1)], axis=0)

    def stationary_start(self, z: np.ndarray) -> np.ndarray:
        """x₀ (..., 2) of the stationary distribution from standard normals z (..., 2); zero for a perfect hover
        (std 0: Σ = 0, which has no Cholesky factor)."""
        if self.std == 0:
            return np.zeros(np.shape(z))
        return z @ np.linalg.cholesky(self.stationary).T

    def posterior(self, s_p: float, s_v: float) -> tuple[np.ndarray, np.ndarray]:
        """K (2, 2) and P (2, 2): the state given the measured position and rate (module docstring)."""
        H = np.array([[0.0, 1.0], [1.0 / self.tc, -1.0 / self.tc]])
        S = self.stationary
        K = S @ H.T @ np.linalg.inv(H @ S @ H.T + np.diag([s_p * s_p, s_v * s_v]))
        return K, S - K @ H @ S

    def from_start(self, free: np.ndarray, x0: np.ndarray) -> np.ndarray:
        """Position errors e₂ (S, N, A) of paths from x₀ (S, A, 2): e₂,ₙ = free + Fⁿ[1] x₀, ``free`` (S, N, A) the
        e₂ of paths from zero driven by the same noise (the process is linear)."""
        return free + np.swapaxes(x0 @ self.power(np.arange(free.shape[1]))[:, 1].T, 1, 2)

    def measure(self, x: np.ndarray) -> np.ndarray:
        """The error-free measurement (position, rate) of states x (..., 2)."""
        return np.stack([x[..., 1], (x[..., 0] - x[..., 1]) / self.tc], axis=-1)


def hover_error(rng: np.random.Generator, t: np.ndarray, std: float, tc: float,
                shape: tuple[int, ...] = ()) -> np.ndarray:
    """States x (N, *shape, 3, 2) of the hover error on the uniform grid t, started stationary; x[..., 1] is the
    position error e₂ of each axis."""
    gm = GaussMarkov(std, tc, float(t[1] - t[0]))
    x0 = gm.stationary_start(rng.standard_normal((*shape, 3, 2)))
    return gm.paths(rng.standard_normal((len(t), *shape, 3)), x0)
