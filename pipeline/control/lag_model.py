"""The tension actuators' first-order lag plus dead time in a controller's prediction (issue 27: an MPC that knows its
actuators; the model identified by pipeline/control/actuator.py from the twin's step responses).

Per cable i, the realised tension τ_i = c_i + s_i follows the desired (commanded) tension u_i with dead time d (one
for every cable: the median of the identified ones) and a first-order lag of time constant T_i and gain g_i,

    ṡ_i(t) = (g_i u_i(t − d) − s_i(t)) / T_i,

anchored at the first command u⁰ (the rig starts at rest with its true tension at u⁰): s(0) = g u⁰, c = (1 − g) u⁰,
so τ = u⁰ until the command changes, and τ → c + g u for a held u (within the fitted window; the twin's PID integral
creeps on after it). With the command held over each control period T (the interface's ZOH) and d = n T + δ,
0 ≤ δ < T, the delayed command over period k is u_{k−n−1} for its first δ and u_{k−n} after, and the exact
discretisation is

    s_{k+1} = a s_k + g (e^{−(T−δ)/T_i} − a) u_{k−n−1} + g (1 − e^{−(T−δ)/T_i}) u_{k−n},   a = e^{−T/T_i},

with the period's mean s̄_k (the tension the platform feels on average over it, what the MPC's held-input platform
model takes) from the integral of the two exponential segments, ∫₀ʰ s = g U h + (s₀ − g U) T_i (1 − e^{−h/T_i}).

Augmented state x = [z (12), s (m), u_{k−1}, …, u_{k−n−1} (m each)], input u_k: :func:`augment` turns the platform's
z_{k+1} = Φ z_k + B τ̄_k + w into x_{k+1} = Φ_a x_k + B_a u_k + w_a, with τ̄_k = C x_k + D u_k + c.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def segment(s0: np.ndarray, u: np.ndarray, h: float, gain: np.ndarray, tc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(s(h), ∫₀ʰ s) of ṡ = (g u − s) / T_c from s(0) = s0 with u held (module docstring)."""
    if h <= 0:
        return s0, np.zeros_like(s0)
    e = np.exp(-h / tc)
    return e * s0 + gain * u * (1 - e), gain * u * h + (s0 - gain * u) * tc * (1 - e)


@dataclass(frozen=True)
class LagModel:
    """Per cable (m,): gain g, time constant T_i (s); the common dead time d (s)."""

    gain: np.ndarray
    time_constant_s: np.ndarray
    delay_s: float

    def discrete(self, period: float) -> Discrete:
        """The exact discretisation at control period T (module docstring)."""
        n = int(np.floor(self.delay_s / period + 1e-9))
        delta = self.delay_s - n * period
        g, tc = np.asarray(self.gain, dtype=float), np.asarray(self.time_constant_s, dtype=float)
        m = len(g)

        def step(s0: np.ndarray, u_old: np.ndarray, u_new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            s1, i1 = segment(s0, u_old, delta, g, tc)
            s2, i2 = segment(s1, u_new, period - delta, g, tc)
            return s2, (i1 + i2) / period

        # the map is linear and diagonal per cable: its coefficients from unit inputs
        one, zero = np.ones(m), np.zeros(m)
        a, alpha = step(one, zero, zero)
        b1, beta1 = step(zero, one, zero)
        b0, beta0 = step(zero, zero, one)
        return Discrete(n, a, b1, b0, alpha, beta1, beta0)


@dataclass(frozen=True)
class Discrete:
    """s_{k+1} = a s_k + b1 u_{k−n−1} + b0 u_{k−n}; s̄_k = α s_k + β1 u_{k−n−1} + β0 u_{k−n} (all (m,))."""

    n: int
    a: np.ndarray
    b1: np.ndarray
    b0: np.ndarray
    alpha: np.ndarray
    beta1: np.ndarray
    beta0: np.ndarray

    @property
    def m(self) -> int:
        return len(self.a)

    @property
    def size(self) -> int:
        """The actuator part of the augmented state: s and the n + 1 last commands."""
        return self.m * (self.n + 2)

    def matrices(self, nz: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For x = [z (nz), s, u_{k−1}, …, u_{k−n−1}]: the actuator rows (A (size, nx), B (size, m)) of x_{k+1} and
        (C (m, nx), D (m, m)) of s̄_k = C x_k + D u_k."""
        m, n = self.m, self.n
        nx = nz + self.size
        eye = np.eye(m)
        col = lambda j: slice(nz + m * (1 + j), nz + m * (2 + j))  # noqa: E731  slot j of x: u_{k−1−j}
        A, B = np.zeros((self.size, nx)), np.zeros((self.size, m))
        C, D = np.zeros((m, nx)), np.zeros((m, m))
        A[:m, nz:nz + m], C[:, nz:nz + m] = np.diag(self.a), np.diag(self.alpha)
        A[:m, col(n)], C[:, col(n)] = np.diag(self.b1), np.diag(self.beta1)                  # u_{k−n−1}
        if n == 0:                                                                              # u_{k−n} = u_k
            B[:m], D = np.diag(self.b0), np.diag(self.beta0)
        else:
            A[:m, col(n - 1)] += np.diag(self.b0)
            C[:, col(n - 1)] += np.diag(self.beta0)
        B[m:2 * m] = eye                                                                        # u_k into slot 0
        for j in range(n):
            A[m * (2 + j):m * (3 + j), col(j)] = eye                                            # slot j → j + 1
        return A, B, C, D

    def start(self, u0: np.ndarray, gain: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The actuator state at rest at the first command u⁰: [s = g u⁰, u⁰ × (n + 1)], and the anchor c."""
        return np.r_[gain * u0, np.tile(u0, self.n + 1)], (1.0 - gain) * u0

    def advance(self, xa: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The actuator state after a period with command u."""
        m, n = self.m, self.n
        s, buf = xa[:m], xa[m:].reshape(n + 1, m)
        u_new = u if n == 0 else buf[n - 1]
        s1 = self.a * s + self.b1 * buf[n] + self.b0 * u_new
        return np.r_[s1, u, buf[:-1].ravel()]


def augment(Phi: np.ndarray, Bd: np.ndarray, w: np.ndarray, act: Discrete,
            anchor: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(Φ_a, B_a, w_a, C, D) of the augmented prediction (module docstring) from the platform's Φ (K, nz, nz),
    B (K, nz, m), w (K, nz); the realised mean tension τ̄_k = C x_k + D u_k + ``anchor``."""
    K, nz, m = Bd.shape
    A, B, C, D = act.matrices(nz)
    nx = nz + act.size
    Pa = np.zeros((K, nx, nx))
    Pa[:, :nz, :nz] = Phi
    Pa[:, :nz, :] += Bd @ C
    Pa[:, nz:, :] = A
    Ba = np.zeros((K, nx, m))
    Ba[:, :nz] = Bd @ D
    Ba[:, nz:] = B
    wa = np.zeros((K, nx))
    wa[:, :nz] = w + Bd @ anchor
    return Pa, Ba, wa, C, D
